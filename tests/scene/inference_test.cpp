// TargetInference on synthetic deictic motions (tests/support/synthetic_session.hpp):
// the right object and action at every completion state, no switch while
// idle, a defined state before the first motion and after room changes, bad
// input ignored, and a per-frame path that allocates nothing.
#define EIGEN_RUNTIME_NO_MALLOC 1
#include <catch2/catch.hpp>

#include <memory>
#include <tuple>

#include "scene/target_inference.hpp"
#include "support/alloc_counter.hpp"
#include "scene/room_json.hpp"
#include "support/demo_session_acts.hpp"
#include "support/synthetic_session.hpp"

using namespace deixis;
using namespace deixis::scene;
using Eigen::Vector3f;

namespace {

SceneObject object(const std::string& id, Vector3f p, bool touchable, float half = 0.05f) {
  SceneObject o;
  o.id = id;
  o.label = id;
  o.position_world = p;
  o.box_world.center = p;
  o.box_world.half_extents = Vector3f::Constant(half);
  o.pointable = !touchable;
  o.touchable = touchable;
  return o;
}

struct Setup {
  RootFrame user_root, avatar_root;
  std::vector<testing::DeicticAct> acts;
  Room user_room, avatar_room;
  std::vector<testing::SyntheticFrame> frames;
};

// Five acts of the demo session, each target an object, plus a distractor
// 15 deg beside each (seen from the head); the avatar's room holds the
// counterparts at the acts' avatar targets.
Setup make_setup() {
  Setup s;
  s.user_root.origin_world = Vector3f(0.5f, 1.6f, -1.0f);
  s.user_root.yaw = 0.35f;
  s.avatar_root.origin_world = Vector3f(-2.0f, 1.6f, 3.0f);
  s.avatar_root.yaw = -0.7f;
  s.acts = {{testing::cylinder_target(-35, 0.0, 1.5), testing::cylinder_target(30, 0.3, 2.5), false},
            {testing::cylinder_target(35, 0.5, 1.5), testing::cylinder_target(-50, 0.0, 1.8), false},
            {testing::cylinder_target(0, -0.5, 1.5), testing::cylinder_target(60, -0.4, 1.5), false},
            {testing::cylinder_target(35, -0.3, 0.45), testing::cylinder_target(-20, -0.6, 0.4), true},
            {testing::cylinder_target(-35, -0.6, 0.4), testing::cylinder_target(35, 0.0, 0.45), true}};
  s.user_room.placement_world = s.user_root;
  s.avatar_room.placement_world = s.avatar_root;
  for (std::size_t i = 0; i < s.acts.size(); ++i) {
    const auto& a = s.acts[i];
    const std::string id = "target-" + std::to_string(i);
    const bool touch = a.touching;
    s.user_room.objects.push_back(object(id, s.user_root.point_to_world(a.user_target_root), touch, touch ? 0.02f : 0.08f));
    s.avatar_room.objects.push_back(object(id, s.avatar_root.point_to_world(a.avatar_target_root), touch, touch ? 0.02f : 0.08f));
    // A distractor turned 15 deg about the vertical through the head.
    const Vector3f beside = Eigen::AngleAxisf(0.26f, Vector3f::UnitY()) * a.user_target_root;
    s.user_room.objects.push_back(object("near-" + std::to_string(i), s.user_root.point_to_world(beside), touch, 0.02f));
  }
  s.frames = testing::synthetic_session(s.acts, s.user_root, s.avatar_root, 1.0f);
  return s;
}

Pose head_of(const testing::SyntheticFrame& f) {
  Pose p;
  p.position = f.user.head_position;
  p.rotation = f.user.head_rotation;
  return p;
}

}  // namespace

