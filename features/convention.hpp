#pragma once
// Conversions between the conventions engines use and the model's. Convert
// once, at the boundary; everything inside deixis uses the model's:
// left-handed, x right, y up, z forward, metres, forward = local +z (Unity's).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pose.hpp"

namespace deixis {

/// Unity: identical to the model's convention.
inline Pose from_unity(const Pose& p) noexcept { return p; }
inline Pose to_unity(const Pose& p) noexcept { return p; }

/// OpenXR / OpenVR: right-handed, x right, y up, -z forward, metres. The
/// z flip is a reflection S; a rotation R becomes S R S, which maps the
/// body's -z forward onto the model's +z forward; on a quaternion it negates
/// x and y. The flip is its own inverse.
inline Pose flip_z(const Pose& p) noexcept {
  Pose out;
  out.position = Eigen::Vector3f(p.position.x(), p.position.y(), -p.position.z());
  out.rotation = Eigen::Quaternionf(p.rotation.w(), -p.rotation.x(), -p.rotation.y(), p.rotation.z());
  return out;
}
inline Pose from_openxr(const Pose& p) noexcept { return flip_z(p); }
inline Pose to_openxr(const Pose& p) noexcept { return flip_z(p); }
inline Eigen::Vector3f point_from_openxr(const Eigen::Vector3f& v) noexcept { return {v.x(), v.y(), -v.z()}; }
inline Eigen::Vector3f point_to_openxr(const Eigen::Vector3f& v) noexcept { return {v.x(), v.y(), -v.z()}; }

/// Unreal: left-handed, x forward, y right, z up, centimetres. A proper
/// (cyclic) axis permutation P: model (x, y, z) = unreal (y, z, x) / 100.
/// Rotations become P R P^T, so Unreal's +x forward lands on the model's +z.
inline constexpr float kUnrealUnitsPerMetre = 100.0f;
inline Eigen::Vector3f point_from_unreal(const Eigen::Vector3f& v_cm) noexcept {
  return Eigen::Vector3f(v_cm.y(), v_cm.z(), v_cm.x()) / kUnrealUnitsPerMetre;
}
inline Eigen::Vector3f point_to_unreal(const Eigen::Vector3f& v_m) noexcept {
  return Eigen::Vector3f(v_m.z(), v_m.x(), v_m.y()) * kUnrealUnitsPerMetre;
}
inline Pose from_unreal(const Pose& p) noexcept {
  Pose out;
  out.position = point_from_unreal(p.position);
  out.rotation = Eigen::Quaternionf(p.rotation.w(), p.rotation.y(), p.rotation.z(), p.rotation.x());
  return out;
}
inline Pose to_unreal(const Pose& p) noexcept {
  Pose out;
  out.position = point_to_unreal(p.position);
  out.rotation = Eigen::Quaternionf(p.rotation.w(), p.rotation.z(), p.rotation.x(), p.rotation.y());
  return out;
}

}  // namespace deixis
