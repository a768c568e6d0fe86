#pragma once
// Builds the kernels' layout (packed_network.hpp) from the network's tensors
// as loaded (gru.hpp, expert_layer.hpp): a pure re-arrangement with zero
// padding, except the batch-norm fold (scale and shift, as
// BatchNormWeights::prepare computes them).
#include "../angle_net.hpp"
#include "../architecture.hpp"
#include "../expert_layer.hpp"
#include "../gru.hpp"
#include "packed_network.hpp"

namespace deixis {

template <int In, int H, int P>
inline void pack_gru_layer(const GruLayerWeights<In, H>& w, PackedGruLayer<In, H, P>& out) noexcept {
  static_assert(H <= P, "padding, not truncation");
  for (int g = 0; g < 3; ++g) {
    for (int j = 0; j < P; ++j) {
      const bool real = j < H;
      for (int k = 0; k < In; ++k) out.w_ih[k][g][j] = real ? w.weight_ih(g * H + j, k) : 0.0f;
      for (int k = 0; k < H; ++k) out.w_hh[k][g][j] = real ? w.weight_hh(g * H + j, k) : 0.0f;
    }
  }
  for (int j = 0; j < P; ++j) {
    const bool real = j < H;
    out.bias_r[j] = real ? w.bias_ih(j) + w.bias_hh(j) : 0.0f;
    out.bias_z[j] = real ? w.bias_ih(H + j) + w.bias_hh(H + j) : 0.0f;
    out.bias_in[j] = real ? w.bias_ih(2 * H + j) : 0.0f;
    out.bias_hn[j] = real ? w.bias_hh(2 * H + j) : 0.0f;
  }
}

/// `net.batch_norm` must be prepared (scale, shift) first.
template <int In, int Out, int OutP>
inline void pack_experts(const MoeMlpWeights<In, kLatent, Out>& net, PackedExperts<In, OutP>& out) noexcept {
  static_assert(Out <= OutP, "padding, not truncation");
  for (int k = 0; k < In; ++k)
    for (int r = 0; r < kExperts * kLatent; ++r) out.w0[k][r] = net.layer0.weight_stacked(r, k);
  for (int e = 0; e < kExperts; ++e)
    for (int j = 0; j < kLatent; ++j) out.b0[e * kLatent + j] = net.layer0.bias(j, e);
  for (int j = 0; j < kLatent; ++j) {
    out.bn_scale[j] = net.batch_norm.scale(j);
    out.bn_shift[j] = net.batch_norm.shift(j);
  }
  for (int e = 0; e < kExperts; ++e) {
    for (int o = 0; o < OutP; ++o) {
      const bool real = o < Out;
      for (int k = 0; k < kLatent; ++k) out.w1[e][k][o] = real ? net.layer1.weight_stacked(e * Out + o, k) : 0.0f;
      out.b1[e][o] = real ? net.layer1.bias(o, e) : 0.0f;
    }
  }
}

/// The whole network; `Model` is ModelWeights (a template so that this header
/// need not include model.hpp, whose prepare() calls it), batch-norms prepared.
template <typename Model>
inline void pack_network(const Model& m, PackedNetwork& out) noexcept {
  pack_gru_layer(m.gating.layer0, out.gating0);
  pack_gru_layer(m.gating.layer1, out.gating1);
  pack_experts(m.angle_net, out.angle);
  pack_gru_layer(m.recurrent.layer0, out.recurrent0);
  pack_gru_layer(m.recurrent.layer1, out.recurrent1);
  pack_experts(m.motion_net, out.motion);
}

}  // namespace deixis
