// Engine benchmarks (issues 2 and 14): the bare window forward (dispatched,
// and through each kernel build), one Retargeter frame (typical, and with
// moving targets), batches of avatars, and one user input row. See bench/README.md, "## Engine", for figures and
// bench/run_comparison.sh for the PyTorch comparison.
//
// Weights: the file named by DEIXIS_BENCH_WEIGHTS (any format load_weights_file
// reads) if set, otherwise seeded random values. The arithmetic does not
// branch on the weights (dense products, vectorised exp/tanh/logistic), so the
// timing hardly depends on them; only the feature code's acos and the
// automatic action choice depend on the inputs, which come from a synthetic
// pointing/touching session either way.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/kernels/dispatch.hpp"
#include "engine/model.hpp"
#include "engine/retargeter.hpp"
#include "engine/retargeter_batch.hpp"
#include "features/angle_features.hpp"
#include "features/input_row.hpp"
#include "tests/support/synthetic_session.hpp"
#include "weights/load.hpp"
#include "weights/tensor_layout.hpp"

namespace {

using deixis::testing::cylinder_target;
using deixis::testing::DeicticAct;
using deixis::testing::SyntheticFrame;

std::shared_ptr<const deixis::ModelWeights> random_model() {
  auto m = std::make_shared<deixis::ModelWeights>();
  std::mt19937 rng(20231016u);
  std::uniform_real_distribution<float> weight(-0.4f, 0.4f);
  std::uniform_real_distribution<float> variance(0.5f, 1.5f);
  for (const deixis::weights::TensorView& v : deixis::weights::tensor_views(*m)) {
    const bool is_variance = v.name.find("running_var") != std::string_view::npos;
    for (int k = 0; k < v.size(); ++k) v.at(k) = is_variance ? variance(rng) : weight(rng);
  }
  m->prepare();
  return m;
}

/// The model every benchmark uses, loaded once; exits on a bad weights file
/// rather than timing something else.
const std::shared_ptr<const deixis::ModelWeights>& bench_model() {
  static const std::shared_ptr<const deixis::ModelWeights> model = [] {
    const char* path = std::getenv("DEIXIS_BENCH_WEIGHTS");
    if (path == nullptr || *path == '\0') {
      std::fprintf(stderr, "bench_engine: weights: seeded random (set DEIXIS_BENCH_WEIGHTS to use a file)\n");
      return random_model();
    }
    deixis::weights::LoadResult r = deixis::weights::load_weights_file(path);
    if (!r) {
      std::fprintf(stderr, "bench_engine: cannot load DEIXIS_BENCH_WEIGHTS=%s: %s\n", path, r.error.c_str());
      std::exit(2);
    }
    std::fprintf(stderr, "bench_engine: weights: %s\n", path);
    return r.model;
  }();
  return model;
}

deixis::RetargeterConfig bench_config() {
  deixis::RetargeterConfig c;
  c.user_root_world.origin_world = Eigen::Vector3f(0.3f, 1.62f, -0.4f);
  c.user_root_world.yaw = 0.35f;
  c.avatar_root_world.origin_world = Eigen::Vector3f(-1.2f, 1.55f, 2.0f);
  c.avatar_root_world.yaw = -2.1f;
  c.user_scale = 1.0f;
  c.avatar_scale = deixis::scale_from_height(1.61f);
  c.mode = deixis::ActionMode::automatic;
  return c;
}

/// About 30 s of pointing and touching on the paper's cylindrical grid
/// (eight acts, 912 frames at 30 fps): user and avatar targets differ.
const std::vector<SyntheticFrame>& bench_session() {
  static const std::vector<SyntheticFrame> frames = [] {
    const std::vector<DeicticAct> acts = {
        {cylinder_target(-60, 0.3, 2.5), cylinder_target(-45, 0.2, 2.0), false},
        {cylinder_target(30, -0.4, 0.55), cylinder_target(20, -0.35, 0.5), true},
        {cylinder_target(90, -0.8, 3.0), cylinder_target(75, -0.6, 2.5), false},
        {cylinder_target(0, -0.3, 0.5), cylinder_target(10, -0.3, 0.45), true},
        {cylinder_target(-20, 0.9, 1.5), cylinder_target(-30, 0.7, 1.8), false},
        {cylinder_target(-40, -0.5, 0.6), cylinder_target(-35, -0.45, 0.55), true},
        {cylinder_target(150, 0.0, 2.0), cylinder_target(120, 0.1, 2.2), false},
        {cylinder_target(60, -0.2, 1.2), cylinder_target(50, -0.2, 1.0), false},
    };
    const deixis::RetargeterConfig c = bench_config();
    return deixis::testing::synthetic_session(acts, c.user_root_world, c.avatar_root_world, c.user_scale);
  }();
  return frames;
}

/// Windows as the Retargeter holds them after frames spread over the session,
/// so the window forward sees realistic values (not zeros or constants). 64
/// pairs (160 KB) stay in cache, as a Retargeter's own two windows do; cycling
/// through all 912 (2.3 MB) would time L2 misses the real call does not have.
struct WindowPair {
  deixis::InputWindow user, avatar;
};

const std::vector<WindowPair>& bench_windows() {
  static const std::vector<WindowPair> windows = [] {
    constexpr std::size_t kPairs = 64;
    const std::vector<SyntheticFrame>& frames = bench_session();
    const std::size_t stride = frames.size() / kPairs;
    std::vector<WindowPair> w;
    deixis::Retargeter r(bench_model(), bench_config());
    for (std::size_t k = 0; k < frames.size() && w.size() < kPairs; ++k) {
      r.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
      if (k % stride == stride - 1) w.push_back({r.user_window(), r.avatar_window()});
    }
    return w;
  }();
  return windows;
}

// The bare network call: gating over both windows, AngleNet over 40 frames,
// the recurrent module and MotionNet. Same work as one PyTorch forward at
// batch 1 (bench/pytorch_baseline.py).
void BM_WindowForward(benchmark::State& state) {
  const deixis::ModelWeights& model = *bench_model();
  const std::vector<WindowPair>& windows = bench_windows();
  auto scratch = std::make_unique<deixis::ForwardScratch>();
  deixis::NetworkOutput y;
  std::size_t k = 0;
  for (auto _ : state) {
    const WindowPair& w = windows[k];
    deixis::forward_window(model, w.user, w.avatar, y, *scratch);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    if (++k == windows.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_WindowForward);

// The window forward through one build of the hot kernels (every build this
// CPU runs, by name: BM_WindowForwardIsa/avx512 ...): the same work as
// BM_WindowForward, nothing reused.
void window_forward_isa(benchmark::State& state, const deixis::NetworkKernels* k) {
  const deixis::PackedNetwork* packed = &bench_model()->packed;
  const std::vector<WindowPair>& windows = bench_windows();
  deixis::WindowGate gu, ga;
  deixis::WindowProducts pu, pa;
  deixis::NetworkOutput y;
  std::size_t n = 0;
  for (auto _ : state) {
    const WindowPair& w = windows[n];
    const deixis::GateArgs g{w.user.data(), w.avatar.data(), gu.data(), ga.data()};
    k->gate(*packed, &g, 1);
    for (int t = 0; t < deixis::kWindowFrames; ++t) {
      k->angle_products(*packed, w.user.col(t).data(), pu.col(t).data());
      k->angle_products(*packed, w.avatar.col(t).data(), pa.col(t).data());
    }
    const deixis::ForwardArgs f{pu.data(), pa.data(), gu.data(), ga.data(),
                                w.avatar(deixis::kScaleOffset, deixis::kWindowFrames - 1), y.data(), 0, 0};
    k->forward(*packed, &f, 1);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    if (++n == windows.size()) n = 0;
  }
  state.SetLabel(k->isa);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

const bool g_isa_benchmarks_registered = [] {
  for (const char* isa : {"sse2", "avx2", "avx512"})
    if (const deixis::NetworkKernels* k = deixis::network_kernels_for(isa))
      benchmark::RegisterBenchmark((std::string("BM_WindowForwardIsa/") + isa).c_str(), window_forward_isa, k);
  return true;
}();

// One Retargeter frame: root-frame transforms, target transition, the user
// row, the window forward, the autoregressive avatar row and the effectors.
// Cycles through the session's frames; the wrap-around is a target switch.
/// Steps a Retargeter through `frames` (once through to warm up, then cycling).
void run_retargeter_frames(benchmark::State& state, const std::vector<SyntheticFrame>& frames) {
  deixis::Retargeter r(bench_model(), bench_config());
  for (const SyntheticFrame& f : frames) r.step(f.user, f.user_target_world, f.avatar_target_world);  // warm
  std::size_t k = 0;
  for (auto _ : state) {
    const SyntheticFrame& f = frames[k];
    const deixis::StepStatus st = r.step(f.user, f.user_target_world, f.avatar_target_world);
    if (st != deixis::StepStatus::ok) {
      state.SkipWithError("Retargeter::step rejected a synthetic frame");
      break;
    }
    benchmark::DoNotOptimize(r.effectors().y.data());
    benchmark::ClobberMemory();
    if (++k == frames.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_RetargeterFrame(benchmark::State& state) { run_retargeter_frames(state, bench_session()); }
BENCHMARK(BM_RetargeterFrame);

// The same frames with both targets drifting 1 mm per frame (below the
// switch distance, so followed as is): the windows' target features change
// every frame and the Retargeter cannot reuse the last gates. The worst
// case for the per-frame budget; BM_RetargeterFrame is the typical frame.
void BM_RetargeterFrameMovingTarget(benchmark::State& state) {
  std::vector<SyntheticFrame> frames = bench_session();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const float drift = 0.001f * static_cast<float>(k % 200);
    frames[k].user_target_world.x() += drift;
    frames[k].avatar_target_world.x() += drift;
  }
  run_retargeter_frames(state, frames);
}
BENCHMARK(BM_RetargeterFrameMovingTarget);

// B avatars in one RetargeterBatch (state.range(0) = B), each its own rooms
// and sizes, all following the session at different offsets (so their
// targets switch at different frames): one iteration is one frame of all B;
// items are avatar-frames. With ->Threads(2), each thread steps its own
// batch of B on its own core (the scaling to both cores; real time).
void BM_RetargeterBatch(benchmark::State& state) {
  const int avatars = static_cast<int>(state.range(0));
  const std::vector<SyntheticFrame>& frames = bench_session();
  deixis::RetargeterBatch batch(bench_model(), avatars);
  std::vector<std::size_t> offset;
  for (int b = 0; b < avatars; ++b) {
    deixis::RetargeterConfig c = bench_config();
    c.avatar_scale = 0.9f + 0.004f * static_cast<float>(b);
    c.avatar_root_world.yaw += 0.05f * static_cast<float>(b);
    if (batch.add(c) != b) {
      state.SkipWithError("RetargeterBatch::add refused an avatar");
      return;
    }
    offset.push_back((static_cast<std::size_t>(b) * 37u) % frames.size());
  }
  auto step_all = [&](std::size_t k) {
    for (int b = 0; b < avatars; ++b) {
      const SyntheticFrame& f = frames[(k + offset[static_cast<std::size_t>(b)]) % frames.size()];
      batch.set_input(b, f.user, f.user_target_world, f.avatar_target_world);
    }
    batch.step();
  };
  for (std::size_t k = 0; k < frames.size(); ++k) step_all(k);  // warm
  std::size_t k = 0;
  for (auto _ : state) {
    step_all(k);
    benchmark::DoNotOptimize(batch.effectors(0).y.data());
    benchmark::ClobberMemory();
    if (++k == frames.size()) k = 0;
  }
  for (int b = 0; b < avatars; ++b)
    if (batch.status(b) != deixis::StepStatus::ok) state.SkipWithError("an avatar's step was rejected");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * avatars);
}
BENCHMARK(BM_RetargeterBatch)->Arg(1)->Arg(8)->Arg(64);
BENCHMARK(BM_RetargeterBatch)->Arg(64)->Threads(2)->UseRealTime();

// One user input row: the 12 angle features, the target feature and the
// scale, from a pose already in the root frame.
void BM_Features(benchmark::State& state) {
  const deixis::RetargeterConfig c = bench_config();
  struct Input {
    deixis::PoseSample_root pose;
    Eigen::Vector3f target;
  };
  std::vector<Input> inputs;
  for (const SyntheticFrame& f : bench_session()) {
    Input in;
    in.pose.head = c.user_root_world.point_to_root(f.user.head_position);
    in.pose.head_forward = c.user_root_world.rotation_to_root(f.user.head_rotation.toRotationMatrix()).col(2);
    in.pose.fingertip = c.user_root_world.point_to_root(f.user.fingertip_position);
    in.target = c.user_root_world.point_to_root(f.user_target_world);
    inputs.push_back(in);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const Input& in = inputs[k];
    deixis::InputRow row = deixis::make_input_row(in.pose, in.target, c.user_scale);
    benchmark::DoNotOptimize(row.data());
    benchmark::ClobberMemory();
    if (++k == inputs.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_Features);

}  // namespace
