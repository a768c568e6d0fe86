#pragma once
// The named tensors of a checkpoint (official PyTorch state-dict names and
// shapes) and where each element lives in ModelWeights. The file formats and
// the loader go through this one table, so no tensor can be forgotten.
#include <array>
#include <cstddef>
#include <string_view>

#include "../engine/model.hpp"

namespace deixis::weights {

/// A view of one tensor inside a ModelWeights. Flat indices are row-major
/// over `shape`, as PyTorch and the files store them. Does not own memory.
struct TensorView {
  enum class Layout { matrix, expert_weight, expert_bias };
  std::string_view name;
  std::array<int, 3> shape{};
  int rank = 0;
  bool learnable = true;  ///< false for batch-norm running statistics (buffers)
  Layout layout = Layout::matrix;
  float* data = nullptr;  ///< the Eigen matrix's column-major storage
  int rows = 0;           ///< its number of rows

  int size() const noexcept {
    int n = 1;
    for (int k = 0; k < rank; ++k) n *= shape[static_cast<std::size_t>(k)];
    return n;
  }

  float& at(int k) const noexcept {
    switch (layout) {
      case Layout::matrix: {
        const int cols = rank == 2 ? shape[1] : 1;
        return data[(k / cols) + (k % cols) * rows];
      }
      case Layout::expert_weight: {  // [E, In, Out] -> weight_stacked(e*Out + j, i)
        const int in = shape[1], out = shape[2];
        const int e = k / (in * out), i = (k / out) % in, j = k % out;
        return data[(e * out + j) + i * rows];
      }
      case Layout::expert_bias: {  // [E, Out] -> bias(j, e)
        const int out = shape[1];
        return data[(k % out) + (k / out) * rows];
      }
    }
    return data[0];
  }
};

inline constexpr std::size_t kTensorCount = 32;

namespace detail {
template <typename M>
TensorView matrix_view(std::string_view name, M& m, bool learnable = true) {
  TensorView v;
  v.name = name;
  v.layout = TensorView::Layout::matrix;
  v.data = m.data();
  v.rows = static_cast<int>(m.rows());
  if (m.cols() == 1) {
    v.rank = 1;
    v.shape = {static_cast<int>(m.rows()), 0, 0};
  } else {
    v.rank = 2;
    v.shape = {static_cast<int>(m.rows()), static_cast<int>(m.cols()), 0};
  }
  v.learnable = learnable;
  return v;
}

template <int In, int H>
void add_gru_layer(std::array<TensorView, kTensorCount>& out, std::size_t& n, const std::string_view (&names)[4],
                   GruLayerWeights<In, H>& w) {
  out[n++] = matrix_view(names[0], w.weight_ih);
  out[n++] = matrix_view(names[1], w.weight_hh);
  out[n++] = matrix_view(names[2], w.bias_ih);
  out[n++] = matrix_view(names[3], w.bias_hh);
}

template <int In, int Out>
void add_expert_layer(std::array<TensorView, kTensorCount>& out, std::size_t& n, std::string_view w_name,
                      std::string_view b_name, ExpertLayerWeights<In, Out>& l) {
  TensorView w;
  w.name = w_name;
  w.rank = 3;
  w.shape = {kExperts, In, Out};
  w.layout = TensorView::Layout::expert_weight;
  w.data = l.weight_stacked.data();
  w.rows = kExperts * Out;
  out[n++] = w;
  TensorView b;
  b.name = b_name;
  b.rank = 2;
  b.shape = {kExperts, Out, 0};
  b.layout = TensorView::Layout::expert_bias;
  b.data = l.bias.data();
  b.rows = Out;
  out[n++] = b;
}

template <int In, int Hid, int Out>
void add_moe(std::array<TensorView, kTensorCount>& out, std::size_t& n, const std::string_view (&names)[8],
             MoeMlpWeights<In, Hid, Out>& net) {
  add_expert_layer(out, n, names[0], names[1], net.layer0);
  add_expert_layer(out, n, names[2], names[3], net.layer1);
  out[n++] = matrix_view(names[4], net.batch_norm.weight);
  out[n++] = matrix_view(names[5], net.batch_norm.bias);
  out[n++] = matrix_view(names[6], net.batch_norm.running_mean, false);
  out[n++] = matrix_view(names[7], net.batch_norm.running_var, false);
}
}  // namespace detail

/// All 32 tensors of `m`, in the canonical order of the files.
inline std::array<TensorView, kTensorCount> tensor_views(ModelWeights& m) {
  std::array<TensorView, kTensorCount> v{};
  std::size_t n = 0;
  static constexpr std::string_view g0[4] = {"gating_network.gru.weight_ih_l0", "gating_network.gru.weight_hh_l0",
                                             "gating_network.gru.bias_ih_l0", "gating_network.gru.bias_hh_l0"};
  static constexpr std::string_view g1[4] = {"gating_network.gru.weight_ih_l1", "gating_network.gru.weight_hh_l1",
                                             "gating_network.gru.bias_ih_l1", "gating_network.gru.bias_hh_l1"};
  static constexpr std::string_view an[8] = {"angle_encoder.w_l1",    "angle_encoder.b_l1",
                                             "angle_encoder.w_l2",    "angle_encoder.b_l2",
                                             "angle_encoder.bn.weight", "angle_encoder.bn.bias",
                                             "angle_encoder.bn.running_mean", "angle_encoder.bn.running_var"};
  static constexpr std::string_view mn[8] = {"motion_decoder.w_l1",    "motion_decoder.b_l1",
                                             "motion_decoder.w_l2",    "motion_decoder.b_l2",
                                             "motion_decoder.bn.weight", "motion_decoder.bn.bias",
                                             "motion_decoder.bn.running_mean", "motion_decoder.bn.running_var"};
  static constexpr std::string_view r0[4] = {"gru.weight_ih_l0", "gru.weight_hh_l0", "gru.bias_ih_l0",
                                             "gru.bias_hh_l0"};
  static constexpr std::string_view r1[4] = {"gru.weight_ih_l1", "gru.weight_hh_l1", "gru.bias_ih_l1",
                                             "gru.bias_hh_l1"};
  detail::add_gru_layer(v, n, g0, m.gating.layer0);
  detail::add_gru_layer(v, n, g1, m.gating.layer1);
  detail::add_moe(v, n, an, m.angle_net);
  detail::add_moe(v, n, mn, m.motion_net);
  detail::add_gru_layer(v, n, r0, m.recurrent.layer0);
  detail::add_gru_layer(v, n, r1, m.recurrent.layer1);
  return v;
}

}  // namespace deixis::weights
