#pragma once
// A model with seeded random weights, for tests that need a network but not
// a trained one (arithmetic, mirroring, loaders, allocation).
#include <memory>
#include <random>

#include "engine/model.hpp"
#include "weights/tensor_layout.hpp"

namespace deixis::testing {

inline std::shared_ptr<ModelWeights> random_model(unsigned seed, Hand hand = Hand::right) {
  auto m = std::make_shared<ModelWeights>();
  m->trained_hand = hand;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> weight(-0.5f, 0.5f), variance(0.2f, 2.0f);
  for (const weights::TensorView& v : weights::tensor_views(*m)) {
    const bool is_var = v.name.size() > 11 && v.name.substr(v.name.size() - 11) == "running_var";
    for (int k = 0; k < v.size(); ++k) v.at(k) = is_var ? variance(rng) : weight(rng);
  }
  m->prepare();
  return m;
}

}  // namespace deixis::testing
