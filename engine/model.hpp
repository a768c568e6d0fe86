#pragma once
// The ISMAR 2023 deictic retargeting network and its window forward
// (paper section 4.2, Figure 5): gating, AngleNet, the recurrent module and
// MotionNet. One ModelWeights is immutable after loading and may be shared
// read-only by any number of Retargeters and threads.
#include <Eigen/Core>

#include "../features/input_row.hpp"
#include "architecture.hpp"
#include "expert_layer.hpp"
#include "gating.hpp"
#include "gru.hpp"

namespace deixis {

enum class Hand { right, left };

/// All tensors of the network. Loaded by weights/ (which checks every name,
/// shape and value); `prepare()` must run after the tensors are set.
struct ModelWeights {
  Hand trained_hand = Hand::right;  ///< the hand whose captures trained it
  GatingWeights gating;
  MoeMlpWeights<kAngleInputs, kLatent, kLatent> angle_net;
  Gru2Weights<kLatent, kLatent> recurrent;
  MoeMlpWeights<kMotionInputs, kLatent, kOutputs> motion_net;

  void prepare() noexcept {
    angle_net.batch_norm.prepare();
    motion_net.batch_norm.prepare();
  }
};

/// A window of input rows, one column per frame, oldest first (16 x 20).
using InputWindow = Eigen::Matrix<float, kInputRowSize, kWindowFrames>;
/// The 21 network outputs (see network_output.hpp for their meaning).
using NetworkOutput = Eigen::Matrix<float, kOutputs, 1>;

/// Everything the window forward writes, preallocated by its owner.
struct ForwardScratch {
  static constexpr int kBoth = 2 * kWindowFrames;  // user and avatar windows side by side
  Eigen::Matrix<float, kTargetInputs, kWindowFrames> targets;
  Eigen::Matrix<float, kExperts, kBoth> gate;  ///< user frames, then avatar frames
  Eigen::Matrix<float, kExperts, kWindowFrames> gate_one;
  GatingScratch<kWindowFrames> gating;
  Eigen::Matrix<float, kAngleInputs, kBoth> angles;
  Eigen::Matrix<float, kLatent, kBoth> latent;
  MoeMlpScratch<kBoth, kLatent, kLatent> angle_net;
  Eigen::Matrix<float, kLatent, kWindowFrames> latent_sum;
  Eigen::Matrix<float, kLatent, kWindowFrames> control;
  Gru2Scratch<kWindowFrames, kLatent> recurrent;
  Eigen::Matrix<float, kMotionInputs, 1> motion_in;
  Eigen::Matrix<float, kExperts, 1> motion_gate;
  MoeMlpScratch<1, kLatent, kOutputs> motion_net;
};

/// One call of the network: the user window holds frames t-19..t, the avatar
/// window frames t-20..t-1. Returns y_t (before any pointing scale).
inline void forward_window(const ModelWeights& m, const InputWindow& user, const InputWindow& avatar,
                           NetworkOutput& y, ForwardScratch& s) noexcept {
  constexpr int N = kWindowFrames;
  // Expert weights per frame, each window's gating run from a zero state.
  s.targets = user.middleRows<kTargetInputs>(kTargetFeatureOffset);
  gating_network<N>(m.gating, s.targets, s.gate_one, s.gating);
  s.gate.leftCols<N>() = s.gate_one;
  s.targets = avatar.middleRows<kTargetInputs>(kTargetFeatureOffset);
  gating_network<N>(m.gating, s.targets, s.gate_one, s.gating);
  s.gate.rightCols<N>() = s.gate_one;

  // AngleNet over both windows' 40 frames in one pass.
  s.angles.leftCols<N>() = user.topRows<kAngleInputs>();
  s.angles.rightCols<N>() = avatar.topRows<kAngleInputs>();
  moe_mlp<ForwardScratch::kBoth, kAngleInputs, kLatent, kLatent>(m.angle_net, s.angles, s.gate, s.latent,
                                                                s.angle_net);

  // Recurrent module (eq. 3) over z_user + z_avatar; c is its last output.
  s.latent_sum = s.latent.leftCols<N>() + s.latent.rightCols<N>();
  gru2_sequence<N, kLatent, kLatent>(m.recurrent, s.latent_sum, s.control, s.recurrent);

  // MotionNet (eq. 4) on [c, scale], blended with the avatar's last weights.
  s.motion_in.head<kLatent>() = s.control.col(N - 1);
  s.motion_in(kLatent) = avatar(kScaleOffset, N - 1);
  s.motion_gate = s.gate.col(2 * N - 1);
  moe_mlp<1, kMotionInputs, kLatent, kOutputs>(m.motion_net, s.motion_in, s.motion_gate, y, s.motion_net);
}

}  // namespace deixis
