// The Avatar pipeline against the engine and IK called by hand, against
// itself at other input rates and conventions, and under hostile input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "cli/session_csv.hpp"
#include "engine/retargeter.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/solver.hpp"
#include "pipeline/avatar.hpp"
#include "pipeline/convention_map.hpp"
#include "pipeline/network_frame.hpp"
#include "pipeline/tracking_frame_input.hpp"
#include "support/alloc_counter.hpp"
#include "weights/default_model.hpp"

using namespace deixis;

namespace {

const std::vector<cli::SessionFrame>& demo_session() {
  static const std::vector<cli::SessionFrame> frames = [] {
    std::vector<cli::SessionFrame> f;
    std::string error;
    if (!cli::read_session_csv(DEIXIS_DEMO_SESSION, f, error)) FAIL(error);
    return f;
  }();
  return frames;
}

std::unique_ptr<Avatar> make_avatar(const AvatarSettings& s) {
  auto r = Avatar::create(default_model(), s);
  INFO(r.status.message());
  REQUIRE(r);
  return std::move(r.value);
}

TrackingInput row_input(const cli::SessionFrame& f, double t) {
  TrackingInput in;
  in.has_head = in.has_wrist = in.has_fingertip = true;
  in.head_time_s = in.wrist_time_s = in.fingertip_time_s = t;
  in.head_world = Pose{f.user.head_position, f.user.head_rotation};
  in.wrist_world = Pose{f.user.hand_position, f.user.hand_rotation};
  in.fingertip_world = f.user.fingertip_position;
  return in;
}

// The demo session as a smooth motion of time: Catmull-Rom through its
// 30 fps rows (positions, and quaternion components kept in one hemisphere
// and normalised), so that it can be sampled at any rate and passes through
// every row exactly at the rows' times.
struct SmoothSession {
  const std::vector<cli::SessionFrame>& rows;
  double dt = 1.0 / 30.0;

  template <typename Get>
  Eigen::Vector4f spline(double t, Get get) const {
    const int n = static_cast<int>(rows.size());
    const double u = std::clamp(t / dt, 0.0, double(n - 1));
    const int i = std::min(static_cast<int>(u), n - 2);
    const float s = static_cast<float>(u - i);
    const auto at = [&](int k) { return get(rows[static_cast<std::size_t>(std::clamp(k, 0, n - 1))]); };
    const Eigen::Vector4f p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    if (s == 0.0f) return p1;
    return 0.5f * ((2.0f * p1) + (-p0 + p2) * s + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * s * s +
                   (-p0 + 3.0f * p1 - 3.0f * p2 + p3) * s * s * s);
  }
  static Eigen::Vector4f q4(const Eigen::Quaternionf& q) {
    Eigen::Vector4f v = q.coeffs();
    return v.w() < 0.0f ? Eigen::Vector4f(-v) : v;  // one hemisphere (the session's rotations stay near upright)
  }
  static Eigen::Vector4f p4(const Eigen::Vector3f& p) { return Eigen::Vector4f(p.x(), p.y(), p.z(), 0.0f); }
  Pose head(double t) const {
    return {spline(t, [](const cli::SessionFrame& f) { return p4(f.user.head_position); }).head<3>(),
            Eigen::Quaternionf(spline(t, [](const cli::SessionFrame& f) { return q4(f.user.head_rotation); })).normalized()};
  }
  Pose wrist(double t) const {
    return {spline(t, [](const cli::SessionFrame& f) { return p4(f.user.hand_position); }).head<3>(),
            Eigen::Quaternionf(spline(t, [](const cli::SessionFrame& f) { return q4(f.user.hand_rotation); })).normalized()};
  }
  Eigen::Vector3f tip(double t) const {
    return spline(t, [](const cli::SessionFrame& f) { return p4(f.user.fingertip_position); }).head<3>();
  }
  const cli::SessionFrame& row_at(double t) const {
    const int n = static_cast<int>(rows.size());
    return rows[static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor(t / dt + 1e-6)), 0, n - 1))];
  }
};

