#pragma once
// Turns the named tensors read from a file into a ModelWeights, checking
// every name, shape, value and the parameter count. The model is built
// aside and handed out only when every check has passed.
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "../io/printable_text.hpp"
#include "load_result.hpp"
#include "tensor_layout.hpp"

namespace deixis::weights {

/// One tensor as a file holds it: row-major data. Owns its memory.
struct NamedTensor {
  std::string name;
  std::vector<int> shape;
  std::vector<float> data;
};

inline std::string shape_string(const std::vector<int>& shape) {
  std::string s = "[";
  for (std::size_t k = 0; k < shape.size(); ++k) s += (k ? ", " : "") + std::to_string(shape[k]);
  return s + "]";
}

inline std::string shape_string(const TensorView& v) {
  std::vector<int> s(v.shape.begin(), v.shape.begin() + v.rank);
  return shape_string(s);
}

inline LoadResult assemble_model(const std::vector<NamedTensor>& tensors, Hand hand, const std::string& source) {
  auto model = std::make_shared<ModelWeights>();
  model->trained_hand = hand;
  auto views = tensor_views(*model);
  std::array<bool, kTensorCount> seen{};
  long learnable = 0;
  for (const NamedTensor& t : tensors) {
    std::size_t slot = kTensorCount;
    for (std::size_t k = 0; k < kTensorCount; ++k)
      if (views[k].name == t.name) slot = k;
    if (slot == kTensorCount) return load_error(source, "unknown tensor '" + printable(t.name) + "' (not part of this network)");
    const TensorView& v = views[slot];
    if (seen[slot]) return load_error(source, "tensor '" + printable(t.name) + "' appears twice");
    seen[slot] = true;
    const std::vector<int> expected(v.shape.begin(), v.shape.begin() + v.rank);
    if (t.shape != expected)
      return load_error(source, "tensor '" + printable(t.name) + "' has shape " + shape_string(t.shape) + ", expected " +
                                    shape_string(expected));
    if (t.data.size() != static_cast<std::size_t>(v.size()))
      return load_error(source, "tensor '" + printable(t.name) + "' has " + std::to_string(t.data.size()) +
                                    " values, its shape needs " + std::to_string(v.size()));
    for (std::size_t k = 0; k < t.data.size(); ++k) {
      if (!std::isfinite(t.data[k]))
        return load_error(source, "tensor '" + printable(t.name) + "' value " + std::to_string(k) + " is not finite");
      v.at(static_cast<int>(k)) = t.data[k];
    }
    if (v.learnable) learnable += v.size();
  }
  for (std::size_t k = 0; k < kTensorCount; ++k)
    if (!seen[k]) return load_error(source, "tensor '" + std::string(views[k].name) + "' is missing");
  if (learnable != kParameterCount)
    return load_error(source, "holds " + std::to_string(learnable) + " parameters, the network has " +
                                  std::to_string(kParameterCount));
  // A negative variance would turn the batch-norm scale into NaN.
  if ((model->angle_net.batch_norm.running_var.array() < 0.0f).any())
    return load_error(source, "tensor 'angle_encoder.bn.running_var' has a negative value");
  if ((model->motion_net.batch_norm.running_var.array() < 0.0f).any())
    return load_error(source, "tensor 'motion_decoder.bn.running_var' has a negative value");
  model->prepare();
  LoadResult r;
  r.model = std::move(model);
  return r;
}

}  // namespace deixis::weights
