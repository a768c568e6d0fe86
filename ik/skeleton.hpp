// The avatar skeleton: joint tree, rest offsets, limits and the effector roles the
// solvers need. Built once (from a file or the default) and then read-only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>

#include "../io/printable_text.hpp"
#include <vector>

#include "../features/handedness.hpp"
#include "joint_limits.hpp"

namespace deixis::ik {

constexpr int kMaxJoints = 32;
constexpr int kMaxChain = 12;


// One joint as written in a skeleton file (see ik/README.md). Offsets in metres, in
// the parent's rest frame (model convention: left-handed, x right, y up, z forward);
// for the root joint, its position in the avatar's root frame (origin at the head,
// so the pelvis has negative y). Limits in degrees, per rotation-vector axis.
struct JointDesc {
  std::string name;
  std::string parent;  // empty for the root joint
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  Eigen::Vector3f limit_min_deg = Eigen::Vector3f::Constant(-180.0f);
  Eigen::Vector3f limit_max_deg = Eigen::Vector3f::Constant(180.0f);
};

struct SkeletonDesc {
  std::vector<JointDesc> joints;
  std::string head;   // joint at the midpoint of the eyes; takes the head target
  std::string wrist;  // takes the hand target (position and rotation)
  std::string tip;    // index fingertip, a descendant of the wrist
  Hand side = Hand::right;
  // Axes of the tracked head / hand frame (the network's rotations: columns right,
  // up, forward) expressed in the head / wrist joint's frame. Forward and up as
  // given; right = up x forward. Identity: the joint frame is the tracked frame.
  Eigen::Vector3f head_frame_forward = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f head_frame_up = Eigen::Vector3f::UnitY();
  Eigen::Vector3f hand_frame_forward = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f hand_frame_up = Eigen::Vector3f::UnitY();
};

// Joints from the root to `end` inclusive, consecutive parent -> child.
struct Chain {
  std::array<int, kMaxChain> joints{};
  int size = 0;
  int front() const { return joints[0]; }
  int back() const { return joints[size - 1]; }
};

// A validated skeleton. Joints are in topological order (parent index < child
// index, root at 0). Leaves are end sites: they carry no rotation. Rest local
// rotations are identity, so every joint frame is parallel to the avatar's root
// frame at rest. Owns its names; the solvers only read the fixed-size arrays.
struct Skeleton {
  int joint_count = 0;
  std::array<std::string, kMaxJoints> names;
  std::array<int, kMaxJoints> parent{};
  std::array<Eigen::Vector3f, kMaxJoints> offset_parent;  // metres, see JointDesc::offset
  std::array<float, kMaxJoints> bone_length{};             // |offset_parent|, 0 for the root
  std::array<JointLimits, kMaxJoints> limits;
  std::array<int, kMaxJoints> child_count{};
  // For hinge-like joints (one child, one wide swing axis): the direction, in the
  // parent's frame, the child bone moves when the joint bends; zero otherwise.
  // FABRIK turns the parent about its bone so that this bend plane holds the goal.
  std::array<Eigen::Vector3f, kMaxJoints> hinge_bend;
  int head = -1;
  int wrist = -1;
  int tip = -1;
  int sub_base = -1;   // deepest common ancestor of head and wrist (the chest)
  Chain trunk;         // root .. sub_base
  Chain head_branch;   // sub_base .. head
  Chain arm_branch;    // sub_base .. wrist
  Chain finger;        // wrist .. tip
  Hand side = Hand::right;
  // Tracked frame relative to the joint frame (see SkeletonDesc): the joint's
  // rotation is target_rotation * frame_in_joint.conjugate().
  Eigen::Quaternionf head_frame_in_joint = Eigen::Quaternionf::Identity();
  Eigen::Quaternionf hand_frame_in_joint = Eigen::Quaternionf::Identity();
  bool valid = false;

