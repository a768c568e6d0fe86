#include "ootx.hpp"

#include <cmath>

#include <zlib.h>

namespace deixis::devices {

void OotxDecoder::reset() {
  framing_ = false;
  bits_ = 0;
  bits_since_sync_ = 0;
  length_ = 0;
}

OotxDecoder::Event OotxDecoder::push_bit(bool bit) {
  preamble_ = (preamble_ << 1) | (bit ? 1u : 0u);
  // 17 zeros then a one: a new packet starts here, whatever was in progress.
  if ((preamble_ & 0x3ffffu) == 0x1u) {
    reset();
    framing_ = true;
    return Event::none;
  }
  if (!framing_) return Event::none;
  if (bits_since_sync_ == 16) {
    bits_since_sync_ = 0;
    if (!bit) {
      reset();
      return Event::bad_sync_bit;
    }
    return Event::none;
  }
  ++bits_since_sync_;
  const std::size_t byte = bits_ / 8;
  if (byte >= buffer_.size()) {
    reset();
    return Event::overflow;
  }
  const auto mask = static_cast<std::uint8_t>(0x80u >> (bits_ % 8));
  buffer_[byte] = static_cast<std::uint8_t>(bit ? (buffer_[byte] | mask) : (buffer_[byte] & ~mask));
  ++bits_;
  if (bits_ % 8 != 0) return Event::none;
  const std::size_t have = bits_ / 8;
  if (have < 2) return Event::none;
  const std::size_t length = static_cast<std::size_t>(buffer_[0]) | (static_cast<std::size_t>(buffer_[1]) << 8);
  if (length > kMaxPayload) {
    reset();
    return Event::overflow;
  }
  const std::size_t padded = length + (length & 1u);
  if (have < padded + 6) return Event::none;
  const std::uint8_t* crc_at = buffer_.data() + 2 + padded;
  const std::uint32_t sent = static_cast<std::uint32_t>(crc_at[0]) | (static_cast<std::uint32_t>(crc_at[1]) << 8) |
                             (static_cast<std::uint32_t>(crc_at[2]) << 16) |
                             (static_cast<std::uint32_t>(crc_at[3]) << 24);
  const auto computed = static_cast<std::uint32_t>(crc32(0L, buffer_.data() + 2, static_cast<uInt>(length)));
  framing_ = false;
  bits_ = 0;
  bits_since_sync_ = 0;
  if (sent != computed) {
    ++bad_crcs_;
    return Event::bad_crc;
  }
  length_ = length;
  ++packets_;
  return Event::packet;
}

double half_to_double(std::uint16_t h) {
  const int sign = (h & 0x8000) ? -1 : 1;
  const int exponent = (h >> 10) & 0x1f;
  const int mantissa = h & 0x3ff;
  if (exponent == 0) return sign * std::ldexp(static_cast<double>(mantissa), -24);  // subnormal
  if (exponent == 31) return mantissa ? std::nan("") : sign * HUGE_VAL;
  return sign * std::ldexp(static_cast<double>(mantissa + 1024), exponent - 25);
}

namespace {

double f16(ByteView p, std::size_t at) { return half_to_double(le16(p, at)); }

bool all_finite(const BaseStation& s) {
  for (const SweepCalibration& c : s.calibration)
    for (double v : {c.phase, c.tilt, c.curve, c.gibbous_phase, c.gibbous_magnitude, c.ogee_phase, c.ogee_magnitude})
      if (!std::isfinite(v)) return false;
  return true;
}

Eigen::Vector3d up_vector(ByteView p, std::size_t at) {
  auto s8 = [&](std::size_t i) { return static_cast<double>(static_cast<std::int8_t>(p[i])); };
  return Eigen::Vector3d(s8(at), s8(at + 1), s8(at + 2));
}

}  // namespace

bool parse_ootx_lh2(ByteView p, BaseStation& out) {
  if (p.size < 43) return false;
  BaseStation s = out;
  s.id = le32(p, 2);
  for (int axis = 0; axis < 2; ++axis) {
    SweepCalibration& c = s.calibration[static_cast<std::size_t>(axis)];
    const std::size_t a = static_cast<std::size_t>(axis) * 2;
    c.phase = f16(p, 6 + a);
    c.tilt = f16(p, 10 + a);
    c.curve = f16(p, 16 + a);
    c.gibbous_phase = f16(p, 23 + a);
    c.gibbous_magnitude = f16(p, 27 + a);
    c.ogee_phase = f16(p, 33 + a);
    c.ogee_magnitude = f16(p, 37 + a);
  }
  s.up_station = up_vector(p, 20);
  s.channel = p[31] & 0x7f;
  s.has_calibration = true;
  if (!all_finite(s)) return false;
  out = s;
  return true;
}

bool parse_ootx_lh1(ByteView p, BaseStation& out) {
  if (p.size < 33) return false;
  BaseStation s = out;
  s.id = le32(p, 2);
  for (int axis = 0; axis < 2; ++axis) {
    SweepCalibration& c = s.calibration[static_cast<std::size_t>(axis)];
    const std::size_t a = static_cast<std::size_t>(axis) * 2;
    c = SweepCalibration{};
    c.phase = f16(p, 6 + a);
    c.tilt = std::tan(f16(p, 10 + a));
    c.curve = f16(p, 16 + a);
    c.gibbous_phase = f16(p, 23 + a);
    c.gibbous_magnitude = f16(p, 27 + a);
  }
  s.up_station = up_vector(p, 20);
  s.channel = p[31];
  s.has_calibration = true;
  if (!all_finite(s)) return false;
  out = s;
  return true;
}

}  // namespace deixis::devices
