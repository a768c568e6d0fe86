// deixis's own base-station calibration (issue 12): one device lies still for
// a few seconds; each visible station's pose relative to the device is solved
// from that station's angles alone (LightPoseSolver with one station and
// min_seed_stations = 1), averaged over the still segment with outliers
// rejected, and the world is defined from the device:
//   - origin: the device's head frame (the point the pose CSV reports);
//   - +z (up, libsurvive's convention): the mean accelerometer over the
//     segment (specific force at rest points up), through the
//     configuration's imu frame into the model frame;
//   - +y (forward; OpenVR's -z forward is world +y, tracking_source.hpp):
//     the head frame's -z projected on the floor, or, when that is within
//     30 degrees of vertical (a device lying on its back), its +y;
//     +x = y x z.
// Calibration terms (fcal): each station's OOTX when its packet completed
// anywhere in the recording, else the fallback file's (a libsurvive .json)
// station of that channel; a station with neither is skipped (noted).
//
// Output: libsurvive-style "lighthouseN" blocks (base_station.hpp reads them
// back), so `deixis devices replay --stations` / `track --stations` take it.
//
// This runs once: it allocates (it keeps every angle batch and IMU sample).
// The per-sample tracker path is untouched.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "base_station.hpp"
#include "io/status.hpp"
#include "lh1_angles.hpp"
#include "lh2_angles.hpp"
#include "light_solver.hpp"
#include "sweep_reading.hpp"
#include "tick_clock.hpp"
#include "vive_config.hpp"
#include "vive_driver.hpp"

namespace deixis::devices {

struct StationCalibrationSettings {
  double still_seconds = 3.0;            ///< length of the still segment used
  double earliest_start_s = 0.0;         ///< the segment starts no earlier than this (host seconds from the first report)
  double block_s = 0.25;                 ///< still-ness is judged per block of this length (host time)
  double max_gyro_radps = 0.1;           ///< a still block's mean |gyro| (bias-calibrated) is below this
  double max_gyro_spread_radps = 0.05;   ///< ... and every sample within this of the block's mean
  double max_accel_spread_mps2 = 0.5;    ///< ... every accelerometer sample within this of the block's mean
  double accel_tolerance = 0.05;         ///< ... and the mean's magnitude within this fraction of 1 g
  int min_solves = 5;                    ///< a station needs this many solves in the segment
  double window_turns = 1.05;            ///< angles older than this many rotor turns are not used
  double outlier_mads = 4.0;             ///< solves further than this x 1.4826 x MAD from the median are rejected ...
  double outlier_floor_m = 0.002;        ///< ... but never within this (position) ...
  double outlier_floor_rad = 0.002;      ///< ... or this (orientation)
  LightSolverSettings solver;            ///< min_seed_stations is forced to 1
};

enum class CalibrationFailure : std::uint8_t { none, device_not_found, no_imu, no_still_segment, no_station };

struct CalibratedStation {
  BaseStation station;            ///< index, channel, id, calibration, station_world (in the new world)
  bool calibration_from_ootx = false;
  int solves = 0;                 ///< single-station solves in the segment
  int kept = 0;                   ///< after outlier rejection
  double spread_m = 0.0;          ///< rms distance of the kept solves' station positions from their mean
  double spread_rad = 0.0;        ///< rms angle of the kept solves' orientations from their mean
  double mean_rms_rad = 0.0;      ///< mean angle residual of the kept solves
  double final_rms_rad = 0.0;     ///< rms residual of the final fit of the segment's median angles
  int final_angles = 0;           ///< angles in that fit
  Pose station_model;             ///< the station in the device's model frame (the final fit; else the averaged solves)
  std::vector<LightMeasurement> median_angles;  ///< the final fit's input (station index = channel), for checks
};

struct StationCalibration {
  std::string serial, model_number;
  /// Lighthouse 1 stations (the device saw no Lighthouse 2 light): each
  /// station's `channel` is its mode (its OOTX's, else 1 for the cycle's
  /// first flash and 2 for the second), as the tracker reads them.
  bool lighthouse1 = false;
  std::vector<CalibratedStation> stations;  ///< in channel (Lighthouse 1: slot) order
  double segment_start_s = 0.0, segment_end_s = 0.0;  ///< host seconds from the first report
  Eigen::Vector3d up_model = Eigen::Vector3d::UnitZ();  ///< measured up, model frame
  Pose head_world;                ///< the device's head frame in the new world (origin zero)
  Pose world_model;               ///< model frame -> new world
  Pose head_model;                ///< head frame in the model frame (the configuration's)
  bool forward_from_y = false;    ///< forward from the head frame's +y (its -z was near vertical)
  std::vector<std::string> notes; ///< stations seen but skipped, and why
  std::vector<Eigen::Vector3d> sensor_positions;  ///< the device's model (its configuration), for checks
};

struct StationCalibrationResult {
  StationCalibration value;
  Status status;
  CalibrationFailure failure = CalibrationFailure::none;
  explicit operator bool() const noexcept { return status.is_ok(); }
};

/// Records one device's decoded events for the calibration (a ViveEventSink).
/// Allocates per event (it keeps everything); not for the real-time path.
class StationCalibrationRecorder final : public ViveEventSink {
 public:
  explicit StationCalibrationRecorder(const ViveConfig& config, const StationCalibrationSettings& settings = {});

