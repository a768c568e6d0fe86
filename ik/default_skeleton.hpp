// The built-in adult skeleton, scaled with body height.
#pragma once

#include <stdexcept>
#include <string>

#include "skeleton.hpp"

namespace deixis::ik {

// Height of the reference body (the training subject of the official checkpoints).
constexpr float kDefaultHeightM = 1.70f;
// Height of the head joint (midpoint of the eyes) of that body above the floor.
constexpr float kDefaultEyeHeightM = 1.60f;

// The description mirrored left <-> right (x -> -x), names "Right" <-> "Left".
inline SkeletonDesc mirrored_desc(const SkeletonDesc& d) {
  auto swap_side = [](std::string s) {
    const std::string r = "Right", l = "Left";
    if (s.rfind(r, 0) == 0) return l + s.substr(r.size());
    if (s.rfind(l, 0) == 0) return r + s.substr(l.size());
    return s;
  };
  SkeletonDesc m = d;
  m.side = d.side == Hand::right ? Hand::left : Hand::right;
  for (JointDesc& j : m.joints) {
    j.name = swap_side(j.name);
    j.parent = swap_side(j.parent);
    j.offset.x() = -j.offset.x();
    JointLimits l;
    l.min_rad = j.limit_min_deg;
    l.max_rad = j.limit_max_deg;
    const JointLimits ml = mirrored_x(l);
    j.limit_min_deg = ml.min_rad;
    j.limit_max_deg = ml.max_rad;
  }
  const Eigen::Vector3f flip(-1.0f, 1.0f, 1.0f);
  // A frame S M S under the reflection S: its axes reflect and right flips sign,
  // which right = up x forward does by itself.
  m.head_frame_forward = d.head_frame_forward.cwiseProduct(flip);
  m.head_frame_up = d.head_frame_up.cwiseProduct(flip);
  m.hand_frame_forward = d.hand_frame_forward.cwiseProduct(flip);
  m.hand_frame_up = d.hand_frame_up.cwiseProduct(flip);
  m.head = swap_side(d.head);
  m.wrist = swap_side(d.wrist);
  m.tip = swap_side(d.tip);
  return m;
}

// Adult upper body of the given height (metres): Mixamo-style names, pelvis root
// below the avatar's root origin (the eyes in standing pose, at 1.60 m for 1.70 m),
// arms hanging at rest, palms facing the thighs. `side` is the pointing arm; the
// other arm has no finger and is held at rest. Rotation-vector limits in degrees,
// model axes (x right, y up, z forward): +x tips a bone pointing up forwards,
// -x swings a bone pointing down forwards, +z swings the right arm outwards.
inline SkeletonDesc default_skeleton_desc(float height_m = kDefaultHeightM, Hand side = Hand::right) {
  const float s = height_m / kDefaultHeightM;
  SkeletonDesc d;
  auto add = [&](const char* name, const char* parent, Eigen::Vector3f offset_1_70, Eigen::Vector3f lo,
                 Eigen::Vector3f hi) {
    JointDesc j;
    j.name = name;
    j.parent = parent;
    j.offset = offset_1_70 * s;
    j.limit_min_deg = lo;
    j.limit_max_deg = hi;
    d.joints.push_back(j);
  };
  using V = Eigen::Vector3f;
  const V none(0, 0, 0);
  add("Hips", "", V(0, -(kDefaultEyeHeightM - 0.95f), -0.09f), V(-15, -30, -15), V(30, 30, 15));
  add("Spine", "Hips", V(0, 0.10f, 0), V(-15, -20, -15), V(30, 20, 15));
  add("Spine1", "Spine", V(0, 0.12f, 0), V(-15, -20, -15), V(30, 20, 15));
  add("Spine2", "Spine1", V(0, 0.13f, 0), V(-15, -20, -15), V(30, 20, 15));
  add("Neck", "Spine2", V(0, 0.15f, 0), V(-40, -50, -30), V(50, 50, 30));
  add("Head", "Neck", V(0, 0.15f, 0.09f), V(-50, -60, -35), V(50, 60, 35));
  add("HeadTop_End", "Head", V(0, 0.11f, -0.04f), none, none);
  // Pointing arm (right).
  add("RightShoulder", "Spine2", V(0.03f, 0.10f, 0.02f), V(-15, -30, -10), V(15, 15, 30));
  add("RightArm", "RightShoulder", V(0.15f, 0.01f, -0.03f), V(-175, -95, -45), V(60, 95, 175));
  add("RightForeArm", "RightArm", V(0, -0.29f, 0), V(-150, -95, -10), V(0, 95, 10));
  add("RightHand", "RightForeArm", V(0, -0.25f, 0), V(-75, -25, -35), V(75, 25, 35));
  add("RightHandIndex1", "RightHand", V(-0.005f, -0.095f, 0.025f), V(-25, -10, -90), V(25, 10, 30));
  add("RightHandIndex2", "RightHandIndex1", V(0, -0.045f, 0), V(-3, -3, -110), V(3, 3, 5));
  add("RightHandIndex3", "RightHandIndex2", V(0, -0.026f, 0), V(-3, -3, -85), V(3, 3, 5));
  add("RightHandIndex4", "RightHandIndex3", V(0, -0.022f, 0), none, none);
  // Resting arm (left): the mirror image of the right, without the finger.
  add("LeftShoulder", "Spine2", V(-0.03f, 0.10f, 0.02f), V(-15, -15, -30), V(15, 30, 10));
  add("LeftArm", "LeftShoulder", V(-0.15f, 0.01f, -0.03f), V(-175, -95, -175), V(60, 95, 45));
  add("LeftForeArm", "LeftArm", V(0, -0.29f, 0), V(-150, -95, -10), V(0, 95, 10));
  add("LeftHand", "LeftForeArm", V(0, -0.25f, 0), V(-75, -25, -35), V(75, 25, 35));
  add("LeftHand_End", "LeftHand", V(0, -0.18f, 0), none, none);
  d.head = "Head";
  d.wrist = "RightHand";
  d.tip = "RightHandIndex4";
  d.side = Hand::right;
  // The network's hand frame (Unity right hand): right axis along the fingers, up
  // out of the back of the hand, forward towards the thumb. At rest the fingers
  // point down (-y) and the back of the hand faces outwards (+x).
  d.hand_frame_forward = Eigen::Vector3f::UnitZ();
  d.hand_frame_up = Eigen::Vector3f::UnitX();
  return side == Hand::right ? d : mirrored_desc(d);
}

inline constexpr float kMinSkeletonHeightM = 0.5f, kMaxSkeletonHeightM = 2.5f;

// The default skeleton, built and validated. For a height outside 0.5 .. 2.5 m
// it is not built (`valid` false), which IkJob::Validate refuses; nothing throws.
inline Skeleton default_skeleton(float height_m = kDefaultHeightM, Hand side = Hand::right) {
  Skeleton s;
  if (!(height_m >= kMinSkeletonHeightM && height_m <= kMaxSkeletonHeightM)) return s;
  std::string error;
  if (!build_skeleton(default_skeleton_desc(height_m, side), "default skeleton", s, error)) s.valid = false;
  return s;
}

}  // namespace deixis::ik
