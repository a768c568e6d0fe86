// IMU orientation: a Mahony complementary filter (gyro integration, pulled
// toward the accelerometer's gravity direction) with gyro-bias estimation
// while the device is at rest.
//
// Frames: input vectors are in the IMU frame (vive_imu.hpp). The output
// rotation maps IMU-frame vectors into a gravity-aligned frame with +y up
// (like Lighthouse tracking space); yaw about +y is unobservable without
// light and starts at zero. Allocation-free.
#pragma once

#include <cmath>

#include <Eigen/Geometry>

#include "vive_imu.hpp"

namespace deixis::devices {

struct OrientationFilterSettings {
  double kp = 2.0;                    ///< rad/s of correction per unit of tilt error (Mahony's proportional gain)
  double rest_gyro_radps = 0.05;      ///< below this (after bias removal) the device may be at rest
  double rest_accel_tolerance_g = 0.05;  ///< | |a| - 1 g | below this may be rest
  double rest_min_s = 0.25;           ///< rest must last this long before the bias adapts
  double bias_time_constant_s = 1.0;  ///< low-pass time constant of the bias estimate at rest
  double max_step_s = 0.1;            ///< larger gaps between samples re-seed the tilt from gravity
};

class OrientationFilter {
 public:
  explicit OrientationFilter(const OrientationFilterSettings& s = {}) : s_(s) {}

  /// Feeds one sample (time from the device ticks). Returns false if ignored (non-finite).
  bool update(const ImuSample& x) {
    if (!x.accel_imu.allFinite() || !x.gyro_imu.allFinite() || !std::isfinite(x.time_s)) return false;
    const double a_norm = x.accel_imu.norm();
    if (!initialised_) {
      if (a_norm < 1e-6) return false;
      // Seed the tilt so that measured specific force (pointing up at rest) maps to +y.
      world_from_imu_ = tilt_to_up(x.accel_imu / a_norm);
      last_time_s_ = x.time_s;
      initialised_ = true;
      return true;
    }
    const double dt = x.time_s - last_time_s_;
    last_time_s_ = x.time_s;
    if (!(dt > 0.0)) return true;
    if (dt > s_.max_step_s) {
      if (a_norm > 1e-6) reseed_tilt(x.accel_imu / a_norm);
      rest_s_ = 0.0;
      return true;
    }

    Eigen::Vector3d omega = x.gyro_imu - bias_;
    // Rest: slow rotation and ~1 g. The bias then follows the raw gyro.
    const bool still = omega.norm() < s_.rest_gyro_radps &&
                       std::abs(a_norm / kStandardGravity - 1.0) < s_.rest_accel_tolerance_g;
    rest_s_ = still ? rest_s_ + dt : 0.0;
    if (rest_s_ >= s_.rest_min_s) {
      const double k = dt / (s_.bias_time_constant_s + dt);
      bias_ += k * (x.gyro_imu - bias_);
      omega = x.gyro_imu - bias_;
    }
    // Mahony: the cross product of measured and predicted "up" in the IMU
    // frame is the axis (and sine of the angle) that removes the tilt error.
    if (a_norm > 1e-6) {
      const Eigen::Vector3d up_imu = world_from_imu_.conjugate() * Eigen::Vector3d::UnitY();
      omega += s_.kp * (x.accel_imu / a_norm).cross(up_imu);
    }
    // q' = q * exp(omega dt / 2): integrate body rates exactly over the step.
    const double angle = omega.norm() * dt;
    if (angle > 0.0) {
      const Eigen::Quaterniond dq(Eigen::AngleAxisd(angle, omega.normalized()));
      world_from_imu_ = (world_from_imu_ * dq).normalized();
    }
    return true;
  }

  bool initialised() const { return initialised_; }
  /// Rotation taking IMU-frame vectors into the gravity-aligned frame (+y up).
  const Eigen::Quaterniond& world_from_imu() const { return world_from_imu_; }
  /// Estimated gyro bias, rad/s, IMU frame.
  const Eigen::Vector3d& gyro_bias() const { return bias_; }
  bool at_rest() const { return rest_s_ >= s_.rest_min_s; }
  void set_gyro_bias(const Eigen::Vector3d& b) { bias_ = b; }

 private:
  // The shortest rotation taking `direction` (non-zero) to +y. Written out: Eigen's
  // FromTwoVectors runs an SVD for opposite vectors, which costs every
  // including file seconds of compile time; here opposite means a half turn
  // about x (the device upside down).
  static Eigen::Quaterniond tilt_to_up(const Eigen::Vector3d& direction) {
    const Eigen::Vector3d u = direction.normalized();
    if (u.y() < -1.0 + 1e-12) return Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
    // q = (1 + u.y, u x y) normalised: the half-angle form.
    return Eigen::Quaterniond(1.0 + u.y(), -u.z(), 0.0, u.x()).normalized();
  }

  void reseed_tilt(const Eigen::Vector3d& up_measured_imu) {
    const Eigen::Vector3d up_now = world_from_imu_ * up_measured_imu;
    world_from_imu_ = (tilt_to_up(up_now) * world_from_imu_).normalized();
  }

  OrientationFilterSettings s_;
  Eigen::Quaterniond world_from_imu_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  double last_time_s_ = 0.0;
  double rest_s_ = 0.0;
  bool initialised_ = false;
};

}  // namespace deixis::devices
