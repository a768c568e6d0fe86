// The IK's solved pose carried onto a humanoid rig: each mapped rig bone turns
// in the avatar's root frame exactly as its deixis joint turns from the deixis
// rest pose (world-space delta, after the rest correction); every other bone
// holds its rest rotation relative to its parent. `bind_rig_map` resolves a
// map (as read from a file, ik/rig_map.hpp) against one skeleton and one rig,
// once; `retarget_to_rig` runs per frame. No JSON here: an engine includes this.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "../io/status.hpp"
#include "pose.hpp"
#include "rotation_math.hpp"
#include "rig_skeleton.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

// One line of a rig map: a deixis joint and the rig bone that follows it.
struct RigMapEntry {
  std::string joint;  // a deixis joint name (ik/README.md, default skeleton)
  std::string bone;   // empty: the rig has no such bone (the joint's turn then reaches the rig through its children)
  // The rig bone's rest frame relative to the deixis joint's rest frame, in the
  // rig's axes: the bone's component-space rotation when the rig stands in the
  // deixis rest pose (arms hanging). Unset: derived from the rig's rest pose by
  // turning the bone onto the deixis bone directions ("align", see bind_rig_map).
  bool has_rest_correction = false;
  Eigen::Quaternionf rest_correction = Eigen::Quaternionf::Identity();
  std::string field;  // where it came from, for messages ("joints.RightArm")
};

// A rig map as written in a file: the rig's axes and units, and the entries.
// Entries for joints a skeleton does not have (the other hand's finger) are
// unused when binding to it, so one map serves right- and left-handed avatars.
struct RigMapDesc {
  std::string rig;
  RigAxes axes;
  std::vector<RigMapEntry> joints;
};

// A map resolved against one Skeleton and one Rig (indices, corrections in the
// rig's axes). Fixed size; read-only per frame.
struct RigMap {
  RigAxes axes;
  Eigen::Quaternionf conjugator = Eigen::Quaternionf::Identity();  // RigAxes::conjugator()
  int joint_count = 0;  // of the skeleton it was bound to
  int bone_count = 0;   // of the rig
  std::array<int, kMaxJoints> bone_of_joint{};  // -1: no bone
  std::array<int, kMaxRigBones> joint_of_bone{};  // -1: the bone holds its rest rotation
  std::array<Eigen::Quaternionf, kMaxJoints> rest_correction;
  // The avatar's root frame origin (the eyes in standing pose) in the rig's
  // component space, rig units: the rig's own origin (usually between the feet)
  // is kept, and the rig stands where its mapped root bone (the pelvis) is at rest.
  Eigen::Vector3f avatar_root_origin_rig = Eigen::Vector3f::Zero();
  bool valid = false;

  // A point of the rig's component space in the avatar's root frame (model
  // convention, metres), and back. The rig's component goes where this puts it.
  Eigen::Vector3f rig_to_avatar_root(const Eigen::Vector3f& p_rig) const noexcept {
    return axes.model_to_rig.transpose() * (p_rig - avatar_root_origin_rig) / axes.units_per_metre;
  }
  Eigen::Vector3f avatar_root_to_rig(const Eigen::Vector3f& p_root) const noexcept {
    return axes.units_per_metre * (axes.model_to_rig * p_root) + avatar_root_origin_rig;
  }
};

// One frame of the rig, caller-owned and reused. local_rotation is what an
// engine writes to its bones (relative to the parent bone, rig axes; a root's:
// to the component); rotation_rig is the component-space rotation. Entries past
// the rig's bone_count are unused.
struct RigPose {
  std::array<Eigen::Quaternionf, kMaxRigBones> local_rotation;
  std::array<Eigen::Quaternionf, kMaxRigBones> rotation_rig;
  RigPose() {
    local_rotation.fill(Eigen::Quaternionf::Identity());
    rotation_rig.fill(Eigen::Quaternionf::Identity());
  }
};

namespace detail {

// Positions of a skeleton's joints at rest (identity rotations), avatar root frame.
inline void skeleton_rest_positions(const Skeleton& s, Eigen::Vector3f* position_root) {
  for (int j = 0; j < s.joint_count; ++j) {
    const int p = s.parent[static_cast<std::size_t>(j)];
    position_root[j] = (p < 0 ? Eigen::Vector3f::Zero() : position_root[p]) + s.offset_parent[static_cast<std::size_t>(j)];
  }
}

// The rotation R that best takes each `from` direction onto its `to` (least
// squares over the pairs, Kabsch); for one pair or pairs on one line, the
// shortest arc, which leaves the twist about the bone as the rig has it.
inline Eigen::Quaternionf best_alignment(const Eigen::Vector3f* from, const Eigen::Vector3f* to, int count) {
  if (count == 1) return rotation_between(from[0], to[0]);
  Eigen::Matrix3f m = Eigen::Matrix3f::Zero();
  for (int i = 0; i < count; ++i) m += to[i] * from[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3f> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-3f * svd.singularValues()(0))
    return rotation_between(from[0], to[0]);
  Eigen::Matrix3f d = Eigen::Matrix3f::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0f ? -1.0f : 1.0f;
  return Eigen::Quaternionf(Eigen::Matrix3f(svd.matrixU() * d * svd.matrixV().transpose())).normalized();
}

}  // namespace detail

