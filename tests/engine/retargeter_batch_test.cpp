// RetargeterBatch: each avatar of the batch against a lone Retargeter on the
// same input, avatars joining and leaving between frames, bad input for one
// avatar, and the per-frame path's allocations and locks.
#define EIGEN_RUNTIME_NO_MALLOC 1
#include <catch2/catch.hpp>

#include <pthread.h>

#include <vector>

#include "engine/retargeter_batch.hpp"
#include "support/alloc_counter.hpp"
#include "support/random_model.hpp"
#include "support/synthetic_session.hpp"

using namespace deixis;

namespace {

RootFrame root(float x, float y, float z, float yaw) {
  RootFrame r;
  r.origin_world = Eigen::Vector3f(x, y, z);
  r.yaw = yaw;
  return r;
}

/// Avatar b's configuration: its own rooms, sizes, hand and mode.
RetargeterConfig config_for(int b) {
  RetargeterConfig c;
  const float f = static_cast<float>(b);
  c.user_root_world = root(0.1f * f, 1.55f + 0.01f * f, -0.2f * f, 0.3f * f);
  c.avatar_root_world = root(-1.0f + 0.2f * f, 1.5f, 2.0f, -0.5f * f);
  c.user_scale = 0.9f + 0.03f * static_cast<float>(b % 7);
  c.avatar_scale = 1.05f - 0.02f * static_cast<float>(b % 5);
  c.user_hand = b % 3 == 2 ? Hand::left : Hand::right;
  c.mode = b % 4 == 3 ? ActionMode::touching : ActionMode::automatic;
  return c;
}

/// Avatar b's session: acts shifted per avatar, so targets switch at
/// different frames and some avatars' gates are recomputed while others'
/// are reused.
std::vector<testing::SyntheticFrame> session_for(int b, const RetargeterConfig& c) {
  const double d = 7.0 * b;
  std::vector<testing::DeicticAct> acts = {
      {testing::cylinder_target(-40 + d, 0.4, 1.6), testing::cylinder_target(25 - d, 0.1, 2.0), false},
      {testing::cylinder_target(30 + d, -0.3, 0.5), testing::cylinder_target(-30 + d, -0.5, 0.45), true},
      {testing::cylinder_target(65 - d, -0.4, 1.4), testing::cylinder_target(-60 + d, 0.4, 1.5), false}};
  return testing::synthetic_session(acts, c.user_root_world, c.avatar_root_world, c.user_scale);
}

float max_abs_diff(const NetworkOutput& a, const NetworkOutput& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("each avatar of a batch follows what a lone Retargeter does", "[engine][batch]") {
  const auto model = testing::random_model(41);
  constexpr int kAvatars = 9;  // blocks of the batched kernels and a remainder
  RetargeterBatch batch(model, 16);
  std::vector<Retargeter> alone;
  std::vector<std::vector<testing::SyntheticFrame>> sessions;
  std::vector<RetargeterBatch::AvatarId> ids;
  for (int b = 0; b < kAvatars; ++b) {
    const RetargeterConfig c = config_for(b);
    ids.push_back(batch.add(c));
    REQUIRE(ids.back() != RetargeterBatch::kNoAvatar);
    alone.emplace_back(model, c);
    sessions.push_back(session_for(b, c));
  }
  CHECK(batch.size() == kAvatars);
  std::size_t frames = sessions[0].size();
  for (const auto& s : sessions) frames = std::min(frames, s.size());
  float worst = 0.0f;
  for (std::size_t t = 0; t < frames; ++t) {
    for (int b = 0; b < kAvatars; ++b) {
      const auto& f = sessions[static_cast<std::size_t>(b)][t];
      batch.set_input(ids[static_cast<std::size_t>(b)], f.user, f.user_target_world, f.avatar_target_world);
      REQUIRE(alone[static_cast<std::size_t>(b)].step(f.user, f.user_target_world, f.avatar_target_world) ==
              StepStatus::ok);
    }
    batch.step();
    for (int b = 0; b < kAvatars; ++b) {
      const RetargeterBatch::AvatarId id = ids[static_cast<std::size_t>(b)];
      REQUIRE(batch.status(id) == StepStatus::ok);
      const AvatarEffectors& got = batch.effectors(id);
      const AvatarEffectors& want = alone[static_cast<std::size_t>(b)].effectors();
      const float d = max_abs_diff(got.y, want.y);
      worst = std::max(worst, d);
      INFO("frame " << t << " avatar " << b);
      REQUIRE(d < 1e-4f);
      CHECK(got.action == want.action);
      CHECK((got.fingertip_position_world - want.fingertip_position_world).norm() < 1e-4f);
    }
  }
  WARN("batch against lone Retargeters over " << frames << " frames x " << kAvatars
                                               << " avatars: max |dy| = " << worst);
  // The outputs move (the test is not comparing constants).
  CHECK((batch.effectors(ids[0]).y - NetworkOutput::Zero()).cwiseAbs().maxCoeff() > 1e-3f);
}

TEST_CASE("avatars join and leave between frames; a newcomer starts like a fresh Retargeter", "[engine][batch]") {
  const auto model = testing::random_model(42);
  RetargeterBatch batch(model, 3);
  const RetargeterConfig c0 = config_for(0), c1 = config_for(1), c2 = config_for(2);
  const auto s0 = session_for(0, c0), s1 = session_for(1, c1), s2 = session_for(2, c2);
  const auto a = batch.add(c0), b = batch.add(c1), c = batch.add(c2);
  REQUIRE((a != RetargeterBatch::kNoAvatar && b != RetargeterBatch::kNoAvatar && c != RetargeterBatch::kNoAvatar));
  CHECK(batch.add(c0) == RetargeterBatch::kNoAvatar);  // full
  Retargeter lone_a(model, c0);
  std::optional<Retargeter> lone_new;
  RetargeterBatch::AvatarId newcomer = RetargeterBatch::kNoAvatar;
  for (std::size_t t = 0; t < 200; ++t) {
    if (t == 60) {
      batch.remove(b);
      CHECK(!batch.contains(b));
      CHECK(batch.size() == 2);
    }
    if (t == 100) {  // the freed slot is reused, by an avatar with its own history
      newcomer = batch.add(c1);
      CHECK(newcomer == b);
      lone_new.emplace(model, c1);
    }
    batch.set_input(a, s0[t].user, s0[t].user_target_world, s0[t].avatar_target_world);
    if (batch.contains(b)) batch.set_input(b, s1[t].user, s1[t].user_target_world, s1[t].avatar_target_world);
    if (t % 2 == 0) batch.set_input(c, s2[t].user, s2[t].user_target_world, s2[t].avatar_target_world);  // 15 fps
    batch.step();
    lone_a.step(s0[t].user, s0[t].user_target_world, s0[t].avatar_target_world);
    CHECK(max_abs_diff(batch.effectors(a).y, lone_a.effectors().y) < 1e-4f);
    if (lone_new) {
      lone_new->step(s1[t].user, s1[t].user_target_world, s1[t].avatar_target_world);
      INFO("frame " << t);
      CHECK(max_abs_diff(batch.effectors(newcomer).y, lone_new->effectors().y) < 1e-4f);
    }
  }
  batch.remove(a);
  batch.remove(a);  // twice: harmless
  batch.remove(99);
  CHECK(batch.size() == 2);
}

TEST_CASE("bad input for one avatar leaves the others alone", "[engine][batch]") {
  const auto model = testing::random_model(43);
  RetargeterBatch batch(model, 4);
  const auto a = batch.add(config_for(0)), b = batch.add(config_for(1));
  const auto s0 = session_for(0, config_for(0)), s1 = session_for(1, config_for(1));
  Retargeter lone(model, config_for(0));
  RetargeterConfig bad = config_for(2);
  bad.user_scale = 7.0f;  // no person is that tall
  const auto c = batch.add(bad);
  for (std::size_t t = 0; t < 40; ++t) {
    TrackingSample_world broken = s1[t].user;
    if (t == 20) broken.head_position.x() = std::numeric_limits<float>::quiet_NaN();
    batch.set_input(a, s0[t].user, s0[t].user_target_world, s0[t].avatar_target_world);
    batch.set_input(b, broken, s1[t].user_target_world, s1[t].avatar_target_world);
    batch.set_input(c, s0[t].user, s0[t].user_target_world, s0[t].avatar_target_world);
    const NetworkOutput before = batch.effectors(b).y;
    batch.step();
    lone.step(s0[t].user, s0[t].user_target_world, s0[t].avatar_target_world);
    CHECK(batch.status(a) == StepStatus::ok);
    CHECK(batch.status(c) == StepStatus::rejected_invalid_setup);
    CHECK(max_abs_diff(batch.effectors(a).y, lone.effectors().y) < 1e-4f);
    if (t == 20) {
      CHECK(batch.status(b) == StepStatus::rejected_non_finite);
      CHECK((batch.effectors(b).y.array() == before.array()).all());  // the last output stands
    } else {
      CHECK(batch.status(b) == StepStatus::ok);
    }
    CHECK(batch.effectors(b).y.allFinite());
  }
  CHECK(batch.status(42) == StepStatus::rejected_invalid_setup);
  RetargeterBatch no_model(nullptr, 2);
  CHECK(no_model.add(config_for(0)) == RetargeterBatch::kNoAvatar);
  no_model.step();
}

TEST_CASE("RetargeterBatch::step allocates nothing and locks nothing", "[engine][batch][realtime]") {
  deixis::testing::g_counting = true;
  const auto model = testing::random_model(44);
  constexpr int kAvatars = 6;
  RetargeterBatch batch(model, 8);
  std::vector<std::vector<testing::SyntheticFrame>> sessions;
  for (int b = 0; b < kAvatars; ++b) {
    batch.add(config_for(b));
    sessions.push_back(session_for(b, config_for(b)));
  }
  static_assert(noexcept(batch.step()), "the per-frame call must be noexcept");
  const long a0 = deixis::testing::g_allocations, l0 = deixis::testing::g_locks;
  Eigen::internal::set_is_malloc_allowed(false);
  for (std::size_t t = 0; t < 150; ++t) {
    if (t == 75) batch.remove(2);  // leaving between frames does not allocate either
    for (int b = 0; b < kAvatars; ++b) {
      const auto& f = sessions[static_cast<std::size_t>(b)][t];
      batch.set_input(b, f.user, f.user_target_world, f.avatar_target_world);
    }
    batch.step();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(deixis::testing::g_allocations - a0 == 0);
  CHECK(deixis::testing::g_locks - l0 == 0);
  for (int b = 0; b < kAvatars; ++b)
    if (batch.contains(b)) CHECK(batch.effectors(b).y.allFinite());
}
