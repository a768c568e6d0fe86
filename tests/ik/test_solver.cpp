// IK solvers, FABRIK and CCD alike: reachable targets met, limits held, smooth
// sweeps, unreachable targets stretched towards, warm start and determinism.
// References: forward kinematics of known poses (the targets are made from them)
// and plain geometry.
#include <catch2/catch.hpp>

#include <cstdio>
#include <vector>

#include "ik/effectors.hpp"
#include "ik/solver.hpp"
#include "ik_test_support.hpp"

using namespace deixis;
using namespace deixis::ik;

namespace {

const char* name_of(Algorithm a) { return a == Algorithm::fabrik ? "FABRIK" : "CCD"; }

struct Solve {
  SkeletonPose pose;
  IkResidual residual;
};

Solve solve(const Skeleton& s, const Effectors& e, Algorithm alg, const SkeletonPose* warm = nullptr,
            RootFrame root = {}) {
  Solve r;
  IkJob job;
  job.skeleton = &s;
  job.effectors = e;
  job.root = root;
  job.settings.algorithm = alg;
  job.settings.deterministic = warm == nullptr;
  job.warm_start = warm;
  job.output = &r.pose;
  job.residual = &r.residual;
  REQUIRE(job.Run());
  return r;
}

bool meets(const IkResidual& r) {
  return r.tip_m <= 1e-3f && r.head_rotation_rad <= deg_to_rad(1.0f) && r.hand_rotation_rad <= deg_to_rad(1.0f);
}

}  // namespace

TEST_CASE("solved pose re-composes: residual agrees with forward kinematics of the output", "[ik][solver]") {
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(3);
  const SkeletonPose truth = test::natural_pose(s, rng);
  const Effectors e = test::effectors_of(s, truth);
  const Solve r = solve(s, e, alg);
  SkeletonPose fk = r.pose;
  forward_kinematics(s, RootFrame{}, fk);
  CHECK((fk.position_world[static_cast<size_t>(s.tip)] - e.fingertip_position_root).norm() == Approx(r.residual.tip_m).margin(1e-5));
  CHECK(angle_between(fk.rotation_world[static_cast<size_t>(s.head)] * s.head_frame_in_joint, e.head_rotation_root) ==
        Approx(r.residual.head_rotation_rad).margin(1e-4));
  for (int j = 0; j < s.joint_count; ++j)
    CHECK((fk.position_world[static_cast<size_t>(j)] - r.pose.position_world[static_cast<size_t>(j)]).norm() < 1e-5f);
}

TEST_CASE("reachable targets along a motion are met within 1 mm and 1 degree", "[ik][solver]") {
  // Targets: forward kinematics of a motion through natural poses (joint-space
  // blends, 30 frames from one pose to the next), solved frame by frame with
  // warm start, as in a live session. Five motions of 360 frames.
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  int frames = 0, met = 0;
  float worst_tip = 0.0f, worst_rotation = 0.0f;
  for (unsigned seed = 11; seed < 16; ++seed) {
    SkeletonPose previous;
    bool have_previous = false;
    for (const SkeletonPose& truth : test::natural_motion(s, seed)) {
      const Solve r = solve(s, test::effectors_of(s, truth), alg, have_previous ? &previous : nullptr);
      previous = r.pose;
      have_previous = true;
      ++frames;
      met += meets(r.residual) ? 1 : 0;
      worst_tip = std::max(worst_tip, r.residual.tip_m);
      worst_rotation = std::max({worst_rotation, r.residual.head_rotation_rad, r.residual.hand_rotation_rad});
    }
  }
  std::printf("%s: %d of %d frames within 1 mm / 1 deg, worst fingertip %.2f mm, worst rotation %.2f deg\n",
              name_of(alg), met, frames, worst_tip * 1000.0f, rad_to_deg(worst_rotation));
  CHECK(met == frames);
}

