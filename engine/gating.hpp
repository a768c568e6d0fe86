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

template <int T>
struct GatingScratch {
  Gru2Scratch<T, kGatingHidden> gru;
};

/// targets: theta, phi, d per frame (3 x T, oldest first); gate: 6 x T.
template <int T>
inline void gating_network(const GatingWeights& w, const Eigen::Matrix<float, kTargetInputs, T>& targets,
                           Eigen::Matrix<float, kExperts, T>& gate, GatingScratch<T>& s) noexcept {
  static_assert(kGatingHidden == kExperts, "the gating GRU's width is the number of experts");
  gru2_sequence<T, kTargetInputs, kGatingHidden>(w, targets, gate, s.gru);
  softmax_columns_in_place(gate);
}

}  // namespace deixis