  bool is_leaf(int j) const { return child_count[j] == 0; }
  int find(const std::string& name) const {
    for (int j = 0; j < joint_count; ++j)
      if (names[j] == name) return j;
    return -1;
  }
};

namespace detail {

inline bool path_from_root(const Skeleton& s, int end, Chain& out) {
  int rev[kMaxJoints];
  int n = 0;
  for (int j = end; j >= 0; j = s.parent[j]) rev[n++] = j;
  if (n > kMaxChain) return false;
  out.size = n;
  for (int i = 0; i < n; ++i) out.joints[i] = rev[n - 1 - i];
  return true;
}

inline bool sub_chain(const Chain& path, int from, Chain& out) {
  int start = -1;
  for (int i = 0; i < path.size; ++i)
    if (path.joints[i] == from) start = i;
  if (start < 0) return false;
  out.size = path.size - start;
  for (int i = 0; i < out.size; ++i) out.joints[i] = path.joints[start + i];
  return true;
}

inline bool finite3(const Eigen::Vector3f& v) { return v.allFinite(); }

}  // namespace detail

// Checks the description and builds the skeleton. On failure returns false and
// sets `error` to a message naming the joint and the problem (`source` names the
// file, prefixed to every message).
inline bool build_skeleton(const SkeletonDesc& desc, const std::string& source, Skeleton& out, std::string& error) {
  out = Skeleton{};
  auto fail = [&](const std::string& what) {
    error = source + ": " + what;
    out.valid = false;
    return false;
  };
  const int n = static_cast<int>(desc.joints.size());
  if (n < 1) return fail("no joints");
  if (n > kMaxJoints) return fail("too many joints (" + std::to_string(n) + ", at most " + std::to_string(kMaxJoints) + ")");

  // Names and parents by file index.
  int parent_of[kMaxJoints];
  int root = -1;
  for (int i = 0; i < n; ++i) {
    const JointDesc& j = desc.joints[static_cast<size_t>(i)];
    if (j.name.empty()) return fail("joint #" + std::to_string(i) + " has no name");
    for (int k = 0; k < i; ++k)
      if (desc.joints[static_cast<size_t>(k)].name == j.name) return fail("joint '" + printable(j.name) + "' is defined twice");
  }
  for (int i = 0; i < n; ++i) {
    const JointDesc& j = desc.joints[static_cast<size_t>(i)];
    parent_of[i] = -1;
    if (j.parent.empty()) {
      if (root >= 0) return fail("two root joints ('" + printable(desc.joints[static_cast<size_t>(root)].name) + "' and '" + printable(j.name) + "'); exactly one joint has no parent");
      root = i;
      continue;
    }
    for (int k = 0; k < n; ++k)
      if (desc.joints[static_cast<size_t>(k)].name == j.parent) parent_of[i] = k;
    if (parent_of[i] < 0) return fail("joint '" + printable(j.name) + "': unknown parent '" + printable(j.parent) + "'");
    if (parent_of[i] == i) return fail("joint '" + printable(j.name) + "' is its own parent (cycle)");
  }
  if (root < 0) return fail("no root joint (every joint has a parent, so the parents form a cycle)");
  for (int i = 0; i < n; ++i) {
    int steps = 0;
    for (int j = i; j >= 0; j = parent_of[j])
      if (++steps > n) return fail("joint '" + printable(desc.joints[static_cast<size_t>(i)].name) + "' is on a parent cycle");
  }

  // Topological order, keeping file order among ready joints.
  int file_to_sorted[kMaxJoints];
  int sorted_to_file[kMaxJoints];
  bool placed[kMaxJoints] = {};
  int count = 0;
  while (count < n) {
    for (int i = 0; i < n; ++i) {
      if (placed[i]) continue;
      if (parent_of[i] < 0 || placed[parent_of[i]]) {
        placed[i] = true;
        file_to_sorted[i] = count;
        sorted_to_file[count++] = i;
      }
    }
  }

  out.joint_count = n;
  out.side = desc.side;
  for (int s = 0; s < n; ++s) {
    const JointDesc& j = desc.joints[static_cast<size_t>(sorted_to_file[s])];
    out.names[s] = j.name;
    out.parent[s] = parent_of[sorted_to_file[s]] < 0 ? -1 : file_to_sorted[parent_of[sorted_to_file[s]]];
    if (!detail::finite3(j.offset)) return fail("joint '" + printable(j.name) + "': offset is not finite");
    out.offset_parent[s] = j.offset;
    out.bone_length[s] = out.parent[s] < 0 ? 0.0f : j.offset.norm();
    if (out.parent[s] >= 0 && out.bone_length[s] < 1e-4f)
      return fail("joint '" + printable(j.name) + "': zero-length bone from '" + printable(j.parent) + "' (offset shorter than 0.1 mm)");
    if (out.parent[s] >= 0 && out.bone_length[s] > 10.0f)
      return fail("joint '" + printable(j.name) + "': bone longer than 10 m (offsets are in metres)");
    for (int a = 0; a < 3; ++a) {
      const float lo = j.limit_min_deg[a];
      const float hi = j.limit_max_deg[a];
      const char* axis = a == 0 ? "x" : (a == 1 ? "y" : "z");
      if (!std::isfinite(lo) || !std::isfinite(hi) || lo < -180.0f || hi > 180.0f || lo > hi || lo > 0.0f || hi < 0.0f)
        return fail("joint '" + printable(j.name) + "': limits out of range on " + axis + " (min " + std::to_string(lo) + ", max " +
                    std::to_string(hi) + " degrees; need -180 <= min <= 0 <= max <= 180)");
    }
    out.limits[s].min_rad = j.limit_min_deg * (kPi / 180.0f);
    out.limits[s].max_rad = j.limit_max_deg * (kPi / 180.0f);
    out.limits[s].update_fast_check();
  }
  int only_child[kMaxJoints];
  for (int s = 0; s < n; ++s) {
    out.hinge_bend[s] = Eigen::Vector3f::Zero();
    if (out.parent[s] >= 0) {
      ++out.child_count[out.parent[s]];
      only_child[out.parent[s]] = s;
    }
  }
  // Twist axis: the coordinate axis nearest the mean direction of the children.
  for (int s = 0; s < n; ++s) {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int c = s + 1; c < n; ++c)
      if (out.parent[c] == s) sum += out.offset_parent[c].normalized();
    if (out.child_count[s] > 0 && sum.norm() > 1e-3f) sum.cwiseAbs().maxCoeff(&out.limits[s].twist_axis);
  }
  for (int s = 0; s < n; ++s) {
    if (out.child_count[s] != 1) continue;
    const Eigen::Vector3f bone = out.offset_parent[only_child[s]].normalized();
    const JointLimits& l = out.limits[s];
    int wide = -1, narrow = -1;
    for (int a = 0; a < 3; ++a) {
      if (a == l.twist_axis) continue;
      if (wide < 0 || l.max_rad[a] - l.min_rad[a] > l.max_rad[wide] - l.min_rad[wide]) {
        narrow = wide;
        wide = a;
      } else {
        narrow = a;
      }
    }
    if (wide < 0 || narrow < 0) continue;
    const float wide_span = l.max_rad[wide] - l.min_rad[wide];
    const float narrow_span = l.max_rad[narrow] - l.min_rad[narrow];
    const float mid = 0.5f * (l.max_rad[wide] + l.min_rad[wide]);
    if (wide_span < 3.0f * narrow_span || wide_span < 0.5f || std::abs(mid) < 0.05f) continue;
    const Eigen::Vector3f bent = Eigen::AngleAxisf(mid, Eigen::Vector3f::Unit(wide)) * bone;
    out.hinge_bend[s] = (bent - bone * bone.dot(bent)).normalized();
  }

