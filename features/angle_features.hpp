#pragma once
// Angle and target features (paper section 4.1; model-and-features.md,
// "Inputs"). Everything here is in the person's root frame, metres, radians.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "rotation6d.hpp"

namespace deixis {

using AngleFeatures = Eigen::Matrix<float, 12, 1>;   ///< a0..a11, radians
using TargetFeature = Eigen::Matrix<float, 3, 1>;    ///< theta, phi (radians), d (metres)

/// Horizontal projection Ph(v) = normalize(v.x, 0, v.z).
inline Eigen::Vector3f project_horizontal(const Eigen::Vector3f& v) noexcept {
  return normalized_or_zero(Eigen::Vector3f(v.x(), 0.0f, v.z()));
}

/// Sagittal projection Ps(v) = normalize(0, v.y, v.z).
inline Eigen::Vector3f project_sagittal(const Eigen::Vector3f& v) noexcept {
  return normalized_or_zero(Eigen::Vector3f(0.0f, v.y(), v.z()));
}

inline float unsigned_angle(const Eigen::Vector3f& a, const Eigen::Vector3f& b) noexcept {
  return std::acos(std::clamp(a.dot(b), -1.0f, 1.0f));
}

/// SA(a, b, axis): the angle from a to b, signed by the side of `axis` that
/// a x b falls on (sign(0) = 0).
inline float signed_angle(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                          const Eigen::Vector3f& axis) noexcept {
  const float s = axis.dot(a.cross(b));
  const float sign = s > 0.0f ? 1.0f : (s < 0.0f ? -1.0f : 0.0f);
  return unsigned_angle(a, b) * sign;
}

/// The 12 angle features from the head position, head forward axis, index
/// fingertip and target, all in the root frame. T = target - H, I = tip - H,
/// F = head forward.
inline AngleFeatures angle_features(const Eigen::Vector3f& head_root,
                                    const Eigen::Vector3f& head_forward_root,
                                    const Eigen::Vector3f& fingertip_root,
                                    const Eigen::Vector3f& target_root) noexcept {
  const Eigen::Vector3f t = target_root - head_root;
  const Eigen::Vector3f i = fingertip_root - head_root;
  const Eigen::Vector3f& f = head_forward_root;
  const Eigen::Vector3f th = project_horizontal(t), ts = project_sagittal(t);
  const Eigen::Vector3f ih = project_horizontal(i), is = project_sagittal(i);
  const Eigen::Vector3f fh = project_horizontal(f), fs = project_sagittal(f);
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY();
  const Eigen::Vector3f down = -y;
  AngleFeatures a;
  a << signed_angle(th, fh, y), signed_angle(ts, fs, x),  // TF
      signed_angle(th, ih, y), signed_angle(ts, is, x),   // TI
      signed_angle(fh, ih, y), signed_angle(fs, is, x),   // FI
      unsigned_angle(th, x), unsigned_angle(ts, down),     // T
      unsigned_angle(ih, x), unsigned_angle(is, down),     // I
      unsigned_angle(fh, x), unsigned_angle(fs, down);     // F
  return a;
}

/// Target feature from Tr = target - root origin (the root, not the head).
/// phi is measured from +y here, unlike the -y of a7/a9/a11: the checkpoints
/// only work this way. d is capped at 1 m for distance-invariant pointing.
inline TargetFeature target_feature(const Eigen::Vector3f& target_root) noexcept {
  TargetFeature tf;
  tf << unsigned_angle(project_horizontal(target_root), Eigen::Vector3f::UnitX()),
      unsigned_angle(project_sagittal(target_root), Eigen::Vector3f::UnitY()),
      std::min(target_root.norm(), 1.0f);
  return tf;
}

}  // namespace deixis
