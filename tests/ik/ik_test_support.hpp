// Helpers for the IK tests: reachable targets made by forward kinematics of
// known poses (the independent reference), and pose checks.
#pragma once

#include <random>

#include "ik/default_skeleton.hpp"
#include "ik/pose.hpp"
#include "ik/solver.hpp"

namespace deixis::ik::test {

// Effectors of a posed skeleton, in its root frame (the pose's root transform
// must be the identity).
inline Effectors effectors_of(const Skeleton& s, const SkeletonPose& pose) {
  Effectors e;
  e.head_position_root = pose.position_world[static_cast<size_t>(s.head)];
  e.head_rotation_root = (pose.rotation_world[static_cast<size_t>(s.head)] * s.head_frame_in_joint).normalized();
  e.hand_position_root = pose.position_world[static_cast<size_t>(s.wrist)];
  e.hand_rotation_root = (pose.rotation_world[static_cast<size_t>(s.wrist)] * s.hand_frame_in_joint).normalized();
  e.tip_position_root = pose.position_world[static_cast<size_t>(s.tip)];
  return e;
}

// A random pose inside `fraction` of every joint's limits (uniform per axis).
inline SkeletonPose random_pose(const Skeleton& s, std::mt19937& rng, float fraction) {
  SkeletonPose pose;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int j = 0; j < s.joint_count; ++j) {
    if (s.is_leaf(j)) continue;
    Eigen::Vector3f r;
    for (int a = 0; a < 3; ++a) {
      const float lo = s.limits[static_cast<size_t>(j)].min_rad[a] * fraction;
      const float hi = s.limits[static_cast<size_t>(j)].max_rad[a] * fraction;
      r[a] = lo + (hi - lo) * u(rng);
    }
    pose.local_rotation[static_cast<size_t>(j)] = from_swing_twist_angles(r, s.limits[static_cast<size_t>(j)].twist_axis);
  }
  forward_kinematics(s, RootTransform{}, pose);
  return pose;
}

inline bool pose_within_limits(const Skeleton& s, const SkeletonPose& pose, float tolerance_rad, int* bad_joint) {
  for (int j = 0; j < s.joint_count; ++j) {
    if (!within_limits(pose.local_rotation[static_cast<size_t>(j)], s.limits[static_cast<size_t>(j)], tolerance_rad)) {
      if (bad_joint) *bad_joint = j;
      return false;
    }
  }
  return true;
}

inline bool pose_finite(const Skeleton& s, const SkeletonPose& pose) {
  for (int j = 0; j < s.joint_count; ++j) {
    const size_t k = static_cast<size_t>(j);
    if (!pose.local_rotation[k].coeffs().allFinite() || !pose.rotation_world[k].coeffs().allFinite() ||
        !pose.position_world[k].allFinite())
      return false;
  }
  return true;
}

// Largest change of any joint's local rotation between two poses.
inline float largest_joint_change(const Skeleton& s, const SkeletonPose& a, const SkeletonPose& b, int* joint) {
  float worst = 0.0f;
  for (int j = 0; j < s.joint_count; ++j) {
    const float d = angle_between(a.local_rotation[static_cast<size_t>(j)], b.local_rotation[static_cast<size_t>(j)]);
    if (d > worst) {
      worst = d;
      if (joint) *joint = j;
    }
  }
  return worst;
}

}  // namespace deixis::ik::test
