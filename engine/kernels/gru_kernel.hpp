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
    DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
      h[s] = Vec<P>::zero();
      h[s].store(h_floats[s]);
    }
  }

  /// Sequence s's state from src[s] (P floats).
  DEIXIS_SIMD_INLINE void load(const float* const (&src)[S]) {
    DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
      h[s] = Vec<P>::load(src[s]);
      h[s].store(h_floats[s]);
    }
  }
};

/// A step's gate pre-activations for S sequences (kSplit partial sums of
/// the recurrent part).
template <int P, int S>
struct GruGates {
  static constexpr int kSplit = S == 1 ? 2 : 1;
  Vec<P> r[kSplit][S], z[kSplit][S], nh[kSplit][S], ni[S];
};

/// The products of a step: x[s] points at sequence s's In inputs; reads the
/// state, writes nothing.
template <int In, int H, int P, int S>
DEIXIS_SIMD_INLINE void gru_gates(const PackedGruLayer<In, H, P>& w, const float* const (&x)[S],
                                  const GruState<P, S>& st, GruGates<P, S>& g) {
  using V = Vec<P>;
  constexpr int kSplit = GruGates<P, S>::kSplit;
  DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
    g.r[0][s] = V::load(w.bias_r);
    g.z[0][s] = V::load(w.bias_z);
    g.ni[s] = V::load(w.bias_in);
    g.nh[0][s] = V::load(w.bias_hn);
    if constexpr (kSplit == 2) g.r[1][s] = g.z[1][s] = g.nh[1][s] = V::zero();
  }
  DEIXIS_UNROLL for (int k = 0; k < In; ++k) {
    const V wr = V::load(w.w_ih[k][0]), wz = V::load(w.w_ih[k][1]), wn = V::load(w.w_ih[k][2]);
    DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
      const V xk = V::set1(x[s][k]);
      g.r[0][s] = fma(wr, xk, g.r[0][s]);
      g.z[0][s] = fma(wz, xk, g.z[0][s]);
      g.ni[s] = fma(wn, xk, g.ni[s]);
    }
  }
  static_assert(H % kSplit == 0, "the split halves the columns");
  DEIXIS_UNROLL for (int k = 0; k < H; k += kSplit) {
    DEIXIS_UNROLL for (int part = 0; part < kSplit; ++part) {
      const V wr = V::load(w.w_hh[k + part][0]), wz = V::load(w.w_hh[k + part][1]), wn = V::load(w.w_hh[k + part][2]);
      DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
        if constexpr (S > 1) {  // columns in registers, shared; each fma broadcasts h_k itself
          const float* hk = &st.h_floats[s][k + part];
          g.r[part][s] = fma_broadcast(wr, hk, g.r[part][s]);
          g.z[part][s] = fma_broadcast(wz, hk, g.z[part][s]);
          g.nh[part][s] = fma_broadcast(wn, hk, g.nh[part][s]);
        } else {
          const V hk = V::set1(st.h_floats[s][k + part]);
          g.r[part][s] = fma(wr, hk, g.r[part][s]);
          g.z[part][s] = fma(wz, hk, g.z[part][s]);
          g.nh[part][s] = fma(wn, hk, g.nh[part][s]);
        }
      }
    }
  }
}

/// The activations and the new state: h' = n + z (h - n).
template <int P, int S>
DEIXIS_SIMD_INLINE void gru_update(const GruGates<P, S>& g, GruState<P, S>& st) {
  using V = Vec<P>;
  DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
    V rs = g.r[0][s], zs = g.z[0][s], nhs = g.nh[0][s];
    if constexpr (GruGates<P, S>::kSplit == 2) {
      rs = rs + g.r[1][s];
      zs = zs + g.z[1][s];
      nhs = nhs + g.nh[1][s];
    }
    const V rg = logistic(rs), zg = logistic(zs);
    const V n = tanh(fma(rg, nhs, g.ni[s]));
    st.h[s] = fma(zg, st.h[s] - n, n);
    st.h[s].store(st.h_floats[s]);
  }
}

/// A two-layer GRU over frames first .. T - 1 of S sequences, software
/// pipelined: iteration i computes layer 0's step i and layer 1's step i - 1
/// (which needs layer 0's step i - 1 only), products of both first, so the
/// core runs the two layers' activation chains side by side instead of one
/// after the other. The states before frame `first` are set by
/// `init(state0, state1)` (a zero state for first = 0). Sequence s's frame t
/// starts at x[s] + t * x_stride. After layer 0's step t,
/// `on_layer0(t, state0)`, and after layer 1's step t, `on_output(t,
/// state1)`, see the new states (the gating network keeps every frame's; the
/// recurrent module only the last). `before_step(i)` runs before layer 0's
/// step i: the recurrent module computes frame i + 1's input there, work the
/// core overlaps with the latency-bound steps instead of doing it all before
/// them.
template <int T, int In, int H, int P, int S, typename Init, typename OnLayer0, typename OnOutput,
          typename BeforeStep>
DEIXIS_SIMD_INLINE void gru2_run_from(const PackedGruLayer<In, H, P>& layer0, const PackedGruLayer<H, H, P>& layer1,
                                      const float* const (&x)[S], int x_stride, int first, Init&& init,
                                      OnLayer0&& on_layer0, OnOutput&& on_output, BeforeStep&& before_step) {
  GruState<P, S> st0, st1;
  init(st0, st1);
  GruGates<P, S> g0, g1;
  const float* h0[S];
  const float* xt[S];
  DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
    h0[s] = st0.h_floats[s];
    xt[s] = x[s] + first * x_stride;
  }
  before_step(first);
  gru_gates<In, H, P, S>(layer0, xt, st0, g0);
  gru_update(g0, st0);
  on_layer0(first, st0);
  for (int i = first + 1; i < T; ++i) {
    DEIXIS_UNROLL for (int s = 0; s < S; ++s) xt[s] = x[s] + i * x_stride;
    before_step(i);
    gru_gates<In, H, P, S>(layer0, xt, st0, g0);
    gru_gates<H, H, P, S>(layer1, h0, st1, g1);  // layer 0's step i - 1, not yet overwritten
    gru_update(g0, st0);
    gru_update(g1, st1);
    on_layer0(i, st0);
    on_output(i - 1, st1);
  }
  gru_gates<H, H, P, S>(layer1, h0, st1, g1);
  gru_update(g1, st1);
  on_output(T - 1, st1);
}

/// gru2_run_from over all T frames from a zero state.
template <int T, int In, int H, int P, int S, typename OnOutput, typename BeforeStep>
DEIXIS_SIMD_INLINE void gru2_run(const PackedGruLayer<In, H, P>& layer0, const PackedGruLayer<H, H, P>& layer1,
                                 const float* const (&x)[S], int x_stride, OnOutput&& on_output,
                                 BeforeStep&& before_step) {
  gru2_run_from<T>(
      layer0, layer1, x, x_stride, 0,
      [](GruState<P, S>& st0, GruState<P, S>& st1) {
        st0.reset();
        st1.reset();
      },
      [](int, const GruState<P, S>&) {}, on_output, before_step);
}

}  // namespace deixis::DEIXIS_SIMD_NS