// The fingertip, wrist and head of every network frame of a run.
struct Run {
  std::vector<Eigen::Vector3f> tip, wrist, head;
  std::vector<double> time;
};

void record(const Avatar& a, Run& run, std::uint64_t& serial) {
  const NetworkFrame& f = a.latest_frame();
  if (f.serial == serial) return;
  serial = f.serial;
  run.tip.push_back(f.effectors.fingertip_position_world);
  run.wrist.push_back(f.effectors.hand_position_world);
  run.head.push_back(f.effectors.head_position_world);
  run.time.push_back(f.time_s);
}

// Feeds each source at its own times (sorted per source), interleaved in time order.
Run run_at_times(const SmoothSession& m, const std::vector<double>& head_t, const std::vector<double>& wrist_t,
                 const std::vector<double>& tip_t) {
  auto avatar = make_avatar(AvatarSettings{});
  Run run;
  std::uint64_t serial = 0;
  std::size_t ih = 0, iw = 0, it = 0;
  while (ih < head_t.size() || iw < wrist_t.size() || it < tip_t.size()) {
    const double inf = 1e300;
    const double th = ih < head_t.size() ? head_t[ih] : inf, tw = iw < wrist_t.size() ? wrist_t[iw] : inf,
                 tt = it < tip_t.size() ? tip_t[it] : inf;
    const double t = std::min({th, tw, tt});
    TrackingInput in;
    if (th == t) {
      in.has_head = true;
      in.head_time_s = t;
      in.head_world = m.head(t);
      ++ih;
    }
    if (tw == t) {
      in.has_wrist = true;
      in.wrist_time_s = t;
      in.wrist_world = m.wrist(t);
      ++iw;
    }
    if (tt == t) {
      in.has_fingertip = true;
      in.fingertip_time_s = t;
      in.fingertip_world = m.tip(t);
      ++it;
    }
    const cli::SessionFrame& row = m.row_at(t);
    const AvatarStatus s = avatar->step(in, row.user_target_world, row.avatar_target_world);
    CHECK((s == AvatarStatus::ok || s == AvatarStatus::source_held));
    record(*avatar, run, serial);
  }
  return run;
}

float max_gap(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b, std::size_t n) {
  float worst = 0.0f;
  for (std::size_t k = 0; k < n; ++k) worst = std::max(worst, (a[k] - b[k]).norm());
  return worst;
}

}  // namespace

TEST_CASE("fed a 30 fps session, the Avatar equals the Retargeter and IK called by hand, bit for bit", "[pipeline]") {
  const auto& rows = demo_session();
  for (const IkSolver solver : {IkSolver::ccd, IkSolver::fabrik}) {
    for (const Hand hand : {Hand::right, Hand::left}) {
      AvatarSettings s;
      s.user_hand = hand;
      s.ik_solver = solver;
      s.avatar_root.position = Eigen::Vector3f(2.0f, 0.0f, -1.0f);
      s.avatar_root.yaw_deg = 90.0f;
      s.avatar_height_m = 1.61f;
      auto avatar = make_avatar(s);

      // By hand, as cli/retarget_command.cpp did before the pipeline.
      RetargeterConfig c;
      c.user_root_world = calibrate_root(rows.front().user.head_position, rows.front().user.head_rotation);
      c.avatar_root_world = root_to_model(s.avatar_root, Convention::model);
      c.user_scale = scale_from_height(1.70f);
      c.avatar_scale = scale_from_height(1.61f);
      c.user_hand = hand;
      Retargeter retargeter(default_model(), c);
      const ik::Skeleton skeleton = ik::default_skeleton(1.61f, hand);
      ik::SkeletonPose pose;
      ik::IkJob job;
      job.skeleton = &skeleton;
      job.root = c.avatar_root_world;
      job.settings.algorithm = solver == IkSolver::fabrik ? ik::Algorithm::fabrik : ik::Algorithm::ccd;
      job.warm_start = &pose;
      job.output = &pose;

      int identical = 0;
      for (const auto& f : rows) {
        REQUIRE(avatar->step(row_input(f, f.time), f.user_target_world, f.avatar_target_world) == AvatarStatus::ok);
        REQUIRE(retargeter.step(f.user, f.user_target_world, f.avatar_target_world) == StepStatus::ok);
        job.effectors = retargeter.effectors().root;
        REQUIRE(job.Run());
        const NetworkFrame& n = avatar->latest_frame();
        const AvatarEffectors& e = retargeter.effectors();
        bool same = n.effectors.y == e.y && n.effectors.fingertip_position_world == e.fingertip_position_world &&
                    n.effectors.head_rotation_world.coeffs() == e.head_rotation_world.coeffs();
        for (int j = 0; j < skeleton.joint_count; ++j) {
          const std::size_t k = static_cast<std::size_t>(j);
          same = same && n.pose.local_rotation[k].coeffs() == pose.local_rotation[k].coeffs() &&
                 n.pose.position_world[k] == pose.position_world[k];
        }
        // pose_at the frame's own time is that frame, exactly.
        AvatarPose p;
        REQUIRE(avatar->pose_at(n.time_s, p) == AvatarStatus::ok);
        same = same && p.fingertip_world == e.fingertip_position_world && p.wrist_world.position == e.hand_position_world &&
               p.joint_local_rotation[3].coeffs() == pose.local_rotation[3].coeffs();
        identical += same;
      }
      CHECK(identical == static_cast<int>(rows.size()));
      CHECK(avatar->network_frames() == rows.size());
    }
  }
}

