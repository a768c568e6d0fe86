// The engine's batched float network against the plain double reference.
#include <catch2/catch.hpp>

#include <random>

#include "engine/model.hpp"
#include "reference_network.hpp"
#include "support/random_model.hpp"

using namespace deixis;

namespace {
InputWindow random_window(std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> angle(-3.1f, 3.1f), positive(0.0f, 3.1f), d(0.2f, 1.0f);
  InputWindow w;
  for (int t = 0; t < kWindowFrames; ++t) {
    for (int k = 0; k < 12; ++k) w(k, t) = angle(rng);
    w(12, t) = positive(rng);
    w(13, t) = positive(rng);
    w(14, t) = d(rng);
    w(15, t) = scale;
  }
  return w;
}
}  // namespace

TEST_CASE("window forward equals the plain reference implementation", "[engine]") {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto model = testing::random_model(seed);
    const testing::ReferenceNetwork reference(*model);
    std::mt19937 rng(seed * 100);
    ForwardScratch scratch;
    for (int c = 0; c < 4; ++c) {
      const InputWindow user = random_window(rng, 1.0f), avatar = random_window(rng, 0.9f + 0.1f * c);
      NetworkOutput y;
      forward_window(*model, user, avatar, y, scratch);
      const auto expected = reference.forward(user, avatar);
      for (int k = 0; k < kOutputs; ++k) {
        INFO("seed " << seed << " case " << c << " output " << k);
        CHECK(std::abs(double(y(k)) - expected[std::size_t(k)]) < 1e-5 * (1.0 + std::abs(expected[std::size_t(k)])));
      }
    }
  }
}

TEST_CASE("window forward is a pure function of its inputs", "[engine]") {
  const auto model = testing::random_model(9);
  std::mt19937 rng(4);
  const InputWindow user = random_window(rng, 1.0f), avatar = random_window(rng, 1.0f);
  ForwardScratch a, b;
  NetworkOutput y1, y2, y3;
  forward_window(*model, user, avatar, y1, a);
  forward_window(*model, random_window(rng, 1.0f), random_window(rng, 1.0f), y2, a);  // dirty scratch
  forward_window(*model, user, avatar, y3, a);
  CHECK((y1.array() == y3.array()).all());
  forward_window(*model, user, avatar, y2, b);
  CHECK((y1.array() == y2.array()).all());
}

TEST_CASE("the scale input reaches MotionNet from the avatar window's last row only", "[engine]") {
  const auto model = testing::random_model(5);
  std::mt19937 rng(8);
  InputWindow user = random_window(rng, 1.0f), avatar = random_window(rng, 1.0f);
  ForwardScratch s;
  NetworkOutput base, changed_user, changed_old, changed_last;
  forward_window(*model, user, avatar, base, s);
  InputWindow u2 = user;
  u2.row(15).setConstant(1.3f);
  forward_window(*model, u2, avatar, changed_user, s);
  CHECK((base.array() == changed_user.array()).all());
  InputWindow a2 = avatar;
  a2(15, 0) = 1.3f;
  forward_window(*model, user, a2, changed_old, s);
  CHECK((base.array() == changed_old.array()).all());
  a2(15, kWindowFrames - 1) = 1.3f;
  forward_window(*model, user, a2, changed_last, s);
  CHECK((base - changed_last).cwiseAbs().maxCoeff() > 1e-4f);
}

TEST_CASE("gating weights are a softmax: positive and summing to one", "[engine]") {
  const auto model = testing::random_model(6);
  std::mt19937 rng(2);
  Eigen::Matrix<float, 3, kWindowFrames> targets = random_window(rng, 1.0f).middleRows<3>(12);
  targets(0, 3) = 500.0f;  // large inputs saturate, never overflow
  Eigen::Matrix<float, kExperts, kWindowFrames> gate;
  GatingScratch<kWindowFrames> s;
  gating_network<kWindowFrames>(model->gating, targets, gate, s);
  CHECK(gate.allFinite());
  CHECK((gate.array() > 0.0f).all());
  CHECK((gate.colwise().sum().array() - 1.0f).abs().maxCoeff() < 1e-6f);
}