TEST_CASE("the inferred target is the true object at every completion state", "[scene][inference]") {
  const Setup s = make_setup();
  auto inference = std::make_unique<TargetInference>();
  REQUIRE(inference->configure(InferenceSettings{}, s.user_room, s.avatar_room));
  const InferredTarget& first = inference->update(s.frames[0].time, head_of(s.frames[0]), s.frames[0].user.fingertip_position);
  // Before any motion: no target; the neutral targets 1.5 m ahead of each root.
  CHECK_FALSE(first.has_target);
  CHECK(first.phase == MotionPhase::idle);
  CHECK(first.user_target_world.isApprox(s.user_root.point_to_world(Vector3f(0, 0, 1.5f))));
  CHECK(first.avatar_target_world.isApprox(s.avatar_root.point_to_world(Vector3f(0, 0, 1.5f))));

  int completions = 0, switches = 0;
  std::size_t act = 0;
  double act_start = 0.0;
  for (std::size_t k = 1; k < s.frames.size(); ++k) {
    const auto& f = s.frames[k];
    const InferredTarget& r = inference->update(f.time, head_of(f), f.user.fingertip_position);
    switches += r.switched;
    // Which act: the target columns change at each act's first frame.
    if ((f.user_target_world - s.frames[k - 1].user_target_world).norm() > 1e-4f) {
      ++act;
      act_start = f.time;
    }
    if (f.time - act_start < 0.45) CHECK_FALSE(r.switched);  // the 0.5 s idle before each reach
    if (!f.completion_state) continue;
    ++completions;
    const std::string want = "target-" + std::to_string(act);
    INFO("act " << act << " at t=" << f.time);
    CHECK(std::string(r.user_object_id) == want);
    CHECK(std::string(r.avatar_object_id) == want);
    CHECK(r.match == MatchKind::by_id);
    CHECK(r.action == (s.acts[act].touching ? DeicticAction::touching : DeicticAction::pointing));
    CHECK(r.confidence > 0.5f);
    const SceneObject& u = s.user_room.objects[static_cast<std::size_t>(r.user_object)];
    const SceneObject& a = s.avatar_room.objects[static_cast<std::size_t>(r.avatar_object)];
    if (s.acts[act].touching) {
      // In contact: the touch point is where the fingertip meets the box, and the
      // avatar's is the same place on its object.
      CHECK((r.user_target_world - f.user.fingertip_position).norm() < 0.002f);
      CHECK(r.avatar_target_world.isApprox(map_box_point(u, a, r.user_target_world), 1e-5f));
    } else {
      CHECK(r.user_target_world == u.position_world);
      CHECK(r.avatar_target_world == a.position_world);
      CHECK(distance_to_box(u.box_world, r.point_on_object_world) < 1e-4f);  // the ray's entry on the box
    }
  }
  CHECK(completions == 5);
  CHECK(switches >= 5);
  CHECK(switches <= 10);  // at most one provisional choice, corrected, per motion
}

TEST_CASE("idle glances at other objects never switch; the last target is kept", "[scene][inference]") {
  Setup s = make_setup();
  TargetInference inference;
  REQUIRE(inference.configure(InferenceSettings{}, s.user_room, s.avatar_room));
  for (const auto& f : s.frames) inference.update(f.time, head_of(f), f.user.fingertip_position);
  REQUIRE(std::string(inference.last().user_object_id) == "target-4");  // the session ends at rest
  const Vector3f kept = inference.last().user_target_world;
  // The hand at rest, the head looking at each object in turn for 20 s.
  const Vector3f rest_tip = s.user_root.point_to_world(Vector3f(0.22f, -0.78f, 0.08f));
  double t = s.frames.back().time;
  int switches = 0;
  for (int step = 0; step < 600; ++step) {
    t += 1.0 / 30.0;
    const SceneObject& look = s.user_room.objects[static_cast<std::size_t>(step / 60) % s.user_room.objects.size()];
    const Vector3f dir = s.user_root.rotation_world().transpose() * (look.position_world - s.user_root.origin_world);
    Pose head;
    head.position = s.user_root.origin_world;
    head.rotation = Eigen::Quaternionf(s.user_root.rotation_to_world(testing::look_rotation(dir)));
    const InferredTarget& r = inference.update(t, head, rest_tip + Vector3f(0.0005f * std::sin(step), 0, 0));
    switches += r.switched;
    CHECK(r.phase == MotionPhase::idle);
  }
  CHECK(switches == 0);
  CHECK(inference.last().user_target_world == kept);
}

