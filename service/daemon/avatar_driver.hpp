#pragma once
// The daemon's one bridge to the retargeting: the team's Avatar pipeline
// (pipeline/avatar.hpp: the Retargeter and the IK, samples at any rate
// resampled to the network's 30 fps). The user's tracking and the two
// targets in; one AvatarFrame (effectors and every joint's local rotation,
// placed in the avatar's room) out per network frame, as `deixis retarget`
// computes it. One driver per remote site (each has its own room).
// configure() allocates (control path); step() does not.
#include <cmath>
#include <memory>

#include "../../engine/retargeter.hpp"
#include "../../ik/skeleton.hpp"
#include "../../io/status.hpp"
#include "../../pipeline/avatar.hpp"
#include "../link/packets.hpp"

namespace deixis::service {

struct AvatarDriverSetup {
  std::shared_ptr<const ModelWeights> model;
  RetargeterConfig retarget;  ///< roots in their rooms, scales, hand, mode (model convention)
  float avatar_height_m = 1.70f;
  bool fabrik = false;
};

class AvatarDriver {
 public:
  Status configure(const AvatarDriverSetup& setup) {
    const char* why = nullptr;
    if (!setup.model) return Status::error("avatar: no model");
    if (!setup.retarget.validate(&why)) return Status::error(std::string("avatar: impossible setup: ") + why);
    constexpr float kDeg = 57.29577951308232f;
    AvatarSettings s;
    s.convention = Convention::model;
    s.user_height_m = setup.retarget.user_scale * kTrainingHeightMetres;
    s.avatar_height_m = setup.avatar_height_m;
    s.user_hand = setup.retarget.user_hand;
    s.mode = setup.retarget.mode;
    s.transition_frames = setup.retarget.target_transition.transition_frames;
    s.calibrate_user_root = false;
    s.user_root.position = setup.retarget.user_root_world.origin_world;
    s.user_root.yaw_deg = setup.retarget.user_root_world.yaw * kDeg;
    s.avatar_root.position = setup.retarget.avatar_root_world.origin_world;
    s.avatar_root.yaw_deg = setup.retarget.avatar_root_world.yaw * kDeg;
    s.ik_solver = setup.fabrik ? IkSolver::fabrik : IkSolver::ccd;
    Result<std::unique_ptr<Avatar>> made = Avatar::create(setup.model, s);
    if (!made) return made.status.prefixed("avatar: ");
    setup_ = setup;
    avatar_ = std::move(made.value);
    emitted_frames_ = 0;
    return Status::ok();
  }

  bool ready() const noexcept { return avatar_ != nullptr; }
  const ik::Skeleton* skeleton() const noexcept { return avatar_ ? &avatar_->skeleton() : nullptr; }
  const AvatarDriverSetup& setup() const noexcept { return setup_; }

  /// One sample at `time_s` (the source's clock). True when a new network
  /// frame came out of it (`out` holds the newest); false otherwise (a
  /// refused sample, or none due yet at a source faster than 30 fps).
  bool step(double time_s, const TrackingSample_world& user, const Eigen::Vector3f& user_target_world,
            const Eigen::Vector3f& avatar_target_world, AvatarFrame& out) noexcept {
    if (!avatar_) return false;
    return take_frame(avatar_->step(input_at(time_s, user), user_target_world, avatar_target_world), out);
  }

  // step() in two halves around the avatar's own step, so that the daemon
  // steps every peer's avatar in one call (step_avatars: their network
  // frames batched).

  /// The sample as the avatar's input.
  static TrackingInput input_at(double time_s, const TrackingSample_world& user) noexcept {
    TrackingInput in;
    in.has_head = in.has_wrist = in.has_fingertip = true;
    in.head_time_s = in.wrist_time_s = in.fingertip_time_s = time_s;
    in.head_world.position = user.head_position;
    in.head_world.rotation = user.head_rotation;
    in.wrist_world.position = user.hand_position;
    in.wrist_world.rotation = user.hand_rotation;
    in.fingertip_world = user.fingertip_position;
    return in;
  }
  /// The avatar (null before configure()).
  Avatar* avatar() noexcept { return avatar_.get(); }
  /// After the avatar stepped with status `st`: as step().
  bool take_frame(AvatarStatus st, AvatarFrame& out) noexcept {
    if (!avatar_) return false;
    if (st != AvatarStatus::ok && st != AvatarStatus::source_held) return false;
    if (avatar_->network_frames() == emitted_frames_) return false;
    emitted_frames_ = avatar_->network_frames();
    if (avatar_->pose_at(avatar_->latest_network_time(), pose_) != AvatarStatus::ok) return false;
    const ik::Skeleton& sk = avatar_->skeleton();
    out.head_world = pose_.head_world;
    out.hand_world = pose_.wrist_world;
    out.tip_world = pose_.fingertip_world;
    out.action = pose_.action == DeicticAction::touching ? 1 : 0;
    const RootFrame& root = setup_.retarget.avatar_root_world;
    out.root_world.position = root.origin_world;
    out.root_world.rotation = root.orientation_world();
    out.ik_tip_world = pose_.joint_world_position[std::size_t(sk.tip)];
    out.ik_head_world = pose_.joint_world_position[std::size_t(sk.head)];
    out.joint_count = std::uint8_t(pose_.joint_count);
    for (int j = 0; j < pose_.joint_count && j < kMaxAvatarJoints; ++j)
      out.joint_local[std::size_t(j)] = pose_.joint_local_rotation[std::size_t(j)];
    return true;
  }

 private:
  AvatarDriverSetup setup_;
  std::unique_ptr<Avatar> avatar_;
  std::uint64_t emitted_frames_ = 0;
  AvatarPose pose_;
};

}  // namespace deixis::service
