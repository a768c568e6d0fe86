#pragma once
// The caller's convention (pipeline/avatar.hpp, Convention) to and from the
// model's, for poses, points, rotations and root placements. Conversion
// happens once, at the Avatar's boundary; the model convention is the
// identity, so a model-convention caller gets the engine's numbers bit for bit.
#include <cmath>

#include "../features/convention.hpp"
#include "../features/root_frame.hpp"
#include "avatar.hpp"

namespace deixis {

inline Pose pose_to_model(const Pose& p, Convention c) noexcept {
  switch (c) {
    case Convention::openxr: return from_openxr(p);
    case Convention::unreal: return from_unreal(p);
    case Convention::model: break;
  }
  return p;
}
inline Pose pose_from_model(const Pose& p, Convention c) noexcept {
  switch (c) {
    case Convention::openxr: return to_openxr(p);
    case Convention::unreal: return to_unreal(p);
    case Convention::model: break;
  }
  return p;
}
inline Eigen::Vector3f point_to_model(const Eigen::Vector3f& v, Convention c) noexcept {
  switch (c) {
    case Convention::openxr: return point_from_openxr(v);
    case Convention::unreal: return point_from_unreal(v);
    case Convention::model: break;
  }
  return v;
}
inline Eigen::Vector3f point_from_model(const Eigen::Vector3f& v, Convention c) noexcept {
  switch (c) {
    case Convention::openxr: return point_to_openxr(v);
    case Convention::unreal: return point_to_unreal(v);
    case Convention::model: break;
  }
  return v;
}
/// A rotation between two frames that are both expressed in the same axes
/// (a joint's local rotation, a world rotation): the same basis change.
inline Eigen::Quaternionf rotation_from_model(const Eigen::Quaternionf& q, Convention c) noexcept {
  Pose p;
  p.rotation = q;
  return pose_from_model(p, c).rotation;
}

inline constexpr float kRadiansPerDegree = 3.14159265358979323846f / 180.0f;

/// Heading conventions of RootPlacement: Unity and Unreal yaw both turn
/// clockwise seen from above from their forward axis, which the axis maps
/// carry onto the model's +z, so their yaw is the model's; OpenXR's turns
/// counter-clockwise from -z, which is the model's yaw negated.
inline RootFrame root_to_model(const RootPlacement& r, Convention c) noexcept {
  RootFrame f;
  f.origin_world = point_to_model(r.position, c);
  const float yaw = r.yaw_deg * kRadiansPerDegree;
  f.yaw = c == Convention::openxr ? -yaw : yaw;
  return f;
}

}  // namespace deixis
