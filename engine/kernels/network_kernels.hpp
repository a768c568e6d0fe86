#pragma once
// The window forward from the kernels (gru_kernel.hpp, expert_kernel.hpp),
// in this translation unit's instruction set, and its NetworkKernels table.
// Same stages and order as the plain ../model.hpp:
//   gate:    2-layer GRU (3 -> 6) over each window's target features, from a
//            zero state (or, after a switch, from the states kept at the
//            first changed frame: GateArgs), softmax per frame (eq. 1);
//   forward: z_t = AngleNet(user frame t) + AngleNet(avatar frame t) from the
//            kept first-layer products (eq. 2), c = the 2-layer recurrent
//            GRU over z (eq. 3), y = MotionNet([c, scale]) with the avatar's
//            last gate (eq. 4).
// Several avatars go through each stage together in blocks (kBlock GRU
// sequences in lockstep, one column load for all of them).
#include "expert_kernel.hpp"
#include "gating_pair_kernel.hpp"
#include "gru_kernel.hpp"
#include "kernel_table.hpp"

namespace deixis::DEIXIS_SIMD_NS {

inline constexpr int kKernelFrames = 20, kKernelRow = 16, kKernelTargetRow = 12, kKernelOutputs = 21;
inline constexpr int kKernelProducts = kKernelExperts * kKernelHidden;

/// Softmax of the 6 real lanes of a gating state, the maximum subtracted first.
DEIXIS_SIMD_INLINE void softmax6(const float* logits, float* gate) {
  float m = logits[0];
  DEIXIS_UNROLL for (int e = 1; e < kKernelExperts; ++e) m = logits[e] > m ? logits[e] : m;
  alignas(32) float ex[8];
  exp(Vec<8>::load(logits) - Vec<8>::set1(m)).store(ex);
  float sum = 0.0f;
  DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) sum += ex[e];
  const float inv = 1.0f / sum;
  DEIXIS_UNROLL for (int e = 0; e < kKernelExperts; ++e) gate[e] = ex[e] * inv;
}

inline constexpr int kKernelGatingState = kGatingStateFloats;

/// S windows' gates from frame `first` on: windows[s] is a 16 x 20 window,
/// gates[s] its 6 x 20 gate, states[s] its 16 x 20 kept states or null
/// (written from frame `first` where set; read at frame first - 1, so every
/// one must be set when first > 0).
template <int S>
inline void gate_windows(const PackedNetwork& net, const float* const (&windows)[S], float* const (&gates)[S],
                         float* const (&states)[S], int first) {
  const float* x[S];
  DEIXIS_UNROLL for (int s = 0; s < S; ++s) x[s] = windows[s] + kKernelTargetRow;
  gru2_run_from<kKernelFrames>(
      net.gating0, net.gating1, x, kKernelRow, first,
      [&](GruState<8, S>& st0, GruState<8, S>& st1) {
        if (first == 0) {
          st0.reset();
          st1.reset();
          return;
        }
        const float* s0[S];
        const float* s1[S];
        DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
          s0[s] = states[s] + (first - 1) * kKernelGatingState;
          s1[s] = s0[s] + 8;
        }
        st0.load(s0);
        st1.load(s1);
      },
      [&](int t, const GruState<8, S>& st0) {
        DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
          if (states[s] != nullptr) st0.h[s].store(states[s] + t * kKernelGatingState);
        }
      },
      [&](int t, const GruState<8, S>& st1) {
        DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
          softmax6(st1.h_floats[s], gates[s] + t * kKernelExperts);
          if (states[s] != nullptr) st1.h[s].store(states[s] + t * kKernelGatingState + 8);
        }
      },
      [](int) {});
}

