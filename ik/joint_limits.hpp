// Joint limits: swing and twist ranges per axis of a joint's local rotation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "rotation_math.hpp"

namespace deixis::ik {

// A joint's local rotation q = swing * twist, in the joint's rest frame (parallel
// to the avatar's root frame at rest: x right, y up, z forward). The twist turns
// about the twist axis (the coordinate axis nearest the joint's bone, chosen when
// the skeleton is built); the swing turns about an axis perpendicular to it and
// is described by its rotation vector (axis * angle), whose two components on the
// other axes are limited. So min_rad / max_rad hold, per axis, the twist range on
// the twist axis and the swing ranges on the other two. Radians; the rest pose
// (all zero) is always allowed. A hinge has one wide swing range and a zero one.
struct JointLimits {
  Eigen::Vector3f min_rad = Eigen::Vector3f::Constant(-kPi);
  Eigen::Vector3f max_rad = Eigen::Vector3f::Constant(kPi);
  int twist_axis = 1;
  // cos(m / 2) for m the smallest |bound|: a rotation of angle <= m is inside
  // (swing and twist angles never exceed the total angle), so clamping can skip
  // the decomposition. Set by update_fast_check(); > 1 disables the shortcut.
  float inside_cos_half = 2.0f;

  void update_fast_check() {
    const float m = std::min(min_rad.cwiseAbs().minCoeff(), max_rad.cwiseAbs().minCoeff());
    inside_cos_half = m > 1e-4f ? std::cos(0.5f * m) : 2.0f;
  }
};

// (swing rotation vector with its twist-axis component replaced by the twist angle).
inline Eigen::Vector3f swing_twist_angles(const Eigen::Quaternionf& local, int twist_axis) {
  const Eigen::Quaternionf c = canonical(local);
  const Eigen::Quaternionf twist = twist_about(c, Eigen::Vector3f::Unit(twist_axis));
  const float twist_angle = 2.0f * atan2_right_half(twist.vec()[twist_axis], twist.w());
  Eigen::Vector3f a = rotation_vector(c * twist.conjugate());
  a[twist_axis] = twist_angle;
  return a;
}

inline Eigen::Quaternionf from_swing_twist_angles(const Eigen::Vector3f& a, int twist_axis) {
  Eigen::Vector3f swing = a;
  swing[twist_axis] = 0.0f;
  const Eigen::Quaternionf twist(Eigen::AngleAxisf(a[twist_axis], Eigen::Vector3f::Unit(twist_axis)));
  return (quaternion_from_rotation_vector(swing) * twist).normalized();
}

// Nearest rotation inside the ranges, clamping swing components and twist angle.
inline Eigen::Quaternionf clamp_to_limits(const Eigen::Quaternionf& local, const JointLimits& limits) {
  if (std::abs(local.w()) >= limits.inside_cos_half * local.norm()) return canonical(local);
  const Eigen::Vector3f a = swing_twist_angles(local, limits.twist_axis);
  const Eigen::Vector3f c = a.cwiseMax(limits.min_rad).cwiseMin(limits.max_rad);
  if (c == a) return canonical(local);
  return from_swing_twist_angles(c, limits.twist_axis);
}

inline bool within_limits(const Eigen::Quaternionf& local, const JointLimits& limits, float tolerance_rad) {
  const Eigen::Vector3f a = swing_twist_angles(local, limits.twist_axis);
  return (a.array() >= limits.min_rad.array() - tolerance_rad).all() &&
         (a.array() <= limits.max_rad.array() + tolerance_rad).all();
}

// The same limits on the mirror-image joint (x -> -x reflection). Swing and twist
// rotation vectors are pseudovectors: they map to (x, -y, -z), so the y and z
// ranges swap sign.
inline JointLimits mirrored_x(const JointLimits& l) {
  JointLimits m;
  m.min_rad = Eigen::Vector3f(l.min_rad.x(), -l.max_rad.y(), -l.max_rad.z());
  m.max_rad = Eigen::Vector3f(l.max_rad.x(), -l.min_rad.y(), -l.min_rad.z());
  m.twist_axis = l.twist_axis;
  m.update_fast_check();
  return m;
}

}  // namespace deixis::ik
