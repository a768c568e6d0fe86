// The network's end effectors as IK targets.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/rotation6d.hpp"

namespace deixis::ik {

// Targets for one frame, in the avatar's root frame (model convention: left-handed,
// y up, z forward, x right; metres). Rotations are orthonormal (unit quaternions);
// their columns are (right, up, forward) of the head / hand.
struct Effectors {
  Eigen::Vector3f head_position_root = Eigen::Vector3f::Zero();
  Eigen::Quaternionf head_rotation_root = Eigen::Quaternionf::Identity();
  Eigen::Vector3f hand_position_root = Eigen::Vector3f::Zero();
  Eigen::Quaternionf hand_rotation_root = Eigen::Quaternionf::Identity();
  Eigen::Vector3f tip_position_root = Eigen::Vector3f::Zero();
};

// Orthonormal rotation from a 6D pair (forward = third column, up = second):
// forward is kept, up is made orthogonal to it, right = up x forward
// (features/rotation6d.hpp). Unlike the network-side decoding, which falls back
// to a nearby frame, false here if either vector is zero, parallel or not
// finite: IK refuses such a frame instead of posing a guess.
inline bool rotation_from_6d(const Eigen::Vector3f& forward, const Eigen::Vector3f& up, Eigen::Quaternionf& out) {
  if (!forward.allFinite() || !up.allFinite()) return false;
  const float fn = forward.norm();
  if (fn < 1e-6f) return false;
  const Eigen::Vector3f f = forward / fn;
  if ((up - f * f.dot(up)).norm() < 1e-6f * (1.0f + up.norm())) return false;
  out = Eigen::Quaternionf(rotation_from_6d_orthonormal(forward, up)).normalized();
  return true;
}

// Effectors from the network's 21 outputs (model-and-features.md, "Output"): head
// 6D, head position, hand 6D, hand position, fingertip in the hand's frame. The
// fingertip is placed with the hand matrix the official code uses
// (rotation_from_6d_raw: not orthonormalised); the rotations handed to IK are
// orthonormalised. False (out untouched) on non-finite or degenerate 6D values.
inline bool effectors_from_network_output(const float* y, Effectors& out) {
  using V = Eigen::Vector3f;
  const V head_f(y[0], y[1], y[2]), head_u(y[3], y[4], y[5]), head_p(y[6], y[7], y[8]);
  const V hand_f(y[9], y[10], y[11]), hand_u(y[12], y[13], y[14]), hand_p(y[15], y[16], y[17]);
  const V tip_hand(y[18], y[19], y[20]);
  Effectors e;
  if (!head_p.allFinite() || !hand_p.allFinite() || !tip_hand.allFinite()) return false;
  if (!rotation_from_6d(head_f, head_u, e.head_rotation_root)) return false;
  if (!rotation_from_6d(hand_f, hand_u, e.hand_rotation_root)) return false;
  e.head_position_root = head_p;
  e.hand_position_root = hand_p;
  e.tip_position_root = rotation_from_6d_raw(hand_f, hand_u) * tip_hand + hand_p;
  out = e;
  return true;
}

}  // namespace deixis::ik
