#pragma once
// Sizes of the ISMAR 2023 network (model-and-features.md, "The network").
namespace deixis {

inline constexpr int kExperts = 6;
inline constexpr int kWindowFrames = 20;      ///< N = 20 frames, 0.667 s at 30 fps
inline constexpr int kAngleInputs = 12;       ///< a0..a11
inline constexpr int kTargetInputs = 3;       ///< theta, phi, d
inline constexpr int kGatingHidden = 6;       ///< = kExperts: softmax of the GRU output
inline constexpr int kLatent = 16;            ///< AngleNet output, recurrent module width
inline constexpr int kMotionInputs = kLatent + 1;  ///< control vector c and the scale
inline constexpr int kOutputs = 21;
inline constexpr int kGruLayers = 2;
inline constexpr float kBatchNormEpsilon = 1e-5f;

/// Learnable parameters (PyTorch `parameters()`, without batch-norm running
/// statistics): 42,112 bytes as float32, the paper's "42,112 parameters".
inline constexpr int kParameterCount = 10528;
/// Batch-norm running means and variances (buffers), two layers of 16.
inline constexpr int kRunningStatCount = 64;

}  // namespace deixis