TEST_CASE("room changes: a moved target is followed, a removed one held, others keep their ids", "[scene][inference]") {
  Setup s = make_setup();
  TargetInference inference;
  REQUIRE(inference.configure(InferenceSettings{}, s.user_room, s.avatar_room));
  std::size_t k = 0;
  for (; k < s.frames.size() && !s.frames[k].completion_state; ++k)
    inference.update(s.frames[k].time, head_of(s.frames[k]), s.frames[k].user.fingertip_position);
  REQUIRE(std::string(inference.last().user_object_id) == "target-0");
  const auto& f = s.frames[k - 1];  // the last frame given
  // The avatar's counterpart moves 20 cm up.
  const Vector3f moved = s.avatar_room.objects[0].position_world + Vector3f(0, 0.2f, 0);
  REQUIRE(move_object(s.avatar_room, "target-0", moved, s.avatar_room.objects[0].box_world.rotation));
  inference.set_rooms(s.user_room, s.avatar_room);
  const InferredTarget& r1 = inference.update(f.time, head_of(f), f.user.fingertip_position);  // same time: ignored
  CHECK(r1.avatar_target_world != moved);
  const InferredTarget& r2 = inference.update(f.time + 1.0 / 30.0, head_of(f), f.user.fingertip_position);
  CHECK(std::string(r2.user_object_id) == "target-0");
  CHECK(r2.avatar_target_world == moved);
  // A new object before it shifts indices; the target keeps its id.
  SceneObject chair = s.user_room.objects[2];
  chair.id = "chair";
  s.user_room.objects.insert(s.user_room.objects.begin(), chair);
  inference.set_rooms(s.user_room, s.avatar_room);
  const InferredTarget& r3 = inference.update(f.time + 2.0 / 30.0, head_of(f), f.user.fingertip_position);
  CHECK(std::string(r3.user_object_id) == "target-0");
  CHECK(r3.user_object == 1);
  // Its counterpart leaves the avatar's room: the avatar's target is the same place relative to its body.
  REQUIRE(remove_object(s.avatar_room, "target-0"));
  inference.set_rooms(s.user_room, s.avatar_room);
  const InferredTarget& r4 = inference.update(f.time + 3.0 / 30.0, head_of(f), f.user.fingertip_position);
  CHECK(r4.match == MatchKind::none);
  CHECK(r4.avatar_object == -1);
  CHECK(r4.avatar_target_world.isApprox(same_place_for_avatar(s.user_root, s.avatar_root, r4.user_target_world)));
  // The target itself is removed from the user's room: its last point is held.
  const Vector3f held = r4.user_target_world;
  REQUIRE(remove_object(s.user_room, "target-0"));
  inference.set_rooms(s.user_room, s.avatar_room);
  CHECK(inference.last().user_object == -1);
  const InferredTarget& r5 = inference.update(f.time + 4.0 / 30.0, head_of(f), f.user.fingertip_position);
  CHECK(r5.user_target_world == held);
  CHECK(std::string(r5.user_object_id).empty());
}

TEST_CASE("bad input is ignored; bad settings are refused", "[scene][inference]") {
  const Setup s = make_setup();
  TargetInference inference;
  CHECK_FALSE(inference.update(0.0, Pose{}, Vector3f::Zero()).has_target);  // not configured: the neutral result
  InferenceSettings bad;
  bad.ray_sigma_deg = 0.0f;
  CHECK(inference.configure(bad, s.user_room, s.avatar_room).message().find("ray_sigma_deg") != std::string::npos);
  bad = InferenceSettings{};
  bad.switch_probability = std::nanf("");
  CHECK_FALSE(inference.configure(bad, s.user_room, s.avatar_room));
  bad = InferenceSettings{};
  bad.eye_separation_m = 0.5f;
  CHECK_FALSE(inference.configure(bad, s.user_room, s.avatar_room));
  REQUIRE(inference.configure(InferenceSettings{}, s.user_room, s.avatar_room));
  const auto& f = s.frames[10];
  inference.update(f.time, head_of(f), f.user.fingertip_position);
  const InferredTarget before = inference.last();
  Pose nan_head = head_of(f);
  nan_head.position.x() = std::nanf("");
  CHECK(inference.update(f.time + 0.1, nan_head, f.user.fingertip_position).phase == before.phase);
  CHECK(inference.update(f.time + 0.1, head_of(f), Vector3f(0, std::numeric_limits<float>::infinity(), 0)).user_target_world ==
        before.user_target_world);
  CHECK(inference.update(std::nan(""), head_of(f), f.user.fingertip_position).user_target_world == before.user_target_world);
  CHECK(inference.update(f.time - 1.0, head_of(f), f.user.fingertip_position).user_target_world == before.user_target_world);
}

TEST_CASE("the per-frame inference and room updates allocate nothing, lock nothing, throw nothing", "[scene][inference][realtime]") {
  const Setup s = make_setup();
  auto inference = std::make_unique<TargetInference>();
  REQUIRE(inference->configure(InferenceSettings{}, s.user_room, s.avatar_room));
  const Pose some_head;
  const Vector3f some_tip = Vector3f::Zero();
  static_assert(noexcept(inference->update(0.0, some_head, some_tip)), "update must be noexcept");
  static_assert(noexcept(inference->set_rooms(s.user_room, s.avatar_room)), "set_rooms must be noexcept");
  deixis::testing::g_counting = true;
  // The counter sees an allocation (the test can fail).
  const long a_check = deixis::testing::g_allocations;
  void* volatile p = ::operator new(16);
  ::operator delete(p);
  CHECK(deixis::testing::g_allocations - a_check == 1);
  const long a0 = deixis::testing::g_allocations, l0 = deixis::testing::g_locks;
  int targets = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  for (const auto& f : s.frames) targets += inference->update(f.time, head_of(f), f.user.fingertip_position).has_target;
  inference->set_rooms(s.user_room, s.avatar_room);
  Eigen::internal::set_is_malloc_allowed(true);
  const long allocations = deixis::testing::g_allocations - a0, locks = deixis::testing::g_locks - l0;
  deixis::testing::g_counting = false;
  CHECK(allocations == 0);
  CHECK(locks == 0);
  CHECK(targets > 0);
}