// Resolves `desc` for skeleton `s` and rig `rig`. Checks: every joint of the
// skeleton that rotates (has a child) has an entry (a bone, or none); the root
// joint has a bone; every bone named is in the rig and named once; a mapped
// joint's bone lies below the bone of its nearest mapped ancestor joint.
// Corrections not given are derived ("align"): the rig's rest pose is turned,
// bone by bone, so that the directions from the bone to its mapped children's
// bones point as the deixis joint's children do at rest (Kabsch over the
// children; one child: the shortest arc; no mapped child: the turn of the
// nearest mapped ancestor). A T-pose or A-pose rig thus has its arms lowered;
// its bones' own axes may be anything. Errors begin with `source`.
inline Result<RigMap> bind_rig_map(const RigMapDesc& desc, const std::string& source, const Skeleton& s,
                                   const Rig& rig) {
  Result<RigMap> r;
  RigMap& m = r.value;
  auto fail = [&](const std::string& what) {
    r.value = RigMap{};
    r.status = Status::error(source + ": " + what);
    return r;
  };
  if (!s.valid) return fail("the skeleton is not valid");
  if (rig.bone_count < 1 || rig.bone_count > kMaxRigBones) return fail("the rig '" + rig.name + "' has no bones");
  m.axes = desc.axes;
  m.conjugator = desc.axes.conjugator();
  m.joint_count = s.joint_count;
  m.bone_count = rig.bone_count;
  m.bone_of_joint.fill(-1);
  m.joint_of_bone.fill(-1);
  m.rest_correction.fill(Eigen::Quaternionf::Identity());

  std::array<const RigMapEntry*, kMaxJoints> entry_of{};
  for (const RigMapEntry& e : desc.joints) {
    const int j = s.find(e.joint);
    if (j < 0) continue;  // a joint of another skeleton (the other hand): unused here
    entry_of[static_cast<std::size_t>(j)] = &e;
    if (e.bone.empty()) continue;
    const int b = rig.find(e.bone);
    if (b < 0) return fail(e.field + ".bone: '" + e.bone + "' is not a bone of the rig '" + rig.name + "'");
    if (m.joint_of_bone[static_cast<std::size_t>(b)] >= 0)
      return fail(e.field + ".bone: '" + e.bone + "' is already the bone of joint '" +
                  s.names[static_cast<std::size_t>(m.joint_of_bone[static_cast<std::size_t>(b)])] + "'");
    m.bone_of_joint[static_cast<std::size_t>(j)] = b;
    m.joint_of_bone[static_cast<std::size_t>(b)] = j;
  }
  for (int j = 0; j < s.joint_count; ++j) {
    const std::string& name = s.names[static_cast<std::size_t>(j)];
    if (entry_of[static_cast<std::size_t>(j)] == nullptr && !s.is_leaf(j))
      return fail("joints." + name + ": missing; the skeleton's joint '" + name +
                  "' needs an entry (its bone, or \"bone\": null if the rig has none)");
  }
  const std::string root_name = s.names[0];
  if (m.bone_of_joint[0] < 0) return fail("joints." + root_name + ".bone: the root joint needs a bone (the pelvis)");

  // Mapped ancestors: the rig's hierarchy must agree with the skeleton's.
  std::array<int, kMaxJoints> mapped_ancestor{};
  for (int j = 0; j < s.joint_count; ++j) {
    int a = s.parent[static_cast<std::size_t>(j)];
    while (a >= 0 && m.bone_of_joint[static_cast<std::size_t>(a)] < 0) a = s.parent[static_cast<std::size_t>(a)];
    mapped_ancestor[static_cast<std::size_t>(j)] = a;
    const int b = m.bone_of_joint[static_cast<std::size_t>(j)];
    if (b < 0 || a < 0) continue;
    const int ab = m.bone_of_joint[static_cast<std::size_t>(a)];
    if (!rig.is_below(b, ab))
      return fail(entry_of[static_cast<std::size_t>(j)]->field + ".bone: '" + rig.names[static_cast<std::size_t>(b)] +
                  "' is not below '" + rig.names[static_cast<std::size_t>(ab)] + "' (the bone of joint '" +
                  s.names[static_cast<std::size_t>(a)] + "'), as joint '" + s.names[static_cast<std::size_t>(j)] +
                  "' is below it in the skeleton");
  }

  std::vector<Eigen::Quaternionf> rest_rotation_rig(static_cast<std::size_t>(rig.bone_count));
  std::vector<Eigen::Vector3f> rest_position_rig(static_cast<std::size_t>(rig.bone_count));
  rig_forward_kinematics(rig, rig.rest_rotation.data(), rest_rotation_rig.data(), rest_position_rig.data());
  std::array<Eigen::Vector3f, kMaxJoints> rest_position_root;
  detail::skeleton_rest_positions(s, rest_position_root.data());

  const Eigen::Matrix3f& c = m.axes.model_to_rig;
  std::array<Eigen::Quaternionf, kMaxJoints> turn;  // rig rest -> deixis rest, per mapped joint
  turn.fill(Eigen::Quaternionf::Identity());
  for (int j = 0; j < s.joint_count; ++j) {
    const int b = m.bone_of_joint[static_cast<std::size_t>(j)];
    if (b < 0) continue;
    const RigMapEntry& e = *entry_of[static_cast<std::size_t>(j)];
    const Eigen::Quaternionf& bone_rest = rest_rotation_rig[static_cast<std::size_t>(b)];
    if (e.has_rest_correction) {
      m.rest_correction[static_cast<std::size_t>(j)] = e.rest_correction.normalized();
      turn[static_cast<std::size_t>(j)] = (e.rest_correction * bone_rest.conjugate()).normalized();
      continue;
    }
    Eigen::Vector3f from[kMaxJoints], to[kMaxJoints];
    int pairs = 0;
    for (int k = j + 1; k < s.joint_count; ++k) {
      const int kb = m.bone_of_joint[static_cast<std::size_t>(k)];
      if (s.parent[static_cast<std::size_t>(k)] != j || kb < 0) continue;
      const Eigen::Vector3f v = rest_position_rig[static_cast<std::size_t>(kb)] - rest_position_rig[static_cast<std::size_t>(b)];
      const Eigen::Vector3f u = c * s.offset_parent[static_cast<std::size_t>(k)];
      if (!(v.norm() > 1e-6f * m.axes.units_per_metre))
        return fail(e.field + ": bones '" + e.bone + "' and '" + rig.names[static_cast<std::size_t>(kb)] +
                    "' are at one place at rest, so the correction cannot be derived; give rest_correction");
      from[pairs] = v.normalized();
      to[pairs] = u.normalized();
      ++pairs;
    }
    const int a = mapped_ancestor[static_cast<std::size_t>(j)];
    const Eigen::Quaternionf t = pairs > 0 ? detail::best_alignment(from, to, pairs)
                                           : (a >= 0 ? turn[static_cast<std::size_t>(a)] : Eigen::Quaternionf::Identity());
    turn[static_cast<std::size_t>(j)] = t;
    m.rest_correction[static_cast<std::size_t>(j)] = (t * bone_rest).normalized();
  }
  m.avatar_root_origin_rig =
      rest_position_rig[static_cast<std::size_t>(m.bone_of_joint[0])] - m.axes.units_per_metre * (c * rest_position_root[0]);
  m.valid = true;
  return r;
}

