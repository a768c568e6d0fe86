#pragma once
// The per-avatar runtime: takes the user's tracked head, wrist and index
// fingertip each frame (30 fps) and gives the avatar's end effectors in the
// avatar's room, keeping the two 20-frame windows and the autoregressive
// avatar row (model-and-features.md, "Windows and the autoregressive avatar").
//
// One Retargeter per avatar; one ModelWeights shared read-only by many.
// After construction, step() allocates nothing, takes no lock and throws
// nothing.
#include <cmath>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/input_row.hpp"
#include "../features/mirror.hpp"
#include "../features/root_frame.hpp"
#include "../features/scale.hpp"
#include "model.hpp"
#include "end_effectors.hpp"
#include "network_output.hpp"
#include "target_transition.hpp"

namespace deixis {

/// Set once per avatar. Roots are placed in their own rooms (model convention,
/// metres); scales are heights over 1.70 m.
struct RetargeterConfig {
  RootFrame user_root_world;
  RootFrame avatar_root_world;
  float user_scale = 1.0f;
  float avatar_scale = 1.0f;
  ActionMode mode = ActionMode::automatic;
  Hand user_hand = Hand::right;  ///< mirrored through the model when it differs from the model's hand
  TargetTransitionSettings target_transition;

  /// False, with the reason, for values no person or room has.
  bool validate(const char** why = nullptr) const noexcept {
    const auto bad = [&](const char* w) {
      if (why) *why = w;
      return false;
    };
    if (!user_root_world.origin_world.allFinite() || !std::isfinite(user_root_world.yaw))
      return bad("user_root_world is not finite");
    if (!avatar_root_world.origin_world.allFinite() || !std::isfinite(avatar_root_world.yaw))
      return bad("avatar_root_world is not finite");
    if (!(user_scale >= 0.2f && user_scale <= 2.0f)) return bad("user_scale is outside 0.2..2");
    if (!(avatar_scale >= 0.2f && avatar_scale <= 2.0f)) return bad("avatar_scale is outside 0.2..2");
    if (!(target_transition.switch_distance_metres >= 0.0f)) return bad("target_transition.switch_distance_metres < 0");
    if (target_transition.transition_frames < 0 || target_transition.transition_frames > 300)
      return bad("target_transition.transition_frames is outside 0..300");
    return true;
  }
};

/// The user's tracking at one frame, in the user's room (model convention,
/// metres, unit quaternions). The wrist pose is carried for completeness; the
/// features use the head and the fingertip.
struct TrackingSample_world {
  Eigen::Vector3f head_position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf head_rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f hand_position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf hand_rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f fingertip_position = Eigen::Vector3f::Zero();
};

/// The avatar at one frame. `_world` members are in the avatar's room;
/// `root` is the decoded network output in its root frame (the one type the
/// IK takes); `y` is the raw network output in the avatar's root frame
/// (pointing: after the scale; mirrored back for a mirrored hand). Owned by
/// the Retargeter, valid until the next step().
struct AvatarEffectors {
  Eigen::Vector3f head_position_world = Eigen::Vector3f::Zero();
  Eigen::Vector3f hand_position_world = Eigen::Vector3f::Zero();
  Eigen::Vector3f fingertip_position_world = Eigen::Vector3f::Zero();
  Eigen::Quaternionf head_rotation_world = Eigen::Quaternionf::Identity();
  Eigen::Quaternionf hand_rotation_world = Eigen::Quaternionf::Identity();
  EndEffectors_root root;
  DecodeStatus decode = DecodeStatus::ok;  ///< degenerate_rotation: a fallback frame stands in
  NetworkOutput y = NetworkOutput::Zero();
  DeicticAction action = DeicticAction::pointing;
  Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();  ///< as used, after any transition
  Eigen::Vector3f avatar_target_world = Eigen::Vector3f::Zero();
};

enum class StepStatus {
  ok,
  rejected_non_finite,     ///< a NaN or infinity in the input: nothing changed, the last output stands
  rejected_invalid_setup,  ///< no model, or a config that fails validate(): step() never runs the network
};

class Retargeter {
 public:
  /// `model` is shared, never modified. A null model or an invalid config
  /// (see RetargeterConfig::validate) makes every step() refuse.
  Retargeter(std::shared_ptr<const ModelWeights> model, const RetargeterConfig& config)
      : model_(std::move(model)), config_(config), transition_(config.target_transition) {
    setup_ok_ = model_ != nullptr && config_.validate();
    mirror_ = model_ != nullptr && config_.user_hand != model_->trained_hand;
    reset();
  }