TEST_CASE("at 90 Hz and at a jittered 72-120 Hz, the Avatar gives the 30 fps result within a stated tolerance",
          "[pipeline]") {
  const SmoothSession m{demo_session()};
  const double end = (static_cast<double>(m.rows.size()) - 1.0) * m.dt;
  std::vector<double> t30, t90;
  for (std::size_t k = 0; k < m.rows.size(); ++k) t30.push_back(static_cast<double>(k) / 30.0);
  for (int k = 0; k <= static_cast<int>(std::round(end * 90.0)); ++k) t90.push_back(k / 90.0);
  const Run reference = run_at_times(m, t30, t30, t30);
  REQUIRE(reference.tip.size() == m.rows.size());

  // 90 Hz: every third sample falls on a network frame (snapped), so the
  // network sees exactly the 30 fps rows.
  const Run at90 = run_at_times(m, t90, t90, t90);
  REQUIRE(at90.tip.size() == reference.tip.size());
  CHECK(max_gap(at90.tip, reference.tip, reference.tip.size()) == 0.0f);

  // Jittered: each source at its own random intervals of 1/120 .. 1/72 s.
  // The network then sees positions interpolated linearly between samples
  // up to 14 ms apart (a few tenths of a millimetre off the motion), which
  // the autoregressive network carries on; measured and bounded here.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> gap(1.0 / 120.0, 1.0 / 72.0);
  const auto jittered = [&] {
    std::vector<double> t = {0.0};
    while (t.back() < end) t.push_back(std::min(end, t.back() + gap(rng)));
    return t;
  };
  const Run jitter = run_at_times(m, jittered(), jittered(), jittered());
  REQUIRE(jitter.tip.size() == reference.tip.size());
  for (std::size_t k = 0; k < jitter.time.size(); ++k) REQUIRE(std::abs(jitter.time[k] - reference.time[k]) < 1e-9);
  const float tip = max_gap(jitter.tip, reference.tip, reference.tip.size());
  const float wrist = max_gap(jitter.wrist, reference.wrist, reference.wrist.size());
  const float head = max_gap(jitter.head, reference.head, reference.head.size());
  std::printf("jittered 72-120 Hz vs 30 fps, worst over %zu frames: fingertip %.2f mm, wrist %.2f mm, head %.2f mm\n",
              reference.tip.size(), 1e3 * tip, 1e3 * wrist, 1e3 * head);
  CHECK(tip < 0.002f);  // 2 mm: the stated tolerance (README, "The Avatar pipeline")
  CHECK(wrist < 0.002f);
  CHECK(head < 0.0005f);
}

