#pragma once
// The network's 21 outputs, named and decoded once (model-and-features.md,
// "Output"). This is the one type that crosses from the engine to the IK:
// the avatar's end effectors in the avatar's root frame (model convention,
// metres). Light on purpose (Eigen and the 6D helpers only), so that ik/
// and the pipeline's public header can include it without the network.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/rotation6d.hpp"
#include "architecture.hpp"

namespace deixis {

/// Offsets of the 3-vectors in the 21 outputs. Rotations are 6D: forward
/// (third column) then up (second column).
namespace output_offset {
inline constexpr int head_forward = 0;
inline constexpr int head_up = 3;
inline constexpr int head_position = 6;
inline constexpr int hand_forward = 9;
inline constexpr int hand_up = 12;
inline constexpr int hand_position = 15;  ///< the wrist
inline constexpr int fingertip_hand = 18;  ///< index fingertip in the hand's frame (columns r, u, f)
}  // namespace output_offset
static_assert(output_offset::fingertip_hand + 3 == kOutputs, "the offsets cover the 21 outputs");

/// The avatar's end effectors at one frame, in its root frame. Rotations are
/// proper (unit quaternions; columns right, up, forward of the head / hand).
/// Plain value type.
struct EndEffectors_root {
  Eigen::Vector3f head_position_root = Eigen::Vector3f::Zero();
  Eigen::Quaternionf head_rotation_root = Eigen::Quaternionf::Identity();
  Eigen::Vector3f hand_position_root = Eigen::Vector3f::Zero();
  Eigen::Quaternionf hand_rotation_root = Eigen::Quaternionf::Identity();
  Eigen::Vector3f fingertip_position_root = Eigen::Vector3f::Zero();
};

enum class DecodeStatus {
  ok,
  /// A 6D pair with a zero or parallel axis: replaced by the nearest
  /// well-defined frame (rotation_from_6d_orthonormal); the result is usable.
  degenerate_rotation,
  /// A NaN or infinity: nothing decoded, `out` untouched.
  non_finite,
};

/// True when forward/up span no frame of their own (zero or parallel).
inline bool is_degenerate_6d(const Eigen::Vector3f& forward, const Eigen::Vector3f& up) noexcept {
  const float fn = forward.norm();
  if (!(fn >= 1e-6f)) return true;
  const Eigen::Vector3f f = forward / fn;
  return (up - f * f.dot(up)).norm() < 1e-6f * (1.0f + up.norm());
}

/// The one decoder, for the 21 floats `y` (any contiguous storage). The
/// fingertip is placed with the hand matrix the official code uses
/// (rotation_from_6d_raw, not orthonormalised), so that it is the point the
/// autoregressive avatar row sees; the rotations are Gram-Schmidt
/// orthonormalised, forward kept. Degenerate rotations: one policy, the
/// fallback frame, reported.
inline DecodeStatus decode_end_effectors(const float* y, EndEffectors_root& out) noexcept {
  using V = Eigen::Map<const Eigen::Vector3f>;
  namespace o = output_offset;
  for (int k = 0; k < kOutputs; ++k)
    if (!std::isfinite(y[k])) return DecodeStatus::non_finite;
  const V head_f(y + o::head_forward), head_u(y + o::head_up), hand_f(y + o::hand_forward), hand_u(y + o::hand_up);
  out.head_position_root = V(y + o::head_position);
  out.hand_position_root = V(y + o::hand_position);
  out.head_rotation_root = Eigen::Quaternionf(rotation_from_6d_orthonormal(head_f, head_u)).normalized();
  out.hand_rotation_root = Eigen::Quaternionf(rotation_from_6d_orthonormal(hand_f, hand_u)).normalized();
  out.fingertip_position_root = rotation_from_6d_raw(hand_f, hand_u) * V(y + o::fingertip_hand) + out.hand_position_root;
  return is_degenerate_6d(head_f, head_u) || is_degenerate_6d(hand_f, hand_u) ? DecodeStatus::degenerate_rotation
                                                                              : DecodeStatus::ok;
}

}  // namespace deixis