  // Effector roles and the chains between them.
  out.head = out.find(desc.head);
  out.wrist = out.find(desc.wrist);
  out.tip = out.find(desc.tip);
  if (out.head < 0) return fail("effector 'head': joint '" + printable(desc.head) + "' is not in the file");
  if (out.wrist < 0) return fail("effector 'wrist': joint '" + printable(desc.wrist) + "' is not in the file");
  if (out.tip < 0) return fail("effector 'tip': joint '" + printable(desc.tip) + "' is not in the file");
  if (out.is_leaf(out.head)) return fail("effector 'head' ('" + printable(desc.head) + "') needs a child (e.g. a head-top end site) to carry its rotation");
  if (out.is_leaf(out.wrist)) return fail("effector 'wrist' ('" + printable(desc.wrist) + "') needs a child (the finger)");
  Chain to_head, to_wrist, to_tip;
  if (!detail::path_from_root(out, out.head, to_head) || !detail::path_from_root(out, out.wrist, to_wrist) ||
      !detail::path_from_root(out, out.tip, to_tip))
    return fail("a chain from the root to an effector has more than " + std::to_string(kMaxChain) + " joints");
  if (!detail::sub_chain(to_tip, out.wrist, out.finger) || out.finger.size < 2)
    return fail("effector 'tip' ('" + printable(desc.tip) + "') is not a descendant of the wrist ('" + printable(desc.wrist) + "')");
  int common = 0;
  while (common < to_head.size && common < to_wrist.size && to_head.joints[common] == to_wrist.joints[common]) ++common;
  out.sub_base = to_head.joints[common - 1];
  if (out.sub_base == out.head || out.sub_base == out.wrist)
    return fail("the head and the wrist are on one line from the root; they need a common ancestor (the chest) they branch from");
  detail::sub_chain(to_head, out.sub_base, out.head_branch);
  detail::sub_chain(to_wrist, out.sub_base, out.arm_branch);
  auto frame = [&](const Eigen::Vector3f& f, const Eigen::Vector3f& u, const char* what, Eigen::Quaternionf& q) {
    if (!f.allFinite() || !u.allFinite() || f.norm() < 1e-6f || u.norm() < 1e-6f ||
        std::abs(f.normalized().dot(u.normalized())) > 1e-3f)
      return fail(std::string(what) + ": forward and up must be finite, non-zero and perpendicular");
    Eigen::Matrix3f m;
    m.col(2) = f.normalized();
    m.col(1) = u.normalized();
    m.col(0) = m.col(1).cross(m.col(2));
    q = Eigen::Quaternionf(m).normalized();
    return true;
  };
  if (!frame(desc.head_frame_forward, desc.head_frame_up, "head_frame", out.head_frame_in_joint)) return false;
  if (!frame(desc.hand_frame_forward, desc.hand_frame_up, "hand_frame", out.hand_frame_in_joint)) return false;
  out.trunk = to_head;
  out.trunk.size = common;
  out.valid = true;
  error.clear();
  return true;
}

}  // namespace deixis::ik