TEST_CASE("pose_at interpolates between network frames and holds the newest", "[pipeline]") {
  const auto& rows = demo_session();
  auto avatar = make_avatar(AvatarSettings{});
  AvatarPose p;
  CHECK(avatar->pose_at(0.0, p) == AvatarStatus::no_pose_yet);
  for (int k = 0; k < 40; ++k)
    REQUIRE(avatar->step(row_input(rows[static_cast<std::size_t>(k)], rows[static_cast<std::size_t>(k)].time),
                         rows[static_cast<std::size_t>(k)].user_target_world,
                         rows[static_cast<std::size_t>(k)].avatar_target_world) == AvatarStatus::ok);
  AvatarPose a, b, mid;
  const double ta = 38.0 / 30.0, tb = 39.0 / 30.0;
  REQUIRE(avatar->pose_at(ta, a) == AvatarStatus::ok);
  REQUIRE(avatar->pose_at(tb, b) == AvatarStatus::ok);
  REQUIRE(avatar->pose_at(0.25 * ta + 0.75 * tb, mid) == AvatarStatus::ok);
  CHECK(b.network_frame == 39);
  CHECK(mid.network_frame == 39);
  CHECK((mid.fingertip_world - (a.fingertip_world + 0.75f * (b.fingertip_world - a.fingertip_world))).norm() < 1e-6f);
  CHECK(mid.head_world.rotation.angularDistance(a.head_world.rotation.slerp(0.75f, b.head_world.rotation)) < 1e-5f);
  // Joint world positions come from forward kinematics of the slerped local
  // rotations: between the frames' own, and exact at the ends.
  for (int j = 0; j < mid.joint_count; ++j) {
    const std::size_t k = static_cast<std::size_t>(j);
    CHECK((mid.joint_world_position[k] - a.joint_world_position[k]).norm() <=
          (b.joint_world_position[k] - a.joint_world_position[k]).norm() + 1e-4f);
  }
  AvatarPose later;
  REQUIRE(avatar->pose_at(tb + 10.0, later) == AvatarStatus::ok);
  CHECK(later.fingertip_world == b.fingertip_world);
  CHECK(avatar->latest_network_time() == Approx(tb).margin(1e-9));
}

TEST_CASE("OpenXR and Unreal callers get the same avatar in their own conventions", "[pipeline]") {
  const auto& rows = demo_session();
  for (const Convention c : {Convention::openxr, Convention::unreal}) {
    AvatarSettings model_s, other_s;
    model_s.avatar_root.position = Eigen::Vector3f(1.0f, 0.0f, 2.0f);
    model_s.avatar_root.yaw_deg = 30.0f;
    other_s = model_s;
    other_s.convention = c;
    other_s.avatar_root.position = point_from_model(model_s.avatar_root.position, c);
    other_s.avatar_root.yaw_deg = c == Convention::openxr ? -30.0f : 30.0f;
    auto reference = make_avatar(model_s), other = make_avatar(other_s);
    const float unit = c == Convention::unreal ? 100.0f : 1.0f;
    float worst_tip = 0.0f, worst_joint = 0.0f, worst_rotation = 0.0f;
    for (std::size_t k = 0; k < 120; ++k) {
      const auto& f = rows[k];
      TrackingInput in = row_input(f, f.time), in_c = in;
      in_c.head_world = pose_from_model(in.head_world, c);
      in_c.wrist_world = pose_from_model(in.wrist_world, c);
      in_c.fingertip_world = point_from_model(in.fingertip_world, c);
      REQUIRE(reference->step(in, f.user_target_world, f.avatar_target_world) == AvatarStatus::ok);
      REQUIRE(other->step(in_c, point_from_model(f.user_target_world, c), point_from_model(f.avatar_target_world, c)) ==
              AvatarStatus::ok);
      AvatarPose p, q;
      REQUIRE(reference->pose_at(f.time, p) == AvatarStatus::ok);
      REQUIRE(other->pose_at(f.time, q) == AvatarStatus::ok);
      worst_tip = std::max(worst_tip, (point_to_model(q.fingertip_world, c) - p.fingertip_world).norm());
      for (int j = 0; j < p.joint_count; ++j) {
        const std::size_t i = static_cast<std::size_t>(j);
        worst_joint = std::max(worst_joint, (point_to_model(q.joint_world_position[i], c) - p.joint_world_position[i]).norm());
        Pose back;
        back.rotation = q.joint_local_rotation[i];
        worst_rotation = std::max(worst_rotation, pose_to_model(back, c).rotation.angularDistance(p.joint_local_rotation[i]));
      }
    }
    INFO("convention " << static_cast<int>(c) << " (units per metre " << unit << ")");
    CHECK(worst_tip < 1e-4f);
    CHECK(worst_joint < 1e-4f);
    CHECK(worst_rotation < 1e-3f);
  }
}

