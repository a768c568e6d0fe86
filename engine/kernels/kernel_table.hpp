#pragma once
// The engine's hot kernels as one table of function pointers, one table per
// instruction set (network_kernels.hpp fills it; dispatch.hpp picks one).
// Plain floats and pointers only: the tables come from translation units
// compiled with different flags. Layouts (all column-major, as the Eigen
// types in ../model.hpp):
//   window: 16 x 20 input rows (InputWindow), oldest frame first;
//   products: 96 x 20, AngleNet's first-layer products of each frame;
//   gate: 6 x 20 expert weights of each frame (WindowGate);
//   y: the 21 network outputs.
#include "packed_network.hpp"

namespace deixis {

/// Floats kept per window frame of the gating GRU's states (GateArgs): its
/// two layers' 6 units, each padded to 8.
inline constexpr int kGatingStateFloats = 16;

/// The gating network's inputs and outputs for one avatar (its two windows).
struct GateArgs {
  const float* user_window;
  const float* avatar_window;
  float* gate_user;
  float* gate_avatar;
  /// The gating GRU's states after each frame of the last run, 16 x 20 per
  /// window (layer 0's 8 floats, then layer 1's), kept by the caller between
  /// runs. When a window's first `first` frames hold the same target
  /// features as at the last run, so are their states and gates: the run
  /// restarts at frame `first` from the kept states (exact; the gates of
  /// the earlier frames stay as they are). Null: every run from frame 0,
  /// nothing kept.
  float* states_user = nullptr;
  float* states_avatar = nullptr;
  int first = 0;  ///< 0 .. 19; read only with states
};

/// The rest of the window forward for one avatar. The products' 20 columns
/// may be rings: window frame t is column (first + t) mod 20 of its window.
struct ForwardArgs {
  const float* products_user;
  const float* products_avatar;
  const float* gate_user;
  const float* gate_avatar;
  float avatar_scale;  ///< the scale of the avatar window's last row
  float* y;
  int user_first;    ///< the user window's oldest frame's column, 0 .. 19
  int avatar_first;  ///< the avatar window's
};

struct NetworkKernels {
  const char* isa;  ///< "avx512", "avx2", "sse2", "neon" or "scalar"
  /// products[96] of one frame's 12 angles.
  void (*angle_products)(const PackedNetwork& net, const float* angles, float* products) noexcept;
  /// Expert weights of both windows of `count` avatars (eq. 1).
  void (*gate)(const PackedNetwork& net, const GateArgs* avatars, int count) noexcept;
  /// AngleNet's blend, the recurrent module and MotionNet for `count` avatars.
  void (*forward)(const PackedNetwork& net, const ForwardArgs* avatars, int count) noexcept;
  /// The vectorised exp, logistic, tanh and ELU of this build on n values
  /// (n a multiple of 16), for the accuracy tests.
  void (*activations)(const float* x, int n, float* exp_x, float* logistic_x, float* tanh_x, float* elu_x) noexcept;
};

}  // namespace deixis