  bool ready() const noexcept { return setup_ok_; }

  /// Replaces the configuration (e.g. the user's root calibrated on the
  /// first tracked frame) and forgets the history. The model is kept; no
  /// allocation. An invalid config makes step() refuse, as at construction.
  void reconfigure(const RetargeterConfig& config) noexcept {
    config_ = config;
    transition_ = TargetTransition(config.target_transition);
    setup_ok_ = model_ != nullptr && config_.validate();
    mirror_ = model_ != nullptr && config_.user_hand != model_->trained_hand;
    reset();
  }

  /// Forget the history: the next step() fills the windows again.
  void reset() noexcept {
    started_ = false;
    gates_valid_ = false;
    transition_.reset();
    effectors_ = AvatarEffectors{};
  }

  /// One frame: user tracking and the two targets (each in its own room).
  /// The frame's critical path is the network: before it, the new user row
  /// and its AngleNet products (once per frame; the window keeps the older
  /// ones); the gating only when a window's target features changed; after
  /// it, the avatar's next row and its products.
  StepStatus step(const TrackingSample_world& user, const Eigen::Vector3f& user_target_world,
                  const Eigen::Vector3f& avatar_target_world) noexcept {
    const StepStatus status = begin_step(user, user_target_world, avatar_target_world);
    if (status != StepStatus::ok) return status;
    if (gate_pending_) {
      const GateArgs g = gate_args();
      kernels_->gate(model_->packed, &g, 1);
    }
    const ForwardArgs f = forward_args();
    kernels_->forward(model_->packed, &f, 1);
    finish_step();
    return StepStatus::ok;
  }

  const AvatarEffectors& effectors() const noexcept { return effectors_; }
  const RetargeterConfig& config() const noexcept { return config_; }
  const ModelWeights& model() const noexcept { return *model_; }
  bool mirrored() const noexcept { return mirror_; }
  /// The current windows (one column per frame, oldest first), for inspection.
  const InputWindow& user_window() const noexcept { return user_window_; }
  const InputWindow& avatar_window() const noexcept { return avatar_window_; }

 private:
  friend class RetargeterBatch;  // steps many Retargeters through one batched kernel call

