#pragma once
// Target switches (paper section 5.2.1): when the target changes, its
// position moves linearly from the old target to the new one, for the user
// and the avatar alike, so neither window sees a jump.
#include <Eigen/Core>

namespace deixis {

/// Settings for detecting and smoothing a switch. A switch is a jump: the
/// target lands more than `switch_distance_metres` away from where its last
/// two frames' motion predicts it. A still or steadily moving target (a moving
/// object, or a session that already interpolates its transitions) is
/// followed as is. While a glide runs, it ends on the latest request.
struct TargetTransitionSettings {
  float switch_distance_metres = 0.05f;
  int transition_frames = 15;  ///< 0.5 s at 30 fps
};

/// The user's and the avatar's targets, in their own worlds, metres. Plain
/// value type; no allocation.
class TargetTransition {
 public:
  explicit TargetTransition(TargetTransitionSettings settings = {}) noexcept : settings_(settings) {}

  void reset() noexcept { started_ = false; }

  /// Takes this frame's requested targets; afterwards user()/avatar() hold
  /// the positions the features should use for this frame.
  void update(const Eigen::Vector3f& user_world, const Eigen::Vector3f& avatar_world) noexcept {
    if (!started_) {
      started_ = true;
      user_ = to_user_ = previous_user_ = user_world;
      avatar_ = to_avatar_ = previous_avatar_ = avatar_world;
      remaining_ = 0;
      return;
    }
    // Constant-velocity prediction from the requests of the last two frames.
    const Eigen::Vector3f predicted_user = 2.0f * to_user_ - previous_user_;
    const Eigen::Vector3f predicted_avatar = 2.0f * to_avatar_ - previous_avatar_;
    const bool switched = (user_world - predicted_user).norm() > settings_.switch_distance_metres ||
                          (avatar_world - predicted_avatar).norm() > settings_.switch_distance_metres;
    previous_user_ = to_user_;
    previous_avatar_ = to_avatar_;
    // A glide under way is not restarted: it heads for the latest request,
    // which also keeps a steady ramp's first frame from re-triggering it.
    if (switched && remaining_ == 0 && settings_.transition_frames > 0) {
      from_user_ = user_;
      from_avatar_ = avatar_;
      remaining_ = settings_.transition_frames;
    }
    to_user_ = user_world;
    to_avatar_ = avatar_world;
    if (remaining_ > 0) {
      --remaining_;
      const float alpha =
          1.0f - static_cast<float>(remaining_) / static_cast<float>(settings_.transition_frames);
      user_ = from_user_ + alpha * (to_user_ - from_user_);
      avatar_ = from_avatar_ + alpha * (to_avatar_ - from_avatar_);
    } else {
      user_ = to_user_;
      avatar_ = to_avatar_;
    }
  }

  const Eigen::Vector3f& user() const noexcept { return user_; }
  const Eigen::Vector3f& avatar() const noexcept { return avatar_; }
  bool in_transition() const noexcept { return remaining_ > 0; }

 private:
  TargetTransitionSettings settings_;
  bool started_ = false;
  int remaining_ = 0;
  Eigen::Vector3f user_ = Eigen::Vector3f::Zero(), avatar_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f from_user_ = Eigen::Vector3f::Zero(), from_avatar_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f to_user_ = Eigen::Vector3f::Zero(), to_avatar_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f previous_user_ = Eigen::Vector3f::Zero(), previous_avatar_ = Eigen::Vector3f::Zero();
};

}  // namespace deixis
