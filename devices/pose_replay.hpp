// Replaying a capture into pose streams: every Lighthouse device of a usbmon
// capture (or raw HID recording) is decoded and tracked (light_tracker.hpp)
// against the base stations of a libsurvive configuration file (by default
// the capture's companion CAPTURE.json). What `deixis devices replay --poses`
// writes and the pose tests check. Allocates (it owns whole streams).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base_station.hpp"
#include "io/status.hpp"
#include "light_tracker.hpp"

namespace deixis::devices {

struct DevicePoses {
  std::string serial;
  std::string model_number;
  std::uint16_t vendor_id = 0, product_id = 0;
  std::vector<TrackedPose> poses;  ///< light and fused, in the order produced
  std::vector<ImuSample> imu;      ///< kept for checks (gravity, motion)
  LightTrackerCounts counts;
  Lh2AngleCounts angle_counts;
  Lh1Counts lh1_counts;
  std::vector<BaseStation> ootx_stations;  ///< stations whose calibration arrived by OOTX (channel, id, terms)
  bool lighthouse2 = false;                ///< the device sent Lighthouse 2 sweeps
  Pose head_model, imu_model;
  double lh1_angle_bias_rad = 0.0;         ///< Lighthouse 1: the receiver's angle bias at the end (LightTracker)
};

struct PoseReplay {
  std::vector<BaseStation> stations;
  std::vector<DevicePoses> devices;  ///< devices with a configuration and light
};

/// `stations_path` empty: CAPTURE.json. Errors name the file.
Result<PoseReplay> replay_poses(const std::string& capture_path, const std::string& stations_path = "",
                                const LightTrackerSettings& settings = {});

/// Writes the pose streams as CSV (header documented in devices/README.md)
/// through io/file_io.hpp's atomic writer.
Status write_poses_csv(const PoseReplay& replay, const std::string& path);

/// The CSV text (for tests and standard output).
std::string poses_csv(const PoseReplay& replay);

}  // namespace deixis::devices