TEST_CASE("a natural motion moves the joints about as smoothly as the motion itself", "[ik][solver]") {
  // The same kind of motion, ten of them: no joint of the solved pose may move
  // much more between frames than the motion's own joints do (at most 4.3 deg
  // per frame here).
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  int frames = 0, over_10 = 0;
  float worst = 0.0f, worst_truth = 0.0f;
  for (unsigned seed = 100; seed < 110; ++seed) {
    SkeletonPose previous, previous_truth;
    bool have_previous = false;
    for (const SkeletonPose& truth : test::natural_motion(s, seed)) {
      const Solve r = solve(s, test::effectors_of(s, truth), alg, have_previous ? &previous : nullptr);
      if (have_previous) {
        const float d = test::largest_joint_change(s, previous, r.pose, nullptr);
        worst = std::max(worst, d);
        worst_truth = std::max(worst_truth, test::largest_joint_change(s, previous_truth, truth, nullptr));
        over_10 += d > deg_to_rad(10.0f) ? 1 : 0;
        ++frames;
      }
      previous = r.pose;
      previous_truth = truth;
      have_previous = true;
    }
  }
  std::printf("%s: largest joint change between frames %.1f deg (the motion's own: %.1f); %d of %d frames over 10 deg\n",
              name_of(alg), rad_to_deg(worst), rad_to_deg(worst_truth), over_10, frames);
  if (alg == Algorithm::ccd) {
    CHECK(worst < worst_truth + deg_to_rad(1.0f));
  } else {
    // FABRIK's known weakness (ik/README.md): where tracking hands over to it,
    // its iteration can redistribute the arm's twist; measured 3 frames in
    // 3590 over 10 deg, worst 19 deg.
    CHECK(over_10 <= frames / 500);
    CHECK(worst < deg_to_rad(30.0f));
  }
}

TEST_CASE("reachable targets from a cold start are met within 1 mm and 1 degree", "[ik][solver]") {
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(5);
  const int cases = 200;
  int met = 0;
  for (int i = 0; i < cases; ++i) {
    const Solve r = solve(s, test::effectors_of(s, test::natural_pose(s, rng)), alg);
    met += meets(r.residual) ? 1 : 0;
  }
  std::printf("%s: %d of %d cold-start natural poses within 1 mm / 1 deg\n", name_of(alg), met, cases);
  // Cold starts can settle in a local minimum even after the restarts; measured
  // on 2000 such poses: FABRIK 1997, CCD 1999.
  CHECK(met >= cases - 2);
}

TEST_CASE("joint limits hold on every joint of every frame of a sweep", "[ik][solver]") {
  // Targets swept far beyond the limits too (a random walk through the whole
  // limit box and beyond), so that the limits are actually pressed.
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(21);
  SkeletonPose previous;
  bool have_previous = false;
  int checked = 0;
  for (int i = 0; i < 150; ++i) {
    Effectors e = test::effectors_of(s, test::random_pose(s, rng, 1.0f));
    e.fingertip_position_root += Eigen::Vector3f(0.3f, 0.2f, 0.4f) * static_cast<float>(i % 3);  // some beyond reach
    const Solve r = solve(s, e, alg, have_previous ? &previous : nullptr);
    previous = r.pose;
    have_previous = true;
    for (int j = 0; j < s.joint_count; ++j) {
      const size_t k = static_cast<size_t>(j);
      const Eigen::Vector3f a = test::independent_swing_twist(r.pose.local_rotation[k], s.limits[k].twist_axis);
      INFO(name_of(alg) << " frame " << i << " joint " << s.names[k] << " swing/twist deg " << a.transpose() * 57.29578f);
      CHECK((a.array() >= s.limits[k].min_rad.array() - 1e-3f).all());
      CHECK((a.array() <= s.limits[k].max_rad.array() + 1e-3f).all());
      ++checked;
    }
  }
  CHECK(checked == 150 * s.joint_count);
}

