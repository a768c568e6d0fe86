// A rig from a BVH file's hierarchy: what most tools export (Blender,
// MotionBuilder, mocap suites), so a character without a rig file still gets
// one. BVH's rest pose has every rotation at identity; its axes and units are
// the file's, stated in the map (ik/README.md, "Humanoid rigs").
#pragma once

#include <string>

#include "../io/status.hpp"
#include "bvh_reader.hpp"
#include "rig_skeleton.hpp"

namespace deixis::ik {

// Bones are the file's joints in file order (parents first), End Sites
// included under the name "<parent>/End Site"; offsets as in the file (the
// root's OFFSET, not its first frame's position channels); rest rotations
// identity. `name` names the rig in messages.
inline Status rig_from_bvh(const BvhFile& bvh, const std::string& name, Rig& out) {
  out = Rig{};
  if (bvh.joints.empty()) return Status::error(name + ": the BVH has no joints");
  if (bvh.joints.size() > static_cast<std::size_t>(kMaxRigBones))
    return Status::error(name + ": " + std::to_string(bvh.joints.size()) + " joints, at most " + std::to_string(kMaxRigBones));
  out.name = name;
  for (std::size_t i = 0; i < bvh.joints.size(); ++i) {
    const BvhJoint& j = bvh.joints[i];
    if (j.parent >= static_cast<int>(i)) {
      out = Rig{};
      return Status::error(name + ": joint '" + printable(j.name) + "' comes before its parent");
    }
    if (out.find(j.name) >= 0) {
      out = Rig{};
      return Status::error(name + ": two joints named '" + printable(j.name) + "'");
    }
    out.names[i] = j.name;
    out.parent[i] = j.parent;
    out.rest_offset[i] = j.offset;
    out.rest_rotation[i] = Eigen::Quaternionf::Identity();
    out.bone_count = static_cast<int>(i) + 1;
  }
  return Status::ok();
}

// Reads a BVH file (bvh_reader.hpp) and makes the rig.
inline Status load_rig_bvh(const std::string& path, Rig& out) {
  BvhFile bvh;
  if (Status read = read_bvh(path, bvh); !read) {
    out = Rig{};
    return read;
  }
  return rig_from_bvh(bvh, path, out);
}

}  // namespace deixis::ik