#if DEIXIS_SIMD_MAX_LANES >= 16
/// gate_windows for Q avatars with both windows of an avatar in one
/// register (gating_pair_kernel.hpp): the same states, about half the
/// instructions.
template <int Q>
inline void gate_avatar_pairs(const PackedNetwork& net, const GateArgs* const (&a)[Q], int first) {
  const float* wa[Q];
  const float* wb[Q];
  DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
    wa[q] = a[q]->user_window;
    wb[q] = a[q]->avatar_window;
  }
  gru2_pair_run_from<Q>(
      net.gating0, net.gating1, wa, wb, kKernelRow, kKernelTargetRow, first, kKernelFrames,
      [&](Vec<16> (&h0)[Q], Vec<16> (&h1)[Q]) {
        DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
          if (first == 0) {
            h0[q] = h1[q] = Vec<16>::zero();
            continue;
          }
          const int at = (first - 1) * kKernelGatingState;
          h0[q] = load_halves(a[q]->states_user + at, a[q]->states_avatar + at);
          h1[q] = load_halves(a[q]->states_user + at + 8, a[q]->states_avatar + at + 8);
        }
      },
      [&](int t, const Vec<16> (&h0)[Q]) {
        DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
          if (a[q]->states_user != nullptr && a[q]->states_avatar != nullptr)
            store_halves(h0[q], a[q]->states_user + t * kKernelGatingState,
                         a[q]->states_avatar + t * kKernelGatingState);
        }
      },
      [&](int t, const Vec<16> (&h1)[Q]) {
        DEIXIS_UNROLL for (int q = 0; q < Q; ++q) {
          softmax6_pair(h1[q], a[q]->gate_user + t * kKernelExperts, a[q]->gate_avatar + t * kKernelExperts);
          if (a[q]->states_user != nullptr && a[q]->states_avatar != nullptr)
            store_halves(h1[q], a[q]->states_user + t * kKernelGatingState + 8,
                         a[q]->states_avatar + t * kKernelGatingState + 8);
        }
      });
}
#endif

/// Where an avatar's run may start: its `first` when it keeps both windows' states.
DEIXIS_SIMD_INLINE int gate_first(const GateArgs& a) {
  return a.states_user != nullptr && a.states_avatar != nullptr ? a.first : 0;
}

DEIXIS_SIMD_INLINE void gate_one(const PackedNetwork& net, const GateArgs& a) {
#if DEIXIS_SIMD_MAX_LANES >= 16
  const GateArgs* const one[1] = {&a};
  gate_avatar_pairs<1>(net, one, gate_first(a));
#else
  const float* const w[2] = {a.user_window, a.avatar_window};
  float* const g[2] = {a.gate_user, a.gate_avatar};
  float* const st[2] = {a.states_user, a.states_avatar};
  gate_windows<2>(net, w, g, st, gate_first(a));
#endif
}

inline void gate(const PackedNetwork& net, const GateArgs* a, int count) noexcept {
  int b = 0;
  while (b + 2 <= count) {
    const GateArgs& p = a[b];
    const GateArgs& q = a[b + 1];
    const int fp = gate_first(p), fq = gate_first(q);
    const int first = fp < fq ? fp : fq;
#if DEIXIS_SIMD_MAX_LANES >= 16
    // Two avatars in lockstep from the earlier first frame: a step of two
    // packed pairs costs little more than one's (one is latency-bound;
    // gate_one 4,200 TSC cycles, a pair 6,200 on the batch bench's core).
    const GateArgs* const two[2] = {&p, &q};
    gate_avatar_pairs<2>(net, two, first);
#else
    // Two avatars in lockstep (four windows) from the earlier first frame,
    // unless one would be carried through many frames it does not need: a
    // step of four windows costs about 1.5 steps of two (measured with
    // AVX2-width steps on the batch bench; 1.0 to 2.0 differ by less than
    // the noise).
    if (3 * (kKernelFrames - first) > 2 * ((kKernelFrames - fp) + (kKernelFrames - fq))) {
      gate_one(net, p);
      ++b;
      continue;
    }
    const float* const w[4] = {p.user_window, p.avatar_window, q.user_window, q.avatar_window};
    float* const g[4] = {p.gate_user, p.gate_avatar, q.gate_user, q.gate_avatar};
    float* const st[4] = {p.states_user, p.states_avatar, q.states_user, q.states_avatar};
    gate_windows<4>(net, w, g, st, first);
#endif
    b += 2;
  }
  for (; b < count; ++b) gate_one(net, a[b]);
}

/// MotionNet on [c, scale] with the avatar's last gate: y[21].
DEIXIS_SIMD_INLINE void motion_net(const PackedNetwork& net, const float* c_and_scale, const float* gate, float* y) {
  alignas(64) float products[kKernelProducts];
  alignas(64) float out[32];
  expert_products(net.motion, c_and_scale, products);
  const Vec<kKernelHidden> h[1][1] = {{expert_hidden(net.motion, products, gate)}};
  const float* const g[1][1] = {{gate}};
  float* const o[1] = {out};
  expert_output<1>(net.motion, h, g, o);
  DEIXIS_UNROLL for (int k = 0; k < kKernelOutputs; ++k) y[k] = out[k];
}

