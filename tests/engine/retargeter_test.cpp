// The Retargeter's bookkeeping: window start-up, the autoregressive avatar
// row, target switches, the automatic mode, mirroring, and bad input.
#include <catch2/catch.hpp>

#include <algorithm>

#include "engine/retargeter.hpp"
#include "support/random_model.hpp"
#include "support/synthetic_session.hpp"

using namespace deixis;

namespace {
std::vector<testing::DeicticAct> acts() {
  std::vector<testing::DeicticAct> a(3);
  a[0] = {testing::cylinder_target(-35, 0.5, 1.5), testing::cylinder_target(20, 0.0, 2.0), false};
  a[1] = {testing::cylinder_target(35, -0.3, 0.45), testing::cylinder_target(-35, -0.6, 0.4), true};
  a[2] = {testing::cylinder_target(70, -0.5, 1.5), testing::cylinder_target(-70, 0.5, 1.5), false};
  return a;
}

RootFrame root(float x, float y, float z, float yaw) {
  RootFrame r;
  r.origin_world = Eigen::Vector3f(x, y, z);
  r.yaw = yaw;
  return r;
}
}  // namespace

TEST_CASE("start-up fills both windows; afterwards each output becomes the avatar's next row", "[engine]") {
  const auto model = testing::random_model(21);
  RetargeterConfig c;
  c.user_root_world = root(0.5f, 1.6f, 1.0f, 0.3f);
  c.avatar_root_world = root(-2.0f, 1.5f, 0.0f, -1.0f);
  const auto frames = testing::synthetic_session(acts(), c.user_root_world, c.avatar_root_world, 1.0f);
  Retargeter r(model, c);
  r.step(frames[0].user, frames[0].user_target_world, frames[0].avatar_target_world);
  // The user window holds copies of the first row, the avatar window the
  // avatar's row for the same pose, then the row from its first output.
  for (int t = 1; t < kWindowFrames; ++t) CHECK(r.user_window().col(t) == r.user_window().col(0));
  for (int t = 1; t < kWindowFrames - 1; ++t) CHECK(r.avatar_window().col(t) == r.avatar_window().col(0));
  PoseSample_root pose;
  pose.fingertip = c.user_root_world.point_to_root(frames[0].user.fingertip_position);
  pose.head_forward = c.user_root_world.rotation_to_root(frames[0].user.head_rotation.toRotationMatrix()).col(2);
  const InputRow first_avatar =
      make_input_row(pose, c.avatar_root_world.point_to_root(frames[0].avatar_target_world), 1.0f);
  CHECK((r.avatar_window().col(0) - first_avatar.transpose()).cwiseAbs().maxCoeff() < 1e-5f);

  for (std::size_t k = 1; k < 40; ++k) {
    const InputWindow previous_avatar = r.avatar_window();
    const InputWindow previous_user = r.user_window();
    r.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
    const AvatarEffectors& e = r.effectors();
    // The windows slide by one frame.
    CHECK(r.user_window().leftCols<kWindowFrames - 1>() == previous_user.rightCols<kWindowFrames - 1>());
    CHECK(r.avatar_window().leftCols<kWindowFrames - 1>() == previous_avatar.rightCols<kWindowFrames - 1>());
    // The network ran on the windows as they were before the new avatar row.
    InputWindow avatar_in = previous_avatar;
    NetworkOutput y;
    ForwardScratch s;
    forward_window(*model, r.user_window(), avatar_in, y, s);
    if (e.action == DeicticAction::pointing) apply_pointing_scale(y, 1.0f);
    CHECK((y - e.y).cwiseAbs().maxCoeff() < 1e-6f);
    const InputRow expected_row = avatar_row_from_output(
        e.y, c.avatar_root_world.point_to_root(e.avatar_target_world), network_scale(e.action, 1.0f));
    CHECK((r.avatar_window().col(kWindowFrames - 1) - expected_row.transpose()).cwiseAbs().maxCoeff() < 1e-6f);
    // World outputs are the root-frame ones placed by the avatar's root.
    CHECK(e.fingertip_position_world.isApprox(c.avatar_root_world.point_to_world(fingertip_root(e.y)), 1e-5f));
    CHECK((e.head_rotation_world.toRotationMatrix() -
           c.avatar_root_world.rotation_to_world(head_rotation_root(e.y)))
              .cwiseAbs()
              .maxCoeff() < 1e-5f);
  }
}

