#include "vive_light.hpp"

namespace deixis::devices {

std::uint32_t nearest_ticks24(std::uint32_t ticks24, std::uint32_t reference) {
  const std::uint32_t base = (reference & 0xff000000u) | (ticks24 & 0x00ffffffu);
  std::uint32_t best = base;
  auto distance = [&](std::uint32_t t) {
    const auto d = static_cast<std::int32_t>(t - reference);
    return d < 0 ? -static_cast<std::int64_t>(d) : static_cast<std::int64_t>(d);
  };
  for (std::uint32_t cand : {base - 0x01000000u, base + 0x01000000u}) {
    if (distance(cand) < distance(best)) best = cand;
  }
  return best;
}

std::uint32_t latest_ticks24(std::uint32_t ticks24, std::uint32_t reference, std::uint32_t slack) {
  const std::uint32_t limit = reference + slack;
  const std::uint32_t t = (limit & 0xff000000u) | (ticks24 & 0x00ffffffu);
  return static_cast<std::int32_t>(t - limit) > 0 ? t - 0x01000000u : t;
}

ParseError decode_raw_mode1(ByteView p, std::uint32_t reference, LightBatch& out) {
  std::size_t i = 0;
  int channel = -1;
  while (i < p.size) {
    const std::uint8_t b = p[i];
    if (b & 0x01) {
      // Channel byte: cccc ?F?1; bits 1 and 3 have never been seen set.
      if (b & 0x0a) return ParseError::unknown_event;
      channel = b >> 4;
      ++i;
      continue;
    }
    if (i + 4 > p.size) return ParseError::truncated;
    if (channel < 0) return ParseError::bad_field;
    const std::uint32_t w = le32(p, i);
    i += 4;
    if ((w & 0x02) == 0) {
      LightSync s;
      s.channel = static_cast<std::uint8_t>(channel);
      s.ticks = nearest_ticks24((w >> 2) & 0xffffffu, reference);
      s.ootx = (w >> 26) & 1u;
      s.g = (w >> 27) & 1u;
      if (!out.add(s)) return ParseError::oversized;
    } else {
      LightPulse e;
      e.sensor = static_cast<std::uint8_t>(w >> 27);
      e.channel = static_cast<std::uint8_t>(channel);
      e.start_ticks = nearest_ticks24((w >> 3) & 0xffffffu, reference);
      if (!out.add(e)) return ParseError::oversized;
    }
  }
  return ParseError::none;
}

ParseError decode_watchman_lh1_light(ByteView d, std::uint32_t reference, LightBatch& out) {
  const std::size_t n = d.size;
  if (n == 0) return ParseError::none;
  if (n < 5) return ParseError::truncated;  // one sensor byte, one delta, three time bytes

  constexpr std::size_t kMaxTimes = 16;  // 8 pulses: two edges each
  std::array<std::uint32_t, kMaxTimes> times{};
  const std::uint32_t end24 = static_cast<std::uint32_t>(d[n - 3]) | (static_cast<std::uint32_t>(d[n - 2]) << 8) |
                              (static_cast<std::uint32_t>(d[n - 1]) << 16);
  // The light arrives late over the radio (up to ~170 ms behind the message's
  // time in vive_cal's controller, more than half the 24-bit range), never
  // ahead of it: the newest edge is the latest time at or before the message
  // time (whose low 16 bits are not sent, hence the slack).
  times[0] = latest_ticks24(end24, reference, 0x40000u);
  std::size_t deltas = 0;

  // Deltas are read backwards from just before the time stamp; each ends
  // (reading backwards) at a byte with bit 7 set. Stop once the bytes left
  // at the front are exactly the sensor bytes the edges imply.
  std::ptrdiff_t pos = static_cast<std::ptrdiff_t>(n) - 4;
  while (static_cast<std::ptrdiff_t>(deltas >> 1) < pos) {
    std::uint32_t value = 0;
    int width = 0;
    bool complete = false;
    while (pos >= 0) {
      const std::uint8_t b = d[static_cast<std::size_t>(pos--)];
      value = (value << 7) | (b & 0x7fu);
      if (++width > 4) return ParseError::bad_field;
      if (b & 0x80) {
        complete = true;
        break;
      }
    }
    if (!complete) return ParseError::bad_field;
    if (deltas + 1 >= kMaxTimes) return ParseError::oversized;
    times[deltas + 1] = times[deltas] - value;
    ++deltas;
  }
  const std::size_t edge_count = deltas + 1;
  if (edge_count % 2 != 0) return ParseError::bad_field;
  const std::size_t pulses = edge_count / 2;
  if (static_cast<std::size_t>(pos + 1) != pulses) return ParseError::bad_field;

  // Pulses are listed by falling edge, newest first; each names how many
  // other edges lie between its falling and rising edge.
  std::uint32_t used = 0;
  std::size_t fall = 0;
  for (std::size_t k = 0; k < pulses; ++k) {
    while (fall < edge_count && (used & (1u << fall))) ++fall;
    if (fall >= edge_count) return ParseError::bad_field;
    const std::size_t rise = fall + 1 + (d[k] & 0x07u);
    if (rise >= edge_count || (used & (1u << rise))) return ParseError::bad_field;
    used |= (1u << fall) | (1u << rise);
    const std::uint32_t length = times[fall] - times[rise];
    if (length > 0xffffu) return ParseError::bad_field;
    LightPulse e;
    e.sensor = static_cast<std::uint8_t>(d[k] >> 3);
    e.start_ticks = times[rise];
    e.length_ticks = length;
    if (!out.add(e)) return ParseError::oversized;
    ++fall;
  }
  return ParseError::none;
}

ParseError LightReportDecoder::decode(ByteView r, std::uint32_t reference, LightBatch& out) {
  out.clear();
  auto fail = [&](ParseError e) {
    stats_.reject(e);
    return e;
  };
  if (r.size < 1) return fail(ParseError::truncated);
  if (r.size > 64) return fail(ParseError::oversized);
  switch (r[0]) {
    case 0x21: {
      if (r.size < 1 + 7 * 8) return fail(ParseError::truncated);
      for (std::size_t i = 0; i < 7; ++i) {
        const std::size_t o = 1 + 8 * i;
        const std::uint16_t sensor = le16(r, o);
        if (sensor > 0xfd) continue;  // 0xffff pads unused slots
        if (sensor > 0xff) return fail(ParseError::bad_field);
        out.add(LightPulse{static_cast<std::uint8_t>(sensor), 255, le32(r, o + 4), le16(r, o + 2)});
      }
      break;
    }
    case 0x25: {
      if (r.size < 1 + 9 * 7) return fail(ParseError::truncated);
      for (std::size_t i = 0; i < 9; ++i) {
        const std::size_t o = 1 + 7 * i;
        if (r[o] > 0xfd) continue;
        out.add(LightPulse{r[o], 255, le32(r, o + 3), le16(r, o + 1)});
      }
      break;
    }
    case 0x28: {
      if (r.size < 2) return fail(ParseError::truncated);
      const std::size_t n = r[1];
      if (2 + n > r.size) return fail(ParseError::bad_field);
      const ParseError e = decode_raw_mode1(r.sub(2, n), reference, out);
      if (e != ParseError::none) return fail(e);
      break;
    }
    default:
      return fail(ParseError::wrong_id);
  }
  ++stats_.accepted;
  return ParseError::none;
}

}  // namespace deixis::devices
