#include "vive_imu.hpp"

#include <cmath>
#include <utility>

namespace deixis::devices {

const char* to_string(ParseError e) {
  switch (e) {
    case ParseError::none: return "none";
    case ParseError::truncated: return "truncated";
    case ParseError::oversized: return "oversized";
    case ParseError::wrong_id: return "wrong report id";
    case ParseError::bad_field: return "field out of range";
    case ParseError::unknown_event: return "unknown event type";
  }
  return "unknown";
}

std::optional<ImuRanges> parse_range_modes(ByteView report, ParseError* error) {
  auto fail = [&](ParseError e) {
    if (error) *error = e;
    return std::optional<ImuRanges>{};
  };
  if (report.size < 3) return fail(ParseError::truncated);
  if (report.size > 65) return fail(ParseError::oversized);
  if (report[0] != 0x01) return fail(ParseError::wrong_id);
  const unsigned gyro_mode = report[1];
  const unsigned accel_mode = report[2];
  if (gyro_mode > 4 || accel_mode > 4) return fail(ParseError::bad_field);
  ImuRanges r;
  r.gyro_full_scale_dps = static_cast<double>(250u << gyro_mode);
  r.accel_full_scale_g = static_cast<double>(2u << accel_mode);
  r.from_device = true;
  if (error) *error = ParseError::none;
  return r;
}

ImuRanges fallback_ranges(bool is_hmd) {
  ImuRanges r;
  r.accel_full_scale_g = is_hmd ? 4.0 : 8.0;
  r.gyro_full_scale_dps = is_hmd ? 500.0 : 2000.0;
  r.from_device = false;
  return r;
}

ImuScaler::ImuScaler(const ImuRanges& ranges, const ImuCalibration& calibration)
    : ranges_(ranges),
      calibration_(calibration),
      accel_per_count_(ranges.accel_full_scale_g * kStandardGravity / 32768.0),
      gyro_per_count_(ranges.gyro_full_scale_dps * 3.14159265358979323846 / 180.0 / 32768.0) {}

ImuSample ImuScaler::scale(const RawImuSample& raw, std::uint64_t unwrapped_ticks) const {
  ImuSample s;
  s.ticks = unwrapped_ticks;
  s.time_s = static_cast<double>(unwrapped_ticks) / kTicksPerSecond;
  for (int i = 0; i < 3; ++i) {
    s.accel_imu[i] = raw.accel[static_cast<std::size_t>(i)] * accel_per_count_ * calibration_.acc_scale[i] -
                     calibration_.acc_bias_mps2[i];
    s.gyro_imu[i] = raw.gyro[static_cast<std::size_t>(i)] * gyro_per_count_ * calibration_.gyro_scale[i] -
                    calibration_.gyro_bias_radps[i];
  }
  return s;
}

ParseError ImuReportDecoder::decode(ByteView report, Batch& out) {
  out.count = 0;
  auto fail = [&](ParseError e) {
    stats_.reject(e);
    return e;
  };
  if (report.size < 1) return fail(ParseError::truncated);
  if (report[0] != 0x20) return fail(ParseError::wrong_id);
  if (report.size < kReportSize) return fail(ParseError::truncated);
  if (report.size > 64) return fail(ParseError::oversized);

  std::array<RawImuSample, 3> ring{};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t o = 1 + 17 * i;
    for (std::size_t k = 0; k < 3; ++k) {
      ring[i].accel[k] = le16s(report, o + 2 * k);
      ring[i].gyro[k] = le16s(report, o + 6 + 2 * k);
    }
    ring[i].ticks = le32(report, o + 12);
    ring[i].sequence = report[o + 16];
  }

  // The ring holds three consecutive sequence numbers; the oldest is the one
  // the other two are 1 and 2 ahead of (mod 256).
  std::size_t oldest = 3;
  for (std::size_t i = 0; i < 3 && oldest == 3; ++i) {
    bool ok = true;
    for (std::size_t j = 0; j < 3; ++j) {
      const auto ahead = static_cast<std::uint8_t>(ring[j].sequence - ring[i].sequence);
      if (ahead > 2) ok = false;
    }
    if (ok) oldest = i;
  }
  if (oldest == 3) return fail(ParseError::bad_field);

  if (!have_last_) {
    last_sequence_ = static_cast<std::uint8_t>(ring[oldest].sequence - 1);
    have_last_ = true;
  }
  // Ahead of the last kept sample by 1..127 means new; anything else was seen.
  std::array<std::pair<std::uint8_t, std::size_t>, 3> fresh{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto ahead = static_cast<std::uint8_t>(ring[i].sequence - last_sequence_);
    if (ahead >= 1 && ahead < 128) {
      fresh[n++] = {ahead, i};
    } else {
      ++repeated_;
    }
  }
  for (std::size_t a = 1; a < n; ++a)  // at most three: insertion sort by age
    for (std::size_t b = a; b > 0 && fresh[b].first < fresh[b - 1].first; --b) std::swap(fresh[b], fresh[b - 1]);
  for (std::size_t k = 0; k < n; ++k) out.samples[k] = ring[fresh[k].second];
  out.count = n;
  if (n > 0) last_sequence_ = out.samples[n - 1].sequence;
  ++stats_.accepted;
  return ParseError::none;
}

}  // namespace deixis::devices
