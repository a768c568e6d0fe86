// A target rig's rest pose (the bones of a Mixamo, Unity Humanoid, Unreal or
// any other character), in the rig's own axes and units, and the change of
// axes between the model convention and the rig's. Read from a rig file
// (ik/rig_map.hpp, format in ik/README.md, "Humanoid rigs"); read-only after.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

namespace deixis::ik {

// Enough for the UE5 Mannequin with its twist, corrective and IK bones.
constexpr int kMaxRigBones = 256;

// The rig's axes and units. `model_to_rig` is a signed permutation: column k is
// where the model's axis k (x right, y up, z forward; left-handed, metres) points
// in the rig's coordinates; a point is p_rig = units_per_metre * model_to_rig *
// p_model. Its determinant is -1 for a right-handed rig (Mixamo's FBX, Blender),
// +1 for a left-handed one (Unity, Unreal).
struct RigAxes {
  Eigen::Matrix3f model_to_rig = Eigen::Matrix3f::Identity();
  float units_per_metre = 1.0f;

  bool right_handed() const noexcept { return model_to_rig.determinant() < 0.0f; }
  // The rotation that turns a model-frame rotation into the rig's: for a
  // reflection C = -P (det -1) the conjugation C R C^T equals P R P^T, so a
  // proper rotation P serves both handednesses.
  Eigen::Quaternionf conjugator() const noexcept {
    const Eigen::Matrix3f p = right_handed() ? Eigen::Matrix3f(-model_to_rig) : model_to_rig;
    return Eigen::Quaternionf(p).normalized();
  }
};

// The rig's bones at rest, parents before children (bone 0 is a root). Offsets
// in the rig's units, in the parent bone's frame (a root's: in the rig's
// component space, the frame the engine places the character by); rest
// rotations are local, relative to the parent's frame. Owns its names; the
// per-frame code reads only the fixed-size arrays. Large (about 20 KB): keep one
// per character, not on a small stack.
struct Rig {
  std::string name;  // for messages
  int bone_count = 0;
  std::array<std::string, kMaxRigBones> names;
  std::array<int, kMaxRigBones> parent{};  // -1 for a root
  std::array<Eigen::Vector3f, kMaxRigBones> rest_offset;
  std::array<Eigen::Quaternionf, kMaxRigBones> rest_rotation;

  Rig() {
    rest_offset.fill(Eigen::Vector3f::Zero());
    rest_rotation.fill(Eigen::Quaternionf::Identity());
  }
  int find(const std::string& bone) const {
    for (int b = 0; b < bone_count; ++b)
      if (names[static_cast<std::size_t>(b)] == bone) return b;
    return -1;
  }
  bool is_below(int bone, int ancestor) const noexcept {  // strictly below
    for (int b = parent[static_cast<std::size_t>(bone)]; b >= 0; b = parent[static_cast<std::size_t>(b)])
      if (b == ancestor) return true;
    return false;
  }
};

// Component-space rotations and positions (rig axes and units) from local
// rotations, e.g. RigPose::local_rotation or Rig::rest_rotation. Bones keep their
// rest offsets: the rig is posed by rotations only.
inline void rig_forward_kinematics(const Rig& rig, const Eigen::Quaternionf* local, Eigen::Quaternionf* rotation_rig,
                                   Eigen::Vector3f* position_rig) noexcept {
  for (int b = 0; b < rig.bone_count; ++b) {
    const int p = rig.parent[static_cast<std::size_t>(b)];
    const Eigen::Vector3f& t = rig.rest_offset[static_cast<std::size_t>(b)];
    if (p < 0) {
      rotation_rig[b] = local[b];
      position_rig[b] = t;
    } else {
      rotation_rig[b] = rotation_rig[p] * local[b];
      position_rig[b] = position_rig[p] + rotation_rig[p] * t;
    }
  }
}

}  // namespace deixis::ik
