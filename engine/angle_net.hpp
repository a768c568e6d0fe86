#pragma once
// AngleNet (paper eq. 2) split where the Retargeter can reuse work:
//  1. per frame, every expert's first layer W0_e^T a + b0_e (96 numbers):
//     it depends on the frame's angles only, not on the gating, so a
//     sliding window computes it once per new frame;
//  2. per window, the gated blend of those products, batch-norm and ELU;
//  3. the recurrent module only needs z_user + z_avatar, which is one
//     product over the frames: sum_e W1_e^T (g_user,e h_user + g_avatar,e
//     h_avatar) + sum_e (g_user,e + g_avatar,e) b1_e.
// Equal, in exact arithmetic, to blending the experts' weights per frame.
#include <Eigen/Core>

#include "architecture.hpp"
#include "dense.hpp"
#include "expert_layer.hpp"

namespace deixis {

using AngleNetWeights = MoeMlpWeights<kAngleInputs, kLatent, kLatent>;
/// Every expert's first-layer output for one frame, expert e in rows 16e..16e+15.
using AngleProducts = Eigen::Matrix<float, kExperts * kLatent, 1>;
/// AngleNet's second layer with the experts side by side (16 x 96), built at load.
using AngleLayer1Concat = Eigen::Matrix<float, kLatent, kExperts * kLatent>;

inline AngleLayer1Concat concat_experts(const ExpertLayerWeights<kLatent, kLatent>& layer) noexcept {
  AngleLayer1Concat c;
  for (int e = 0; e < kExperts; ++e) c.middleCols<kLatent>(e * kLatent) = layer.weight_stacked.middleRows<kLatent>(e * kLatent);
  return c;
}

/// Step 1 for one frame's 12 angles.
template <typename A, typename P>
inline void angle_layer0_products(const AngleNetWeights& net, const Eigen::MatrixBase<A>& angles,
                                  const Eigen::MatrixBase<P>& products) noexcept {
  const Eigen::Map<const AngleProducts> stacked_bias(net.layer0.bias.data());  // column e = b0_e
  mat_vec_bias(net.layer0.weight_stacked, angles, AngleProducts(stacked_bias), products);
}

/// Step 2: h = ELU(BN(sum_e g_e (W0_e^T a + b0_e))) for T frames.
template <int T>
inline void angle_hidden(const AngleNetWeights& net, const Eigen::Matrix<float, kExperts * kLatent, T>& products,
                         const Eigen::Matrix<float, kExperts, T>& gate,
                         Eigen::Matrix<float, kLatent, T>& hidden) noexcept {
  for (int t = 0; t < T; ++t) {
    auto h = hidden.col(t);
    h = products.col(t).template segment<kLatent>(0) * gate(0, t);
    for (int e = 1; e < kExperts; ++e) h += products.col(t).template segment<kLatent>(e * kLatent) * gate(e, t);
  }
  hidden.array().colwise() *= net.batch_norm.scale.array();
  hidden.array().colwise() += net.batch_norm.shift.array();
  auto a = hidden.array();
  elu_in_place(a);
}

/// Per-frame scratch of angle_latent_sum (one frame's gated hidden vector).
struct AngleSumScratch {
  Eigen::Matrix<float, kExperts * kLatent, 1> gated_hidden;
};

/// Step 3: z_user + z_avatar for T frames.
template <int T>
inline void angle_latent_sum(const AngleNetWeights& net, const AngleLayer1Concat& layer1,
                             const Eigen::Matrix<float, kLatent, T>& hidden_user,
                             const Eigen::Matrix<float, kExperts, T>& gate_user,
                             const Eigen::Matrix<float, kLatent, T>& hidden_avatar,
                             const Eigen::Matrix<float, kExperts, T>& gate_avatar,
                             Eigen::Matrix<float, kLatent, T>& latent_sum, AngleSumScratch& s) noexcept {
  for (int t = 0; t < T; ++t) {
    for (int e = 0; e < kExperts; ++e)
      s.gated_hidden.template segment<kLatent>(e * kLatent) =
          hidden_user.col(t) * gate_user(e, t) + hidden_avatar.col(t) * gate_avatar(e, t);
    auto z = latent_sum.col(t);
    mat_vec(layer1, s.gated_hidden, z);
    for (int e = 0; e < kExperts; ++e) z += net.layer1.bias.col(e) * (gate_user(e, t) + gate_avatar(e, t));
  }
}

}  // namespace deixis
