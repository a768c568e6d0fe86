// A rigid transform. Which frame it maps from and to is in each user's name
// (e.g. `head_world` maps head coordinates into the world). Metres.
#pragma once

#include <Eigen/Geometry>

namespace deixis::devices {

struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< unit quaternion
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            ///< metres

  /// Maps a point given in this pose's local frame into its parent frame.
  Eigen::Vector3d apply(const Eigen::Vector3d& local) const { return rotation * local + position; }
  /// Composition: (a * b) maps b's local frame through b then a.
  friend Pose operator*(const Pose& a, const Pose& b) {
    Pose p;
    p.rotation = (a.rotation * b.rotation).normalized();
    p.position = a.apply(b.position);
    return p;
  }
  /// Linear position, spherical rotation interpolation; u in [0, 1].
  static Pose interpolate(const Pose& a, const Pose& b, double u) {
    Pose p;
    p.rotation = a.rotation.slerp(u, b.rotation).normalized();
    p.position = a.position + u * (b.position - a.position);
    return p;
  }
};

}  // namespace deixis::devices