  /// step() before the network: checks, transition, the user row and its
  /// products, and whether the gates must be recomputed (gate_pending_).
  StepStatus begin_step(const TrackingSample_world& user, const Eigen::Vector3f& user_target_world,
                        const Eigen::Vector3f& avatar_target_world) noexcept {
    if (!setup_ok_) return StepStatus::rejected_invalid_setup;
    if (!finite(user) || !user_target_world.allFinite() || !avatar_target_world.allFinite())
      return StepStatus::rejected_non_finite;
    transition_.update(user_target_world, avatar_target_world);

    const RootFrame& ur = config_.user_root_world;
    const RootFrame& ar = config_.avatar_root_world;
    PoseSample_root pose;
    pose.head = ur.point_to_root(user.head_position);
    pose.head_forward = ur.rotation_to_root(user.head_rotation.toRotationMatrix()).col(2);
    pose.fingertip = ur.point_to_root(user.fingertip_position);
    Eigen::Vector3f user_target = ur.point_to_root(transition_.user());
    Eigen::Vector3f avatar_target = ar.point_to_root(transition_.avatar());
    if (mirror_) {
      pose.head = mirror_sagittal(pose.head);
      pose.head_forward = mirror_sagittal(pose.head_forward);
      pose.fingertip = mirror_sagittal(pose.fingertip);
      user_target = mirror_sagittal(user_target);
      avatar_target = mirror_sagittal(avatar_target);
    }

    const DeicticAction action = choose_action(user_target);
    pending_action_ = action;
    pending_avatar_target_root_ = avatar_target;
    const InputRow user_row = make_input_row(pose, user_target, network_scale(action, config_.user_scale));
    const float avatar_net_scale = network_scale(action, config_.avatar_scale);
    pending_avatar_net_scale_ = avatar_net_scale;
    if (!started_) {
      // Before 20 frames exist: the first user row repeated, and the avatar
      // in the same first pose (sized to the avatar) seen against its target.
      started_ = true;
      user_window_.colwise() = user_row.transpose();
      const float ratio = config_.avatar_scale / config_.user_scale;
      PoseSample_root avatar_pose = pose;
      avatar_pose.head *= ratio;
      avatar_pose.fingertip *= ratio;
      avatar_window_.colwise() = make_input_row(avatar_pose, avatar_target, avatar_net_scale).transpose();
      kernels_->angle_products(model_->packed, user_window_.col(0).data(), products_user_.col(0).data());
      kernels_->angle_products(model_->packed, avatar_window_.col(0).data(), products_avatar_.col(0).data());
      products_user_.colwise() = AngleProducts(products_user_.col(0));
      products_avatar_.colwise() = AngleProducts(products_avatar_.col(0));
      user_first_ = avatar_first_ = 0;
      gates_valid_ = false;
    } else {
      push(user_window_, user_row);
      kernels_->angle_products(model_->packed, user_row.data(), products_user_.col(user_first_).data());
      user_first_ = user_first_ + 1 == kWindowFrames ? 0 : user_first_ + 1;  // the oldest column became the newest
    }

    gate_pending_ = false;
    // The gating only sees the windows' target features, frame t's gate those
    // of frames 0 .. t: while neither target moves (most frames) the gates
    // are the previous frame's exactly, and after a switch the frames before
    // the first changed one keep their gates and GRU states (the run restarts
    // there, GateArgs::first).
    int first = 0;
    if (gates_valid_) {
      while (first < kWindowFrames &&
             user_window_.col(first).segment<kTargetInputs>(kTargetFeatureOffset) == gated_user_targets_.col(first) &&
             avatar_window_.col(first).segment<kTargetInputs>(kTargetFeatureOffset) ==
                 gated_avatar_targets_.col(first))
        ++first;
    }
    if (first < kWindowFrames) {
      gate_pending_ = true;
      gate_first_ = first;
      gated_user_targets_ = user_window_.middleRows<kTargetInputs>(kTargetFeatureOffset);
      gated_avatar_targets_ = avatar_window_.middleRows<kTargetInputs>(kTargetFeatureOffset);
      gates_valid_ = true;
    }
    return StepStatus::ok;
  }

  GateArgs gate_args() noexcept {
    return {user_window_.data(), avatar_window_.data(), gate_user_.data(), gate_avatar_.data(),
            gating_states_user_.data(), gating_states_avatar_.data(), gate_first_};
  }

  ForwardArgs forward_args() noexcept {
    return {products_user_.data(), products_avatar_.data(), gate_user_.data(), gate_avatar_.data(),
            avatar_window_(kScaleOffset, kWindowFrames - 1), effectors_.y.data(), user_first_, avatar_first_};
  }

