#pragma once
// Angle and target features (paper section 4.1; model-and-features.md,
// "Inputs"). Everything here is in the person's root frame, metres, radians.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "acos_lanes.hpp"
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

/// The 12 angle features and the target feature of one frame.
struct InputFeatures {
  AngleFeatures angles;
  TargetFeature target;
};

/// The angle features (from the head position, head forward axis, index
/// fingertip and target, all in the root frame; T = target - H, I = tip - H,
/// F = head forward) and the target feature (from the target itself, see
/// target_feature), computed together: the eight 2-D projections are
/// normalised side by side, and the 14 angles' acos run side by side
/// (acos_lanes). The projections, dot products and signs are the
/// definitions' above, term for term (each dot's third term is an exact
/// zero), so only the acos differs from the definitions (at most 3e-7 rad).
inline InputFeatures input_features(const Eigen::Vector3f& head_root, const Eigen::Vector3f& head_forward_root,
                                    const Eigen::Vector3f& fingertip_root,
                                    const Eigen::Vector3f& target_root) noexcept {
  const Eigen::Vector3f t = target_root - head_root;
  const Eigen::Vector3f i = fingertip_root - head_root;
  const Eigen::Vector3f& f = head_forward_root;
  const Eigen::Vector3f& r = target_root;
  // Lanes 0-3: Ph of T, I, F, Tr as (x, z); lanes 4-7: Ps of the same as (y, z).
  float u[8] = {t.x(), i.x(), f.x(), r.x(), t.y(), i.y(), f.y(), r.y()};
  float w[8] = {t.z(), i.z(), f.z(), r.z(), t.z(), i.z(), f.z(), r.z()};
  normalize2_lanes<8>(u, w);
  enum { kTh, kIh, kFh, kRh, kTs, kIs, kFs, kRs };
  // Pairs (a, b) of SA(a, b, axis): TF, TI, FI in the horizontal (about +y)
  // and sagittal (about +x) planes; axis . (a x b) is w_a u_b - u_a w_b
  // about +y and u_a w_b - w_a u_b about +x.
  constexpr int kA[6] = {kTh, kTs, kTh, kTs, kFh, kFs}, kB[6] = {kFh, kFs, kIh, kIs, kIh, kIs};
  float c[16] = {};
  float sign[6];
  for (int k = 0; k < 6; ++k) {
    const int a = kA[k], b = kB[k];
    c[k] = u[a] * u[b] + w[a] * w[b];
    const float cross_y = w[a] * u[b] - u[a] * w[b];
    const float s = k % 2 == 0 ? cross_y : -cross_y;
    sign[k] = s > 0.0f ? 1.0f : (s < 0.0f ? -1.0f : 0.0f);
  }
  // T, I, F against +x (horizontal) and -y (sagittal); Tr against +x and +y.
  c[6] = u[kTh], c[7] = -u[kTs], c[8] = u[kIh], c[9] = -u[kIs], c[10] = u[kFh], c[11] = -u[kFs];
  c[12] = u[kRh], c[13] = u[kRs];
  for (float& x : c) x = std::clamp(x, -1.0f, 1.0f);
  float angle[16];
  acos_lanes<16>(c, angle);
  InputFeatures out;
  for (int k = 0; k < 6; ++k) out.angles(k) = angle[k] * sign[k];
  for (int k = 6; k < 12; ++k) out.angles(k) = angle[k];
  out.target << angle[12], angle[13], std::min(target_root.norm(), 1.0f);
  return out;
}

/// The 12 angle features alone (input_features).
inline AngleFeatures angle_features(const Eigen::Vector3f& head_root, const Eigen::Vector3f& head_forward_root,
                                    const Eigen::Vector3f& fingertip_root,
                                    const Eigen::Vector3f& target_root) noexcept {
  return input_features(head_root, head_forward_root, fingertip_root, target_root).angles;
}

/// Target feature from Tr = target - root origin (the root, not the head).
/// phi is measured from +y here, unlike the -y of a7/a9/a11: the checkpoints
/// only work this way. d is capped at 1 m for distance-invariant pointing.
/// The definition; input_features computes the same with the angle features.
inline TargetFeature target_feature(const Eigen::Vector3f& target_root) noexcept {
  TargetFeature tf;
  tf << unsigned_angle(project_horizontal(target_root), Eigen::Vector3f::UnitX()),
      unsigned_angle(project_sagittal(target_root), Eigen::Vector3f::UnitY()),
      std::min(target_root.norm(), 1.0f);
  return tf;
}

}  // namespace deixis