  /// The host time of the report about to be decoded.
  void begin_report(std::uint64_t host_ns);
  void on_imu(const ImuSample& s) override;
  void on_light(const LightPulse& p) override;
  void on_sync(const LightSync& s) override;

  /// Channels whose sweeps were seen (bit c: channel c).
  std::uint32_t channels_seen() const { return channels_seen_; }
  /// Channels whose OOTX packet has completed.
  std::uint32_t channels_with_ootx() const;
  /// Lighthouse 1 cycle slots whose sweeps were seen (bit s: slot s), and those whose OOTX completed.
  std::uint32_t lh1_slots_seen() const { return lh1_slots_seen_; }
  std::uint32_t lh1_slots_with_ootx() const;
  /// Host seconds covered so far.
  double seconds() const;

  /// Solves the calibration from what was recorded. `fallback` supplies
  /// calibration terms (and ids) for stations whose OOTX did not complete.
  StationCalibrationResult solve(const std::vector<BaseStation>& fallback) const;

 private:
  using Reading = SweepReading;
  struct Batch {
    bool lh1 = false;
    int channel = 0;  // Lighthouse 1: the slot
    std::uint64_t host_ns = 0;
    std::vector<LightMeasurement> m;
  };
  struct Imu {
    std::uint64_t host_ns = 0;
    Eigen::Vector3d accel, gyro;
  };

  ViveConfig config_;
  StationCalibrationSettings settings_;
  std::vector<int> raw_to_model_;
  int sensor_count_ = 0;
  Lh2AngleDecoder angles_;
  std::vector<std::array<std::array<Reading, 2>, kMaxSensors>> readings_;  // [channel][sensor][plane]
  Lh1AngleDecoder lh1_;
  Lh1AngleDecoder::Events lh1_events_{};
  std::array<std::array<std::array<Reading, 2>, kMaxSensors>, 2> lh1_readings_{};  // [slot][sensor][rotor]
  std::uint32_t lh1_slots_seen_ = 0;
  std::vector<Batch> batches_;
  std::vector<Imu> imu_;
  std::uint32_t channels_seen_ = 0;
  TickClock clock_;
  std::uint64_t host_ns_ = 0;
  bool have_first_host_ = false;
  std::uint64_t first_host_ns_ = 0;
};

/// The calibration from a capture (usbmon pcap or raw HID recording): the
/// device with `serial` (empty: the first device with a light-sensor
/// configuration and light), calibration fallback from `fallback_path` (empty:
/// CAPTURE.json when it exists; the file is then used for fcal terms only).
StationCalibrationResult calibrate_from_capture(const std::string& capture_path, const std::string& serial,
                                                const std::string& fallback_path,
                                                const StationCalibrationSettings& settings = {});

/// The stations as libsurvive configuration text ("lighthouseN" blocks, pose
/// x y z qw qx qy qz), which parse_libsurvive_config reads back;
/// `generation` is written as "lighthouse-gen" (the reader ignores it).
std::string stations_file_text(const std::vector<BaseStation>& stations, int generation = 2);

/// Writes stations_file_text atomically (io/file_io.hpp).
Status write_stations_file(const std::vector<BaseStation>& stations, const std::string& path, int generation = 2);

/// The stations of a calibration, as a BaseStation list.
std::vector<BaseStation> calibrated_stations(const StationCalibration& c);

}  // namespace deixis::devices
