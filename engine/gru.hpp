#pragma once
// Gated recurrent unit with PyTorch's equations and storage (torch.nn.GRU):
// gate rows stacked r, z, n in weight_ih / weight_hh, both biases kept apart,
// and the reset gate applied to the recurrent product *plus its bias*:
//   r = sig(Wir x + bir + Whr h + bhr)
//   z = sig(Wiz x + biz + Whz h + bhz)
//   n = tanh(Win x + bin + r * (Whn h + bhn))
//   h' = (1 - z) * n + z * h
#include <Eigen/Core>

#include "architecture.hpp"

namespace deixis {

/// One layer's tensors, as in a PyTorch state dict (weight_ih_lK [3H, In],
/// weight_hh_lK [3H, H], bias_ih_lK [3H], bias_hh_lK [3H]). Plain value type.
template <int In, int H>
struct GruLayerWeights {
  Eigen::Matrix<float, 3 * H, In> weight_ih;
  Eigen::Matrix<float, 3 * H, H> weight_hh;
  Eigen::Matrix<float, 3 * H, 1> bias_ih;
  Eigen::Matrix<float, 3 * H, 1> bias_hh;
};

/// Scratch for one layer over a T-frame sequence; owned by the caller so the
/// per-frame path never allocates.
template <int T, int H>
struct GruScratch {
  Eigen::Matrix<float, 3 * H, T> input_gates;
  Eigen::Matrix<float, 3 * H, 1> hidden_gates;
  Eigen::Matrix<float, H, 1> h;
};

/// Runs one layer over a sequence from a zero state. Frames are columns:
/// x is In x T, the hidden states come out as H x T.
template <int T, int In, int H>
inline void gru_layer_sequence(const GruLayerWeights<In, H>& w, const Eigen::Matrix<float, In, T>& x,
                               Eigen::Matrix<float, H, T>& h_out, GruScratch<T, H>& s) noexcept {
  // The input projections of all frames at once; only W_hh h is sequential.
  s.input_gates.noalias() = w.weight_ih * x;
  s.input_gates.colwise() += w.bias_ih;
  s.h.setZero();
  for (int t = 0; t < T; ++t) {
    s.hidden_gates.noalias() = w.weight_hh * s.h;
    s.hidden_gates += w.bias_hh;
    const auto gi = s.input_gates.col(t);
    const Eigen::Array<float, H, 1> r =
        (gi.template segment<H>(0) + s.hidden_gates.template segment<H>(0)).array().logistic();
    const Eigen::Array<float, H, 1> z =
        (gi.template segment<H>(H) + s.hidden_gates.template segment<H>(H)).array().logistic();
    const Eigen::Array<float, H, 1> n =
        (gi.template segment<H>(2 * H).array() + r * s.hidden_gates.template segment<H>(2 * H).array())
            .tanh();
    s.h.array() = (1.0f - z) * n + z * s.h.array();
    h_out.col(t) = s.h;
  }
}

/// A two-layer GRU (num_layers = 2): layer 1 reads the inputs, layer 2 reads
/// layer 1's hidden states.
template <int In, int H>
struct Gru2Weights {
  GruLayerWeights<In, H> layer0;
  GruLayerWeights<H, H> layer1;
};

template <int T, int H>
struct Gru2Scratch {
  Eigen::Matrix<float, H, T> layer0_out;
  GruScratch<T, H> layer;
};

/// Second-layer outputs at every frame (H x T), from a zero state.
template <int T, int In, int H>
inline void gru2_sequence(const Gru2Weights<In, H>& w, const Eigen::Matrix<float, In, T>& x,
                          Eigen::Matrix<float, H, T>& h_out, Gru2Scratch<T, H>& s) noexcept {
  gru_layer_sequence<T, In, H>(w.layer0, x, s.layer0_out, s.layer);
  gru_layer_sequence<T, H, H>(w.layer1, s.layer0_out, h_out, s.layer);
}

}  // namespace deixis