TEST_CASE("Avatar::step and pose_at allocate nothing and lock nothing", "[pipeline][realtime]") {
  const auto& rows = demo_session();
  auto avatar = make_avatar(AvatarSettings{});
  static_assert(noexcept(avatar->step(std::declval<const TrackingInput&>(), std::declval<const Eigen::Vector3f&>(),
                                     std::declval<const Eigen::Vector3f&>())),
                "noexcept per frame");
  AvatarPose p;
  testing::g_counting = true;
  const long a0 = testing::g_allocations, l0 = testing::g_locks;
  int ok = 0;
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (const auto& f : rows) {
    ok += avatar->step(row_input(f, f.time), f.user_target_world, f.avatar_target_world) == AvatarStatus::ok;
    ok += avatar->pose_at(f.time - 0.5 / 30.0, p) == AvatarStatus::ok;
  }
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  testing::g_counting = false;
  CHECK(ok == 2 * static_cast<int>(rows.size()));
  CHECK(testing::g_allocations - a0 == 0);
  CHECK(testing::g_locks - l0 == 0);
}

TEST_CASE("step_avatars runs many avatars' network frames together and leaves each as its own step() would",
          "[pipeline][realtime]") {
  // Five avatars of different sizes, rooms and solvers, each at its own
  // offset in the demo session; one fed at 90 Hz (some calls have no frame
  // due), one whose stream pauses for a second (a gap: its grid restarts),
  // one given a NaN target once. Reference: five lone Avatars fed the same.
  const auto& rows = demo_session();
  constexpr int kAvatars = 5;
  std::vector<std::unique_ptr<Avatar>> alone, together;
  for (int j = 0; j < kAvatars; ++j) {
    AvatarSettings s;
    s.avatar_height_m = 1.45f + 0.12f * static_cast<float>(j);
    s.avatar_root.position = Eigen::Vector3f(0.4f * static_cast<float>(j), 0.0f, -1.0f);
    s.avatar_root.yaw_deg = 35.0f * static_cast<float>(j);
    s.ik_solver = j % 2 == 0 ? IkSolver::ccd : IkSolver::fabrik;
    alone.push_back(make_avatar(s));
    together.push_back(make_avatar(s));
  }
  const int calls = 3 * static_cast<int>(rows.size()) / 2;
  Avatar* group[kAvatars];
  for (int j = 0; j < kAvatars; ++j) group[j] = together[static_cast<std::size_t>(j)].get();
  TrackingInput inputs[kAvatars];
  Eigen::Vector3f user_targets[kAvatars], avatar_targets[kAvatars];
  AvatarStatus statuses[kAvatars];
  float worst = 0.0f, worst_joint = 0.0f;
  int frames = 0, gaps_checked = 0;
  std::uint64_t serial[kAvatars] = {};
  for (int c = 0; c < calls; ++c) {
    for (int j = 0; j < kAvatars; ++j) {
      const bool at90 = j == 1;
      const int k = at90 ? c / 3 : c;
      const std::size_t row = static_cast<std::size_t>((k + 37 * j) % static_cast<int>(rows.size()));
      double t = at90 ? c / 90.0 : k / 30.0;
      if (j == 2 && c >= 100) t += 1.0;  // a one-second pause in this avatar's stream
      inputs[j] = at90 && c % 3 != 0 ? TrackingInput{} : row_input(rows[row], t);
      if (at90 && c % 3 != 0) {  // a wrist sample alone, between the frames
        inputs[j].has_wrist = true;
        inputs[j].wrist_time_s = t;
        inputs[j].wrist_world = Pose{rows[row].user.hand_position, rows[row].user.hand_rotation};
      }
      if (j == 2 && c > 100 && c < 130) inputs[j] = TrackingInput{};  // ... nothing during it
      user_targets[j] = rows[row].user_target_world;
      avatar_targets[j] = rows[row].avatar_target_world;
      if (j == 3 && c == 200) user_targets[j].x() = std::nanf("");
    }
    AvatarStatus lone[kAvatars];
    for (int j = 0; j < kAvatars; ++j)
      lone[j] = alone[static_cast<std::size_t>(j)]->step(inputs[j], user_targets[j], avatar_targets[j]);
    testing::g_counting = true;
    const long a0 = testing::g_allocations, l0 = testing::g_locks;
    step_avatars(group, inputs, user_targets, avatar_targets, statuses, kAvatars);
    testing::g_counting = false;
    REQUIRE(testing::g_allocations == a0);
    REQUIRE(testing::g_locks == l0);
    for (int j = 0; j < kAvatars; ++j) {
      const Avatar& a = *alone[static_cast<std::size_t>(j)];
      const Avatar& b = *together[static_cast<std::size_t>(j)];
      REQUIRE(lone[j] == statuses[j]);
      REQUIRE(a.network_frames() == b.network_frames());
      if (a.network_frames() == 0 || b.latest_frame().serial == serial[j]) continue;
      serial[j] = b.latest_frame().serial;
      ++frames;
      const NetworkFrame& fa = a.latest_frame();
      const NetworkFrame& fb = b.latest_frame();
      REQUIRE(fa.time_s == fb.time_s);
      REQUIRE(fa.ik_ok == fb.ik_ok);
      worst = std::max({worst, (fa.effectors.fingertip_position_world - fb.effectors.fingertip_position_world).norm(),
                        (fa.effectors.hand_position_world - fb.effectors.hand_position_world).norm(),
                        (fa.effectors.head_position_world - fb.effectors.head_position_world).norm()});
      for (int joint = 0; joint < a.joint_count(); ++joint) {
        const auto ja = static_cast<std::size_t>(joint);
        worst_joint = std::max(worst_joint, (fa.pose.position_world[ja] - fb.pose.position_world[ja]).norm());
      }
      if (j == 2 && c == 131) ++gaps_checked;
    }
  }
  std::printf("step_avatars against lone Avatars: %d network frames, worst effector difference %.2g m, joint %.2g m\n",
              frames, static_cast<double>(worst), static_cast<double>(worst_joint));
  CHECK(frames > 4 * static_cast<int>(rows.size()));
  CHECK(gaps_checked == 1);
  // The network's outputs differ by float rounding (batched sums in another
  // order), which the autoregressive avatar window carries on over hundreds
  // of frames: 0.11-0.18 mm measured (the engine's own batch test allows
  // 0.1 mm on a shorter session). The IK is warm-started from each avatar's
  // own last pose, so where its targets differ in the last bits it can
  // settle in a neighbouring solution and stay there: 2.2 mm measured, then
  // 9.9 mm (the index finger, the spine and the left arm of avatar 2, at a
  // frame whose effectors agree to 1.2e-7 m) once the gating's softmax sum
  // changed order. Two centimetres is that; a pose solved from another
  // avatar's effectors is decimetres off.
  CHECK(worst < 3e-4f);
  CHECK(worst_joint < 2e-2f);
}