TEST_CASE("a target swept in small steps moves every joint by a few degrees at most", "[ik][solver]") {
  // A pointing sweep: the fingertip moves on an arc in front of the avatar
  // (azimuth -60..60 degrees at 0.45 m from the right shoulder, 1.5 mm steps),
  // hand and head turned towards it.
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  const Eigen::Vector3f shoulder(0.18f, -0.19f, -0.10f);
  SkeletonPose previous;
  bool have_previous = false;
  float worst = 0.0f;
  int worst_joint = 0, frames = 0;
  // The first 10 frames hold the start target: the solve settles from its cold
  // start there (measured from the 11th frame on).
  for (int step = -10; step <= 600; ++step, ++frames) {
    const float az = -60.0f + 0.2f * static_cast<float>(std::max(0, step));
    const float r = deg_to_rad(az);
    const Eigen::Vector3f dir(std::sin(r), -0.2f, std::cos(r));
    Effectors e;
    e.fingertip_position_root = shoulder + 0.45f * dir.normalized();
    Eigen::Quaternionf hand;
    REQUIRE(rotation_from_6d(Eigen::Vector3f(-dir.z(), 0.0f, dir.x()), Eigen::Vector3f(0.0f, 1.0f, 0.0f), hand));
    // The hand frame's right axis runs along the fingers: point it at the target.
    const Eigen::Quaternionf turn = rotation_between(hand * Eigen::Vector3f::UnitX(), dir.normalized());
    e.hand_rotation_root = (turn * hand).normalized();
    e.hand_position_root = e.fingertip_position_root - e.hand_rotation_root * Eigen::Vector3f(0.17f, -0.02f, 0.01f);
    REQUIRE(rotation_from_6d(Eigen::Vector3f(dir.x() * 0.5f, -0.1f, 1.0f), Eigen::Vector3f::UnitY(), e.head_rotation_root));
    e.head_position_root = Eigen::Vector3f(0.0f, -0.01f, 0.01f);
    const Solve now = solve(s, e, alg, have_previous ? &previous : nullptr);
    REQUIRE(test::pose_finite(s, now.pose));
    if (have_previous && step > 0) {
      int j = 0;
      const float d = test::largest_joint_change(s, previous, now.pose, &j);
      if (d > deg_to_rad(5.0f)) std::printf("  %s az %.1f: %s moved %.1f deg, tip %.2f mm\n", name_of(alg), az, s.names[static_cast<size_t>(j)].c_str(), rad_to_deg(d), now.residual.tip_m * 1000.0f);
      if (d > worst) {
        worst = d;
        worst_joint = j;
      }
    }
    previous = now.pose;
    have_previous = true;
  }
  std::printf("%s: largest joint change between frames %.2f deg (%s) over %d frames\n", name_of(alg), rad_to_deg(worst),
              s.names[static_cast<size_t>(worst_joint)].c_str(), frames);
  CHECK(rad_to_deg(worst) < 5.0f);
}

TEST_CASE("unreachable targets give a straight chain towards the target", "[ik][solver]") {
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  const Eigen::Vector3f dir_in = GENERATE(Eigen::Vector3f(0.0f, 0.0f, 1.0f), Eigen::Vector3f(0.6f, -0.3f, 0.75f),
                                          Eigen::Vector3f(0.3f, 0.4f, 0.85f));
  const Eigen::Vector3f dir = dir_in.normalized();
  const int shoulder = s.find("RightArm"), elbow = s.find("RightForeArm"), wrist = s.wrist;
  const Eigen::Vector3f shoulder_rest(0.18f, -0.19f, -0.10f);
  Effectors e;
  e.fingertip_position_root = shoulder_rest + 3.0f * dir;  // 3 m away: far beyond reach
  Eigen::Quaternionf hand;
  REQUIRE(rotation_from_6d(Eigen::Vector3f(-dir.z(), 0.0f, dir.x()), Eigen::Vector3f::UnitY(), hand));
  e.hand_rotation_root = (rotation_between(hand * Eigen::Vector3f::UnitX(), dir) * hand).normalized();
  e.hand_position_root = e.fingertip_position_root - 0.17f * dir;
  e.head_rotation_root = Eigen::Quaternionf::Identity();
  const Solve r = solve(s, e, alg);
  REQUIRE(test::pose_finite(s, r.pose));
  const auto& p = r.pose.position_world;
  const Eigen::Vector3f upper = (p[static_cast<size_t>(elbow)] - p[static_cast<size_t>(shoulder)]).normalized();
  const Eigen::Vector3f fore = (p[static_cast<size_t>(wrist)] - p[static_cast<size_t>(elbow)]).normalized();
  const Eigen::Vector3f to_target = (e.fingertip_position_root - p[static_cast<size_t>(shoulder)]).normalized();
  const Eigen::Vector3f finger = (p[static_cast<size_t>(s.tip)] - p[static_cast<size_t>(wrist)]).normalized();
  INFO(name_of(alg) << " direction " << dir.transpose());
  CHECK(rad_to_deg(std::acos(std::min(1.0f, upper.dot(fore)))) < 4.0f);        // elbow (nearly) straight
  CHECK(rad_to_deg(std::acos(std::min(1.0f, fore.dot(to_target)))) < 5.0f);    // arm towards the target
  CHECK(rad_to_deg(std::acos(std::min(1.0f, finger.dot(to_target)))) < 12.0f);  // hand and finger too
  // Nearer than the reach it had at rest, and no further from the target than straight.
  const float reach = (p[static_cast<size_t>(s.tip)] - p[static_cast<size_t>(shoulder)]).norm();
  CHECK(reach > 0.29f + 0.25f + 0.15f);
}

