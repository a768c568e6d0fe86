// Fuses light poses (light_solver.hpp, 50 to 200 Hz, noisy, gone under
// occlusion) with the IMU (250 to 1000 Hz): the gyroscope carries the
// orientation and the accelerometer (gravity removed) the position between
// light poses; each light pose pulls the state back (a second-order
// complementary filter: position, velocity and accelerometer-bias
// corrections; orientation and gyro-bias corrections). Output at IMU rate; after `max_coast_s` without
// light the filter reports nothing until light returns.
//
// Frames: the state is the device's model frame in the world
// (base_station.hpp; `up_world` says which way is up there, libsurvive's
// +z). IMU vectors are in the IMU frame, placed on the model by `imu_model`.
// The IMU's lever arm is ignored for the accelerometer (centripetal terms
// under a few cm/s^2 at hand rotation rates). Units: m, s, rad.
//
// No allocation; plain arithmetic.
#pragma once

#include <Eigen/Geometry>

#include "pose.hpp"
#include "vive_imu.hpp"

namespace deixis::devices {

struct PoseFilterSettings {
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();
  double gravity_mps2 = kStandardGravity;
  /// Position loop: position, velocity and a world-frame acceleration bias
  /// (accelerometer scale error, gravity leaking through a tilted world) are
  /// corrected with the gains of a third-order observer whose three poles sit
  /// at -bandwidth_radps: per light pose of interval dt, p += 3 w dt e,
  /// v += 3 w^2 dt e, bias -= w^3 dt e (e = light - predicted position).
  double bandwidth_radps = 8.0;
  double orientation_time_s = 0.1;  ///< orientation error removed with this time constant
  double gyro_bias_time_s = 2.0;    ///< gyro bias follows the orientation error with this time constant
  double max_coast_s = 0.5;         ///< IMU-only ride-through limit
  double reset_distance_m = 0.15;   ///< a light pose this far from the prediction resets the state to it
  double max_imu_step_s = 0.05;     ///< a longer IMU gap is not integrated (re-synchronised)
};

class PoseFilter {
 public:
  explicit PoseFilter(const PoseFilterSettings& settings = {}, const Pose& imu_model = {});

  /// A light pose of the model frame. `time_s`: device time.
  void correct(const Pose& model_world, double time_s);
  /// An IMU sample; returns true when `out` holds a fused pose (light seen within max_coast_s).
  bool predict(const ImuSample& s, Pose& out);

  bool initialised() const { return have_light_; }
  /// The current estimate; false before the first light pose.
  bool current(Pose& out) const {
    out.rotation = q_;
    out.position = p_;
    return have_light_;
  }
  double light_age_s() const { return have_light_ && have_time_ ? now_s_ - light_s_ : 1e9; }
  const Eigen::Vector3d& velocity_world() const { return v_; }
  const Eigen::Vector3d& gyro_bias_imu() const { return bias_; }
  const Eigen::Vector3d& accel_bias_world() const { return accel_bias_; }

 private:
  PoseFilterSettings settings_;
  Eigen::Quaterniond imu_to_model_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();  // world frame, m/s^2
  bool have_light_ = false, have_time_ = false;
  double light_s_ = 0.0, now_s_ = 0.0, last_imu_s_ = 0.0;
};

}  // namespace deixis::devices
