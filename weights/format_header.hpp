#pragma once
// What both weight formats record besides the tensors: the format version
// and the architecture's sizes, so a file for another network is refused by
// name rather than by a confusing shape error.
#include <array>
#include <string_view>

#include "../engine/architecture.hpp"

namespace deixis::weights {

inline constexpr int kFormatVersion = 1;

struct ArchitectureField {
  std::string_view name;
  int value;
};

inline constexpr std::array<ArchitectureField, 9> kArchitecture = {{
    {"experts", kExperts},
    {"window_frames", kWindowFrames},
    {"angle_inputs", kAngleInputs},
    {"target_inputs", kTargetInputs},
    {"gating_hidden", kGatingHidden},
    {"latent", kLatent},
    {"motion_inputs", kMotionInputs},
    {"outputs", kOutputs},
    {"gru_layers", kGruLayers},
}};

}  // namespace deixis::weights
