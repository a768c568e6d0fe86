// IkJob::Validate: every bad field is refused, with a message naming it, and
// Run() returns false without touching the output.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "ik/default_skeleton.hpp"
#include "ik/effectors.hpp"
#include "ik/solver.hpp"

using namespace deixis;
using namespace deixis::ik;

namespace {
struct Case {
  const char* field;
  std::function<void(IkJob&)> breaks;
};
}  // namespace

TEST_CASE("Validate refuses every bad field, naming it", "[ik][validate]") {
  const Skeleton s = default_skeleton();
  Skeleton unbuilt;
  SkeletonPose bad_warm;
  bad_warm.local_rotation[3] = Eigen::Quaternionf(0.0f, 0.0f, 0.0f, 0.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Quaternionf not_unit(1.0f, 1.0f, 0.0f, 0.0f);
  const Case cases[] = {
      {"skeleton", [](IkJob& j) { j.skeleton = nullptr; }},
      {"skeleton", [&](IkJob& j) { j.skeleton = &unbuilt; }},
      {"output", [](IkJob& j) { j.output = nullptr; }},
      {"head_position_root", [&](IkJob& j) { j.effectors.head_position_root.x() = nan; }},
      {"hand_position_root", [&](IkJob& j) { j.effectors.hand_position_root.y() = nan; }},
      {"fingertip_position_root", [&](IkJob& j) { j.effectors.fingertip_position_root.z() = nan; }},
      {"fingertip_position_root", [](IkJob& j) { j.effectors.fingertip_position_root.z() = 1e6f; }},
      {"head_rotation_root", [&](IkJob& j) { j.effectors.head_rotation_root = not_unit; }},
      {"hand_rotation_root", [&](IkJob& j) { j.effectors.hand_rotation_root.w() = nan; }},
      {"root.origin_world", [&](IkJob& j) { j.root.origin_world.x() = nan; }},
      {"root.yaw", [&](IkJob& j) { j.root.yaw = nan; }},
      {"algorithm", [](IkJob& j) { j.settings.algorithm = static_cast<Algorithm>(7); }},
      {"max_iterations", [](IkJob& j) { j.settings.max_iterations = -1; }},
      {"max_iterations", [](IkJob& j) { j.settings.max_iterations = 5000; }},
      {"warm_max_iterations", [](IkJob& j) { j.settings.warm_max_iterations = -2; }},
      {"tracking_steps", [](IkJob& j) { j.settings.tracking_steps = -1; }},
      {"tracking_steps", [](IkJob& j) { j.settings.tracking_steps = 1001; }},
      {"closure_steps", [](IkJob& j) { j.settings.closure_steps = -1; }},
      {"cold_restarts", [](IkJob& j) { j.settings.cold_restarts = 3; }},
      {"tolerance_m", [](IkJob& j) { j.settings.tolerance_m = 0.0f; }},
      {"tolerance_m", [&](IkJob& j) { j.settings.tolerance_m = nan; }},
      {"tolerance_rad", [](IkJob& j) { j.settings.tolerance_rad = -1.0f; }},
      {"max_step_rad", [](IkJob& j) { j.settings.max_step_rad = 0.0f; }},
      {"max_step_rad", [](IkJob& j) { j.settings.max_step_rad = 4.0f; }},
      {"head_weight", [](IkJob& j) { j.settings.head_weight = -1.0f; }},
      {"head_weight", [](IkJob& j) {
         j.settings.head_weight = 0.0f;
         j.settings.hand_weight = 0.0f;
       }},
      {"chest_stiffness", [&](IkJob& j) { j.settings.chest_stiffness = nan; }},
      {"orientation_weight", [](IkJob& j) { j.settings.orientation_weight = -0.5f; }},
      {"orientation_lever_m", [](IkJob& j) { j.settings.orientation_lever_m = 0.0f; }},
      {"warm_start", [&](IkJob& j) { j.warm_start = &bad_warm; }},
  };
  for (const Case& c : cases) {
    SkeletonPose out;
    out.position_world[0] = Eigen::Vector3f(7.0f, 7.0f, 7.0f);  // must stay untouched
    IkJob job;
    job.skeleton = &s;
    job.output = &out;
    job.effectors.hand_position_root = Eigen::Vector3f(0.2f, -0.5f, 0.1f);
    const char* why = nullptr;
    REQUIRE(job.Validate(&why));
    c.breaks(job);
    INFO("breaking " << c.field);
    CHECK_FALSE(job.Validate(&why));
    REQUIRE(why != nullptr);
    CHECK(std::string(why).find(c.field) != std::string::npos);
    CHECK_FALSE(job.Run());
    CHECK(out.position_world[0] == Eigen::Vector3f(7.0f, 7.0f, 7.0f));
  }
}

TEST_CASE("a bad warm start is fine in deterministic mode, which ignores it", "[ik][validate]") {
  const Skeleton s = default_skeleton();
  SkeletonPose bad_warm, out;
  bad_warm.local_rotation[2].coeffs().setConstant(std::numeric_limits<float>::quiet_NaN());
  IkJob job;
  job.skeleton = &s;
  job.output = &out;
  job.warm_start = &bad_warm;
  job.settings.deterministic = true;
  CHECK(job.Run());
}

TEST_CASE("6D network outputs become orthonormal rotations; bad ones are refused", "[ik][effectors]") {
  // A known rotation: 6D = its forward and up columns, skewed by a non-orthogonal
  // up and scaled lengths, as the network produces.
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.3f, 1.0f, -0.2f).normalized()).toRotationMatrix();
  Eigen::Quaternionf q;
  REQUIRE(rotation_from_6d(2.0f * r.col(2), 0.5f * r.col(1) + 0.1f * r.col(2), q));
  CHECK((q.toRotationMatrix() - r).norm() < 1e-5f);
  CHECK_FALSE(rotation_from_6d(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(), q));
  CHECK_FALSE(rotation_from_6d(Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitZ() * 3.0f, q));

  float y[21];
  const Eigen::Vector3f hp(0.01f, -0.02f, 0.03f), wp(0.2f, -0.3f, 0.4f), tip_hand(0.15f, -0.05f, 0.02f);
  for (int i = 0; i < 3; ++i) {
    y[i] = r(i, 2);
    y[3 + i] = r(i, 1);
    y[6 + i] = hp[i];
    y[9 + i] = r(i, 2);
    y[12 + i] = r(i, 1);
    y[15 + i] = wp[i];
    y[18 + i] = tip_hand[i];
  }
  Effectors e;
  REQUIRE(decode_end_effectors(y, e) == DecodeStatus::ok);
  CHECK((e.fingertip_position_root - (r * tip_hand + wp)).norm() < 1e-5f);
  CHECK((e.head_position_root - hp).norm() == 0.0f);
  CHECK(angle_between(e.hand_rotation_root, Eigen::Quaternionf(r)) < 1e-4f);
  // One policy for a degenerate rotation: the fallback frame, reported.
  for (int i = 0; i < 3; ++i) y[12 + i] = y[9 + i] * 2.0f;  // hand up parallel to its forward
  REQUIRE(decode_end_effectors(y, e) == DecodeStatus::degenerate_rotation);
  CHECK(is_unit_quaternion(e.hand_rotation_root));
  CHECK((e.hand_rotation_root * Eigen::Vector3f::UnitZ() - r.col(2)).norm() < 1e-4f);
  const Effectors before = e;
  y[10] = std::numeric_limits<float>::quiet_NaN();
  CHECK(decode_end_effectors(y, e) == DecodeStatus::non_finite);
  CHECK(e.head_position_root == before.head_position_root);
}
