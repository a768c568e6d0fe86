// Vive device configuration: feature report 0x10 starts a read, 0x11 returns
// it in chunks; the joined chunks are a zlib stream of JSON (model, serial,
// light-sensor positions and normals, IMU calibration).
//
// Frame of the sensor positions and normals: the device's own model frame as
// stored in the JSON (metres), not converted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bytes.hpp"
#include "parse_stats.hpp"
#include "vive_imu.hpp"

namespace deixis::devices {

/// Joins 0x11 chunks ([0x11, n, n payload bytes]; n = 0 ends the stream).
/// Owns the joined bytes. Rejects chunks longer than their report and
/// streams larger than kMaxCompressedBytes.
class ConfigAssembler {
 public:
  static constexpr std::size_t kMaxCompressedBytes = 64 * 1024;
  enum class Step { need_more, done, failed };

  void reset() {
    compressed_.clear();
    done_ = false;
  }
  Step add_chunk(ByteView report_0x11, ParseError* error = nullptr);
  const std::vector<std::uint8_t>& compressed() const { return compressed_; }
  bool done() const { return done_; }

 private:
  std::vector<std::uint8_t> compressed_;
  bool done_ = false;
};

/// Inflates a zlib stream into `out`, refusing more than `max_out` bytes.
/// Returns an empty string on success, otherwise what went wrong.
std::string inflate_zlib(ByteView compressed, std::string& out, std::size_t max_out = 4u << 20);

/// What the configuration says about a device. Owns its strings and arrays.
struct ViveConfig {
  std::string model_number;   ///< "model_number" (or "model_name" on older trackers)
  std::string serial;         ///< "device_serial_number"
  std::string device_class;   ///< "hmd", "controller", "generic_tracker", ...
  int device_vid = 0, device_pid = 0;
  std::vector<Eigen::Vector3d> sensor_positions;  ///< lighthouse_config.modelPoints, metres
  std::vector<Eigen::Vector3d> sensor_normals;    ///< lighthouse_config.modelNormals, unit
  std::vector<int> channel_map;                   ///< per model index, the raw sensor channel it is reported on (libsurvive inverts it)
  ImuCalibration imu;
  /// A frame placed on the device by the configuration: unit axes plus_x and
  /// plus_z and an origin, all in the model frame (light_tracker.hpp makes a Pose of it).
  struct Axes {
    bool present = false;
    Eigen::Vector3d plus_x = Eigen::Vector3d::UnitX(), plus_z = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
  };
  Axes head;      ///< "head": the frame libsurvive and OpenVR report the device's pose in
  Axes imu_axes;  ///< "imu": where the IMU frame sits
  bool is_hmd() const { return device_class == "hmd"; }
  std::size_t sensor_count() const { return sensor_positions.size(); }
  /// The inverse of channel_map for the first `sensors` model indices:
  /// element r is the model index reported on raw channel r (0 .. 63), -1
  /// for none; without a channel map, raw channel k is model index k.
  std::vector<int> model_sensor_of_raw_channel(int sensors) const;
};

/// Parses the inflated JSON. On failure returns nullopt and sets `error`.
std::optional<ViveConfig> parse_config_json(const std::string& json, std::string* error);

/// Inflates and parses; the one call the driver and the fuzzer use.
std::optional<ViveConfig> parse_config_stream(ByteView compressed, std::string* error);

}  // namespace deixis::devices
