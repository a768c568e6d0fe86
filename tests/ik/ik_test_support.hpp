// Helpers for the IK tests: reachable targets made by forward kinematics of
// known poses (the independent reference), and pose checks.
#pragma once

#include <random>
#include <vector>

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
  e.fingertip_position_root = pose.position_world[static_cast<size_t>(s.tip)];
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
  forward_kinematics(s, RootFrame{}, pose);
  return pose;
}

// A job solving frame after frame in place, as a live session does: the output
// is the next frame's warm start.
inline IkJob warm_job(const Skeleton& s, Algorithm alg, SkeletonPose& pose, IkResidual& residual) {
  IkJob job;
  job.skeleton = &s;
  job.settings.algorithm = alg;
  job.warm_start = &pose;
  job.output = &pose;
  job.residual = &residual;
  return job;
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

namespace deixis::ik::test {

// A natural upper-body pose of the default skeleton: small spine motion, head
// turned moderately, the right arm anywhere from hanging to raised forwards and
// outwards, fingers slightly curled. Swing-twist degrees per joint (x, y, z).
inline SkeletonPose natural_pose(const Skeleton& s, std::mt19937& rng) {
  SkeletonPose pose;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto set = [&](const char* name, Eigen::Vector3f lo, Eigen::Vector3f hi) {
    const int j = s.find(name);
    Eigen::Vector3f a;
    for (int k = 0; k < 3; ++k) a[k] = deg_to_rad(lo[k] + (hi[k] - lo[k]) * u(rng));
    pose.local_rotation[static_cast<size_t>(j)] = from_swing_twist_angles(a, s.limits[static_cast<size_t>(j)].twist_axis);
  };
  using V = Eigen::Vector3f;
  for (const char* n : {"Hips", "Spine", "Spine1", "Spine2"}) set(n, V(-5, -8, -5), V(10, 8, 5));
  set("Neck", V(-15, -25, -10), V(20, 25, 10));
  set("Head", V(-20, -30, -10), V(20, 30, 10));
  set("RightShoulder", V(-5, -15, -5), V(5, 5, 15));
  set("RightArm", V(-120, -30, -10), V(0, 30, 70));
  set("RightForeArm", V(-100, -50, -5), V(0, 50, 5));
  set("RightHand", V(-30, -15, -20), V(30, 15, 20));
  set("RightHandIndex1", V(-5, -3, -20), V(5, 3, 5));
  set("RightHandIndex2", V(0, 0, -30), V(0, 0, 0));
  set("RightHandIndex3", V(0, 0, -20), V(0, 0, 0));
  forward_kinematics(s, RootFrame{}, pose);
  return pose;
}

// Joint-space blend of two poses (slerp per joint), with forward kinematics.
inline SkeletonPose blend(const Skeleton& s, const SkeletonPose& a, const SkeletonPose& b, float t) {
  SkeletonPose m;
  for (int j = 0; j < s.joint_count; ++j) {
    const size_t k = static_cast<size_t>(j);
    m.local_rotation[k] = a.local_rotation[k].slerp(t, b.local_rotation[k]);
  }
  forward_kinematics(s, RootFrame{}, m);
  return m;
}

// A motion through natural poses: `segments` joint-space blends from one random
// natural pose to the next, `frames_per_segment` frames each (30 fps: about 1 s
// per gesture), with forward kinematics. The poses are the reference; their
// effectors the targets.
inline std::vector<SkeletonPose> natural_motion(const Skeleton& s, unsigned seed, int segments = 12,
                                                int frames_per_segment = 30) {
  std::mt19937 rng(seed);
  std::vector<SkeletonPose> out;
  SkeletonPose a = natural_pose(s, rng);
  for (int segment = 0; segment < segments; ++segment) {
    const SkeletonPose b = natural_pose(s, rng);
    for (int f = 0; f < frames_per_segment; ++f)
      out.push_back(blend(s, a, b, static_cast<float>(f) / static_cast<float>(frames_per_segment)));
    a = b;
  }
  return out;
}

// Swing and twist of a local rotation computed independently of joint_limits.hpp:
// the swing is the shortest turn taking the twist axis to where q puts it.
inline Eigen::Vector3f independent_swing_twist(const Eigen::Quaternionf& q, int twist_axis) {
  const Eigen::Vector3f e = Eigen::Vector3f::Unit(twist_axis);
  // Shortest arc from e to q e as an angle about e x (q e); a twist axis turned
  // half over has no unique swing and does not occur in the tested poses.
  const Eigen::Vector3f f = q * e, axis = e.cross(f);
  const float sin_angle = axis.norm();
  const Eigen::Quaternionf swing =
      sin_angle < 1e-7f ? Eigen::Quaternionf::Identity()
                        : Eigen::Quaternionf(Eigen::AngleAxisf(std::atan2(sin_angle, e.dot(f)), axis / sin_angle));
  const Eigen::Quaternionf twist = swing.conjugate() * q;  // rotation about e
  const Eigen::AngleAxisf sw(swing), tw(twist);
  Eigen::Vector3f out = sw.axis() * sw.angle();
  float t = tw.angle() * (tw.axis().dot(e) >= 0.0f ? 1.0f : -1.0f);
  if (t > kPi) t -= 2.0f * kPi;
  if (t < -kPi) t += 2.0f * kPi;
  out[twist_axis] = t;
  return out;
}

}  // namespace deixis::ik::test
