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
#include "dense.hpp"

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

/// Scratch for one layer over B sequences of T frames; owned by the caller
/// so the per-frame path never allocates.
template <int T, int H, int B = 1>
struct GruScratch {
  Eigen::Matrix<float, 3 * H, B * T> input_gates;
  Eigen::Matrix<float, 3 * H, B> hidden_gates;
  Eigen::Matrix<float, H, B> h;
};

/// Runs one layer over B independent sequences from a zero state. Frames are
/// columns; sequence b's frame t is column b*T + t of x (In x BT) and of
/// h_out (H x BT). Stepping the sequences together shares the loop.
template <int T, int In, int H, int B = 1>
inline void gru_layer_sequence(const GruLayerWeights<In, H>& w, const Eigen::Matrix<float, In, B * T>& x,
                               Eigen::Matrix<float, H, B * T>& h_out, GruScratch<T, H, B>& s) noexcept {
  // The input projections of all frames first; only W_hh h is sequential.
  for (int c = 0; c < B * T; ++c) mat_vec_bias(w.weight_ih, x.col(c), w.bias_ih, s.input_gates.col(c));
  s.h.setZero();
  for (int t = 0; t < T; ++t) {
    for (int b = 0; b < B; ++b) {
      mat_vec_bias(w.weight_hh, s.h.col(b), w.bias_hh, s.hidden_gates.col(b));
      const auto gi = s.input_gates.col(b * T + t);
      const auto gh = s.hidden_gates.col(b);
      const Eigen::Array<float, H, 1> r =
          (gi.template segment<H>(0) + gh.template segment<H>(0)).array().logistic();
      const Eigen::Array<float, H, 1> z =
          (gi.template segment<H>(H) + gh.template segment<H>(H)).array().logistic();
      const Eigen::Array<float, H, 1> n =
          (gi.template segment<H>(2 * H).array() + r * gh.template segment<H>(2 * H).array()).tanh();
      s.h.col(b).array() = (1.0f - z) * n + z * s.h.col(b).array();
      h_out.col(b * T + t) = s.h.col(b);
    }
  }
}

/// A two-layer GRU (num_layers = 2): layer 1 reads the inputs, layer 2 reads
/// layer 1's hidden states.
template <int In, int H>
struct Gru2Weights {
  GruLayerWeights<In, H> layer0;
  GruLayerWeights<H, H> layer1;
};

template <int T, int H, int B = 1>
struct Gru2Scratch {
  Eigen::Matrix<float, H, B * T> layer0_out;
  GruScratch<T, H, B> layer;
};

/// Second-layer outputs at every frame of B sequences, from a zero state.
template <int T, int In, int H, int B = 1>
inline void gru2_sequence(const Gru2Weights<In, H>& w, const Eigen::Matrix<float, In, B * T>& x,
                          Eigen::Matrix<float, H, B * T>& h_out, Gru2Scratch<T, H, B>& s) noexcept {
  gru_layer_sequence<T, In, H, B>(w.layer0, x, s.layer0_out, s.layer);
  gru_layer_sequence<T, H, H, B>(w.layer1, s.layer0_out, h_out, s.layer);
}

}  // namespace deixis