enum class RigRetargetStatus {
  ok,
  not_bound,        // the map was not bound to this skeleton and rig (or failed to bind): output untouched
  non_finite_pose,  // a NaN or infinity in the pose's local rotations: output untouched
};

// The rig's bone rotations for one solved frame. A mapped bone b of joint j
// takes, in the rig's component space, G_b = F_j * K_j, where F_j is the
// joint's rotation in the avatar's root frame (the chain of
// pose.local_rotation) carried into the rig's axes (C F C^T) and K_j its rest
// correction; its local rotation is G_parent^-1 * G_b. Unmapped bones keep
// their rest local rotation (they follow their parent). Rotations only: the rig
// keeps its rest offsets, and the avatar's root placement is the caller's
// (RigMap::rig_to_avatar_root). No allocation, no exception, no lock.
inline RigRetargetStatus retarget_to_rig(const Skeleton& s, const SkeletonPose& pose, const Rig& rig, const RigMap& map,
                                         RigPose& out) noexcept {
  if (!map.valid || map.joint_count != s.joint_count || map.bone_count != rig.bone_count) return RigRetargetStatus::not_bound;
  Eigen::Quaternionf rotation_root[kMaxJoints];
  for (int j = 0; j < s.joint_count; ++j) {
    const Eigen::Quaternionf& l = pose.local_rotation[static_cast<std::size_t>(j)];
    if (!l.coeffs().allFinite()) return RigRetargetStatus::non_finite_pose;
    const int p = s.parent[static_cast<std::size_t>(j)];
    rotation_root[j] = p < 0 ? l : rotation_root[p] * l;
  }
  const Eigen::Quaternionf& cq = map.conjugator;
  for (int b = 0; b < rig.bone_count; ++b) {
    const std::size_t bi = static_cast<std::size_t>(b);
    const int j = map.joint_of_bone[bi];
    const int p = rig.parent[bi];
    if (j >= 0) {
      const Eigen::Quaternionf g =
          (cq * rotation_root[j] * cq.conjugate() * map.rest_correction[static_cast<std::size_t>(j)]).normalized();
      out.rotation_rig[bi] = g;
      out.local_rotation[bi] = p < 0 ? g : (out.rotation_rig[static_cast<std::size_t>(p)].conjugate() * g).normalized();
    } else {
      out.local_rotation[bi] = rig.rest_rotation[bi];
      out.rotation_rig[bi] = p < 0 ? rig.rest_rotation[bi] : out.rotation_rig[static_cast<std::size_t>(p)] * rig.rest_rotation[bi];
    }
  }
  return RigRetargetStatus::ok;
}

}  // namespace deixis::ik
