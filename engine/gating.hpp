#pragma once
// Gating network (paper eq. 1): a two-layer GRU over a window's target
// features from a zero state; the softmax of its second layer at each frame
// gives that frame's expert weights.
#include <Eigen/Core>

#include "activations.hpp"
#include "architecture.hpp"
#include "gru.hpp"

namespace deixis {

using GatingWeights = Gru2Weights<kTargetInputs, kGatingHidden>;

template <int T, int B = 1>
struct GatingScratch {
  Gru2Scratch<T, kGatingHidden, B> gru;
};

/// targets: theta, phi, d per frame of B windows side by side (3 x BT,
/// oldest first in each); gate: 6 x BT, each window run from a zero state.
template <int T, int B = 1>
inline void gating_network(const GatingWeights& w, const Eigen::Matrix<float, kTargetInputs, B * T>& targets,
                           Eigen::Matrix<float, kExperts, B * T>& gate, GatingScratch<T, B>& s) noexcept {
  static_assert(kGatingHidden == kExperts, "the gating GRU's width is the number of experts");
  gru2_sequence<T, kTargetInputs, kGatingHidden, B>(w, targets, gate, s.gru);
  softmax_columns_in_place(gate);
}

}  // namespace deixis