TEST_CASE("the example rooms give the demo session's own targets at its completion states", "[scene][inference][examples]") {
  const auto user_room = load_room(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-user-room.json");
  const auto avatar_room = load_room(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-avatar-room.json");
  REQUIRE(user_room.status.message() == "");
  REQUIRE(avatar_room.status.message() == "");
  // The session of examples/demo-session.csv, as make_demo_session writes it.
  RootFrame user_root;
  user_root.origin_world = Vector3f(0.0f, 1.6f, 0.0f);
  const auto frames = testing::synthetic_session(testing::demo_session_acts(), user_root, RootFrame{}, 1.0f);
  TargetInference inference;
  REQUIRE(inference.configure(InferenceSettings{}, user_room.value, avatar_room.value));
  int completions = 0;
  for (const auto& f : frames) {
    const InferredTarget& r = inference.update(f.time, head_of(f), f.user.fingertip_position);
    if (!f.completion_state) continue;
    ++completions;
    INFO("t=" << f.time << " inferred " << r.user_object_id);
    CHECK((r.user_target_world - f.user_target_world).norm() < 0.002f);
    CHECK((r.avatar_target_world - f.avatar_target_world).norm() < 0.002f);
    CHECK(r.match == (std::string(r.user_object_id) == "lamp" ? MatchKind::by_label : MatchKind::by_id));
  }
  CHECK(completions == 5);
}

// A hand rising straight to the lower of two touchables 6 cm apart (5.2 deg
// seen from the eyes), the head turned towards their midpoint: over the
// reach's last part a fixed 0.15 s lookahead puts the fingertip past its
// end, towards the upper one; lookahead_stops keeps the extrapolation at the
// deceleration's stop (InferenceSettings), so the upper one is less likely.
// (On this clean straight reach the heading cue keeps the lower one chosen
// either way; in the generated sessions' curved, noisy reaches the fixed
// lookahead did flip some touches to the neighbour: scene/README.md.)
TEST_CASE("a decelerating reach is extrapolated no further than its end", "[scene][inference]") {
  Room user_room, avatar_room;
  const Vector3f lower(0.15f, -0.35f, 0.38f), upper(0.15f, -0.29f, 0.38f);
  user_room.objects = {object("lower", lower, true, 0.015f), object("upper", upper, true, 0.015f)};
  avatar_room.objects = user_room.objects;
  const Vector3f rest(0.2f, -0.75f, 0.05f);
  // The head turned 70 % / 60 % towards the midpoint of the two: no help.
  const Vector3f mid = 0.5f * (lower + upper);
  const float yaw = 0.7f * std::atan2(mid.x(), mid.z());
  const float pitch = 0.6f * std::atan2(mid.y(), std::hypot(mid.x(), mid.z()));
  Pose head;
  head.rotation = Eigen::Quaternionf(testing::look_rotation(
      Vector3f(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw))));
  const auto run = [&](bool stops) {
    InferenceSettings settings;
    settings.dominant_eye = Eye::center;
    settings.lookahead_stops = stops;
    TargetInference inference;
    REQUIRE(inference.configure(settings, user_room, avatar_room));
    const double fps = 30.0, idle = 0.5, reach = 0.8;
    int upper_frames_late = 0;
    float upper_p = 0.0f;
    std::string at_end;
    for (int k = 0; k < int((idle + reach + 0.5) * fps); ++k) {
      const double t = k / fps;
      const float u = float(testing::minimum_jerk((t - idle) / reach));
      const InferredTarget& r = inference.update(t, head, rest + u * (lower - rest));
      const double tau = (t - idle) / reach;
      if (tau >= 0.6 && tau <= 1.0 && std::string(r.user_object_id) == "upper") ++upper_frames_late;
      if (tau >= 0.8 && tau <= 1.0) upper_p = std::max(upper_p, inference.probability(1));
      if (tau <= 1.0) at_end = r.user_object_id;
    }
    return std::make_tuple(upper_frames_late, at_end, upper_p);
  };
  const auto with_stop = run(true), fixed = run(false);
  INFO("upper held over the last 40 % of the reach " << std::get<0>(with_stop) << " frames, its probability over the last 20 % up to "
                                                      << std::get<2>(with_stop) << " with the stop; " << std::get<0>(fixed)
                                                      << " frames, up to " << std::get<2>(fixed) << " with the fixed lookahead");
  CHECK(std::get<1>(with_stop) == "lower");
  CHECK(std::get<0>(with_stop) == 0);
  CHECK(std::get<2>(with_stop) < std::get<2>(fixed) - 0.05f);  // measured 0.32 and 0.43
}
