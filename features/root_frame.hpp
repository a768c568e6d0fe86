#pragma once
// The root frame (paper section 4.1): the head transform of a person standing
// upright in the default posture. Origin: the head position (midpoint of the
// eyes). Orientation: the head's forward axis projected on the ground plane,
// with world up as up. All features and network outputs live in this frame.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace deixis {

/// A person's root frame placed in their room. World convention: the model's
/// (left-handed, y up, z forward, x right), metres. Yaw turns about +y in
/// radians; yaw 0 faces +z, yaw +pi/2 faces +x. Plain value type.
struct RootFrame {
  Eigen::Vector3f origin_world = Eigen::Vector3f::Zero();
  float yaw = 0.0f;

  /// Root-to-world rotation: a turn of `yaw` about +y.
  Eigen::Matrix3f rotation_world() const noexcept {
    const float c = std::cos(yaw), s = std::sin(yaw);
    Eigen::Matrix3f r;
    r << c, 0.0f, s,  //
        0.0f, 1.0f, 0.0f,  //
        -s, 0.0f, c;
    return r;
  }

  /// The same turn as a unit quaternion.
  Eigen::Quaternionf orientation_world() const noexcept {
    return Eigen::Quaternionf(std::cos(0.5f * yaw), 0.0f, std::sin(0.5f * yaw), 0.0f);
  }
  bool all_finite() const noexcept { return origin_world.allFinite() && std::isfinite(yaw); }

  Eigen::Vector3f point_to_root(const Eigen::Vector3f& p_world) const noexcept {
    return rotation_world().transpose() * (p_world - origin_world);
  }
  Eigen::Vector3f point_to_world(const Eigen::Vector3f& p_root) const noexcept {
    return rotation_world() * p_root + origin_world;
  }
  Eigen::Matrix3f rotation_to_root(const Eigen::Matrix3f& r_world) const noexcept {
    return rotation_world().transpose() * r_world;
  }
  Eigen::Matrix3f rotation_to_world(const Eigen::Matrix3f& r_root) const noexcept {
    return rotation_world() * r_root;
  }
};

/// Yaw of a forward direction projected on the ground plane (0 for a
/// vertical or zero direction, which has no heading).
inline float yaw_of_forward(const Eigen::Vector3f& forward_world) noexcept {
  if (forward_world.x() == 0.0f && forward_world.z() == 0.0f) return 0.0f;
  return std::atan2(forward_world.x(), forward_world.z());
}

/// Calibrates the root from a standing pose: the head position and the
/// heading of the head's forward axis (third column of its rotation).
inline RootFrame calibrate_root(const Eigen::Vector3f& head_position_world,
                                const Eigen::Quaternionf& head_rotation_world) noexcept {
  RootFrame root;
  root.origin_world = head_position_world;
  root.yaw = yaw_of_forward(head_rotation_world.toRotationMatrix().col(2));
  return root;
}

}  // namespace deixis
