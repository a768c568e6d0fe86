// The built-in model and the default skeleton agree: the model's hand frame is
// the one the skeleton expects (the official checkpoints' convention: the
// fingertip lies along the hand's right axis), and the skeleton meets the
// model's end effectors on the demo session, frame after frame, warm-started as
// `deixis retarget` runs it. Independent reference: the network's own outputs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "engine/retargeter.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/effectors.hpp"
#include "ik/solver.hpp"
#include "ik_test_support.hpp"
#include "support/demo_session_acts.hpp"
#include "weights/default_model.hpp"

using namespace deixis;
using namespace deixis::ik;

namespace {

struct SessionOutputs {
  std::vector<deixis::NetworkOutput> y;
};

SessionOutputs default_model_on_demo_session(deixis::Hand hand = deixis::Hand::right) {
  const deixis::weights::LoadResult model = deixis::weights::load_default_model();
  INFO(model.error);
  REQUIRE(model);
  deixis::RetargeterConfig config;
  config.user_root_world.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  config.user_hand = hand;
  auto frames = deixis::testing::synthetic_session(deixis::testing::demo_session_acts(), config.user_root_world,
                                                   config.avatar_root_world, 1.0f);
  if (hand == deixis::Hand::left)
    frames = deixis::testing::mirrored_session(frames, config.user_root_world, config.avatar_root_world);
  deixis::Retargeter retargeter(model.model, config);
  SessionOutputs out;
  for (const auto& f : frames) {
    REQUIRE(retargeter.step(f.user, f.user_target_world, f.avatar_target_world) == deixis::StepStatus::ok);
    out.y.push_back(retargeter.effectors().y);
  }
  return out;
}

float percentile(std::vector<float> v, int p) {
  std::sort(v.begin(), v.end());
  return v[v.size() * static_cast<size_t>(p) / 100];
}

}  // namespace

TEST_CASE("the built-in model's fingertip lies along its hand's right axis", "[ik][default-model]") {
  const SessionOutputs s = default_model_on_demo_session();
  float worst_cos = 1.0f;
  for (const deixis::NetworkOutput& y : s.y) {
    const Eigen::Vector3f tip_in_hand = y.segment<3>(18);
    worst_cos = std::min(worst_cos, tip_in_hand.normalized().x());
  }
  std::printf("built-in model: fingertip direction in the hand frame, smallest x component %.3f over %zu frames\n",
              worst_cos, s.y.size());
  CHECK(worst_cos > 0.9f);
}

TEST_CASE("the default skeleton meets the built-in model's end effectors on the demo session", "[ik][default-model]") {
  // Right-handed, and the same session performed with the left hand (mirrored
  // through the right-handed model; the left-handed default skeleton).
  const deixis::Hand hand = GENERATE(deixis::Hand::right, deixis::Hand::left);
  const SessionOutputs s = default_model_on_demo_session(hand);
  const Skeleton skeleton = default_skeleton(1.70f, hand == deixis::Hand::left ? Hand::left : Hand::right);
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  SkeletonPose pose;
  IkResidual r;
  IkJob job = test::warm_job(skeleton, alg, pose, r);
  std::vector<float> tip, wrist, rotation;
  for (const deixis::NetworkOutput& y : s.y) {
    REQUIRE(decode_end_effectors(y.data(), job.effectors) == DecodeStatus::ok);
    REQUIRE(job.Run());
    tip.push_back(r.tip_m);
    wrist.push_back(r.hand_position_m);
    rotation.push_back(std::max(r.head_rotation_rad, r.hand_rotation_rad));
  }
  std::printf("%s, %s hand, on the built-in model's demo session (%zu frames): fingertip p50 %.2f p90 %.2f mm, wrist "
              "p50 %.2f p90 %.2f mm, rotation p90 %.2f deg\n",
              alg == Algorithm::fabrik ? "FABRIK" : "CCD", hand == deixis::Hand::left ? "left" : "right", tip.size(), percentile(tip, 50) * 1e3f,
              percentile(tip, 90) * 1e3f, percentile(wrist, 50) * 1e3f, percentile(wrist, 90) * 1e3f,
              rad_to_deg(percentile(rotation, 90)));
  CHECK(percentile(tip, 90) < 1e-3f);
  CHECK(percentile(wrist, 90) < 0.01f);
  CHECK(percentile(rotation, 90) < deg_to_rad(1.0f));
}
