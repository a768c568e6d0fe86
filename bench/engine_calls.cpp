// The engine timed call by call, the statistic ort_window_forward and
// pytorch_baseline.py report (bench/README.md, "Engine"): each call timed on
// its own (steady_clock, and the thread's CPU time), medians and minima in
// microseconds. On a loaded machine a Google Benchmark repetition's mean
// includes every preemption, while a per-call median mostly skips the
// preempted calls: comparing like with like needs the same statistic on both
// sides, so run_comparison.sh takes the ratios from this program.
//
//   engine_calls [--calls N]        weights: DEIXIS_BENCH_WEIGHTS (as bench_engine)
//
// Prints one JSON object: window_forward (nothing reused), retargeter_frame
// (the typical frame), retargeter_frame_moving (targets drifting: gates
// recomputed every frame), batch64 (one RetargeterBatch step of 64 avatars,
// per avatar-frame), and the kernel build the dispatcher chose. Each with the
// median, minimum and CPU-time median, and the mean: over the session, the
// frame's mean includes the frames after a target switch that recompute the
// gates (about a quarter of them), which its median does not show.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "engine/kernels/dispatch.hpp"
#include "engine/model.hpp"
#include "engine/retargeter.hpp"
#include "engine/retargeter_batch.hpp"
#include "tests/support/random_model.hpp"
#include "tests/support/synthetic_session.hpp"
#include "weights/load.hpp"

namespace {

using deixis::testing::cylinder_target;
using deixis::testing::SyntheticFrame;

double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

struct Stats {
  double median_us, min_us, cpu_median_us, mean_us;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Times `calls` calls of f(k) one by one, after `calls / 10` warm-up calls;
/// each time divided by `per` (avatars per call).
template <typename F>
Stats time_calls(int calls, double per, F&& f) {
  for (int k = 0; k < calls / 10; ++k) f(k);
  std::vector<double> wall, cpu;
  wall.reserve(static_cast<std::size_t>(calls));
  cpu.reserve(static_cast<std::size_t>(calls));
  for (int k = 0; k < calls; ++k) {
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    f(k);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_us();
    wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / per);
    cpu.push_back((c1 - c0) / per);
  }
  double sum = 0.0;
  for (double w : wall) sum += w;
  return {median(wall), *std::min_element(wall.begin(), wall.end()), median(cpu), sum / static_cast<double>(wall.size())};
}

deixis::RetargeterConfig config() {  // as bench_engine's
  deixis::RetargeterConfig c;
  c.user_root_world.origin_world = Eigen::Vector3f(0.3f, 1.62f, -0.4f);
  c.user_root_world.yaw = 0.35f;
  c.avatar_root_world.origin_world = Eigen::Vector3f(-1.2f, 1.55f, 2.0f);
  c.avatar_root_world.yaw = -2.1f;
  c.avatar_scale = deixis::scale_from_height(1.61f);
  return c;
}

std::vector<SyntheticFrame> session() {  // bench_engine's eight acts
  const std::vector<deixis::testing::DeicticAct> acts = {
      {cylinder_target(-60, 0.3, 2.5), cylinder_target(-45, 0.2, 2.0), false},
      {cylinder_target(30, -0.4, 0.55), cylinder_target(20, -0.35, 0.5), true},
      {cylinder_target(90, -0.8, 3.0), cylinder_target(75, -0.6, 2.5), false},
      {cylinder_target(0, -0.3, 0.5), cylinder_target(10, -0.3, 0.45), true},
      {cylinder_target(-20, 0.9, 1.5), cylinder_target(-30, 0.7, 1.8), false},
      {cylinder_target(-40, -0.5, 0.6), cylinder_target(-35, -0.45, 0.55), true},
      {cylinder_target(150, 0.0, 2.0), cylinder_target(120, 0.1, 2.2), false},
      {cylinder_target(60, -0.2, 1.2), cylinder_target(50, -0.2, 1.0), false},
  };
  const deixis::RetargeterConfig c = config();
  return deixis::testing::synthetic_session(acts, c.user_root_world, c.avatar_root_world, c.user_scale);
}

void print(const char* name, const Stats& s, bool last = false) {
  std::printf("\"%s\": {\"median_us\": %.4f, \"min_us\": %.4f, \"cpu_median_us\": %.4f, \"mean_us\": %.4f}%s", name,
              s.median_us, s.min_us, s.cpu_median_us, s.mean_us, last ? "" : ", ");
}

}  // namespace

