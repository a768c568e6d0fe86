// A device's pose from base-station angles: a seed (rays from each station's
// two angles per sensor, then the best of a fixed set of orientations with
// the position in closed form), then Levenberg-Marquardt on the angle
// residuals of the measurement model (lighthouse_model.hpp), all stations
// together, with sensor-normal visibility and outlier rejection.
//
// Frames: sensor positions and normals in the device's model frame (the
// configuration's lighthouse_config, metres); base-station poses in the
// world (base_station.hpp); the result `model_world` maps model-frame points
// into the world.
//
// solve() never allocates: measurements come in a caller's array, every
// working buffer is fixed-size and sized at construction.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "base_station.hpp"
#include "pose.hpp"

namespace deixis::devices {

inline constexpr int kMaxStations = 16;
inline constexpr int kMaxSensors = 64;
inline constexpr int kMaxMeasurements = 512;

/// One angle measurement.
struct LightMeasurement {
  int station = 0;        ///< index into the solver's station list
  int sensor = 0;         ///< model index (the configuration's channel map already applied)
  int plane = 0;          ///< 0 or 1 (Lighthouse 2 plane / Lighthouse 1 rotor)
  double angle = 0.0;     ///< rad
  bool ambiguous = false; ///< Lighthouse 2: the plane may be the other one; then `other_angle` is that reading
  double other_angle = 0.0;
};

struct LightSolverSettings {
  int max_iterations = 30;
  int min_measurements = 8;          ///< fewer angles than this: no solve
  /// A first pose (no prior) needs rays from this many stations: one station's
  /// depth is weak, and a station that moved cannot be told from a good one.
  int min_seed_stations = 2;
  double robust_scale_rad = 2e-3;    ///< Cauchy scale of the first (robust) fit
  double outlier_floor_rad = 2.5e-3; ///< residuals below this are never outliers
  double outlier_mads = 6.0;         ///< ... above max(floor, this x 1.4826 x median |residual|) are
  double max_rms_rad = 4e-3;         ///< a solution with a larger rms residual is refused
  double visibility_cos = -0.05;     ///< a sensor whose normal is this far from facing the station is not seen
  double station_outlier_floor_rad = 1.5e-3;  ///< a station whose mean |residual| is above this ...
  double station_outlier_ratio = 4.0;         ///< ... and this many times the other stations' is inconsistent
  /// Seeding with three or more stations: a fit without one station replaces
  /// the all-station fit only if its rms residual is below this fraction of it.
  double leave_out_gain = 0.3;
  /// Lighthouse 1, two or more stations: also fit one angle bias common to
  /// every angle (measured = model + bias), a seventh parameter. A receiver
  /// that reads its flash starts late (vive_cal's controller: ~140 ticks,
  /// 1.1 mrad) times every sweep from a late reference; the stations then
  /// disagree and the fit compromises (devices/README.md). The bias is held
  /// near zero by a prior worth one angle; the tracker feeds its running
  /// estimate back into the angles.
  bool fit_lh1_angle_bias = true;
};

/// The outcome of one solve.
struct LightSolution {
  bool ok = false;
  Pose model_world;
  int used = 0;             ///< measurements in the final fit
  int rejected = 0;         ///< outliers and invisible sensors removed
  int iterations = 0;
  double rms_rad = 0.0;     ///< over the used measurements
  std::uint32_t station_mask = 0;  ///< bit i: station i contributed
  std::array<double, kMaxStations> station_mean_abs_rad{};  ///< mean |residual| per station (used ones)
  std::array<int, kMaxStations> station_used{};
  bool inconsistent_station = false;  ///< one station's residuals are far above the others'
  int left_out_station = -1;          ///< the station left out to reach this fit, if any
  bool angle_bias_fitted = false;     ///< Lighthouse 1: the common angle bias was a parameter of this fit
  double angle_bias_rad = 0.0;        ///< ... its value (measured = model + bias)
};

enum class LighthouseModelKind : std::uint8_t { lh2, lh1 };

class LightPoseSolver {
 public:
  /// Copies stations (those with a pose and calibration are usable) and the
  /// model's sensors. Allocates here only.
  LightPoseSolver(LighthouseModelKind kind, const std::vector<BaseStation>& stations,
                  const std::vector<Eigen::Vector3d>& sensor_positions_model,
                  const std::vector<Eigen::Vector3d>& sensor_normals_model, const LightSolverSettings& settings = {});

  /// Solves from `prior` when given (the last pose), else seeds. No allocation.
  /// Stations in `exclude_stations` (bit i: station i) are not used. When the
  /// fit of all stations is poor or one station disagrees with the rest, and
  /// three or more stations are present, each is left out in turn and the
  /// best consistent fit kept (LightSolution::left_out_station).
  bool solve(const LightMeasurement* measurements, std::size_t count, const Pose* prior, LightSolution& out,
             std::uint32_t exclude_stations = 0);

  /// The model's angle for a sensor at `point_world` (for tests and residuals).
  double predict(int station, int plane, const Eigen::Vector3d& point_world) const;
  /// The station-frame direction of a sensor seen at angles (a0, a1); false if the model cannot be inverted there.
  bool ray_from_angles(int station, double a0, double a1, Eigen::Vector3d& direction_station) const;

  /// Replaces a station's calibration (e.g. freshly decoded from OOTX). No allocation.
  void set_calibration(int station, const std::array<SweepCalibration, 2>& calibration);

  int station_count() const { return station_count_; }
  int sensor_count() const { return sensor_count_; }
  const LightSolverSettings& settings() const { return settings_; }

 private:
  struct Station {
    bool usable = false;
    BaseStation info;
    Eigen::Matrix3d world_to_station_r = Eigen::Matrix3d::Identity();
    Eigen::Vector3d world_to_station_t = Eigen::Vector3d::Zero();
    Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();
  };
  struct Active {
    int index = 0;      // into the caller's measurements
    int plane = 0;
    double angle = 0.0;
  };

  bool attempt(std::size_t count, const Pose* prior, std::uint32_t stations, LightSolution& out);
  bool seed(std::size_t n, Pose& out);
  // LM over active_[0, active_count_); returns the final cost. N = 6: the
  // pose; N = 7: the pose and bias_ (fit_bias_).
  double refine(Pose& pose, int& iterations, double robust) {
    return fit_bias_ ? refine_n<7>(pose, iterations, robust) : refine_n<6>(pose, iterations, robust);
  }
  template <int N>
  double refine_n(Pose& pose, int& iterations, double robust);
  double residual(const Active& a, const LightMeasurement& m, const Pose& pose) const;
  double cost(const Pose& pose, double robust) const;
  bool visible(const LightMeasurement& m, const Pose& pose) const;

  LighthouseModelKind kind_;
  LightSolverSettings settings_;
  std::array<Station, kMaxStations> stations_{};
  int station_count_ = 0;
  std::array<Eigen::Vector3d, kMaxSensors> points_{};
  std::array<Eigen::Vector3d, kMaxSensors> normals_{};
  int sensor_count_ = 0;
  std::vector<Eigen::Quaterniond> candidates_;  // seed orientations, made at construction
  // Working state of one solve.
  const LightMeasurement* m_ = nullptr;
  std::array<Active, kMaxMeasurements> active_{};
  int active_count_ = 0;
  bool fit_bias_ = false;  // this attempt fits the common angle bias
  double bias_ = 0.0;      // rad, added to every predicted angle (0 unless fit_bias_)
  std::array<double, kMaxMeasurements> scratch_{};
  std::array<int, kMaxMeasurements> chosen_{};
};

}  // namespace deixis::devices