TEST_CASE("hostile input is refused and leaves the avatar as it was", "[pipeline]") {
  const auto& rows = demo_session();
  auto avatar = make_avatar(AvatarSettings{});
  const auto& f = rows[0];
  REQUIRE(avatar->step(row_input(f, f.time), f.user_target_world, f.avatar_target_world) == AvatarStatus::ok);
  const std::uint64_t frames = avatar->network_frames();
  TrackingInput in = row_input(rows[1], rows[1].time);
  in.fingertip_world.x() = std::nanf("");
  CHECK(avatar->step(in, f.user_target_world, f.avatar_target_world) == AvatarStatus::rejected_non_finite);
  in = row_input(rows[1], rows[0].time - 1.0);
  CHECK(avatar->step(in, f.user_target_world, f.avatar_target_world) == AvatarStatus::rejected_time);
  // (The NaN step above took its head and wrist: samples are per source.)
  in = row_input(rows[2], rows[2].time);
  in.head_world.rotation.coeffs() *= 1.5f;
  in.has_wrist = in.has_fingertip = false;
  CHECK(avatar->step(in, f.user_target_world, f.avatar_target_world) == AvatarStatus::rejected_bad_input);
  CHECK(avatar->step(row_input(rows[3], rows[3].time), Eigen::Vector3f::Constant(INFINITY), f.avatar_target_world) ==
        AvatarStatus::rejected_non_finite);
  CHECK(avatar->network_frames() == frames);
  AvatarPose p;
  CHECK(avatar->pose_at(std::nan(""), p) == AvatarStatus::rejected_non_finite);

  // A gap of an hour does not run 108,000 frames: the grid restarts.
  REQUIRE(avatar->step(row_input(rows[2], 3600.0), f.user_target_world, f.avatar_target_world) == AvatarStatus::ok);
  CHECK(avatar->network_frames() <= 3);
  REQUIRE(avatar->pose_at(3600.0, p) == AvatarStatus::ok);
  CHECK(p.fingertip_world.allFinite());

  // Settings out of range: each is named.
  const auto refused = [](AvatarSettings s, const char* field) {
    auto r = Avatar::create(default_model(), s);
    CHECK_FALSE(r);
    CHECK(r.status.message().find(field) != std::string::npos);
  };
  AvatarSettings s;
  s.user_height_m = 3.0f;
  refused(s, "user_height_m");
  s = AvatarSettings{};
  s.avatar_height_m = 0.2f;
  refused(s, "avatar_height_m");
  s = AvatarSettings{};
  s.avatar_root.yaw_deg = NAN;
  refused(s, "avatar_root");
  s = AvatarSettings{};
  s.transition_frames = -1;
  refused(s, "transition_frames");
  s = AvatarSettings{};
  s.network_rate_hz = 60.0;
  refused(s, "network_rate_hz");
  CHECK_FALSE(Avatar::create(nullptr, AvatarSettings{}));
}