int main(int argc, char** argv) {
  int calls = 20000;
  for (int k = 1; k + 1 < argc; ++k)
    if (std::string(argv[k]) == "--calls") calls = std::max(100, std::atoi(argv[k + 1]));
  std::shared_ptr<const deixis::ModelWeights> model;
  const char* path = std::getenv("DEIXIS_BENCH_WEIGHTS");
  if (path != nullptr && *path != '\0') {
    deixis::weights::LoadResult r = deixis::weights::load_weights_file(path);
    if (!r) {
      std::fprintf(stderr, "engine_calls: cannot load DEIXIS_BENCH_WEIGHTS=%s: %s\n", path, r.error.c_str());
      return 2;
    }
    model = r.model;
  } else {
    model = deixis::testing::random_model(20231016u);
  }
  const std::vector<SyntheticFrame> frames = session();
  std::vector<SyntheticFrame> moving = frames;
  for (std::size_t k = 0; k < moving.size(); ++k) {  // as BM_RetargeterFrameMovingTarget
    const float drift = 0.001f * static_cast<float>(k % 200);
    moving[k].user_target_world.x() += drift;
    moving[k].avatar_target_world.x() += drift;
  }

  // Window pairs from a run over the session (as BM_WindowForward).
  std::vector<std::pair<deixis::InputWindow, deixis::InputWindow>> windows;
  {
    deixis::Retargeter r(model, config());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      r.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
      if (k % 14 == 13 && windows.size() < 64) windows.emplace_back(r.user_window(), r.avatar_window());
    }
  }
  auto scratch = std::make_unique<deixis::ForwardScratch>();
  deixis::NetworkOutput y;
  const Stats fwd = time_calls(calls, 1.0, [&](int k) {
    const auto& w = windows[static_cast<std::size_t>(k) % windows.size()];
    deixis::forward_window(*model, w.first, w.second, y, *scratch);
  });

  auto frame_stats = [&](const std::vector<SyntheticFrame>& fs) {
    deixis::Retargeter r(model, config());
    for (const SyntheticFrame& f : fs) r.step(f.user, f.user_target_world, f.avatar_target_world);
    return time_calls(calls, 1.0, [&](int k) {
      const SyntheticFrame& f = fs[static_cast<std::size_t>(k) % fs.size()];
      r.step(f.user, f.user_target_world, f.avatar_target_world);
    });
  };
  const Stats frame = frame_stats(frames), frame_moving = frame_stats(moving);

  constexpr int kAvatars = 64;
  deixis::RetargeterBatch batch(model, kAvatars);
  for (int b = 0; b < kAvatars; ++b) {
    deixis::RetargeterConfig c = config();
    c.avatar_scale = 0.9f + 0.004f * static_cast<float>(b);
    c.avatar_root_world.yaw += 0.05f * static_cast<float>(b);
    batch.add(c);
  }
  auto batch_frame = [&](int k) {
    for (int b = 0; b < kAvatars; ++b) {
      const SyntheticFrame& f = frames[(static_cast<std::size_t>(k) + 37u * static_cast<std::size_t>(b)) % frames.size()];
      batch.set_input(b, f.user, f.user_target_world, f.avatar_target_world);
    }
    batch.step();
  };
  for (int k = 0; k < static_cast<int>(frames.size()); ++k) batch_frame(k);
  const Stats batch64 = time_calls(std::max(100, calls / 64), kAvatars, batch_frame);

  std::printf("{\"benchmark\": \"engine_calls\", \"isa\": \"%s\", \"calls\": %d, ", deixis::best_network_kernels().isa,
              calls);
  print("window_forward", fwd);
  print("retargeter_frame", frame);
  print("retargeter_frame_moving", frame_moving);
  print("batch64_per_avatar_frame", batch64, true);
  std::printf("}\n");
  return 0;
}
