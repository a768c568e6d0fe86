#pragma once
// The daemon's one bridge to the retargeting: the user's tracking and the
// two targets in, one AvatarFrame (effectors and every joint's local
// rotation, placed in the avatar's room) out. Until the team's Avatar
// pipeline (pipeline/avatar.hpp) lands, this runs the engine's Retargeter
// and the IK exactly as `deixis retarget` does (one network step and one
// warm-started solve per 30 fps sample), so that the daemon's output equals
// the offline tool's; it is then switched to Avatar, and nothing else in
// the daemon changes. One driver per remote site (each has its own room).
// configure() allocates (control path); step() does not.
#include <memory>

#include "../../engine/retargeter.hpp"
#include "../../ik/default_skeleton.hpp"
#include "../../ik/solver.hpp"
#include "../../io/status.hpp"
#include "../link/packets.hpp"

namespace deixis::service {

struct AvatarDriverSetup {
  std::shared_ptr<const ModelWeights> model;
  RetargeterConfig retarget;  ///< roots in their rooms, scales, hand, mode
  float avatar_height_m = 1.70f;
  bool fabrik = false;
};

class AvatarDriver {
 public:
  Status configure(const AvatarDriverSetup& setup) {
    const char* why = nullptr;
    if (!setup.model) return Status::error("avatar: no model");
    if (!setup.retarget.validate(&why)) return Status::error(std::string("avatar: impossible setup: ") + why);
    auto skeleton = std::make_unique<ik::Skeleton>(ik::default_skeleton(setup.avatar_height_m, setup.retarget.user_hand));
    if (!skeleton->valid) return Status::error("avatar: no skeleton at height " + std::to_string(setup.avatar_height_m));
    setup_ = setup;
    skeleton_ = std::move(skeleton);
    retargeter_ = std::make_unique<Retargeter>(setup.model, setup.retarget);
    pose_ = std::make_unique<ik::SkeletonPose>();
    job_ = ik::IkJob{};
    job_.skeleton = skeleton_.get();
    job_.root = setup.retarget.avatar_root_world;
    job_.settings.algorithm = setup.fabrik ? ik::Algorithm::fabrik : ik::Algorithm::ccd;
    job_.warm_start = pose_.get();
    job_.output = pose_.get();
    return Status::ok();
  }

  bool ready() const noexcept { return retargeter_ != nullptr && retargeter_->ready(); }
  const ik::Skeleton* skeleton() const noexcept { return skeleton_.get(); }
  const AvatarDriverSetup& setup() const noexcept { return setup_; }

  /// One sample (30 fps). False (out untouched) for a non-finite sample or a failed solve.
  bool step(const TrackingSample_world& user, const Eigen::Vector3f& user_target_world,
            const Eigen::Vector3f& avatar_target_world, AvatarFrame& out) noexcept {
    if (!ready()) return false;
    if (retargeter_->step(user, user_target_world, avatar_target_world) != StepStatus::ok) return false;
    const AvatarEffectors& e = retargeter_->effectors();
    job_.effectors = e.root;
    if (!job_.Run()) return false;
    out.head_world.position = e.head_position_world;
    out.head_world.rotation = e.head_rotation_world;
    out.hand_world.position = e.hand_position_world;
    out.hand_world.rotation = e.hand_rotation_world;
    out.tip_world = e.fingertip_position_world;
    out.action = e.action == DeicticAction::touching ? 1 : 0;
    const RootFrame& root = setup_.retarget.avatar_root_world;
    out.root_world.position = root.origin_world;
    out.root_world.rotation = root.orientation_world();
    out.ik_tip_world = pose_->position_world[std::size_t(skeleton_->tip)];
    out.ik_head_world = pose_->position_world[std::size_t(skeleton_->head)];
    out.joint_count = std::uint8_t(skeleton_->joint_count);
    for (int j = 0; j < skeleton_->joint_count && j < kMaxAvatarJoints; ++j)
      out.joint_local[std::size_t(j)] = pose_->local_rotation[std::size_t(j)];
    return true;
  }

 private:
  AvatarDriverSetup setup_;
  std::unique_ptr<ik::Skeleton> skeleton_;
  std::unique_ptr<Retargeter> retargeter_;
  std::unique_ptr<ik::SkeletonPose> pose_;
  ik::IkJob job_;
};

}  // namespace deixis::service