TEST_CASE("warm start and deterministic mode", "[ik][solver]") {
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(8);
  const SkeletonPose p0 = test::natural_pose(s, rng), p1 = test::natural_pose(s, rng);
  const Effectors e0 = test::effectors_of(s, p0), e1 = test::effectors_of(s, p1);

  SECTION("deterministic: the same inputs give the same pose whatever came before") {
    SkeletonPose out;
    IkJob job;
    job.skeleton = &s;
    job.settings.algorithm = alg;
    job.settings.deterministic = true;
    job.output = &out;
    job.warm_start = &out;  // ignored in deterministic mode
    job.effectors = e1;
    REQUIRE(job.Run());
    const SkeletonPose fresh = out;
    job.effectors = e0;
    REQUIRE(job.Run());
    job.effectors = e1;
    REQUIRE(job.Run());
    for (int j = 0; j < s.joint_count; ++j)
      CHECK(out.local_rotation[static_cast<size_t>(j)].coeffs() == fresh.local_rotation[static_cast<size_t>(j)].coeffs());
  }
  SECTION("warm start from the answer stops at once, and stays there") {
    IkJob job;
    SkeletonPose out = p1;  // the pose the targets were made from
    IkResidual r;
    job.skeleton = &s;
    job.effectors = e1;
    job.settings.algorithm = alg;
    job.warm_start = &out;
    job.output = &out;
    job.residual = &r;
    REQUIRE(job.Run());
    CHECK(r.iterations == 0);
    CHECK(r.converged);
    CHECK(test::largest_joint_change(s, out, p1, nullptr) < 1e-3f);
  }
  SECTION("warm start from a nearby pose: tracking alone meets the targets, far less work than a cold start") {
    const Solve cold = solve(s, e1, alg);
    const SkeletonPose near = test::blend(s, p0, p1, 0.97f);
    const Solve warm_near = solve(s, e1, alg, &near);
    CHECK(warm_near.residual.converged);
    CHECK(warm_near.residual.iterations == 0);
    CHECK(warm_near.residual.tracking_steps > 0);
    CHECK(warm_near.residual.tracking_steps < cold.residual.iterations + cold.residual.closure_steps);
  }
}

