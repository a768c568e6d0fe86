// The network's end effectors as IK targets.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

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
// forward is kept, up is made orthogonal to it, right = up x forward.
// False if either vector is zero, parallel or not finite.
inline bool rotation_from_6d(const Eigen::Vector3f& forward, const Eigen::Vector3f& up, Eigen::Quaternionf& out) {
  if (!forward.allFinite() || !up.allFinite()) return false;
  const float fn = forward.norm();
  if (fn < 1e-6f) return false;
  const Eigen::Vector3f f = forward / fn;
  const Eigen::Vector3f u_raw = up - f * f.dot(up);
  const float un = u_raw.norm();
  if (un < 1e-6f * (1.0f + up.norm())) return false;
  const Eigen::Vector3f u = u_raw / un;
  Eigen::Matrix3f m;
  m.col(0) = u.cross(f);
  m.col(1) = u;
  m.col(2) = f;
  out = Eigen::Quaternionf(m).normalized();
  return true;
}

// Effectors from the network's 21 outputs (model-and-features.md, "Output"): head
// 6D, head position, hand 6D, hand position, fingertip in the hand's frame. The
// fingertip is placed with the hand matrix the official code uses (f and u
// normalised, r = u x f, not orthonormalised); the rotations handed to IK are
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
  const V f = hand_f.normalized(), u = hand_u.normalized();
  Eigen::Matrix3f r_hand;
  r_hand.col(0) = u.cross(f);
  r_hand.col(1) = u;
  r_hand.col(2) = f;
  e.head_position_root = head_p;
  e.hand_position_root = hand_p;
  e.tip_position_root = r_hand * tip_hand + hand_p;
  out = e;
  return true;
}

}  // namespace deixis::ik
