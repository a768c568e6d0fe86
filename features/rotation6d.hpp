#pragma once
// 6D rotation representation (Zhou et al., CVPR 2019) as the model uses it:
// the first three numbers are the forward axis (third column of the rotation
// matrix), the next three the up axis (second column).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace deixis {

using Vector6f = Eigen::Matrix<float, 6, 1>;

/// Normalises v, or returns the zero vector for a zero vector (never NaN).
inline Eigen::Vector3f normalized_or_zero(const Eigen::Vector3f& v) noexcept {
  const float n = v.norm();
  return n > 0.0f ? Eigen::Vector3f(v / n) : Eigen::Vector3f::Zero();
}

/// Forward (column 2) then up (column 1) of a rotation matrix.
inline Vector6f rotation_to_6d(const Eigen::Matrix3f& r) noexcept {
  // Element by element: GCC 12 flags Eigen's packet copy of a 3-float column
  // as an out-of-bounds read (-Warray-bounds) in optimised builds.
  Vector6f v;
  for (int k = 0; k < 3; ++k) {
    v(k) = r(k, 2);
    v(3 + k) = r(k, 1);
  }
  return v;
}

/// The official decoding: f and u normalised, r = u x f, columns (r, u, f).
/// Not orthonormal when f and u are not perpendicular; the network's own
/// fingertip arithmetic uses exactly this matrix.
inline Eigen::Matrix3f rotation_from_6d_raw(const Eigen::Vector3f& forward,
                                            const Eigen::Vector3f& up) noexcept {
  const Eigen::Vector3f f = normalized_or_zero(forward);
  const Eigen::Vector3f u = normalized_or_zero(up);
  Eigen::Matrix3f r;
  r.col(0) = u.cross(f);
  r.col(1) = u;
  r.col(2) = f;
  return r;
}

/// Gram-Schmidt keeping the forward axis: what leaves the network (quaternions,
/// IK) must be a proper rotation. Degenerate input (zero or parallel axes)
/// falls back to the nearest well-defined frame instead of producing NaN.
inline Eigen::Matrix3f rotation_from_6d_orthonormal(const Eigen::Vector3f& forward,
                                                    const Eigen::Vector3f& up) noexcept {
  Eigen::Vector3f f = normalized_or_zero(forward);
  if (f.isZero()) f = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f u = up - up.dot(f) * f;
  if (u.norm() < 1e-6f) {
    // Up parallel to forward: take world up, or world forward if f is vertical.
    const Eigen::Vector3f helper =
        std::abs(f.y()) < 0.9f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitZ();
    u = helper - helper.dot(f) * f;
  }
  u.normalize();
  Eigen::Matrix3f r;
  r.col(0) = u.cross(f);
  r.col(1) = u;
  r.col(2) = f;
  return r;
}

inline Eigen::Matrix3f rotation_from_6d_orthonormal(const Vector6f& v) noexcept {
  return rotation_from_6d_orthonormal(v.head<3>(), v.tail<3>());
}

}  // namespace deixis
