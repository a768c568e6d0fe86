#pragma once
// The one rigid pose that crosses between deixis's folders (devices,
// features, engine, ik, pipeline, scene). Its convention is the model's
// unless a name says otherwise: left-handed, x right, y up, z forward,
// metres; which frame it maps into is in each user's name (`head_world`:
// head coordinates into the room). A plain value type.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace deixis {

/// Quaternions are unit, stored x y z w by Eigen; the rotation maps the
/// body's local axes into the parent frame (columns: right, up, forward).
struct Pose {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();

  /// A point given in this pose's local frame, in its parent frame.
  Eigen::Vector3f apply(const Eigen::Vector3f& local) const noexcept { return rotation * local + position; }
  /// (a * b) maps b's local frame through b, then a.
  friend Pose operator*(const Pose& a, const Pose& b) noexcept {
    Pose p;
    p.rotation = (a.rotation * b.rotation).normalized();
    p.position = a.apply(b.position);
    return p;
  }
  Pose inverse() const noexcept {
    Pose p;
    p.rotation = rotation.conjugate();
    p.position = -(p.rotation * position);
    return p;
  }
  bool all_finite() const noexcept { return position.allFinite() && rotation.coeffs().allFinite(); }
};

/// Linear in position, slerp in rotation (shortest arc); u in [0, 1].
inline Pose interpolate(const Pose& a, const Pose& b, float u) noexcept {
  Pose p;
  p.position = a.position + u * (b.position - a.position);
  p.rotation = a.rotation.slerp(u, b.rotation).normalized();
  return p;
}

}  // namespace deixis
