#pragma once
// The network's tensors laid out for the hot kernels: plain float arrays,
// no Eigen (the kernels are compiled once per instruction set, and Eigen's
// types change layout with the flags). Every array is a list of column
// vectors the kernels load whole: column k of a layer holds the weights that
// multiply input k, for all output units (padded with zeros to the vector
// width), so a product is a chain of  acc += column_k * broadcast(x_k).
// Built from ModelWeights by pack_network() (pack.hpp) in
// ModelWeights::prepare(); immutable afterwards, shared read-only.
namespace deixis {

/// One GRU layer of In inputs and H units, each gate's units padded to P
/// lanes (padding: zero weights and biases, so a padded unit stays 0).
/// Gates r, z, n as in gru.hpp; r and z get one bias (b_i + b_h), the n gate
/// keeps b_in and b_hn apart (b_hn sits inside r * (W_hn h + b_hn)).
template <int In, int H, int P>
struct PackedGruLayer {
  static constexpr int kInputs = In, kUnits = H, kLanes = P;
  alignas(64) float w_ih[In][3][P];  ///< [input k][gate][unit]
  alignas(64) float w_hh[H][3][P];   ///< [hidden k][gate][unit]
  alignas(64) float bias_r[P], bias_z[P], bias_in[P], bias_hn[P];
};

/// A gated expert network (AngleNet, MotionNet) for the kernels: the first
/// layer's experts side by side (E*16 products per input column), the eval
/// batch-norm as scale and shift, and the second layer per expert, its
/// outputs padded to OutP lanes.
template <int In, int OutP>
struct PackedExperts {
  static constexpr int kExperts = 6, kHidden = 16;
  alignas(64) float w0[In][kExperts * kHidden];  ///< column k: W0_e^T row k of every expert e
  alignas(64) float b0[kExperts * kHidden];
  alignas(64) float bn_scale[kHidden], bn_shift[kHidden];
  alignas(64) float w1[kExperts][kHidden][OutP];  ///< [expert][hidden k][output]
  alignas(64) float b1[kExperts][OutP];
};

/// The whole network (architecture.hpp sizes: 6 experts, window 20, 12
/// angles, 3 target features, gating width 6 padded to 8, latent 16, 21
/// outputs padded to 32).
struct PackedNetwork {
  PackedGruLayer<3, 6, 8> gating0;
  PackedGruLayer<6, 6, 8> gating1;
  PackedExperts<12, 16> angle;
  PackedGruLayer<16, 16, 16> recurrent0, recurrent1;
  PackedExperts<17, 32> motion;
};

}  // namespace deixis
