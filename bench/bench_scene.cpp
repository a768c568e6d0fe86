// Scene benchmarks (issue 10): one TargetInference::update per frame over a
// synthetic session, in rooms of 8 and of 128 (the limit) objects; and the
// room-change path (set_rooms) and a room file parse. See bench/README.md,
// "## Scene".
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "scene/room_json.hpp"
#include "scene/target_inference.hpp"
#include "tests/support/demo_session_acts.hpp"
#include "tests/support/synthetic_session.hpp"

namespace {

using namespace deixis::scene;

struct Bench {
  Room user, avatar;
  std::vector<deixis::testing::SyntheticFrame> frames;
};

// The demo session's acts; the rooms hold their targets, then objects on a
// ring around the user up to `objects`.
Bench make(int objects) {
  Bench b;
  deixis::RootFrame root;
  root.origin_world = Eigen::Vector3f(0, 1.6f, 0);
  b.user.placement_world = root;
  const auto acts = deixis::testing::demo_session_acts();
  b.frames = deixis::testing::synthetic_session(acts, root, deixis::RootFrame{}, 1.0f);
  for (int i = 0; i < objects; ++i) {
    SceneObject o;
    o.id = "o" + std::to_string(i);
    o.label = "thing";
    const bool act = i < static_cast<int>(acts.size());
    const Eigen::Vector3f p_root =
        act ? acts[static_cast<std::size_t>(i)].user_target_root
            : deixis::testing::cylinder_target(-80.0 + 160.0 * (i % 17) / 16.0, -0.5 + 0.1 * (i % 11), 1.0 + 0.05 * (i % 23));
    o.position_world = root.point_to_world(p_root);
    o.box_world.center = o.position_world;
    o.touchable = act && acts[static_cast<std::size_t>(i)].touching;
    o.pointable = !o.touchable;
    b.user.objects.push_back(o);
    SceneObject a = o;
    a.position_world = a.box_world.center = p_root;
    b.avatar.objects.push_back(a);
  }
  return b;
}

void BM_InferenceUpdate(benchmark::State& state) {
  const Bench b = make(static_cast<int>(state.range(0)));
  auto inference = std::make_unique<TargetInference>();
  if (!inference->configure(InferenceSettings{}, b.user, b.avatar)) state.SkipWithError("configure failed");
  std::size_t k = 0;
  double t = 0.0;
  for (auto _ : state) {
    const auto& f = b.frames[k];
    deixis::Pose head;
    head.position = f.user.head_position;
    head.rotation = f.user.head_rotation;
    benchmark::DoNotOptimize(inference->update(t, head, f.user.fingertip_position));
    t += 1.0 / 30.0;
    if (++k == b.frames.size()) k = 0;
  }
}
BENCHMARK(BM_InferenceUpdate)->Arg(8)->Arg(128);

void BM_SetRooms(benchmark::State& state) {
  const Bench b = make(static_cast<int>(state.range(0)));
  auto inference = std::make_unique<TargetInference>();
  if (!inference->configure(InferenceSettings{}, b.user, b.avatar)) state.SkipWithError("configure failed");
  for (auto _ : state) inference->set_rooms(b.user, b.avatar);
}
BENCHMARK(BM_SetRooms)->Arg(8)->Arg(128);

void BM_ParseRoom(benchmark::State& state) {
  const Bench b = make(static_cast<int>(state.range(0)));
  const std::string text = room_to_json(b.user);
  for (auto _ : state) benchmark::DoNotOptimize(parse_room(text, "bench.json"));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_ParseRoom)->Arg(8)->Arg(128);

}  // namespace

BENCHMARK_MAIN();
