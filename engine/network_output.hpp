#pragma once
// Meaning of the 21 network outputs (model-and-features.md, "Output"): the
// avatar's end effectors in the avatar's root frame, metres.
//   0-2 head forward, 3-5 head up (6D), 6-8 head position,
//   9-11 hand forward, 12-14 hand up (6D), 15-17 hand (wrist) position,
//   18-20 index fingertip in the hand's local frame (columns r, u, f).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/input_row.hpp"
#include "../features/rotation6d.hpp"
#include "model.hpp"

namespace deixis {

inline Eigen::Vector3f head_position_root(const NetworkOutput& y) noexcept { return y.segment<3>(6); }
inline Eigen::Vector3f hand_position_root(const NetworkOutput& y) noexcept { return y.segment<3>(15); }

/// Fingertip in the root frame as the official code computes it:
/// R_hand y[18:21] + y[15:18] with R_hand rebuilt from the raw 6D (not
/// orthonormalised). The autoregressive row and the reported tip use it.
inline Eigen::Vector3f fingertip_root(const NetworkOutput& y) noexcept {
  return rotation_from_6d_raw(y.segment<3>(9), y.segment<3>(12)) * y.segment<3>(18) + y.segment<3>(15);
}

/// Proper rotations for what leaves the network (quaternions, IK).
inline Eigen::Matrix3f head_rotation_root(const NetworkOutput& y) noexcept {
  return rotation_from_6d_orthonormal(y.segment<3>(0), y.segment<3>(3));
}
inline Eigen::Matrix3f hand_rotation_root(const NetworkOutput& y) noexcept {
  return rotation_from_6d_orthonormal(y.segment<3>(9), y.segment<3>(12));
}

/// Pointing runs the network at scale 1; its positions (head, hand, and the
/// fingertip offset) are then multiplied by the body scale.
inline void apply_pointing_scale(NetworkOutput& y, float scale) noexcept {
  y.segment<3>(6) *= scale;
  y.segment<6>(15) *= scale;
}

/// The avatar's own input row for frame t, computed from its output y_t.
inline InputRow avatar_row_from_output(const NetworkOutput& y, const Eigen::Vector3f& avatar_target_root,
                                       float network_scale_value) noexcept {
  PoseSample_root pose;
  pose.head = head_position_root(y);
  pose.head_forward = y.segment<3>(0);
  pose.fingertip = fingertip_root(y);
  return make_input_row(pose, avatar_target_root, network_scale_value);
}

}  // namespace deixis