TEST_CASE("the root transform places the solved skeleton in the room", "[ik][solver]") {
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(4);
  const Effectors e = test::effectors_of(s, test::natural_pose(s, rng));
  RootFrame root;
  root.origin_world = Eigen::Vector3f(1.5f, 1.62f, -2.0f);
  root.yaw = deg_to_rad(130.0f);
  const Solve local = solve(s, e, alg);
  const Solve placed = solve(s, e, alg, nullptr, root);
  for (int j = 0; j < s.joint_count; ++j) {
    const size_t k = static_cast<size_t>(j);
    CHECK((placed.pose.position_world[k] - root.point_to_world(local.pose.position_world[k])).norm() < 1e-5f);
    CHECK(angle_between(placed.pose.rotation_world[k], root.orientation_world() * local.pose.rotation_world[k]) < 1e-4f);
    CHECK(placed.pose.local_rotation[k].coeffs() == local.pose.local_rotation[k].coeffs());
  }
  // Room-frame effectors brought back to the root frame give the same targets.
  Effectors world;
  world.head_position_root = root.point_to_world(e.head_position_root);
  world.hand_position_root = root.point_to_world(e.hand_position_root);
  world.fingertip_position_root = root.point_to_world(e.fingertip_position_root);
  world.head_rotation_root = root.orientation_world() * e.head_rotation_root;
  world.hand_rotation_root = root.orientation_world() * e.hand_rotation_root;
  const Effectors back = effectors_world_to_root(world, root);
  CHECK((back.fingertip_position_root - e.fingertip_position_root).norm() < 1e-5f);
  CHECK(angle_between(back.hand_rotation_root, e.hand_rotation_root) < 1e-4f);
}

TEST_CASE("the fingertip wins when the hand target and the finger disagree", "[ik][solver]") {
  // A fingertip 3 cm further out than the finger can reach from the hand target:
  // the wrist moves so that the tip is still met.
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(9);
  const SkeletonPose truth = test::natural_pose(s, rng);
  Effectors e = test::effectors_of(s, truth);
  const Eigen::Vector3f out = (e.fingertip_position_root - e.hand_position_root).normalized();
  e.fingertip_position_root += 0.03f * out;
  const Solve r = solve(s, e, alg);
  CHECK(r.residual.tip_m < 2e-3f);
  CHECK(r.residual.hand_position_m > 0.005f);
}

TEST_CASE("targets out of reach frame after frame: the best reachable pose, found once, then tracked", "[ik][solver]") {
  // A fingertip target 1.6 m from the shoulder (the arm, leaning the spine,
  // reaches about 1.1 m), moving
  // slowly: the first frame tries fresh starts, records that the targets stay
  // unmet, and later frames neither retry them nor run more than
  // warm_max_iterations; the pose stays finite and within the limits.
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  const Eigen::Vector3f shoulder(0.18f, -0.19f, -0.10f);
  SkeletonPose pose;
  IkResidual r;
  IkJob job = test::warm_job(s, alg, pose, r);
  int most_iterations_after_first = 0;
  for (int f = 0; f < 60; ++f) {
    const float az = deg_to_rad(-20.0f + 0.5f * static_cast<float>(f));
    const Eigen::Vector3f dir = Eigen::Vector3f(std::sin(az), -0.1f, std::cos(az)).normalized();
    job.effectors.fingertip_position_root = shoulder + 1.6f * dir;
    REQUIRE(rotation_from_6d(Eigen::Vector3f(-dir.z(), 0.0f, dir.x()), Eigen::Vector3f::UnitY(),
                             job.effectors.hand_rotation_root));
    job.effectors.hand_rotation_root =
        (rotation_between(job.effectors.hand_rotation_root * Eigen::Vector3f::UnitX(), dir) *
         job.effectors.hand_rotation_root).normalized();
    job.effectors.hand_position_root = job.effectors.fingertip_position_root - 0.17f * dir;
    REQUIRE(job.Run());
    INFO(name_of(alg) << " frame " << f);
    REQUIRE(test::pose_finite(s, pose));
    int bad = -1;
    CHECK(test::pose_within_limits(s, pose, 1e-3f, &bad));
    CHECK_FALSE(r.converged);
    CHECK(pose.unmet_after_fresh_starts);
    if (f > 0) most_iterations_after_first = std::max(most_iterations_after_first, r.iterations);
    // As near as the stretched body gets: 0.4 to 0.6 m short.
    CHECK(r.tip_m > 0.3f);
    CHECK(r.tip_m < 0.7f);
    if (f == 59) std::printf("%s: out of reach, fingertip %.2f m short, %d iterations, %d closure steps\n", name_of(alg),
                             r.tip_m, r.iterations, r.closure_steps);
  }
  CHECK(most_iterations_after_first <= job.settings.warm_max_iterations);
}
