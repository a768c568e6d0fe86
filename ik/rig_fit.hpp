// A deixis skeleton with a rig's own proportions, so that the character's
// fingertip and head (by its own bones) land on the network's effectors: the
// IK then solves the character's bone lengths, not the default adult's.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "../io/status.hpp"
#include "rig_retarget.hpp"
#include "rig_skeleton.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

// `base` (usually default_skeleton_desc(height, hand)) with each joint's offset
// replaced by the rig's: where joint j and its parent both have bones, the
// offset is the vector between those bones at the rig's rest, turned into the
// deixis rest pose by the parent's rest correction (bind_rig_map), in the model
// axes and metres. The root joint's offset puts the head joint at the root
// frame's origin, as in the default skeleton. Joints without a bone, or whose
// parent has none, keep `base`'s offset; so do names, limits, effectors and the
// hand and head frames. The head joint becomes the rig's head bone: if that
// bone is not at the eyes (most rigs put it at the top of the neck), the
// avatar's eyes sit that far from the network's head position.
inline Result<SkeletonDesc> fit_skeleton_to_rig(const SkeletonDesc& base, const RigMapDesc& map, const std::string& source,
                                                const Rig& rig) {
  Result<SkeletonDesc> r;
  Skeleton s;
  std::string error;
  if (!build_skeleton(base, "base skeleton", s, error)) {
    r.status = Status::error(error);
    return r;
  }
  const Result<RigMap> bound = bind_rig_map(map, source, s, rig);
  if (!bound) {
    r.status = bound.status;
    return r;
  }
  const RigMap& m = bound.value;
  std::vector<Eigen::Quaternionf> rest_rotation(static_cast<std::size_t>(rig.bone_count));
  std::vector<Eigen::Vector3f> rest_position(static_cast<std::size_t>(rig.bone_count));
  rig_forward_kinematics(rig, rig.rest_rotation.data(), rest_rotation.data(), rest_position.data());

  // Offsets in the built skeleton's (sorted) order, then back to the file's.
  std::vector<Eigen::Vector3f> offset(static_cast<std::size_t>(s.joint_count));
  for (int j = 0; j < s.joint_count; ++j) {
    const std::size_t ju = static_cast<std::size_t>(j);
    offset[ju] = s.offset_parent[ju];
    const int p = s.parent[ju];
    const int b = m.bone_of_joint[ju];
    if (p < 0 || b < 0) continue;
    const int pb = m.bone_of_joint[static_cast<std::size_t>(p)];
    if (pb < 0) continue;
    // The parent bone's turn from the rig's rest into the deixis rest pose.
    const Eigen::Quaternionf turn =
        m.rest_correction[static_cast<std::size_t>(p)] * rest_rotation[static_cast<std::size_t>(pb)].conjugate();
    const Eigen::Vector3f v_rig = turn * (rest_position[static_cast<std::size_t>(b)] - rest_position[static_cast<std::size_t>(pb)]);
    offset[ju] = m.axes.model_to_rig.transpose() * v_rig / m.axes.units_per_metre;
  }
  // The root: the head joint at the origin at rest.
  Eigen::Vector3f root_to_head = Eigen::Vector3f::Zero();
  for (int j = s.head; s.parent[static_cast<std::size_t>(j)] >= 0; j = s.parent[static_cast<std::size_t>(j)])
    root_to_head += offset[static_cast<std::size_t>(j)];
  offset[0] = -root_to_head;

  r.value = base;
  for (JointDesc& jd : r.value.joints) jd.offset = offset[static_cast<std::size_t>(s.find(jd.name))];
  // The result must still be a skeleton (bone lengths within range, etc.).
  Skeleton check;
  if (!build_skeleton(r.value, source + ": fitted skeleton", check, error)) {
    r.value = SkeletonDesc{};
    r.status = Status::error(error);
  }
  return r;
}

}  // namespace deixis::ik
