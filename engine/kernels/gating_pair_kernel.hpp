#pragma once
// The gating GRU of two windows in one 16-lane register (AVX-512 builds only):
// window A's 6 units in lanes 0-7, window B's in lanes 8-15, each padded to 8
// as in PackedGruLayer. The gating's 8-lane steps (gru_kernel.hpp) leave half
// of an AVX-512 register unused, and their activations cost about as many
// instructions as their products; two windows per register halve both.
// A weight column is loaded into both halves (vbroadcastf32x8, a plain
// load); a unit's value is spread over its own half by one permute. Every
// lane computes what gru_gates / gru_update compute for its window, in the
// same order (bias, input columns, hidden columns; the same activations), so
// the states and the gates are the same floats as the 8-lane steps' and
// softmax6's.
#include "gru_kernel.hpp"
#include "../simd/vec_math.hpp"

#if DEIXIS_SIMD_MAX_LANES >= 16

namespace deixis::DEIXIS_SIMD_NS {

DEIXIS_SIMD_INLINE Vec<16> vec16(__m512 x) {
  Vec<16> o;
  o.r[0].v = x;
  return o;
}

/// An 8-lane weight row in both halves.
DEIXIS_SIMD_INLINE Vec<16> pair_row(const float* row8) { return vec16(_mm512_broadcast_f32x8(_mm256_loadu_ps(row8))); }

/// Lane k of each half spread over that half.
DEIXIS_SIMD_INLINE Vec<16> half_broadcast(Vec<16> v, int k) {
  const __m512i index = _mm512_add_epi32(_mm512_set1_epi32(k),
                                         _mm512_set_epi32(8, 8, 8, 8, 8, 8, 8, 8, 0, 0, 0, 0, 0, 0, 0, 0));
  return vec16(_mm512_permutexvar_ps(index, v.r[0].v));
}

/// Input k of frame t of two windows (row_a, row_b: 16 floats each) in the
/// two halves: row_a[offset + k] in lanes 0-7, row_b[offset + k] in 8-15.
DEIXIS_SIMD_INLINE Vec<16> pair_input(Vec<16> row_a, Vec<16> row_b, int offset_k) {
  const __m512i index = _mm512_add_epi32(_mm512_set1_epi32(offset_k),
                                         _mm512_set_epi32(16, 16, 16, 16, 16, 16, 16, 16, 0, 0, 0, 0, 0, 0, 0, 0));
  return vec16(_mm512_permutex2var_ps(row_a.r[0].v, index, row_b.r[0].v));
}

/// Halves of a register as two 8-float rows.
DEIXIS_SIMD_INLINE void store_halves(Vec<16> v, float* a, float* b) {
  _mm256_storeu_ps(a, _mm512_castps512_ps256(v.r[0].v));
  _mm256_storeu_ps(b, _mm512_extractf32x8_ps(v.r[0].v, 1));
}

DEIXIS_SIMD_INLINE Vec<16> load_halves(const float* a, const float* b) {
  return vec16(_mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(a)), _mm256_loadu_ps(b), 1));
}

/// The softmax of the 6 units of each half (eq. 1's expert weights):
/// gate_a[0..5] from lanes 0-5, gate_b[0..5] from lanes 8-13, the same
/// floats as softmax6's. The maximum and the sum of each half are reduced in
/// the register (the scalar softmax6's loops were ~40 % of the gating); the
/// sum is added in softmax6's order, e0 + e1 + ... + e5, so that every build
/// gives one model the same gates (the shifted copies of e are independent
/// of the sum, so only the five adds are in sequence).
DEIXIS_SIMD_INLINE void softmax6_pair(Vec<16> h, float* gate_a, float* gate_b) {
  const __mmask16 units = 0x3F3F;
  const __m512 x = h.r[0].v;
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i half_start = _mm512_set_epi32(8, 8, 8, 8, 8, 8, 8, 8, 0, 0, 0, 0, 0, 0, 0, 0);
  const auto shifted = [&](__m512 v, int k) {  // lane i gets lane i + k (lanes 0 and 8 are read)
    return _mm512_permutexvar_ps(_mm512_add_epi32(lane, _mm512_set1_epi32(k)), v);
  };
  // The maximum is exact in any order: neighbours, pairs, then the other 4 lanes.
  __m512 m = _mm512_mask_blend_ps(units, _mm512_set1_ps(-3.0e38f), x);
  m = _mm512_max_ps(m, _mm512_permute_ps(m, 0xB1));           // lanes 1 0 3 2
  m = _mm512_max_ps(m, _mm512_permute_ps(m, 0x4E));           // lanes 2 3 0 1
  m = _mm512_max_ps(m, _mm512_shuffle_f32x4(m, m, 0xB1));     // 128-bit blocks 1 0 3 2
  const __m512 e = _mm512_maskz_mov_ps(units, exp(vec16(_mm512_sub_ps(x, m))).r[0].v);
  __m512 sum = e;
  DEIXIS_UNROLL for (int k = 1; k < kKernelExperts; ++k) sum = _mm512_add_ps(sum, shifted(e, k));
  sum = _mm512_permutexvar_ps(half_start, sum);  // lane 0 / 8 over its half
  const __m512 g = _mm512_mul_ps(e, _mm512_div_ps(_mm512_set1_ps(1.0f), sum));
  _mm256_mask_storeu_ps(gate_a, 0x3F, _mm512_castps512_ps256(g));
  _mm256_mask_storeu_ps(gate_b, 0x3F, _mm512_extractf32x8_ps(g, 1));
}