TEST_CASE("through switches, glides and a moving target, each step equals the network run afresh on its windows",
          "[engine]") {
  // The Retargeter keeps the gates, and after a switch the gating GRU's
  // states of the frames before the first changed target feature, instead
  // of recomputing them (GateArgs::first). Reference: forward_window on the
  // same windows, gating every frame from a zero state.
  const auto model = testing::random_model(23);
  RetargeterConfig c;
  c.user_root_world = root(0.5f, 1.6f, 1.0f, 0.3f);
  c.avatar_root_world = root(-2.0f, 1.5f, 0.0f, -1.0f);
  c.target_transition.transition_frames = 7;
  auto frames = testing::synthetic_session(acts(), c.user_root_world, c.avatar_root_world, 1.0f);
  // A stretch where the user's target drifts every frame (each frame a new
  // first changed frame, the last).
  for (std::size_t k = 60; k < 75 && k < frames.size(); ++k)
    frames[k].user_target_world += Eigen::Vector3f(0.002f * static_cast<float>(k - 59), 0, 0);
  Retargeter r(model, c);
  float worst = 0.0f;
  int switches = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const InputWindow avatar_in = r.avatar_window();
    const auto before = r.user_window().middleRows<kTargetInputs>(kTargetFeatureOffset).eval();
    REQUIRE(r.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world) == StepStatus::ok);
    if (k == 0) continue;
    if (r.user_window().middleRows<kTargetInputs>(kTargetFeatureOffset).col(kWindowFrames - 1) !=
        before.col(kWindowFrames - 1))
      ++switches;
    NetworkOutput y;
    ForwardScratch s;
    forward_window(*model, r.user_window(), avatar_in, y, s);
    if (r.effectors().action == DeicticAction::pointing) apply_pointing_scale(y, 1.0f);
    worst = std::max(worst, (y - r.effectors().y).cwiseAbs().maxCoeff());
  }
  CHECK(switches > 20);  // the session does exercise partial gating runs
  CHECK(worst < 1e-6f);
}

