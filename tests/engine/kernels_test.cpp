// Every build of the hot kernels (engine/kernels/) that this CPU runs,
// against the plain Eigen path of engine/model.hpp: the activations against
// double precision, and the gating, AngleNet products and the rest of the
// forward on random models, one avatar and batches.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/kernels/dispatch.hpp"
#include "engine/kernels/pack.hpp"
#include "engine/forward_plain.hpp"
#include "engine/model.hpp"
#include "support/random_model.hpp"

using namespace deixis;

namespace {

std::vector<const NetworkKernels*> available_kernels() {
  std::vector<const NetworkKernels*> out;
  for (const char* isa : {"sse2", "avx2", "avx512", "scalar"})
    if (const NetworkKernels* k = network_kernels_for(isa)) out.push_back(k);
  return out;
}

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

template <typename A, typename B>
double max_abs_diff(const A& a, const B& b) {
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("the dispatcher picks a build this CPU runs, and the baseline is always there", "[engine][kernels]") {
  const NetworkKernels& best = best_network_kernels();
  INFO("best: " << best.isa);
  REQUIRE(network_kernels_for(best.isa) == &best);
  CHECK(network_kernels_for("no-such-isa") == nullptr);
  const auto all = available_kernels();
  CHECK(!all.empty());
  // The widest available is the one chosen.
  CHECK(std::string(all.back()->isa) == best.isa);
}

TEST_CASE("vectorised exp, logistic, tanh and ELU are within their stated error", "[engine][kernels]") {
  std::vector<float> x;
  for (float v = -30.0f; v <= 30.0f; v += 0.00137f) x.push_back(v);
  for (float v : {-200.0f, -88.0f, -87.0f, -1e-30f, 0.0f, 1e-30f, 1e-7f, -1e-7f, 87.0f, 88.0f, 200.0f}) x.push_back(v);
  while (x.size() % 16) x.push_back(0.5f);
  const int n = static_cast<int>(x.size());
  for (const NetworkKernels* k : available_kernels()) {
    std::vector<float> e(x.size()), lg(x.size()), th(x.size()), el(x.size());
    k->activations(x.data(), n, e.data(), lg.data(), th.data(), el.data());
    double exp_rel = 0, lg_abs = 0, th_abs = 0, elu_abs = 0;
    for (int i = 0; i < n; ++i) {
      const double v = x[static_cast<std::size_t>(i)];
      const std::size_t u = static_cast<std::size_t>(i);
      if (v > -87.0 && v < 88.0) exp_rel = std::max(exp_rel, std::abs(e[u] - std::exp(v)) / std::exp(v));
      lg_abs = std::max(lg_abs, std::abs(lg[u] - 1.0 / (1.0 + std::exp(-v))));
      th_abs = std::max(th_abs, std::abs(th[u] - std::tanh(v)));
      elu_abs = std::max(elu_abs, std::abs(el[u] - (v > 0 ? v : std::expm1(v))));
      REQUIRE(std::isfinite(lg[u]));
      REQUIRE(std::isfinite(th[u]));
    }
    INFO(k->isa << ": exp rel " << exp_rel << ", logistic " << lg_abs << ", tanh " << th_abs << ", elu " << elu_abs);
    // The bounds stated in engine/simd/vec_math.hpp (2 ulp = 2.4e-7 relative).
    CHECK(exp_rel <= 2.4e-7);
    CHECK(lg_abs <= 2e-7);
    CHECK(th_abs <= 4e-7);
    CHECK(elu_abs <= 1.5e-7);
    WARN(k->isa << ": max errors: exp " << exp_rel << " (relative), logistic " << lg_abs << ", tanh " << th_abs
                << ", elu " << elu_abs << " (absolute)");
  }
}

TEST_CASE("each kernel build equals the plain network: gates, products, forward", "[engine][kernels]") {
  for (unsigned seed : {11u, 12u, 13u}) {
    const auto model = testing::random_model(seed);
    const PackedNetwork* packed = &model->packed;
    std::mt19937 rng(seed);
    for (int c = 0; c < 3; ++c) {
      const InputWindow user = random_window(rng, 1.0f), avatar = random_window(rng, 0.95f);
      ForwardScratch plain;
      NetworkOutput y_plain;
      forward_window_plain(*model, user, avatar, y_plain, plain);
      for (const NetworkKernels* k : available_kernels()) {
        INFO("seed " << seed << " case " << c << " isa " << k->isa);
        WindowGate gu, ga;
        const GateArgs g{user.data(), avatar.data(), gu.data(), ga.data()};
        k->gate(*packed, &g, 1);
        CHECK(max_abs_diff(gu, plain.gate_user) < 2e-6);
        CHECK(max_abs_diff(ga, plain.gate_avatar) < 2e-6);
        WindowProducts pu, pa;
        for (int t = 0; t < kWindowFrames; ++t) {
          const Eigen::Matrix<float, kAngleInputs, 1> au = user.col(t).head<kAngleInputs>();
          const Eigen::Matrix<float, kAngleInputs, 1> aa = avatar.col(t).head<kAngleInputs>();
          k->angle_products(*packed, au.data(), pu.col(t).data());
          k->angle_products(*packed, aa.data(), pa.col(t).data());
        }
        CHECK(max_abs_diff(pu, plain.products_user) < 1e-5);
        CHECK(max_abs_diff(pa, plain.products_avatar) < 1e-5);
        // The rest of the forward on the plain gates and products: only this stage differs.
        NetworkOutput y;
        const ForwardArgs f{plain.products_user.data(), plain.products_avatar.data(), plain.gate_user.data(),
                            plain.gate_avatar.data(), avatar(kScaleOffset, kWindowFrames - 1), y.data(), 0, 0};
        k->forward(*packed, &f, 1);
        CHECK(max_abs_diff(y, y_plain) < 1e-5 * (1.0 + y_plain.cwiseAbs().maxCoeff()));
      }
    }
  }
}

TEST_CASE("each kernel build's gating restarted at a frame from its kept states equals the full run",
          "[engine][kernels]") {
  // GateArgs::first: a window whose first frames' target features are those
  // of the last run keeps their states. Reference: the full run of the new
  // windows (no states), for every restart frame, one avatar and pairs.
  const auto model = testing::random_model(16);
  std::mt19937 rng(16);
  for (const NetworkKernels* k : available_kernels()) {
    for (int first = 1; first < kWindowFrames; first += 3) {
      InputWindow user[2], avatar[2];
      WindowGate gu[2], ga[2], full_u[2], full_a[2];
      Eigen::Matrix<float, kGatingStateFloats, kWindowFrames> su[2], sa[2];
      GateArgs args[2];
      for (int b = 0; b < 2; ++b) {
        user[b] = random_window(rng, 1.0f);
        avatar[b] = random_window(rng, 0.95f);
        args[b] = GateArgs{user[b].data(), avatar[b].data(), gu[b].data(), ga[b].data(), su[b].data(), sa[b].data(), 0};
      }
      k->gate(model->packed, args, 2);  // the last run: keeps every frame's states
      for (int b = 0; b < 2; ++b) {
        // New target features from frame `first` (the second avatar one frame later).
        const int from = b == 0 ? first : std::min(first + 1, kWindowFrames - 1);
        for (int t = from; t < kWindowFrames; ++t) {
          user[b].col(t).segment<kTargetInputs>(kTargetFeatureOffset) += Eigen::Vector3f(0.3f, -0.2f, 0.1f);
          avatar[b].col(t).segment<kTargetInputs>(kTargetFeatureOffset) -= Eigen::Vector3f(0.1f, 0.4f, 0.2f);
        }
        args[b].first = from;
        const GateArgs plain{user[b].data(), avatar[b].data(), full_u[b].data(), full_a[b].data()};
        k->gate(model->packed, &plain, 1);
      }
      // One avatar, then both (the first one again: its restart rewrote only
      // frames from `first`, whose kept states are again valid for it).
      for (int count : {1, 2}) {
        INFO(k->isa << " first " << first << " avatars " << count);
        k->gate(model->packed, args, count);
        for (int b = 0; b < count; ++b) {
          CHECK(max_abs_diff(gu[b], full_u[b]) == 0.0);  // the same arithmetic, so the same floats
          CHECK(max_abs_diff(ga[b], full_a[b]) == 0.0);
        }
      }
    }
  }
}

TEST_CASE("the AVX-512 gating pairs give the AVX2 build's gates, float for float", "[engine][kernels]") {
  // Both builds contract into fmas in the same order and softmax6_pair adds
  // its sum in softmax6's order, so one model gates alike on either CPU.
  const NetworkKernels* avx2 = network_kernels_for("avx2");
  const NetworkKernels* avx512 = network_kernels_for("avx512");
  if (avx2 == nullptr || avx512 == nullptr) {
    WARN("this CPU does not run both the AVX2 and the AVX-512 builds");
    return;
  }
  const auto model = testing::random_model(17);
  std::mt19937 rng(17);
  constexpr int kAvatars = 5;  // two pairs of avatars and one alone
  std::vector<InputWindow> users, avatars;
  for (int b = 0; b < kAvatars; ++b) {
    users.push_back(random_window(rng, 1.0f));
    avatars.push_back(random_window(rng, 0.9f + 0.05f * static_cast<float>(b)));
  }
  std::vector<WindowGate> gu2(kAvatars), ga2(kAvatars), gu5(kAvatars), ga5(kAvatars);
  std::vector<GateArgs> args2, args5;
  for (int b = 0; b < kAvatars; ++b) {
    args2.push_back({users[b].data(), avatars[b].data(), gu2[b].data(), ga2[b].data()});
    args5.push_back({users[b].data(), avatars[b].data(), gu5[b].data(), ga5[b].data()});
  }
  avx2->gate(model->packed, args2.data(), kAvatars);
  avx512->gate(model->packed, args5.data(), kAvatars);
  for (int b = 0; b < kAvatars; ++b) {
    INFO("avatar " << b);
    CHECK(max_abs_diff(gu5[b], gu2[b]) == 0.0);
    CHECK(max_abs_diff(ga5[b], ga2[b]) == 0.0);
  }
}

TEST_CASE("the whole window forward through each build equals the plain one", "[engine][kernels]") {
  const auto model = testing::random_model(15);
  std::mt19937 rng(15);
  for (int c = 0; c < 8; ++c) {
    const InputWindow user = random_window(rng, 1.0f), avatar = random_window(rng, 1.05f);
    ForwardScratch s;
    NetworkOutput y_plain, y_best;
    forward_window_plain(*model, user, avatar, y_plain, s);
    forward_window(*model, user, avatar, y_best, s);  // the dispatched build
    CHECK(max_abs_diff(y_best, y_plain) < 1e-5 * (1.0 + y_plain.cwiseAbs().maxCoeff()));
    for (const NetworkKernels* k : available_kernels()) {
      INFO(k->isa << " case " << c);
      NetworkOutput y;
      forward_window(*model, user, avatar, y, s, *k);
      CHECK(max_abs_diff(y, y_plain) < 1e-5 * (1.0 + y_plain.cwiseAbs().maxCoeff()));
      if (k == &best_network_kernels()) CHECK((y.array() == y_best.array()).all());
    }
  }
}

TEST_CASE("products kept as rings give the same forward as in order", "[engine][kernels]") {
  const auto model = testing::random_model(16);
  std::mt19937 rng(16);
  const InputWindow user = random_window(rng, 1.0f), avatar = random_window(rng, 1.0f);
  ForwardScratch s;
  NetworkOutput y_in_order;
  forward_window(*model, user, avatar, y_in_order, s);  // leaves gates and products in s
  for (int first_u : {0, 1, 7, 19})
    for (int first_a : {0, 5, 19}) {
      WindowProducts ru, ra;  // column (first + t) mod 20 holds frame t
      for (int t = 0; t < kWindowFrames; ++t) {
        ru.col((first_u + t) % kWindowFrames) = s.products_user.col(t);
        ra.col((first_a + t) % kWindowFrames) = s.products_avatar.col(t);
      }
      NetworkOutput y;
      const ForwardArgs f{ru.data(), ra.data(), s.gate_user.data(), s.gate_avatar.data(),
                          avatar(kScaleOffset, kWindowFrames - 1), y.data(), first_u, first_a};
      best_network_kernels().forward(model->packed, &f, 1);
      INFO("first " << first_u << ", " << first_a);
      CHECK((y.array() == y_in_order.array()).all());
    }
}

TEST_CASE("batched kernels give each avatar what it gets alone", "[engine][kernels]") {
  const auto model = testing::random_model(14);
  const PackedNetwork* packed = &model->packed;
  std::mt19937 rng(7);
  constexpr int kAvatars = 7;  // a block of 4 or two pairs, and the remainder alone
  std::vector<InputWindow> users, avatars;
  for (int b = 0; b < kAvatars; ++b) {
    users.push_back(random_window(rng, 1.0f));
    avatars.push_back(random_window(rng, 0.9f + 0.02f * static_cast<float>(b)));
  }
  for (const NetworkKernels* k : available_kernels()) {
    INFO(k->isa);
    std::vector<WindowGate> gu(kAvatars), ga(kAvatars), gu1(kAvatars), ga1(kAvatars);
    std::vector<GateArgs> gargs;
    for (int b = 0; b < kAvatars; ++b)
      gargs.push_back({users[b].data(), avatars[b].data(), gu[b].data(), ga[b].data()});
    k->gate(*packed, gargs.data(), kAvatars);
    std::vector<WindowProducts> pu(kAvatars), pa(kAvatars);
    std::vector<NetworkOutput> y(kAvatars), y1(kAvatars);
    std::vector<ForwardArgs> fargs;
    for (int b = 0; b < kAvatars; ++b) {
      const GateArgs alone{users[b].data(), avatars[b].data(), gu1[b].data(), ga1[b].data()};
      k->gate(*packed, &alone, 1);
      CHECK(max_abs_diff(gu[b], gu1[b]) < 1e-6);
      CHECK(max_abs_diff(ga[b], ga1[b]) < 1e-6);
      for (int t = 0; t < kWindowFrames; ++t) {
        const Eigen::Matrix<float, kAngleInputs, 1> au = users[b].col(t).head<kAngleInputs>();
        const Eigen::Matrix<float, kAngleInputs, 1> aa = avatars[b].col(t).head<kAngleInputs>();
        k->angle_products(*packed, au.data(), pu[b].col(t).data());
        k->angle_products(*packed, aa.data(), pa[b].col(t).data());
      }
      fargs.push_back({pu[b].data(), pa[b].data(), gu[b].data(), ga[b].data(), avatars[b](kScaleOffset, 19), y[b].data(), 0, 0});
    }
    k->forward(*packed, fargs.data(), kAvatars);
    for (int b = 0; b < kAvatars; ++b) {
      ForwardArgs alone = fargs[static_cast<std::size_t>(b)];
      alone.y = y1[b].data();
      k->forward(*packed, &alone, 1);
      INFO("avatar " << b);
      CHECK(max_abs_diff(y[b], y1[b]) < 2e-6 * (1.0 + y1[b].cwiseAbs().maxCoeff()));
      CHECK(y[b].allFinite());
    }
  }
}
