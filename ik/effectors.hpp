// The network's end effectors as IK targets, and a strict 6D decoding for
// effectors that come from elsewhere (tests, tools).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../engine/end_effectors.hpp"
#include "../features/rotation6d.hpp"

namespace deixis::ik {

// The IK's targets are the network's decoded output, EndEffectors_root
// (engine/end_effectors.hpp): one type from the engine to the IK.
using Effectors = EndEffectors_root;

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

}  // namespace deixis::ik