TEST_CASE("pointing scales the output positions by the avatar's scale; touching feeds the scale", "[engine]") {
  const auto model = testing::random_model(22);
  RetargeterConfig c;
  c.user_scale = 0.95f;
  c.avatar_scale = 1.1f;
  c.mode = ActionMode::pointing;
  const auto frames = testing::synthetic_session(acts(), c.user_root_world, c.avatar_root_world, 0.95f);
  Retargeter pointing(model, c);
  c.mode = ActionMode::touching;
  Retargeter touching(model, c);
  InputWindow user_before, avatar_before;
  for (std::size_t k = 0; k < 30; ++k) {
    user_before = pointing.user_window();
    avatar_before = pointing.avatar_window();
    pointing.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
    touching.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
  }
  CHECK(pointing.effectors().action == DeicticAction::pointing);
  CHECK(pointing.user_window()(kScaleOffset, kWindowFrames - 1) == 1.0f);
  CHECK(pointing.avatar_window()(kScaleOffset, kWindowFrames - 1) == 1.0f);
  CHECK(touching.user_window()(kScaleOffset, kWindowFrames - 1) == 0.95f);
  CHECK(touching.avatar_window()(kScaleOffset, kWindowFrames - 1) == 1.1f);
  // Pointing: the network's scale-1 output with positions times 1.1, 6D untouched.
  NetworkOutput y;
  ForwardScratch s;
  InputWindow user_now = user_before;
  for (int t = 0; t + 1 < kWindowFrames; ++t) user_now.col(t) = user_now.col(t + 1);
  user_now.col(kWindowFrames - 1) = pointing.user_window().col(kWindowFrames - 1);
  forward_window(*model, user_now, avatar_before, y, s);
  const NetworkOutput& got = pointing.effectors().y;
  CHECK((got.segment<6>(0) - y.segment<6>(0)).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK((got.segment<3>(6) - 1.1f * y.segment<3>(6)).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK((got.segment<6>(9) - y.segment<6>(9)).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK((got.segment<6>(15) - 1.1f * y.segment<6>(15)).cwiseAbs().maxCoeff() < 1e-6f);
}

TEST_CASE("automatic mode touches within 0.8 m x scale of the user's root", "[engine]") {
  const auto model = testing::random_model(23);
  RetargeterConfig c;
  c.user_root_world = root(0, 1.6f, 0, 0);
  Retargeter r(model, c);
  TrackingSample_world s;
  s.head_position = Eigen::Vector3f(0, 1.6f, 0);
  s.fingertip_position = Eigen::Vector3f(0.2f, 0.9f, 0.1f);
  r.step(s, Eigen::Vector3f(0, 1.6f, 0.7f), Eigen::Vector3f(0, 0, 1));
  CHECK(r.effectors().action == DeicticAction::touching);
  r.reset();
  r.step(s, Eigen::Vector3f(0, 1.6f, 0.9f), Eigen::Vector3f(0, 0, 1));
  CHECK(r.effectors().action == DeicticAction::pointing);
  c.user_scale = 1.2f;  // 0.96 m of reach
  Retargeter tall(model, c);
  tall.step(s, Eigen::Vector3f(0, 1.6f, 0.9f), Eigen::Vector3f(0, 0, 1));
  CHECK(tall.effectors().action == DeicticAction::touching);
}

TEST_CASE("a target switch glides linearly for user and avatar alike", "[engine]") {
  TargetTransitionSettings settings;
  settings.transition_frames = 10;
  TargetTransition tr(settings);
  const Eigen::Vector3f u0(0, 0, 1), u1(1, 0, 1), a0(0, 1, 2), a1(0, 2, 2);
  tr.update(u0, a0);
  CHECK(tr.user() == u0);
  for (int k = 1; k <= 10; ++k) {
    tr.update(u1, a1);
    CHECK(tr.user().isApprox(u0 + (k / 10.0f) * (u1 - u0)));
    CHECK(tr.avatar().isApprox(a0 + (k / 10.0f) * (a1 - a0)));
  }
  CHECK_FALSE(tr.in_transition());
  tr.update(u1, a1);
  CHECK(tr.user() == u1);
  // A slowly moving target is followed as is.
  tr.update(u1 + Eigen::Vector3f(0.01f, 0, 0), a1);
  CHECK(tr.user().isApprox(u1 + Eigen::Vector3f(0.01f, 0, 0)));

  // A fast but steady move (a session that interpolates its own transition,
  // 9 cm per frame) is followed as is after its first frame, with no lag.
  TargetTransition ramp(settings);
  const Eigen::Vector3f step(0.09f, 0, 0);
  ramp.update(u0, a0);
  ramp.update(u0, a0);
  for (int k = 1; k <= 20; ++k) ramp.update(u0 + float(k) * step, a0);
  CHECK_FALSE(ramp.in_transition());
  CHECK(ramp.user().isApprox(u0 + 20.0f * step));
  // ... and a jump after it still glides.
  ramp.update(u1 + Eigen::Vector3f(0, 1, 0), a0);
  CHECK(ramp.in_transition());
}

TEST_CASE("a left-handed user through the right-handed model: the mirrored take gives the mirrored answer",
          "[engine]") {
  const auto model = testing::random_model(24, Hand::right);
  RetargeterConfig right_cfg;
  right_cfg.user_root_world = root(0.3f, 1.7f, -0.4f, 0.6f);
  right_cfg.avatar_root_world = root(1.0f, 1.5f, 2.0f, -0.8f);
  RetargeterConfig left_cfg = right_cfg;
  left_cfg.user_hand = Hand::left;
  const auto frames = testing::synthetic_session(acts(), right_cfg.user_root_world, right_cfg.avatar_root_world, 1.0f);
  Retargeter right(model, right_cfg), left(model, left_cfg);
  CHECK_FALSE(right.mirrored());
  CHECK(left.mirrored());
  // Mirror a point or rotation of a room about its person's sagittal plane.
  const auto mirror_point = [](const RootFrame& r, const Eigen::Vector3f& p) {
    return r.point_to_world(mirror_sagittal(r.point_to_root(p)));
  };
  const auto mirror_rot = [](const RootFrame& r, const Eigen::Quaternionf& q) {
    return Eigen::Quaternionf(r.rotation_to_world(mirror_sagittal(r.rotation_to_root(q.toRotationMatrix()))));
  };
  const RootFrame& ur = right_cfg.user_root_world;
  const RootFrame& ar = right_cfg.avatar_root_world;
  float worst = 0.0f;
  for (const auto& f : frames) {
    TrackingSample_world m = f.user;
    m.head_position = mirror_point(ur, f.user.head_position);
    m.head_rotation = mirror_rot(ur, f.user.head_rotation);
    m.hand_position = mirror_point(ur, f.user.hand_position);
    m.hand_rotation = mirror_rot(ur, f.user.hand_rotation);
    m.fingertip_position = mirror_point(ur, f.user.fingertip_position);
    right.step(f.user, f.user_target_world, f.avatar_target_world);
    left.step(m, mirror_point(ur, f.user_target_world), mirror_point(ar, f.avatar_target_world));
    const AvatarEffectors& a = right.effectors();
    const AvatarEffectors& b = left.effectors();
    worst = std::max(worst, (mirror_point(ar, a.fingertip_position_world) - b.fingertip_position_world).norm());
    worst = std::max(worst, (mirror_point(ar, a.head_position_world) - b.head_position_world).norm());
    worst = std::max(worst, (mirror_point(ar, a.hand_position_world) - b.hand_position_world).norm());
    worst = std::max(worst, (mirror_rot(ar, a.hand_rotation_world).toRotationMatrix() -
                             b.hand_rotation_world.toRotationMatrix()).cwiseAbs().maxCoeff());
    CHECK(a.action == b.action);
  }
  CHECK(worst < 1e-4f);
}

TEST_CASE("non-finite input is refused and leaves the state untouched", "[engine]") {
  const auto model = testing::random_model(25);
  Retargeter r(model, RetargeterConfig{});
  const auto frames = testing::synthetic_session(acts(), RootFrame{}, RootFrame{}, 1.0f);
  for (std::size_t k = 0; k < 25; ++k) r.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
  const AvatarEffectors before = r.effectors();
  const InputWindow before_avatar = r.avatar_window();
  TrackingSample_world bad = frames[25].user;
  bad.fingertip_position.x() = std::numeric_limits<float>::quiet_NaN();
  CHECK(r.step(bad, frames[25].user_target_world, frames[25].avatar_target_world) == StepStatus::rejected_non_finite);
  CHECK(r.step(frames[25].user, Eigen::Vector3f(0, std::numeric_limits<float>::infinity(), 0),
               frames[25].avatar_target_world) == StepStatus::rejected_non_finite);
  CHECK((r.effectors().y.array() == before.y.array()).all());
  CHECK(r.avatar_window() == before_avatar);
  CHECK(r.step(frames[25].user, frames[25].user_target_world, frames[25].avatar_target_world) == StepStatus::ok);
  CHECK(r.effectors().y.allFinite());
}

TEST_CASE("a missing model or an impossible config makes step() refuse instead of crashing", "[engine]") {
  TrackingSample_world s;
  Retargeter no_model(nullptr, RetargeterConfig{});
  CHECK_FALSE(no_model.ready());
  CHECK(no_model.step(s, Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, 1)) == StepStatus::rejected_invalid_setup);
  RetargeterConfig c;
  const char* why = nullptr;
  CHECK(c.validate(&why));
  c.user_scale = 0.0f;
  CHECK_FALSE(c.validate(&why));
  CHECK(std::string(why).find("user_scale") != std::string::npos);
  Retargeter zero_scale(testing::random_model(26), c);
  CHECK(zero_scale.step(s, Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, 1)) == StepStatus::rejected_invalid_setup);
  c = RetargeterConfig{};
  c.avatar_root_world.yaw = std::numeric_limits<float>::quiet_NaN();
  CHECK_FALSE(c.validate(&why));
  c = RetargeterConfig{};
  c.target_transition.transition_frames = -1;
  CHECK_FALSE(c.validate(&why));
}
