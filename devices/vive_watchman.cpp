#include "vive_watchman.hpp"

namespace deixis::devices {

namespace {

constexpr std::size_t kImuBytes = 13;  // fine time byte + 3 x i16 accel + 3 x i16 gyro

RawImuSample read_imu(ByteView p, std::size_t o, std::uint16_t time) {
  RawImuSample s;
  s.ticks = (static_cast<std::uint32_t>(time) << 16) | (static_cast<std::uint32_t>(p[o]) << 8);
  for (std::size_t k = 0; k < 3; ++k) {
    s.accel[k] = le16s(p, o + 1 + 2 * k);
    s.gyro[k] = le16s(p, o + 7 + 2 * k);
  }
  return s;
}

// Input flags "-----tmb": button byte, trigger byte, 4-byte trackpad, in that
// order; all clear means a second-generation block (0xa1 + 7 bytes, Index).
// Fields an event does not carry keep their last reported value (`held`).
ParseError read_input(ByteView p, std::size_t& pos, std::uint8_t flags, const ButtonState& held, WatchmanEvents& out) {
  ButtonState b = out.button_count ? out.buttons[out.button_count - 1] : held;
  if (flags & 0x07) {
    if (flags & 0x01) {
      if (pos + 1 > p.size) return ParseError::truncated;
      b.pressed = p[pos++];
    }
    if (flags & 0x04) {
      if (pos + 1 > p.size) return ParseError::truncated;
      b.trigger = static_cast<std::uint16_t>(p[pos++] << 7);
      b.has_trigger = true;
    }
    if (flags & 0x02) {
      if (pos + 4 > p.size) return ParseError::truncated;
      b.touch_x = le16s(p, pos);
      b.touch_y = le16s(p, pos + 2);
      b.has_touch = true;
      pos += 4;
    }
  } else {
    if (pos + 8 > p.size) return ParseError::truncated;
    if (p[pos] != 0xa1) return ParseError::unknown_event;
    pos += 8;
    return ParseError::none;  // finger proximity and grip force: not a button change
  }
  if (out.button_count < out.buttons.size()) out.buttons[out.button_count++] = b;
  return ParseError::none;
}

}  // namespace

void WatchmanDecoder::on_host_feature(ByteView s) {
  // ff 87 06 01 <m> 00 02 00 00: m = 0 Lighthouse 1 light, m = 1 raw mode 1 (Lighthouse 2).
  if (s.size >= 5 && s[0] == 0xff && s[1] == 0x87 && s[2] == 0x06) {
    light_mode_ = s[4] == 0x01 ? WatchmanLightMode::raw_mode1 : WatchmanLightMode::lighthouse1;
  }
}

ParseError WatchmanDecoder::decode(ByteView r, WatchmanEvents& out) {
  out.clear();
  auto fail = [&](ParseError e) {
    stats_.reject(e);
    return e;
  };
  if (r.size < 1) return fail(ParseError::truncated);
  if (r.size > 64) return fail(ParseError::oversized);
  std::size_t messages = 0;
  switch (r[0]) {
    case 0x23: messages = 1; break;
    case 0x24: messages = 2; break;
    case 0x26:
      out.turned_off = true;
      ++stats_.accepted;
      return ParseError::none;
    default: return fail(ParseError::wrong_id);
  }
  if (r.size < 1 + messages * kMessageSize) return fail(ParseError::truncated);
  ParseError first = ParseError::none;
  for (std::size_t m = 0; m < messages; ++m) {
    const ParseError e = decode_message(r.sub(1 + m * kMessageSize, kMessageSize), out);
    if (e != ParseError::none) {
      ++rejected_messages_;
      if (first == ParseError::none) first = e;
    }
  }
  if (out.button_count > 0) held_ = out.buttons[out.button_count - 1];
  if (first != ParseError::none) return fail(first);
  ++stats_.accepted;
  return ParseError::none;
}

ParseError WatchmanDecoder::decode_message(ByteView m, WatchmanEvents& out) {
  const std::uint8_t length = m[1];
  if (length == 0) return ParseError::none;  // idle slot
  const std::size_t payload_size = static_cast<std::size_t>(length) - 1;
  if (3 + payload_size > m.size) return ParseError::bad_field;
  const auto time = static_cast<std::uint16_t>((m[0] << 8) | m[2]);
  const ByteView payload = m.sub(3, payload_size);

  // Decode into a scratch copy so a failed message leaves `out` untouched.
  scratch_ = out;
  const ParseError e = decode_payload(grammar_, payload, time, scratch_);
  if (e == ParseError::none) {
    evidence_for_other_ = 0;
    out = scratch_;
    return e;
  }
  const WatchmanGrammar other = grammar_ == WatchmanGrammar::events ? WatchmanGrammar::flags : WatchmanGrammar::events;
  scratch_ = out;
  if (decode_payload(other, payload, time, scratch_) != ParseError::none) {
    evidence_for_other_ = 0;
    return e;
  }
  if (++evidence_for_other_ < 3) return e;
  grammar_ = other;
  evidence_for_other_ = 0;
  ++grammar_switches_;
  out = scratch_;
  return ParseError::none;
}

ParseError WatchmanDecoder::decode_payload(WatchmanGrammar g, ByteView p, std::uint16_t time,
                                           WatchmanEvents& out) const {
  return g == WatchmanGrammar::events ? decode_events(p, time, out) : decode_flags(p, time, out);
}

ParseError WatchmanDecoder::decode_events(ByteView p, std::uint16_t time, WatchmanEvents& out) const {
  std::size_t pos = 0;
  // Events start with 111xxxxx; light data never does (sensor ids stop at 23).
  while (pos < p.size && (p[pos] >> 5) == 0x7) {
    const std::uint8_t flags = p[pos++];
    if (flags & 0x10) {
      const ParseError e = read_input(p, pos, flags & 0x07, held_, out);
      if (e != ParseError::none) return e;
    } else {
      if (flags & 0x06) return ParseError::unknown_event;
      if (flags & 0x01) {
        if (pos + 1 > p.size) return ParseError::truncated;
        out.battery = p[pos++];
        out.has_battery = true;
      }
    }
    if (flags & 0x08) {
      if (pos + kImuBytes > p.size) return ParseError::truncated;
      if (out.imu_count < out.imu.size()) out.imu[out.imu_count++] = read_imu(p, pos, time);
      pos += kImuBytes;
    }
  }
  return decode_watchman_lh1_light(p.sub(pos, p.size - pos), static_cast<std::uint32_t>(time) << 16, out.light);
}

ParseError WatchmanDecoder::decode_flags(ByteView p, std::uint16_t time, WatchmanEvents& out) const {
  if (p.size == 0) return ParseError::none;
  // Flags: 0x80 IMU, 0x40 two unknown bytes, 0x20 input, 0x10 light follows.
  const std::uint8_t flags = p[0];
  std::size_t pos = 1;
  if (flags & 0x80) {
    if (pos + kImuBytes > p.size) return ParseError::truncated;
    if (out.imu_count < out.imu.size()) out.imu[out.imu_count++] = read_imu(p, pos, time);
    pos += kImuBytes;
  }
  if (flags & 0x40) {
    if (pos + 2 > p.size) return ParseError::truncated;
    pos += 2;
  }
  if (flags & 0x20) {
    if (pos + 1 > p.size) return ParseError::truncated;
    const std::uint8_t input_flags = p[pos++];
    const ParseError e = read_input(p, pos, input_flags, held_, out);
    if (e != ParseError::none) return e;
  }
  const ByteView rest = p.sub(pos, p.size - pos);
  const std::uint32_t reference = static_cast<std::uint32_t>(time) << 16;
  if (flags & 0x10) {
    return light_mode_ == WatchmanLightMode::raw_mode1 ? decode_raw_mode1(rest, reference, out.light)
                                                       : decode_watchman_lh1_light(rest, reference, out.light);
  }
  return rest.size == 0 ? ParseError::none : ParseError::oversized;
}

}  // namespace deixis::devices
