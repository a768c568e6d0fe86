#pragma once
// The GRU step at register level (the plain form and PyTorch's equations
// are in ../gru.hpp):
//   r = sig(W_ir x + W_hr h + (b_ir + b_hr))
//   z = sig(W_iz x + W_hz h + (b_iz + b_hz))
//   n = tanh(W_in x + b_in + r * (W_hn h + b_hn))
//   h' = (1 - z) n + z h = n + z (h - n)
// Each gate is one vector of P lanes (a unit per lane). A product W v is a
// chain of fma(column_k, broadcast(v_k)) over the columns of the packed
// layer; the input part does not depend on h, so the out-of-order core
// computes it ahead and only the W_h h chain is on the critical path. For one
// sequence that chain is split in two (even and odd k) to halve its latency;
// S > 1 sequences stepped in lockstep share each column load and give the
// core S independent chains instead (the small matrix-matrix product
// W [h_1 .. h_S] of a batch).
#include "../simd/vec_math.hpp"
#include "packed_network.hpp"

namespace deixis::DEIXIS_SIMD_NS {

/// The state of S sequences of one layer: h as registers and as floats (the
/// broadcasts read the floats).
template <int P, int S>
struct GruState {
  Vec<P> h[S];
  alignas(64) float h_floats[S][P];

  DEIXIS_SIMD_INLINE void reset() {
    for (int s = 0; s < S; ++s) {
      h[s] = Vec<P>::zero();
      h[s].store(h_floats[s]);
    }
  }
};

/// One step of S sequences: x[s] points at sequence s's In inputs.
template <int In, int H, int P, int S>
DEIXIS_SIMD_INLINE void gru_step(const PackedGruLayer<In, H, P>& w, const float* const (&x)[S], GruState<P, S>& st) {
  using V = Vec<P>;
  constexpr int kSplit = S == 1 ? 2 : 1;  // partial sums per gate for the recurrent part
  V r[kSplit][S], z[kSplit][S], nh[kSplit][S], ni[S];
  for (int s = 0; s < S; ++s) {
    r[0][s] = V::load(w.bias_r);
    z[0][s] = V::load(w.bias_z);
    ni[s] = V::load(w.bias_in);
    nh[0][s] = V::load(w.bias_hn);
    if constexpr (kSplit == 2) r[1][s] = z[1][s] = nh[1][s] = V::zero();
  }
  for (int k = 0; k < In; ++k) {
    const V wr = V::load(w.w_ih[k][0]), wz = V::load(w.w_ih[k][1]), wn = V::load(w.w_ih[k][2]);
    for (int s = 0; s < S; ++s) {
      const V xk = V::set1(x[s][k]);
      r[0][s] = fma(wr, xk, r[0][s]);
      z[0][s] = fma(wz, xk, z[0][s]);
      ni[s] = fma(wn, xk, ni[s]);
    }
  }
  for (int k = 0; k < H; ++k) {
    const int part = k % kSplit;
    const V wr = V::load(w.w_hh[k][0]), wz = V::load(w.w_hh[k][1]), wn = V::load(w.w_hh[k][2]);
    for (int s = 0; s < S; ++s) {
      const V hk = V::set1(st.h_floats[s][k]);
      r[part][s] = fma(wr, hk, r[part][s]);
      z[part][s] = fma(wz, hk, z[part][s]);
      nh[part][s] = fma(wn, hk, nh[part][s]);
    }
  }
  for (int s = 0; s < S; ++s) {
    V rs = r[0][s], zs = z[0][s], nhs = nh[0][s];
    if constexpr (kSplit == 2) {
      rs = rs + r[1][s];
      zs = zs + z[1][s];
      nhs = nhs + nh[1][s];
    }
    const V rg = logistic(rs), zg = logistic(zs);
    const V n = tanh(fma(rg, nhs, ni[s]));
    st.h[s] = fma(zg, st.h[s] - n, n);
    st.h[s].store(st.h_floats[s]);
  }
}

/// A two-layer GRU over T frames of S sequences from a zero state, the layers
/// interleaved frame by frame (layer 1's step t needs layer 0's step t only,
/// so the core overlaps it with layer 0's step t + 1). Sequence s's frame t
/// starts at x[s] + t * x_stride. After each frame, `on_output(t, state1)`
/// sees layer 1's new state (the gating network keeps every frame's; the
/// recurrent module only the last).
template <int T, int In, int H, int P, int S, typename OnOutput>
DEIXIS_SIMD_INLINE void gru2_run(const PackedGruLayer<In, H, P>& layer0, const PackedGruLayer<H, H, P>& layer1,
                                 const float* const (&x)[S], int x_stride, OnOutput&& on_output) {
  GruState<P, S> st0, st1;
  st0.reset();
  st1.reset();
  for (int t = 0; t < T; ++t) {
    const float* xt[S];
    const float* h0[S];
    for (int s = 0; s < S; ++s) {
      xt[s] = x[s] + t * x_stride;
      h0[s] = st0.h_floats[s];
    }
    gru_step<In, H, P, S>(layer0, xt, st0);
    gru_step<H, H, P, S>(layer1, h0, st1);
    on_output(t, st1);
  }
}

}  // namespace deixis::DEIXIS_SIMD_NS
