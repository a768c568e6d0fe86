#pragma once
// Body scale and the deictic action (paper sections 3.3 and 4.3).
namespace deixis {

/// Height of the person whose captures trained the official checkpoints.
inline constexpr float kTrainingHeightMetres = 1.70f;

/// Scale = height / training height (161 cm gives 0.9471).
inline constexpr float scale_from_height(float height_metres) noexcept {
  return height_metres / kTrainingHeightMetres;
}

enum class DeicticAction { pointing, touching };

/// Which deictic action the network is run for. `automatic` touches when the
/// user's target is within arm's reach of the user's root (0.8 m x scale).
enum class ActionMode { pointing, touching, automatic };

/// Pointing feeds the network scale 1 and scales its output positions
/// afterwards, since the eye-fingertip ray does not change with body size;
/// touching feeds the scale as is.
inline constexpr float network_scale(DeicticAction action, float scale) noexcept {
  return action == DeicticAction::touching ? scale : 1.0f;
}

/// The automatic mode's arm's reach from the root origin, metres at scale 1.
inline constexpr float kTouchReachMetres = 0.8f;

inline constexpr DeicticAction action_for_target_distance(float distance_from_root_metres,
                                                          float scale) noexcept {
  return distance_from_root_metres < kTouchReachMetres * scale ? DeicticAction::touching
                                                               : DeicticAction::pointing;
}

}  // namespace deixis
