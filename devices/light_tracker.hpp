// One Lighthouse device's light turned into poses: decoded sync and sweep
// events (vive_driver.hpp) become angles (lh2_angles.hpp; Lighthouse 1:
// lh1_angles.hpp), each base station's newest angles per sensor are kept,
// and at every sync (Lighthouse 1: every cycle) a pose is solved
// (light_solver.hpp) from the angles of the last rotor turn of every station
// (Lighthouse 1: the last four cycles, both rotors of both stations).
// Optional IMU fusion (pose_filter.hpp) runs at IMU rate on top.
//
// Frames: poses are of the device's model frame (the configuration's sensor
// frame) and of its "head" frame (the configuration's head block: for trackers
// the mounting point; identity when absent) in the base stations' world
// (base_station.hpp). Times: device ticks (48 MHz), unwrapped to 64 bits.
//
// Per-event calls allocate nothing; construction copies the configuration.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "base_station.hpp"
#include "lh1_angles.hpp"
#include "lh2_angles.hpp"
#include "light_solver.hpp"
#include "pose_filter.hpp"
#include "sweep_reading.hpp"
#include "tick_clock.hpp"
#include "vive_config.hpp"
#include "vive_driver.hpp"

namespace deixis::devices {

/// One pose out of the tracker.
struct TrackedPose {
  enum class Kind : std::uint8_t { light, fused };
  Kind kind = Kind::light;
  std::uint64_t device_ticks = 0;  ///< unwrapped device clock of the pose
  std::uint64_t host_ns = 0;       ///< host time of the report that produced it
  Pose model_world;                ///< device model frame -> world
  Pose head_world;                 ///< device head frame -> world (what libsurvive and OpenVR report)
  std::uint32_t station_mask = 0;  ///< bit i: the tracker's station i contributed (light poses; fused: the last light pose's)
  double rms_rad = 0.0;            ///< angle residual of the light solve
  std::array<float, kMaxStations> station_mean_abs_rad{};  ///< per station: mean |residual| of its angles (0: not used)
  int used = 0, rejected = 0;
  double light_age_s = 0.0;        ///< fused: time since the last light pose
};

/// Receives poses; called on the device's reading thread, must not block.
class PoseSink {
 public:
  virtual ~PoseSink() = default;
  virtual void on_pose(const TrackedPose&) = 0;
};

struct LightTrackerSettings {
  LightSolverSettings solver;
  /// Angles older than this many rotor turns of their station are not used.
  double window_turns = 1.05;
  /// A light pose implying more than this speed (plus jump_margin_m) or turn
  /// rate (plus 0.1 rad) since the last one is dropped as a bad fit.
  double max_speed_mps = 8.0;
  double jump_margin_m = 0.01;
  double max_turn_radps = 40.0;
  /// With the IMU filter tracking, a light pose further than this from its prediction is dropped.
  double filter_gate_m = 0.015;
  /// A first pose seen by only two stations is held back (and re-seeded each
  /// solve) until a third station agrees or this long has passed.
  double confirm_s = 0.5;
  /// Without a confirmed pose, a seed is tried at most once per this long (device time).
  double seed_interval_s = 0.02;
  /// Fuse with the IMU (when the device sends one).
  bool fuse_imu = true;
  PoseFilterSettings filter;
};

struct LightTrackerCounts {
  std::uint64_t solves = 0, solve_failures = 0, seeds = 0;
  std::uint64_t unknown_channel = 0;  ///< sweeps from a channel no configured station uses (or whose station serves a Lighthouse 1 slot)
  std::uint64_t unmapped_sensor = 0;  ///< sweeps whose sensor is not in the channel map
  std::uint64_t lh1_unidentified = 0; ///< Lighthouse 1 sweeps of a slot no station is known for (no OOTX yet, no station of its mode)
  std::uint64_t fused = 0;
  std::uint64_t stations_left_out = 0;
  std::uint64_t jumps_rejected = 0;     ///< light poses dropped as impossible jumps  ///< solves that found a station inconsistent and left it out
};

/// Note on time: light poses carry light ticks; fused poses carry the IMU's
/// unwrapped ticks (the driver re-bases those after a device clock reset).
/// Light corrections reach the filter in arrival order, stamped with the
/// newest IMU time.

class LightTracker final : public ViveEventSink {
 public:
  /// Copies what it needs from `config` and `stations` (stations with a pose
  /// and calibration are used). `sink` is borrowed and must outlive the tracker.
  LightTracker(const ViveConfig& config, const std::vector<BaseStation>& stations, PoseSink& sink,
               const LightTrackerSettings& settings = {});

