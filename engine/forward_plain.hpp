#pragma once
// The plain window forward: the network in Eigen, in the order of the
// paper's equations, with no packing and no kernels. It is the reference the
// hot kernels (kernels/) are tested against, not a path the Retargeter runs;
// it has its own header because instantiating it costs every including
// translation unit several seconds of compile time.
#include "model.hpp"

namespace deixis {

/// Expert weights of both windows (eq. 1), each window's gating GRU run from
/// a zero state; the two are stepped together.
inline void gate_windows(const ModelWeights& m, const InputWindow& user, const InputWindow& avatar,
                         WindowGate& gate_user, WindowGate& gate_avatar, ForwardScratch& s) noexcept {
  constexpr int N = kWindowFrames;
  s.targets.leftCols<N>() = user.middleRows<kTargetInputs>(kTargetFeatureOffset);
  s.targets.rightCols<N>() = avatar.middleRows<kTargetInputs>(kTargetFeatureOffset);
  gating_network<N, 2>(m.gating, s.targets, s.gate, s.gating);
  gate_user = s.gate.leftCols<N>();
  gate_avatar = s.gate.rightCols<N>();
}

/// The network from AngleNet's first-layer products and the gates on:
/// AngleNet's blend, the recurrent module (eq. 3) and MotionNet (eq. 4).
/// `avatar_scale` is the scale of the avatar window's last row.
inline void forward_from_products(const ModelWeights& m, const WindowProducts& products_user,
                                  const WindowProducts& products_avatar, const WindowGate& gate_user,
                                  const WindowGate& gate_avatar, float avatar_scale, NetworkOutput& y,
                                  ForwardScratch& s) noexcept {
  constexpr int N = kWindowFrames;
  angle_hidden<N>(m.angle_net, products_user, gate_user, s.hidden_user);
  angle_hidden<N>(m.angle_net, products_avatar, gate_avatar, s.hidden_avatar);
  angle_latent_sum<N>(m.angle_net, m.angle_layer1_concat, s.hidden_user, gate_user, s.hidden_avatar, gate_avatar,
                      s.latent_sum, s.angle_sum);
  gru2_sequence<N, kLatent, kLatent>(m.recurrent, s.latent_sum, s.control, s.recurrent);
  // MotionNet on [c, scale], blended with the avatar's last expert weights.
  s.motion_in.head<kLatent>() = s.control.col(N - 1);
  s.motion_in(kLatent) = avatar_scale;
  s.motion_gate = gate_avatar.col(N - 1);
  moe_mlp<1, kMotionInputs, kLatent, kOutputs>(m.motion_net, s.motion_in, s.motion_gate, y, s.motion_net);
}

/// The plain window forward (Eigen, the order of the paper's equations): the
/// reference the kernels are tested against. The user window holds frames
/// t-19..t, the avatar window frames t-20..t-1. Returns y_t (before any
/// pointing scale).
inline void forward_window_plain(const ModelWeights& m, const InputWindow& user, const InputWindow& avatar,
                                 NetworkOutput& y, ForwardScratch& s) noexcept {
  gate_windows(m, user, avatar, s.gate_user, s.gate_avatar, s);
  for (int t = 0; t < kWindowFrames; ++t) {
    angle_layer0_products(m.angle_net, user.col(t).head<kAngleInputs>(), s.products_user.col(t));
    angle_layer0_products(m.angle_net, avatar.col(t).head<kAngleInputs>(), s.products_avatar.col(t));
  }
  forward_from_products(m, s.products_user, s.products_avatar, s.gate_user, s.gate_avatar,
                        avatar(kScaleOffset, kWindowFrames - 1), y, s);
}

}  // namespace deixis
