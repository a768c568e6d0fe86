#pragma once
// The ISMAR 2023 deictic retargeting network and its window forward
// (paper section 4.2, Figure 5): gating, AngleNet, the recurrent module and
// MotionNet. One ModelWeights is immutable after loading and may be shared
// read-only by any number of Retargeters and threads.
#include <Eigen/Core>

#include "../features/handedness.hpp"
#include "../features/input_row.hpp"
#include "angle_net.hpp"
#include "architecture.hpp"
#include "expert_layer.hpp"
#include "gating.hpp"
#include "gru.hpp"
#include "kernels/dispatch.hpp"
#include "kernels/pack.hpp"
#include "kernels/packed_network.hpp"

namespace deixis {

/// All tensors of the network. Loaded by weights/ (which checks every name,
/// shape and value); `prepare()` must run after the tensors are set, to
/// derive the folded batch-norms, AngleNet's concatenated second layer and
/// the hot kernels' layout.
struct ModelWeights {
  Hand trained_hand = Hand::right;  ///< the hand whose captures trained it
  GatingWeights gating;
  AngleNetWeights angle_net;
  Gru2Weights<kLatent, kLatent> recurrent;
  MoeMlpWeights<kMotionInputs, kLatent, kOutputs> motion_net;
  AngleLayer1Concat angle_layer1_concat;  ///< derived from angle_net.layer1
  PackedNetwork packed;                   ///< derived: all of the above for kernels/ (packed_network.hpp)

  void prepare() noexcept {
    angle_net.batch_norm.prepare();
    motion_net.batch_norm.prepare();
    angle_layer1_concat = concat_experts(angle_net.layer1);
    pack_network(*this, packed);
  }
};

/// A window of input rows, one column per frame, oldest first (16 x 20).
using InputWindow = Eigen::Matrix<float, kInputRowSize, kWindowFrames>;
/// The 21 network outputs (see network_output.hpp for their meaning).
using NetworkOutput = Eigen::Matrix<float, kOutputs, 1>;
/// AngleNet's per-frame first-layer products for a window (96 x 20).
using WindowProducts = Eigen::Matrix<float, kExperts * kLatent, kWindowFrames>;
/// Expert weights for each frame of a window (6 x 20).
using WindowGate = Eigen::Matrix<float, kExperts, kWindowFrames>;
/// Both windows' target features side by side: user frames, then avatar's.
using BothTargets = Eigen::Matrix<float, kTargetInputs, 2 * kWindowFrames>;
using BothGates = Eigen::Matrix<float, kExperts, 2 * kWindowFrames>;

/// Everything the window forward writes, preallocated by its owner.
struct ForwardScratch {
  BothTargets targets;
  BothGates gate;
  WindowGate gate_user, gate_avatar;
  GatingScratch<kWindowFrames, 2> gating;
  WindowProducts products_user, products_avatar;
  Eigen::Matrix<float, kLatent, kWindowFrames> hidden_user, hidden_avatar;
  AngleSumScratch angle_sum;
  Eigen::Matrix<float, kLatent, kWindowFrames> latent_sum;
  Eigen::Matrix<float, kLatent, kWindowFrames> control;
  Gru2Scratch<kWindowFrames, kLatent> recurrent;
  Eigen::Matrix<float, kMotionInputs, 1> motion_in;
  Eigen::Matrix<float, kExperts, 1> motion_gate;
  MoeMlpScratch<1, kLatent, kOutputs> motion_net;
};

/// One call of the network through a given build of the hot kernels (the
/// same function as forward_window_plain in forward_plain.hpp, to float
/// rounding: see tests/engine/kernels_test.cpp). Gates and products are left in `s`.
inline void forward_window(const ModelWeights& m, const InputWindow& user, const InputWindow& avatar,
                           NetworkOutput& y, ForwardScratch& s, const NetworkKernels& k) noexcept {
  const GateArgs g{user.data(), avatar.data(), s.gate_user.data(), s.gate_avatar.data()};
  k.gate(m.packed, &g, 1);
  for (int t = 0; t < kWindowFrames; ++t) {
    k.angle_products(m.packed, user.col(t).data(), s.products_user.col(t).data());  // rows 0..11: the angles
    k.angle_products(m.packed, avatar.col(t).data(), s.products_avatar.col(t).data());
  }
  const ForwardArgs f{s.products_user.data(), s.products_avatar.data(), s.gate_user.data(), s.gate_avatar.data(),
                      avatar(kScaleOffset, kWindowFrames - 1), y.data(), 0, 0};
  k.forward(m.packed, &f, 1);
}

/// One call of the network, at the best instruction set of this CPU
/// (kernels/dispatch.hpp): the user window holds frames t-19..t, the avatar
/// window frames t-20..t-1. Returns y_t (before any pointing scale).
inline void forward_window(const ModelWeights& m, const InputWindow& user, const InputWindow& avatar,
                           NetworkOutput& y, ForwardScratch& s) noexcept {
  forward_window(m, user, avatar, y, s, best_network_kernels());
}

}  // namespace deixis