#ifdef DEIXIS_HAVE_DEVICES
TEST_CASE("a devices TrackingFrame (OpenVR space) reaches the Avatar as the same motion", "[pipeline]") {
  const auto& rows = demo_session();
  auto direct = make_avatar(AvatarSettings{});
  auto via_devices = make_avatar(AvatarSettings{});
  float worst = 0.0f;
  for (std::size_t k = 0; k < 60; ++k) {
    const auto& f = rows[k];
    devices::TrackingFrame tf;
    tf.time_s = f.time;
    tf.head_valid = tf.wrist_valid = true;
    const Pose head_vr = to_openxr(Pose{f.user.head_position, f.user.head_rotation});
    const Pose wrist_vr = to_openxr(Pose{f.user.hand_position, f.user.hand_rotation});
    tf.head_world.position = head_vr.position.cast<double>();
    tf.head_world.rotation = head_vr.rotation.cast<double>();
    tf.right_wrist_world.position = wrist_vr.position.cast<double>();
    tf.right_wrist_world.rotation = wrist_vr.rotation.cast<double>();
    tf.index_tip_world = point_to_openxr(f.user.fingertip_position).cast<double>();
    REQUIRE(via_devices->step(tracking_input_from(tf, Convention::model), f.user_target_world, f.avatar_target_world) ==
            AvatarStatus::ok);
    REQUIRE(direct->step(row_input(f, f.time), f.user_target_world, f.avatar_target_world) == AvatarStatus::ok);
    worst = std::max(worst, (via_devices->latest_frame().effectors.fingertip_position_world -
                             direct->latest_frame().effectors.fingertip_position_world).norm());
  }
  CHECK(worst < 1e-4f);
}
#endif
