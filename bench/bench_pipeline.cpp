// The Avatar pipeline per frame on the demo session, beside the bare
// Retargeter on the same rows: what resampling, the IK and pose_at add.
//   Retargeter:        the network frame alone (engine/retargeter.hpp)
//   Avatar/30fps:      one row a step (one network frame + IK) and pose_at
//   Avatar/90Hz:       three samples per network frame (interpolated rows)
//   Avatars/B:         B avatars a frame, together (step_avatars) or one by one
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cli/session_csv.hpp"
#include "engine/retargeter.hpp"
#include "pipeline/avatar.hpp"
#include "pipeline/network_frame.hpp"

namespace {

const std::vector<deixis::cli::SessionFrame>& rows() {
  static const std::vector<deixis::cli::SessionFrame> r = [] {
    std::vector<deixis::cli::SessionFrame> f;
    std::string error;
    if (!deixis::cli::read_session_csv(DEIXIS_DEMO_SESSION, f, error)) {
      std::fprintf(stderr, "bench_pipeline: %s\n", error.c_str());
      std::exit(2);
    }
    return f;
  }();
  return r;
}

deixis::TrackingInput input(const deixis::cli::SessionFrame& f, double t) {
  deixis::TrackingInput in;
  in.has_head = in.has_wrist = in.has_fingertip = true;
  in.head_time_s = in.wrist_time_s = in.fingertip_time_s = t;
  in.head_world = deixis::Pose{f.user.head_position, f.user.head_rotation};
  in.wrist_world = deixis::Pose{f.user.hand_position, f.user.hand_rotation};
  in.fingertip_world = f.user.fingertip_position;
  return in;
}

void BM_RetargeterFrame(benchmark::State& state) {
  deixis::RetargeterConfig c;
  c.user_root_world = deixis::calibrate_root(rows()[0].user.head_position, rows()[0].user.head_rotation);
  deixis::Retargeter r(deixis::default_model(), c);
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& f = rows()[k];
    benchmark::DoNotOptimize(r.step(f.user, f.user_target_world, f.avatar_target_world));
    k = (k + 1) % rows().size();
  }
}
BENCHMARK(BM_RetargeterFrame);

// One network frame per iteration; the session is replayed with increasing
// times so the IK stays warm as in a live session.
void avatar_frames(benchmark::State& state, int samples_per_frame) {
  auto a = deixis::Avatar::create(deixis::default_model(), deixis::AvatarSettings{});
  if (!a) {
    state.SkipWithError(a.status.message().c_str());
    return;
  }
  deixis::AvatarPose pose;
  std::size_t k = 0;
  double t = 0.0;
  const double dt = 1.0 / (30.0 * samples_per_frame);
  for (auto _ : state) {
    for (int s = 0; s < samples_per_frame; ++s) {
      const auto& f = rows()[k];
      benchmark::DoNotOptimize(a.value->step(input(f, t), f.user_target_world, f.avatar_target_world));
      t += dt;
      if (s + 1 == samples_per_frame) k = (k + 1) % rows().size();
    }
    benchmark::DoNotOptimize(a.value->pose_at(t - 0.5 / 30.0, pose));
  }
}
void BM_AvatarFrame30(benchmark::State& state) { avatar_frames(state, 1); }
void BM_AvatarFrame90(benchmark::State& state) { avatar_frames(state, 3); }
BENCHMARK(BM_AvatarFrame30);
BENCHMARK(BM_AvatarFrame90);

// B avatars (sizes and offsets in the session of their own), one network
// frame each per iteration: one step_avatars call (network batched, then
// each IK) against B Avatar::step calls. Items are avatar-frames.
void avatar_group(benchmark::State& state, bool together) {
  const int n = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<deixis::Avatar>> owned;
  std::vector<deixis::Avatar*> avatars;
  for (int j = 0; j < n; ++j) {
    deixis::AvatarSettings s;
    s.avatar_height_m = 1.5f + 0.01f * static_cast<float>(j);
    auto a = deixis::Avatar::create(deixis::default_model(), s);
    if (!a) {
      state.SkipWithError(a.status.message().c_str());
      return;
    }
    avatars.push_back(a.value.get());
    owned.push_back(std::move(a.value));
  }
  std::vector<deixis::TrackingInput> inputs(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3f> user_targets(static_cast<std::size_t>(n)), avatar_targets(static_cast<std::size_t>(n));
  std::vector<deixis::AvatarStatus> statuses(static_cast<std::size_t>(n));
  std::size_t k = 0;
  double t = 0.0;
  for (auto _ : state) {
    for (int j = 0; j < n; ++j) {
      const auto& f = rows()[(k + 37 * static_cast<std::size_t>(j)) % rows().size()];
      inputs[static_cast<std::size_t>(j)] = input(f, t);
      user_targets[static_cast<std::size_t>(j)] = f.user_target_world;
      avatar_targets[static_cast<std::size_t>(j)] = f.avatar_target_world;
    }
    if (together) {
      deixis::step_avatars(avatars.data(), inputs.data(), user_targets.data(), avatar_targets.data(), statuses.data(), n);
    } else {
      for (int j = 0; j < n; ++j) {
        const auto u = static_cast<std::size_t>(j);
        statuses[u] = avatars[u]->step(inputs[u], user_targets[u], avatar_targets[u]);
      }
    }
    benchmark::DoNotOptimize(statuses.data());
    t += 1.0 / 30.0;
    k = (k + 1) % rows().size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * n);
}
void BM_AvatarsTogether(benchmark::State& state) { avatar_group(state, true); }
void BM_AvatarsOneByOne(benchmark::State& state) { avatar_group(state, false); }
BENCHMARK(BM_AvatarsTogether)->Arg(8)->Arg(64);
BENCHMARK(BM_AvatarsOneByOne)->Arg(8)->Arg(64);

void BM_PoseAt(benchmark::State& state) {
  auto a = deixis::Avatar::create(deixis::default_model(), deixis::AvatarSettings{});
  for (std::size_t k = 0; k < 60; ++k)
    a.value->step(input(rows()[k], rows()[k].time), rows()[k].user_target_world, rows()[k].avatar_target_world);
  deixis::AvatarPose pose;
  const double t = a.value->latest_network_time() - 0.4 / 30.0;
  for (auto _ : state) benchmark::DoNotOptimize(a.value->pose_at(t, pose));
}
BENCHMARK(BM_PoseAt);

}  // namespace

BENCHMARK_MAIN();
