#pragma once
// Gated expert layers (paper eqs. 2 and 4): the layer's weights are the
// w-weighted sum of the experts' weights. Blending the weights and then
// multiplying equals multiplying by every expert and blending the products
// (the layer is linear in its weights), which lets a whole window of frames,
// each with its own expert weights, go through as one matrix product.
#include <Eigen/Core>

#include "activations.hpp"
#include "architecture.hpp"
#include "dense.hpp"

namespace deixis {

/// One gated layer. The checkpoint stores w [E, In, Out] for row vectors
/// (x W); here expert e's W^T sits in rows e*Out .. e*Out+Out-1 of
/// `weight_stacked` so columns (frames) can be multiplied directly.
template <int In, int Out>
struct ExpertLayerWeights {
  Eigen::Matrix<float, kExperts * Out, In> weight_stacked;
  Eigen::Matrix<float, Out, kExperts> bias;  ///< column e = expert e's bias
};

/// BatchNorm1d in eval mode. scale and shift fold gamma / sqrt(var + eps)
/// and the mean in once, at load (prepare()).
template <int N>
struct BatchNormWeights {
  Eigen::Matrix<float, N, 1> weight, bias, running_mean, running_var;
  Eigen::Matrix<float, N, 1> scale, shift;

  void prepare() noexcept {
    scale = weight.array() / (running_var.array() + kBatchNormEpsilon).sqrt();
    shift = bias.array() - running_mean.array() * scale.array();
  }
};

template <int T, int Out>
struct ExpertLayerScratch {
  Eigen::Matrix<float, kExperts * Out, T> products;
};

/// y(:, t) = sum_e w(e, t) * (W_e^T x(:, t) + b_e) for T frames at once.
template <int T, int In, int Out>
inline void expert_layer(const ExpertLayerWeights<In, Out>& layer, const Eigen::Matrix<float, In, T>& x,
                         const Eigen::Matrix<float, kExperts, T>& gate, Eigen::Matrix<float, Out, T>& y,
                         ExpertLayerScratch<T, Out>& s) noexcept {
  for (int t = 0; t < T; ++t) {
    mat_vec(layer.weight_stacked, x.col(t), s.products.col(t));
    auto yt = y.col(t);
    yt = layer.bias.col(0) * gate(0, t);
    for (int e = 1; e < kExperts; ++e) yt += layer.bias.col(e) * gate(e, t);
    for (int e = 0; e < kExperts; ++e) yt += s.products.col(t).template segment<Out>(e * Out) * gate(e, t);
  }
}

/// A two-layer gated expert network (AngleNet, MotionNet):
/// h = ELU(BN(x W0 + b0)), out = h W1 + b1, W and b blended per frame.
template <int In, int Hidden, int Out>
struct MoeMlpWeights {
  ExpertLayerWeights<In, Hidden> layer0;
  BatchNormWeights<Hidden> batch_norm;
  ExpertLayerWeights<Hidden, Out> layer1;
};

template <int T, int Hidden, int Out>
struct MoeMlpScratch {
  Eigen::Matrix<float, Hidden, T> hidden;
  ExpertLayerScratch<T, Hidden> layer0;
  ExpertLayerScratch<T, Out> layer1;
};

template <int T, int In, int Hidden, int Out>
inline void moe_mlp(const MoeMlpWeights<In, Hidden, Out>& net, const Eigen::Matrix<float, In, T>& x,
                    const Eigen::Matrix<float, kExperts, T>& gate, Eigen::Matrix<float, Out, T>& out,
                    MoeMlpScratch<T, Hidden, Out>& s) noexcept {
  expert_layer<T, In, Hidden>(net.layer0, x, gate, s.hidden, s.layer0);
  s.hidden.array().colwise() *= net.batch_norm.scale.array();
  s.hidden.array().colwise() += net.batch_norm.shift.array();
  auto hidden = s.hidden.array();
  elu_in_place(hidden);
  expert_layer<T, Hidden, Out>(net.layer1, s.hidden, gate, out, s.layer1);
}

}  // namespace deixis
