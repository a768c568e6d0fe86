#pragma once
// Gated expert layers at register level (the plain form is in
// ../angle_net.hpp and ../expert_layer.hpp). With the experts side by side:
//   products p = W0cat^T x + b0cat          (E blocks of 16: W0_e^T x + b0_e)
//   hidden   h = ELU(s * sum_e g_e p_e + t)  (eval batch-norm: scale s, shift t)
//   output   o = sum_e W1_e^T (g_e h) + sum_e g_e b1_e
// The products depend on the input only, not on the gate, so a sliding
// window computes them once per new frame (expert_products); the rest runs
// per window. AngleNet's output only feeds the recurrent module through
// z_user + z_avatar, and the second layer is linear, so both windows go
// through it at once: o = sum_e W1_e^T (g_user,e h_user + g_avatar,e h_avatar)
// + sum_e (g_user,e + g_avatar,e) b1_e (expert_output with two sides).
#include "../simd/vec_math.hpp"
#include "packed_network.hpp"

namespace deixis::DEIXIS_SIMD_NS {

inline constexpr int kKernelExperts = 6;
inline constexpr int kKernelHidden = 16;

/// p[96] = W0cat^T x + b0cat for one input x[In].
template <int In, int OutP>
DEIXIS_SIMD_INLINE void expert_products(const PackedExperts<In, OutP>& w, const float* x, float* p) {
  using V = Vec<kKernelHidden>;
  V acc[kKernelExperts];
  DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) acc[e] = V::load(w.b0 + e * kKernelHidden);
  DEIXIS_UNROLL for (int k = 0; k < In; ++k) {
    const V xk = V::set1(x[k]);
    DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) acc[e] = fma(V::load(w.w0[k] + e * kKernelHidden), xk, acc[e]);
  }
  DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) acc[e].store(p + e * kKernelHidden);
}

/// h = ELU(s * sum_e g_e p_e + t): one frame's hidden layer from its products.
template <int In, int OutP>
DEIXIS_SIMD_INLINE Vec<kKernelHidden> expert_hidden(const PackedExperts<In, OutP>& w, const float* p,
                                                    const float* gate) {
  using V = Vec<kKernelHidden>;
  V blend = V::load(p) * V::set1(gate[0]);
  DEIXIS_UNROLL for (int e = 1; e < kKernelExperts; ++e) blend = fma(V::load(p + e * kKernelHidden), V::set1(gate[e]), blend);
  return elu(fma(blend, V::load(w.bn_scale), V::load(w.bn_shift)));
}

/// Frames whose second layer runs together (expert_output): each weight
/// column is loaded once for all of them. As many as the accumulators fit
/// in the registers: 32 zmm (AVX-512), 32 q (NEON), 16 ymm (AVX2), 16 xmm.
#if DEIXIS_SIMD_MAX_LANES >= 16
inline constexpr int kKernelFrameBlock = 4;
#elif DEIXIS_SIMD_MAX_LANES >= 8 || defined(DEIXIS_SIMD_NEON)
inline constexpr int kKernelFrameBlock = 2;
#else
inline constexpr int kKernelFrameBlock = 1;
#endif

/// For F frames f: out[f][OutP] = sum over the `Sides` (1 or 2) of
/// sum_e W1_e^T (g_e h) + g_e b1_e. The layer is bound by its loads (a
/// weight column and a broadcast per fma), so the F frames share each
/// column load; two accumulators per frame and output vector (even and odd
/// experts) keep the chains short.
template <int F, int Sides, int In, int OutP>
DEIXIS_SIMD_INLINE void expert_output(const PackedExperts<In, OutP>& w, const Vec<kKernelHidden> (&h)[F][Sides],
                                      const float* const (&gate)[F][Sides], float* const (&out)[F]) {
  using V = Vec<kKernelHidden>;
  constexpr int kOut = OutP / kKernelHidden;
  alignas(64) float gh[F][kKernelExperts][kKernelHidden];  // g_e h, summed over the sides
  float g[F][kKernelExperts];                              // g_e, summed over the sides
  DEIXIS_UNROLL for (int f = 0; f < F; ++f) {
    DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) {
      V v = h[f][0] * V::set1(gate[f][0][e]);
      g[f][e] = gate[f][0][e];
      if constexpr (Sides == 2) {
        v = fma(h[f][1], V::set1(gate[f][1][e]), v);
        g[f][e] += gate[f][1][e];
      }
      v.store(gh[f][e]);
    }
  }
  V acc[F][2][kOut];
  DEIXIS_UNROLL for (int f = 0; f < F; ++f) {
    DEIXIS_UNROLL for (int o = 0; o < kOut; ++o) {
      acc[f][0][o] = V::zero();
      acc[f][1][o] = V::zero();
    }
  }
  DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) {
    DEIXIS_UNROLL for (int o = 0; o < kOut; ++o) {
      const V b = V::load(w.b1[e] + o * kKernelHidden);
      DEIXIS_UNROLL for (int f = 0; f < F; ++f) acc[f][e & 1][o] = fma(b, V::set1(g[f][e]), acc[f][e & 1][o]);
    }
    DEIXIS_UNROLL for (int k = 0; k < kKernelHidden; ++k) {
      DEIXIS_UNROLL for (int o = 0; o < kOut; ++o) {
        const V col = V::load(w.w1[e][k] + o * kKernelHidden);
        // With several frames the column sits in a register and each fma
        // broadcasts its g_e h_k itself; with one the fma reads the column.
        DEIXIS_UNROLL for (int f = 0; f < F; ++f) {
          if constexpr (F > 1) acc[f][e & 1][o] = fma_broadcast(col, &gh[f][e][k], acc[f][e & 1][o]);
          else acc[f][e & 1][o] = fma(col, V::set1(gh[f][e][k]), acc[f][e & 1][o]);
        }
      }
    }
  }
  DEIXIS_UNROLL for (int f = 0; f < F; ++f)
    DEIXIS_UNROLL for (int o = 0; o < kOut; ++o) (acc[f][0][o] + acc[f][1][o]).store(out[f] + o * kKernelHidden);
}

}  // namespace deixis::DEIXIS_SIMD_NS