/// Products of window frame t: the window's columns form a ring whose
/// oldest frame is column `first` (the Retargeter adds one column per frame
/// instead of shifting all twenty).
DEIXIS_SIMD_INLINE const float* ring_column(const float* products, int first, int t) {
  const int c = first + t;
  return products + (c < kKernelFrames ? c : c - kKernelFrames) * kKernelProducts;
}

template <int S>
inline void forward_block(const PackedNetwork& net, const ForwardArgs* a) {
  constexpr int F = kKernelFrameBlock;
  static_assert(kKernelFrames % F == 0, "the window splits into frame blocks");
  alignas(64) float z[S][kKernelFrames][kKernelHidden];  // z_user + z_avatar per frame
  // AngleNet of frames t .. t + F - 1 for every avatar of the block (eq. 2,
  // both windows), F frames sharing each weight column load
  // (expert_output). Frames i + F .. i + 2F - 1 are computed while the
  // recurrent module's steps i .. i + F - 1 run: throughput-bound work beside
  // the latency-bound steps.
  auto angle_frames = [&](int t) {
    DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
      const float* g[F][2];
      Vec<kKernelHidden> h[F][2];
      float* out[F];
      DEIXIS_UNROLL for (int f = 0; f < F; ++f) {
        g[f][0] = a[s].gate_user + (t + f) * kKernelExperts;
        g[f][1] = a[s].gate_avatar + (t + f) * kKernelExperts;
        h[f][0] = expert_hidden(net.angle, ring_column(a[s].products_user, a[s].user_first, t + f), g[f][0]);
        h[f][1] = expert_hidden(net.angle, ring_column(a[s].products_avatar, a[s].avatar_first, t + f), g[f][1]);
        out[f] = z[s][t + f];
      }
      expert_output<F>(net.angle, h, g, out);
    }
  };
  angle_frames(0);
  alignas(64) float c[S][kKernelHidden + 1];
  const float* x[S];
  DEIXIS_UNROLL for (int s = 0; s < S; ++s) x[s] = z[s][0];
  gru2_run<kKernelFrames>(
      net.recurrent0, net.recurrent1, x, kKernelHidden,
      [&](int t, const GruState<kKernelHidden, S>& st) {
        if (t != kKernelFrames - 1) return;
        DEIXIS_UNROLL for (int s = 0; s < S; ++s)
          DEIXIS_UNROLL for (int k = 0; k < kKernelHidden; ++k) c[s][k] = st.h_floats[s][k];
      },
      [&](int i) {
        if (i % F == 0 && i + F < kKernelFrames) angle_frames(i + F);
      });
  DEIXIS_UNROLL for (int s = 0; s < S; ++s) {
    c[s][kKernelHidden] = a[s].avatar_scale;
    motion_net(net, c[s], a[s].gate_avatar + (kKernelFrames - 1) * kKernelExperts, a[s].y);
  }
}

inline void forward(const PackedNetwork& net, const ForwardArgs* a, int count) noexcept {
  constexpr int kBlock = 2;
  int b = 0;
  for (; b + kBlock <= count; b += kBlock) forward_block<kBlock>(net, a + b);
  for (; b < count; ++b) forward_block<1>(net, a + b);
}

inline void angle_products(const PackedNetwork& net, const float* angles, float* products) noexcept {
  expert_products(net.angle, angles, products);
}

inline void activations(const float* x, int n, float* exp_x, float* logistic_x, float* tanh_x,
                        float* elu_x) noexcept {
  for (int k = 0; k + 16 <= n; k += 16) {
    const Vec<16> v = Vec<16>::load(x + k);
    exp(v).store(exp_x + k);
    logistic(v).store(logistic_x + k);
    tanh(v).store(tanh_x + k);
    elu(v).store(elu_x + k);
  }
}

/// This instruction set's table.
inline const NetworkKernels& network_kernels_table() noexcept {
  static constexpr NetworkKernels table{kIsaName, &angle_products, &gate, &forward, &activations};
  return table;
}

}  // namespace deixis::DEIXIS_SIMD_NS
