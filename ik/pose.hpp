// A solved skeleton pose and forward kinematics.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "../features/root_frame.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

// Every joint of one frame. Caller-owned, fixed size (entries past
// Skeleton::joint_count are unused). local_rotation[j] is joint j's frame relative
// to its parent's (for the root joint: relative to the avatar's root frame);
// identity is the rest pose. rotation_world / position_world are in the room
// (the avatar's RootFrame applied), model convention, metres.
struct SkeletonPose {
  std::array<Eigen::Quaternionf, kMaxJoints> local_rotation;
  std::array<Eigen::Quaternionf, kMaxJoints> rotation_world;
  std::array<Eigen::Vector3f, kMaxJoints> position_world;
  // Set by IkJob::Run: the targets were not met even from fresh starts (out of
  // reach). A warm start from this pose then skips the fresh starts while the
  // targets stay unmet, so that each frame's solve stays short.
  bool unmet_after_fresh_starts = false;

  SkeletonPose() {
    local_rotation.fill(Eigen::Quaternionf::Identity());
    rotation_world.fill(Eigen::Quaternionf::Identity());
    position_world.fill(Eigen::Vector3f::Zero());
  }
};

// World transforms from local rotations, joints first..count-1 (parents come first,
// so recomputing from `first` on is enough after changing joint `first`).
inline void forward_kinematics(const Skeleton& s, const Eigen::Quaternionf& base_rotation,
                               const Eigen::Vector3f& base_position, const Eigen::Quaternionf* local,
                               Eigen::Quaternionf* rotation, Eigen::Vector3f* position, int first = 0) {
  for (int j = first; j < s.joint_count; ++j) {
    const int p = s.parent[j];
    if (p < 0) {
      rotation[j] = base_rotation * local[j];
      position[j] = base_rotation * s.offset_parent[j] + base_position;
    } else {
      rotation[j] = rotation[p] * local[j];
      position[j] = position[p] + rotation[p] * s.offset_parent[j];
    }
  }
}

// Fills pose.rotation_world / position_world from pose.local_rotation.
inline void forward_kinematics(const Skeleton& s, const RootFrame& root, SkeletonPose& pose) {
  forward_kinematics(s, root.orientation_world(), root.origin_world, pose.local_rotation.data(),
                     pose.rotation_world.data(), pose.position_world.data());
}

}  // namespace deixis::ik
