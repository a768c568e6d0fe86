// Vive IMU: range-mode feature report 0x01, IMU input report 0x20 (a ring of
// three samples), and the conversion of raw counts to SI units.
//
// Frame: every vector here is in the device's IMU frame, axes exactly as the
// device sends them (no remapping); the configuration's "imu" block (plus_x,
// plus_z, position) places that frame on the device. Units: m/s^2 and rad/s.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "bytes.hpp"
#include "parse_stats.hpp"

namespace deixis::devices {

/// Standard gravity, used to express accelerations in g.
inline constexpr double kStandardGravity = 9.80665;
/// Lighthouse devices time-stamp everything with a 48 MHz tick counter.
inline constexpr double kTicksPerSecond = 48e6;

/// Full-scale ranges of the MPU-6500 class IMU (accel +/-2..16 g, gyro +/-250..2000 deg/s).
struct ImuRanges {
  double accel_full_scale_g = 8.0;
  double gyro_full_scale_dps = 2000.0;
  bool from_device = false;  ///< true when read from feature report 0x01
};

/// Feature report 0x01: [0x01, gyro_mode, accel_mode, ...]; mode m means
/// +/-(250 << m) deg/s and +/-(2 << m) g. Modes above 4 are rejected.
std::optional<ImuRanges> parse_range_modes(ByteView report, ParseError* error = nullptr);

/// Ranges used when a device does not answer report 0x01 (no answer in the
/// capture). Chosen from what captured HMD and tracker data show at rest
/// (HMD: +/-4 g, +/-500 deg/s; everything else: +/-8 g, +/-2000 deg/s),
/// documented in devices/README.md.
ImuRanges fallback_ranges(bool is_hmd);

/// Per-axis calibration from the device configuration: value = raw_si * scale - bias.
struct ImuCalibration {
  Eigen::Vector3d acc_scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d acc_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
};

/// One IMU sample in raw counts, with the device's 48 MHz tick time stamp.
struct RawImuSample {
  std::array<std::int16_t, 3> accel{};
  std::array<std::int16_t, 3> gyro{};
  std::uint32_t ticks = 0;  ///< device clock, wraps every 2^32 / 48e6 = 89.5 s
  std::uint8_t sequence = 0;
};

/// One IMU sample in SI units, IMU frame.
struct ImuSample {
  std::uint64_t ticks = 0;  ///< unwrapped device clock (48 MHz)
  double time_s = 0.0;      ///< ticks / 48e6
  Eigen::Vector3d accel_imu = Eigen::Vector3d::Zero();  ///< m/s^2, includes gravity
  Eigen::Vector3d gyro_imu = Eigen::Vector3d::Zero();   ///< rad/s
};

/// Converts raw counts to SI: counts * full_scale / 32768, then the calibration.
class ImuScaler {
 public:
  ImuScaler() = default;
  ImuScaler(const ImuRanges& ranges, const ImuCalibration& calibration);
  ImuSample scale(const RawImuSample& raw, std::uint64_t unwrapped_ticks) const;
  const ImuRanges& ranges() const { return ranges_; }

 private:
  ImuRanges ranges_{};
  ImuCalibration calibration_{};
  double accel_per_count_ = 8.0 * kStandardGravity / 32768.0;
  double gyro_per_count_ = 2000.0 * 3.14159265358979323846 / 180.0 / 32768.0;
};

/// Report 0x20 decoder. The device re-sends its last three samples in a ring,
/// so each report holds 0..3 new ones: they are returned once each, oldest
/// first, by sequence number.
class ImuReportDecoder {
 public:
  static constexpr std::size_t kReportSize = 52;  ///< 1 id + 3 x 17-byte samples

  struct Batch {
    std::array<RawImuSample, 3> samples{};
    std::size_t count = 0;
  };

  /// Decodes one input report; on error `out.count` is 0 and the error is counted.
  ParseError decode(ByteView report, Batch& out);

  const ParseStats& stats() const { return stats_; }
  std::uint64_t repeated_samples() const { return repeated_; }
  void reset() { *this = ImuReportDecoder{}; }

 private:
  bool have_last_ = false;
  std::uint8_t last_sequence_ = 0;
  ParseStats stats_{};
  std::uint64_t repeated_ = 0;
};

}  // namespace deixis::devices
