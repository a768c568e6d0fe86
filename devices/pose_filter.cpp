#include "pose_filter.hpp"

#include <algorithm>
#include <cmath>

namespace deixis::devices {

namespace {
Eigen::Quaterniond rotation_exp(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}
Eigen::Vector3d rotation_log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}
// Finite and within what the IMU can measure (2000 deg/s = 35 rad/s, 16 g): anything else is not a sample.
bool plausible(const ImuSample& s) {
  return s.accel_imu.allFinite() && s.gyro_imu.allFinite() && std::isfinite(s.time_s) && s.gyro_imu.norm() < 40.0 &&
         s.accel_imu.norm() < 200.0;
}
}  // namespace

PoseFilter::PoseFilter(const PoseFilterSettings& settings, const Pose& imu_model)
    : settings_(settings), imu_to_model_(imu_model.rotation.normalized()) {
  settings_.up_world.normalize();
}

void PoseFilter::correct(const Pose& model_world, double time_s) {
  if (!model_world.position.allFinite() || !model_world.rotation.coeffs().allFinite() || !std::isfinite(time_s)) return;
  const Eigen::Quaterniond measured = model_world.rotation.normalized();
  if (!have_light_ || (time_s - light_s_) > settings_.max_coast_s ||
      (model_world.position - p_).norm() > settings_.reset_distance_m) {
    q_ = measured;
    p_ = model_world.position;
    v_.setZero();
    accel_bias_.setZero();
    have_light_ = true;
    light_s_ = time_s;
    if (!have_time_) now_s_ = time_s;
    return;
  }
  const double dt = std::clamp(time_s - light_s_, 1e-3, 0.05);
  const double w = settings_.bandwidth_radps;
  const double k1 = std::min(0.9, 3.0 * w * dt);
  const Eigen::Vector3d e = model_world.position - p_;
  p_ += k1 * e;
  v_ += 3.0 * w * w * dt * e;
  accel_bias_ -= w * w * w * dt * e;
  if (accel_bias_.norm() > 2.0) accel_bias_ *= 2.0 / accel_bias_.norm();
  const Eigen::Vector3d theta_world = rotation_log(measured * q_.conjugate());
  q_ = (rotation_exp(std::min(1.0, dt / settings_.orientation_time_s) * theta_world) * q_).normalized();
  // The remaining error, seen in the IMU frame, is what a gyro bias would have caused.
  const Eigen::Vector3d theta_imu = imu_to_model_.conjugate() * (q_.conjugate() * theta_world);
  bias_ -= theta_imu * dt / (settings_.gyro_bias_time_s * settings_.gyro_bias_time_s);
  light_s_ = time_s;
}

bool PoseFilter::predict(const ImuSample& s, Pose& out) {
  if (!plausible(s)) return false;
  if (!have_time_) {
    have_time_ = true;
    last_imu_s_ = now_s_ = s.time_s;
  }
  const double dt = s.time_s - last_imu_s_;
  last_imu_s_ = s.time_s;
  now_s_ = s.time_s;
  if (!have_light_) return false;
  if (dt > 0.0 && dt <= settings_.max_imu_step_s) {
    const Eigen::Vector3d w_model = imu_to_model_ * (s.gyro_imu - bias_);
    q_ = (q_ * rotation_exp(w_model * dt)).normalized();
    const Eigen::Vector3d f_world = q_ * (imu_to_model_ * s.accel_imu);
    const Eigen::Vector3d a = f_world - settings_.gravity_mps2 * settings_.up_world - accel_bias_;
    p_ += v_ * dt + 0.5 * a * dt * dt;
    v_ += a * dt;
  }
  if (!p_.allFinite() || !v_.allFinite() || !q_.coeffs().allFinite() || v_.norm() > 100.0) {
    have_light_ = false;  // diverged (a clock jump, corrupt samples): wait for light
    return false;
  }
  if (now_s_ - light_s_ > settings_.max_coast_s) return false;
  out.rotation = q_;
  out.position = p_;
  return true;
}

}  // namespace deixis::devices