  /// step() after the network (effectors_.y holds y_t): the avatar's next
  /// row and its products, the effectors.
  void finish_step() noexcept {
    const DeicticAction action = pending_action_;
    const Eigen::Vector3f& avatar_target = pending_avatar_target_root_;
    const float avatar_net_scale = pending_avatar_net_scale_;
    const RootFrame& ar = config_.avatar_root_world;
    NetworkOutput& y = effectors_.y;
    if (action == DeicticAction::pointing) apply_pointing_scale(y, config_.avatar_scale);
    const InputRow avatar_row = avatar_row_from_output(y, avatar_target, avatar_net_scale);
    push(avatar_window_, avatar_row);
    kernels_->angle_products(model_->packed, avatar_row.data(), products_avatar_.col(avatar_first_).data());
    avatar_first_ = avatar_first_ + 1 == kWindowFrames ? 0 : avatar_first_ + 1;
    if (mirror_) mirror_output_sagittal(y);

    effectors_.action = action;
    effectors_.user_target_world = transition_.user();
    effectors_.avatar_target_world = transition_.avatar();
    // The outputs are finite here (finite inputs, finite weights), so the
    // decoder always fills `root`; a degenerate 6D pair gets its fallback frame.
    effectors_.decode = decode_end_effectors(y.data(), effectors_.root);
    const EndEffectors_root& r = effectors_.root;
    const Eigen::Quaternionf avatar_yaw(ar.rotation_world());
    effectors_.head_position_world = ar.point_to_world(r.head_position_root);
    effectors_.hand_position_world = ar.point_to_world(r.hand_position_root);
    effectors_.fingertip_position_world = ar.point_to_world(r.fingertip_position_root);
    effectors_.head_rotation_world = (avatar_yaw * r.head_rotation_root).normalized();
    effectors_.hand_rotation_world = (avatar_yaw * r.hand_rotation_root).normalized();
  }


  static bool finite(const TrackingSample_world& s) noexcept {
    return s.head_position.allFinite() && s.head_rotation.coeffs().allFinite() && s.hand_position.allFinite() &&
           s.hand_rotation.coeffs().allFinite() && s.fingertip_position.allFinite();
  }

  DeicticAction choose_action(const Eigen::Vector3f& user_target_root) const noexcept {
    switch (config_.mode) {
      case ActionMode::pointing: return DeicticAction::pointing;
      case ActionMode::touching: return DeicticAction::touching;
      case ActionMode::automatic: break;
    }
    return action_for_target_distance(user_target_root.norm(), config_.user_scale);
  }

  static void push(InputWindow& w, const InputRow& row) noexcept {
    for (int t = 0; t + 1 < kWindowFrames; ++t) w.col(t) = w.col(t + 1);
    w.col(kWindowFrames - 1) = row.transpose();
  }

  std::shared_ptr<const ModelWeights> model_;
  RetargeterConfig config_;
  bool setup_ok_ = false;
  bool mirror_ = false;
  bool started_ = false;
  TargetTransition transition_;
  InputWindow user_window_, avatar_window_;
  // AngleNet's first-layer products of the windows' frames, kept beside them
  // (each frame's is computed once) as rings whose oldest frame is column
  // *_first_, and the last gates with their inputs.
  WindowProducts products_user_, products_avatar_;
  int user_first_ = 0, avatar_first_ = 0;
  bool gates_valid_ = false;
  Eigen::Matrix<float, kTargetInputs, kWindowFrames> gated_user_targets_, gated_avatar_targets_;
  WindowGate gate_user_, gate_avatar_;
  // The gating GRU's states after each frame of its last run (GateArgs).
  Eigen::Matrix<float, kGatingStateFloats, kWindowFrames> gating_states_user_, gating_states_avatar_;
  int gate_first_ = 0;
  // Between begin_step() and finish_step().
  bool gate_pending_ = false;
  DeicticAction pending_action_ = DeicticAction::pointing;
  Eigen::Vector3f pending_avatar_target_root_ = Eigen::Vector3f::Zero();
  float pending_avatar_net_scale_ = 1.0f;
  const NetworkKernels* kernels_ = &best_network_kernels();  // chosen once, at start-up
  AvatarEffectors effectors_;
};

}  // namespace deixis
