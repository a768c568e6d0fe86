#pragma once
// One object of a room and the geometry of its oriented box: normalised box
// coordinates (the touch-point mapping between corresponding objects), the
// closest point on the box, and the eye-fingertip ray's hit on it.
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace deixis::scene {

/// An oriented box in a room: centre and half extents in metres, its axes
/// turned into the room by `rotation` (unit quaternion). Plain value type.
struct OrientedBox {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f half_extents = Eigen::Vector3f::Constant(0.05f);  ///< > 0 along each box axis
};

/// An object someone may point at or touch. Coordinates are the room's
/// (model convention: left-handed, x right, y up, z forward, metres).
/// Plain value type; owns its strings.
struct SceneObject {
  std::string id;     ///< unique in its room; matches objects across rooms first
  std::string label;  ///< category ("tv", "lamp"); matches when the ids differ
  /// The target point fed to the network when this object is pointed at
  /// (paper: "the target position"); within 1 cm of the box.
  Eigen::Vector3f position_world = Eigen::Vector3f::Zero();
  OrientedBox box_world;
  /// Outward normal of the surface meant to be touched (unit, room frame);
  /// zero when not given. Informative: the touch point comes from the box.
  Eigen::Vector3f surface_normal_world = Eigen::Vector3f::Zero();
  bool pointable = true;
  bool touchable = false;

  bool has_surface_normal() const noexcept { return surface_normal_world.squaredNorm() > 0.0f; }
};

/// A room point in the box's normalised coordinates: each axis -1..1 across
/// the box (beyond +-1 outside it).
inline Eigen::Vector3f to_box_normalized(const OrientedBox& b, const Eigen::Vector3f& p_world) noexcept {
  return (b.rotation.conjugate() * (p_world - b.center)).cwiseQuotient(b.half_extents);
}

/// The inverse of to_box_normalized.
inline Eigen::Vector3f from_box_normalized(const OrientedBox& b, const Eigen::Vector3f& u_box) noexcept {
  return b.center + b.rotation * u_box.cwiseProduct(b.half_extents);
}

/// The point of the box (surface or inside) nearest to `p_world`.
inline Eigen::Vector3f closest_point_on_box(const OrientedBox& b, const Eigen::Vector3f& p_world) noexcept {
  const Eigen::Vector3f local = b.rotation.conjugate() * (p_world - b.center);
  const Eigen::Vector3f clamped = local.cwiseMax(-b.half_extents).cwiseMin(b.half_extents);
  return b.center + b.rotation * clamped;
}

/// Distance from `p_world` to the box (0 inside).
inline float distance_to_box(const OrientedBox& b, const Eigen::Vector3f& p_world) noexcept {
  return (closest_point_on_box(b, p_world) - p_world).norm();
}

/// Entry distance along the ray origin + t * direction (direction unit) into
/// the box, by the slab method; negative when the ray misses or the box is
/// behind. An origin inside the box gives 0.
inline float ray_box_entry(const OrientedBox& b, const Eigen::Vector3f& origin_world,
                           const Eigen::Vector3f& direction_world) noexcept {
  const Eigen::Vector3f p = b.rotation.conjugate() * (origin_world - b.center);
  const Eigen::Vector3f d = b.rotation.conjugate() * direction_world;
  float t_near = 0.0f, t_far = 1e30f;
  for (int k = 0; k < 3; ++k) {
    const float h = b.half_extents[k];
    if (std::abs(d[k]) < 1e-12f) {
      if (p[k] < -h || p[k] > h) return -1.0f;
      continue;
    }
    float t0 = (-h - p[k]) / d[k], t1 = (h - p[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return -1.0f;
  }
  return t_near;
}

}  // namespace deixis::scene