  /// The host time of the report about to be decoded (for the poses' host_ns).
  void begin_report(std::uint64_t host_ns) { host_ns_ = host_ns; }

  void on_imu(const ImuSample& s) override;
  void on_light(const LightPulse& p) override;
  void on_sync(const LightSync& s) override;

  const LightTrackerCounts& counts() const { return counts_; }
  const Lh2AngleDecoder& angles() const { return angles_; }
  const Lh1AngleDecoder& lh1_angles() const { return lh1_; }
  /// Lighthouse 1: the configuration station a cycle slot stands for (by its OOTX id once decoded, until then by mode), -1 if none.
  int lh1_station_of_slot(int slot) const { return lh1_slot_station_[static_cast<std::size_t>(slot & 1)]; }
  /// Lighthouse 1: the receiver's common angle bias (rad; measured = model +
  /// bias) estimated so far from two-station fits, removed from its angles.
  double lh1_angle_bias_rad() const { return lh1_angle_bias_rad_; }
  const std::vector<BaseStation>& stations() const { return stations_; }
  /// Head frame in the model frame, from the configuration.
  const Pose& head_model() const { return head_model_; }
  /// IMU frame in the model frame, from the configuration.
  const Pose& imu_model() const { return imu_model_; }

 private:
  using Reading = SweepReading;
  void solve(std::uint64_t now_ticks, bool lh1);
  void on_lh1_pulse(const LightPulse& p);
  void on_lh1_event(const Lh1Event& e);
  void clear_lh1_readings(int station);
  std::uint32_t lh1_slot_mask() const {
    std::uint32_t m = 0;
    for (int st : lh1_slot_station_)
      if (st >= 0) m |= 1u << st;
    return m;
  }
  int mapped_sensor(int raw);

  std::vector<BaseStation> stations_;
  std::array<int, kLh2Channels> station_of_channel_{};
  std::vector<int> raw_to_model_;  // raw sensor channel -> model index, -1 if none
  int sensor_count_ = 0;
  Pose head_model_, imu_model_;
  PoseSink& sink_;
  LightTrackerSettings settings_;
  LightPoseSolver solver_;
  Lh2AngleDecoder angles_;
  LightPoseSolver solver_lh1_;
  Lh1AngleDecoder lh1_;
  Lh1AngleDecoder::Events lh1_events_{};
  std::array<int, 2> lh1_slot_station_{{-1, -1}};
  std::array<bool, 2> lh1_slot_by_ootx_{{false, false}};
  std::array<int, 2> lh1_station_of_slot_by_mode_{{-1, -1}};
  PoseFilter filter_;
  // readings_[station][sensor][plane]
  std::vector<std::array<std::array<Reading, 2>, kMaxSensors>> readings_;
  std::array<LightMeasurement, kMaxMeasurements> batch_{};
  TickClock clock_;
  std::uint64_t host_ns_ = 0;
  bool have_pose_ = false;
  bool have_imu_ = false;
  std::uint32_t excluded_ = 0;
  int solves_since_exclusion_ = 0;
  int consecutive_jumps_ = 0;
  bool confirmed_ = false;
  std::uint64_t first_seed_ticks_ = 0;
  bool have_seed_time_ = false;
  std::uint64_t last_seed_ticks_ = 0;
  double imu_time_s_ = 0.0;
  LightSolution last_{};
  std::uint64_t last_light_ticks_ = 0;
  std::uint64_t last_solve_ticks_ = 0;
  double lh1_angle_bias_rad_ = 0.0;
  LightTrackerCounts counts_;
};

/// The pose of a frame given in the configuration as plus_x, plus_z and
/// position (model frame): columns plus_x, plus_z x plus_x, plus_z.
Pose pose_from_axes(const Eigen::Vector3d& plus_x, const Eigen::Vector3d& plus_z, const Eigen::Vector3d& position);

}  // namespace deixis::devices
