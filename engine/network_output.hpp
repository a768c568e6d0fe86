#pragma once
// The network's side of its 21 outputs: the parts the autoregressive avatar
// row and the pointing scale need. Offsets are named in end_effectors.hpp,
// which also holds the one decoder of what leaves the network.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/input_row.hpp"
#include "../features/rotation6d.hpp"
#include "end_effectors.hpp"
#include "model.hpp"

namespace deixis {

inline Eigen::Vector3f head_position_root(const NetworkOutput& y) noexcept { return y.segment<3>(output_offset::head_position); }
inline Eigen::Vector3f hand_position_root(const NetworkOutput& y) noexcept { return y.segment<3>(output_offset::hand_position); }

/// Fingertip in the root frame as the official code computes it:
/// R_hand y[18:21] + y[15:18] with R_hand rebuilt from the raw 6D (not
/// orthonormalised). The autoregressive row and the reported tip use it.
inline Eigen::Vector3f fingertip_root(const NetworkOutput& y) noexcept {
  return rotation_from_6d_raw(y.segment<3>(output_offset::hand_forward), y.segment<3>(output_offset::hand_up)) * y.segment<3>(output_offset::fingertip_hand) +
         y.segment<3>(output_offset::hand_position);
}

/// Proper rotations for what leaves the network (quaternions, IK).
inline Eigen::Matrix3f head_rotation_root(const NetworkOutput& y) noexcept {
  return rotation_from_6d_orthonormal(y.segment<3>(output_offset::head_forward), y.segment<3>(output_offset::head_up));
}
inline Eigen::Matrix3f hand_rotation_root(const NetworkOutput& y) noexcept {
  return rotation_from_6d_orthonormal(y.segment<3>(output_offset::hand_forward), y.segment<3>(output_offset::hand_up));
}

/// Pointing runs the network at scale 1; its positions (head, hand, and the
/// fingertip offset) are then multiplied by the body scale.
inline void apply_pointing_scale(NetworkOutput& y, float scale) noexcept {
  y.segment<3>(output_offset::head_position) *= scale;
  y.segment<6>(output_offset::hand_position) *= scale;  // the wrist and the fingertip offset
}

/// The avatar's own input row for frame t, computed from its output y_t.
inline InputRow avatar_row_from_output(const NetworkOutput& y, const Eigen::Vector3f& avatar_target_root,
                                       float network_scale_value) noexcept {
  PoseSample_root pose;
  pose.head = head_position_root(y);
  pose.head_forward = y.segment<3>(output_offset::head_forward);
  pose.fingertip = fingertip_root(y);
  return make_input_row(pose, avatar_target_root, network_scale_value);
}

}  // namespace deixis