/// One step of one layer for Q window pairs: h[q] its packed state,
/// input(q, k) its packed input k.
template <int In, int Q, typename Input>
DEIXIS_SIMD_INLINE void gru_pair_gates(const PackedGruLayer<In, 6, 8>& w, Input&& input, const Vec<16> (&h)[Q],
                                       Vec<16> (&r)[Q], Vec<16> (&z)[Q], Vec<16> (&ni)[Q], Vec<16> (&nh)[Q]) {
  using V = Vec<16>;
  DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
    r[q] = pair_row(w.bias_r);
    z[q] = pair_row(w.bias_z);
    ni[q] = pair_row(w.bias_in);
    nh[q] = pair_row(w.bias_hn);
  }
  DEIXIS_UNROLL for (int k = 0; k < In; ++k) {
    const V wr = pair_row(w.w_ih[k][0]), wz = pair_row(w.w_ih[k][1]), wn = pair_row(w.w_ih[k][2]);
    DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
      const V xk = input(q, k);
      r[q] = fma(wr, xk, r[q]);
      z[q] = fma(wz, xk, z[q]);
      ni[q] = fma(wn, xk, ni[q]);
    }
  }
  DEIXIS_UNROLL for (int k = 0; k < 6; ++k) {
    const V wr = pair_row(w.w_hh[k][0]), wz = pair_row(w.w_hh[k][1]), wn = pair_row(w.w_hh[k][2]);
    DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
      const V hk = half_broadcast(h[q], k);
      r[q] = fma(wr, hk, r[q]);
      z[q] = fma(wz, hk, z[q]);
      nh[q] = fma(wn, hk, nh[q]);
    }
  }
}

template <int Q>
DEIXIS_SIMD_INLINE void gru_pair_update(const Vec<16> (&r)[Q], const Vec<16> (&z)[Q], const Vec<16> (&ni)[Q],
                                        const Vec<16> (&nh)[Q], Vec<16> (&h)[Q]) {
  DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
    const Vec<16> rg = logistic(r[q]), zg = logistic(z[q]);
    const Vec<16> n = tanh(fma(rg, nh[q], ni[q]));
    h[q] = fma(zg, h[q] - n, n);
  }
}

/// The gating network's two layers over frames first .. frames - 1 of Q
/// window pairs (win_a[q], win_b[q]: `row` floats per frame, the 3 target
/// features at `target_row`), pipelined as gru2_run_from (layer 0's step i
/// beside layer 1's step i - 1). `init(h0, h1)` sets the packed states
/// before frame `first`; `on_layer0(t, h0)` and `on_output(t, h1)` see them
/// after each step.
template <int Q, typename Init, typename OnLayer0, typename OnOutput>
DEIXIS_SIMD_INLINE void gru2_pair_run_from(const PackedGruLayer<3, 6, 8>& layer0, const PackedGruLayer<6, 6, 8>& layer1,
                                           const float* const (&win_a)[Q], const float* const (&win_b)[Q], int row,
                                           int target_row, int first, int frames, Init&& init, OnLayer0&& on_layer0,
                                           OnOutput&& on_output) {
  using V = Vec<16>;
  V h0[Q], h1[Q];
  init(h0, h1);
  V r0[Q], z0[Q], ni0[Q], nh0[Q], r1[Q], z1[Q], ni1[Q], nh1[Q];
  V row_a[Q], row_b[Q];
  const auto load_rows = [&](int t) {
    DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
      row_a[q] = V::load(win_a[q] + t * row);
      row_b[q] = V::load(win_b[q] + t * row);
    }
  };
  const auto x_input = [&](int q, int k) { return pair_input(row_a[q], row_b[q], target_row + k); };
  const auto h0_input = [&](int q, int k) { return half_broadcast(h0[q], k); };
  load_rows(first);
  gru_pair_gates<3, Q>(layer0, x_input, h0, r0, z0, ni0, nh0);
  gru_pair_update<Q>(r0, z0, ni0, nh0, h0);
  on_layer0(first, h0);
  for (int i = first + 1; i < frames; ++i) {
    load_rows(i);
    gru_pair_gates<3, Q>(layer0, x_input, h0, r0, z0, ni0, nh0);
    gru_pair_gates<6, Q>(layer1, h0_input, h1, r1, z1, ni1, nh1);  // layer 0's step i - 1
    gru_pair_update<Q>(r0, z0, ni0, nh0, h0);
    gru_pair_update<Q>(r1, z1, ni1, nh1, h1);
    on_layer0(i, h0);
    on_output(i - 1, h1);
  }
  gru_pair_gates<6, Q>(layer1, h0_input, h1, r1, z1, ni1, nh1);
  gru_pair_update<Q>(r1, z1, ni1, nh1, h1);
  on_output(frames - 1, h1);
}

}  // namespace deixis::DEIXIS_SIMD_NS

#endif
