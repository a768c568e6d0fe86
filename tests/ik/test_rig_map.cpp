// Humanoid rigs (ik/rig_map.hpp, ik/rig_retarget.hpp). Independent references:
// the rig's own forward kinematics (written here, double precision, 4x4
// transforms) against the network's effectors and the solved deixis skeleton;
// the rig's construction (tests/ik/data/make_test_rig.py: right-handed, z up,
// centimetres, T-pose, random bone frames) for where its origin is; and the
// published bone lists of Mixamo, Unity's HumanBodyBones and the UE5 Mannequin.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cli/session_csv.hpp"
#include "engine/retargeter.hpp"
#include "features/scale.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/bvh_reader.hpp"
#include "ik/bvh_writer.hpp"
#include "ik/rig_bvh.hpp"
#include "ik/rig_fit.hpp"
#include "ik/rig_map.hpp"
#include "ik/rig_retarget.hpp"
#include "ik_test_support.hpp"
#include "ik/solver.hpp"
#include "support/alloc_counter.hpp"
#include "weights/default_model.hpp"

using namespace deixis::ik;

namespace {

const std::string kData = std::string(DEIXIS_SOURCE_DIR) + "/tests/ik/data/";
const std::string kRigs = std::string(DEIXIS_SOURCE_DIR) + "/ik/rigs/";

std::string slurp(const std::string& path) {
  std::string text;
  const deixis::Status st = deixis::read_file(path, text);
  INFO(st.message());
  REQUIRE(st);
  return text;
}

std::unique_ptr<Rig> load_rig_or_fail(const std::string& path) {
  auto rig = std::make_unique<Rig>();
  const deixis::Status st = load_rig_json(path, *rig);
  INFO(st.message());
  REQUIRE(st.is_ok());
  return rig;
}

// The test rig's component space (cm; x forward, y left, z up, origin on the
// floor) to the avatar's root frame (origin at the eyes, 1.60 m up), from its
// construction, not from the map.
Eigen::Vector3d test_rig_to_root(const Eigen::Vector3d& p_rig) {
  return Eigen::Vector3d(-p_rig.y(), p_rig.z(), p_rig.x()) / 100.0 - Eigen::Vector3d(0.0, 1.60, 0.0);
}

// The rig's forward kinematics, written independently of rig_skeleton.hpp:
// 4x4 transforms in double, T_b = T_parent * [R_local | offset].
std::vector<Eigen::Vector3d> rig_positions(const Rig& rig, const Eigen::Quaternionf* local) {
  std::vector<Eigen::Matrix4d> world(static_cast<std::size_t>(rig.bone_count));
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(rig.bone_count));
  for (int b = 0; b < rig.bone_count; ++b) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topLeftCorner<3, 3>() = local[b].cast<double>().normalized().toRotationMatrix();
    t.topRightCorner<3, 1>() = rig.rest_offset[static_cast<std::size_t>(b)].cast<double>();
    const int p = rig.parent[static_cast<std::size_t>(b)];
    world[static_cast<std::size_t>(b)] = p < 0 ? t : Eigen::Matrix4d(world[static_cast<std::size_t>(p)] * t);
    out[static_cast<std::size_t>(b)] = world[static_cast<std::size_t>(b)].topRightCorner<3, 1>();
  }
  return out;
}

float rotation_gap(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) { return a.angularDistance(b); }

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// The line of the rig file that describes `bone`, replaced by `line`.
std::string replace_bone_line(const std::string& text, const std::string& bone, const std::string& line) {
  const std::size_t at = text.find("{\"name\": \"" + bone + "\"");
  REQUIRE(at != std::string::npos);
  const std::size_t end = text.find('}', at);
  return text.substr(0, at) + line + text.substr(end + 1);
}

// A rig with the skeleton's proportions and bone names from `map`, in the map's
// axes, every bone frame at identity: a stand-in for the real character when
// checking a shipped map binds and drives. Bones follow the skeleton's order.
std::unique_ptr<Rig> stand_in_rig(const Skeleton& s, const RigMapDesc& map) {
  auto rig = std::make_unique<Rig>();
  rig->name = map.rig + " (stand-in)";
  std::vector<Eigen::Vector3f> rest(static_cast<std::size_t>(s.joint_count));
  std::vector<int> bone_of(static_cast<std::size_t>(s.joint_count), -1);
  for (int j = 0; j < s.joint_count; ++j) {
    const int p = s.parent[static_cast<std::size_t>(j)];
    rest[static_cast<std::size_t>(j)] =
        (p < 0 ? Eigen::Vector3f::Zero() : rest[static_cast<std::size_t>(p)]) + s.offset_parent[static_cast<std::size_t>(j)];
  }
  std::vector<int> mapped_parent(static_cast<std::size_t>(s.joint_count), -1);
  for (int j = 0; j < s.joint_count; ++j) {
    std::string bone;
    for (const RigMapEntry& e : map.joints)
      if (e.joint == s.names[static_cast<std::size_t>(j)]) bone = e.bone;
    int a = s.parent[static_cast<std::size_t>(j)];
    while (a >= 0 && bone_of[static_cast<std::size_t>(a)] < 0) a = s.parent[static_cast<std::size_t>(a)];
    if (bone.empty()) continue;
    const int b = rig->bone_count++;
    bone_of[static_cast<std::size_t>(j)] = b;
    rig->names[static_cast<std::size_t>(b)] = bone;
    const int pb = a < 0 ? -1 : bone_of[static_cast<std::size_t>(a)];
    rig->parent[static_cast<std::size_t>(b)] = pb;
    const Eigen::Vector3f from = a < 0 ? Eigen::Vector3f(0.0f, -1.60f, 0.0f) : rest[static_cast<std::size_t>(a)];
    rig->rest_offset[static_cast<std::size_t>(b)] =
        map.axes.units_per_metre * (map.axes.model_to_rig * (rest[static_cast<std::size_t>(j)] - from));
  }
  return rig;
}

}  // namespace

TEST_CASE("a rig identical to the skeleton takes the skeleton's own local rotations", "[ik][rig]") {
  // Analytic case: model axes, metres, identity rest rotations, the same
  // offsets: every correction is the identity and bone = joint.
  const Skeleton s = default_skeleton();
  RigMapDesc d;
  d.rig = "identical";
  auto rig = std::make_unique<Rig>();
  rig->name = "identical";
  for (int j = 0; j < s.joint_count; ++j) {
    rig->names[static_cast<std::size_t>(j)] = s.names[static_cast<std::size_t>(j)];
    rig->parent[static_cast<std::size_t>(j)] = s.parent[static_cast<std::size_t>(j)];
    rig->rest_offset[static_cast<std::size_t>(j)] = s.offset_parent[static_cast<std::size_t>(j)];
    RigMapEntry e;
    e.joint = e.bone = s.names[static_cast<std::size_t>(j)];
    e.field = "joints." + e.joint;
    d.joints.push_back(e);
  }
  rig->bone_count = s.joint_count;
  const deixis::Result<RigMap> map = bind_rig_map(d, "identical", s, *rig);
  INFO(map.status.message());
  REQUIRE(map);
  for (int j = 0; j < s.joint_count; ++j)
    CHECK(rotation_gap(map.value.rest_correction[static_cast<std::size_t>(j)], Eigen::Quaternionf::Identity()) < 1e-6f);
  std::mt19937 rng(7);
  auto out = std::make_unique<RigPose>();
  for (int i = 0; i < 20; ++i) {
    const SkeletonPose pose = test::natural_pose(s, rng);
    REQUIRE(retarget_to_rig(s, pose, *rig, map.value, *out) == RigRetargetStatus::ok);
    for (int j = 0; j < s.joint_count; ++j)
      CHECK(rotation_gap(out->local_rotation[static_cast<std::size_t>(j)], pose.local_rotation[static_cast<std::size_t>(j)]) <
            1e-5f);
  }
}

TEST_CASE("the test rig, driven through its map, follows the skeleton joint for joint", "[ik][rig]") {
  // Right- and left-handed skeletons (one map file serves both).
  const deixis::Hand hand = GENERATE(deixis::Hand::right, deixis::Hand::left);
  const Skeleton s = default_skeleton(1.70f, hand);
  const auto rig = load_rig_or_fail(kData + "test_rig.json");
  const deixis::Result<RigMap> map = load_rig_map(kData + "test_rig_map.json", s, *rig);
  INFO(map.status.message());
  REQUIRE(map);
  // The rig was built with the default skeleton's proportions (the premise of
  // meeting the effectors); if the skeleton changes, rerun make_test_rig.py.
  // (Leaves mapped for their direction only, such as LeftHand_End onto the
  // middle finger's first bone, may lie at another distance; the fingertip may not.)
  const auto checked = [&](int j) { return !s.is_leaf(j) || j == s.tip || j == s.find("HeadTop_End"); };
  const std::vector<Eigen::Vector3d> rest = rig_positions(*rig, rig->rest_rotation.data());
  for (int j = 1; j < s.joint_count; ++j) {
    if (!checked(j)) continue;
    const int b = map.value.bone_of_joint[static_cast<std::size_t>(j)];
    const int pb = map.value.bone_of_joint[static_cast<std::size_t>(s.parent[static_cast<std::size_t>(j)])];
    INFO("joint " << s.names[static_cast<std::size_t>(j)] << ": regenerate tests/ik/data/test_rig.json");
    REQUIRE(b >= 0);
    CHECK(std::abs((rest[static_cast<std::size_t>(b)] - rest[static_cast<std::size_t>(pb)]).norm() / 100.0 -
                   s.bone_length[static_cast<std::size_t>(j)]) < 1e-6);
  }
  // The rig's T-pose really differs from the deixis rest pose: its right hand
  // is out to the side, not hanging below the shoulder.
  const Eigen::Vector3d hand_rest = test_rig_to_root(rest[static_cast<std::size_t>(rig->find("tr_hand_r"))]);
  CHECK(hand_rest.x() > 0.6);

  // Poses of the skeleton, every joint turned up to 40 degrees (FK: the
  // reference), carried onto the rig.
  std::mt19937 rng(hand == deixis::Hand::right ? 11 : 12);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  auto out = std::make_unique<RigPose>();
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    SkeletonPose pose;
    for (int j = 0; j < s.joint_count; ++j)
      if (!s.is_leaf(j)) pose.local_rotation[static_cast<std::size_t>(j)] = quaternion_from_rotation_vector(Eigen::Vector3f(u(rng), u(rng), u(rng)));
    forward_kinematics(s, Eigen::Quaternionf::Identity(), Eigen::Vector3f::Zero(), pose.local_rotation.data(),
                       pose.rotation_world.data(), pose.position_world.data());
    REQUIRE(retarget_to_rig(s, pose, *rig, map.value, *out) == RigRetargetStatus::ok);
    const std::vector<Eigen::Vector3d> p = rig_positions(*rig, out->local_rotation.data());
    for (int j = 0; j < s.joint_count; ++j) {
      const int b = map.value.bone_of_joint[static_cast<std::size_t>(j)];
      if (b < 0 || !checked(j)) continue;
      const double e = (test_rig_to_root(p[static_cast<std::size_t>(b)]) -
                        pose.position_world[static_cast<std::size_t>(j)].cast<double>())
                           .norm();
      worst = std::max(worst, e);
    }
    // Bones deixis does not solve hold their rest rotation.
    for (int b = 0; b < rig->bone_count; ++b)
      if (map.value.joint_of_bone[static_cast<std::size_t>(b)] < 0)
        CHECK(out->local_rotation[static_cast<std::size_t>(b)].coeffs() ==
              rig->rest_rotation[static_cast<std::size_t>(b)].coeffs());
  }
  std::printf("test rig through its map, %s-handed skeleton, 200 poses: every mapped bone within %.4f mm of its joint\n",
              deixis::hand_name(hand), worst * 1e3);
  CHECK(worst < 1e-4);

  // The map's own placement of the rig agrees with its construction.
  const Eigen::Vector3f probe(12.0f, -30.0f, 140.0f);
  CHECK((map.value.rig_to_avatar_root(probe).cast<double>() - test_rig_to_root(probe.cast<double>())).norm() < 1e-6);
  CHECK((map.value.avatar_root_to_rig(map.value.rig_to_avatar_root(probe)) - probe).norm() < 1e-4f);
}

namespace {

struct SessionOffsets {
  std::size_t frames = 0;
  std::vector<double> tip, head;              // rig to the network's effectors, metres
  std::vector<double> tip_vs_ik, head_vs_ik;  // rig to the solved skeleton's joints
};

// As `deixis retarget --avatar-root 2,0,-1,90 examples/demo-session.csv` runs
// it (cli/retarget_command.cpp): the built-in model, user height 1.70, the
// user's root from the first frame, CCD, warm; then the rig through its map.
// `rig_to_root` places the rig's component in the avatar's root frame.
template <typename RigToRoot>
SessionOffsets drive_rig_on_demo_session(const Skeleton& s, const Rig& rig, const RigMap& map, int rig_tip, int rig_head,
                                         RigToRoot rig_to_root) {
  const deixis::weights::LoadResult model = deixis::weights::load_default_model();
  INFO(model.error);
  REQUIRE(model);
  std::vector<deixis::cli::SessionFrame> frames;
  std::string error;
  REQUIRE(deixis::cli::read_session_csv(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-session.csv", frames, error));
  REQUIRE(frames.size() > 100);
  deixis::RetargeterConfig config;
  config.user_root_world = deixis::calibrate_root(frames.front().user.head_position, frames.front().user.head_rotation);
  config.avatar_root_world.origin_world = Eigen::Vector3f(2.0f, 0.0f, -1.0f);
  config.avatar_root_world.yaw = 0.5f * kPi;
  config.user_scale = config.avatar_scale = deixis::scale_from_height(1.70f);
  auto retargeter = std::make_unique<deixis::Retargeter>(model.model, config);

  auto pose = std::make_unique<SkeletonPose>();
  auto rig_pose = std::make_unique<RigPose>();
  IkResidual residual;
  IkJob job;
  job.skeleton = &s;
  job.root = config.avatar_root_world;
  job.settings.algorithm = Algorithm::ccd;
  job.warm_start = pose.get();
  job.output = pose.get();
  job.residual = &residual;
  const Eigen::Matrix3d avatar_to_room = config.avatar_root_world.rotation_world().cast<double>();
  const Eigen::Vector3d avatar_origin = config.avatar_root_world.origin_world.cast<double>();
  SessionOffsets out;
  out.frames = frames.size();
  for (const deixis::cli::SessionFrame& f : frames) {
    REQUIRE(retargeter->step(f.user, f.user_target_world, f.avatar_target_world) == deixis::StepStatus::ok);
    const deixis::AvatarEffectors& e = retargeter->effectors();
    job.effectors = e.root;
    const char* why = nullptr;
    INFO("frame " << f.frame);
    REQUIRE(job.Validate(&why));
    REQUIRE(job.Run());
    REQUIRE(retarget_to_rig(s, *pose, rig, map, *rig_pose) == RigRetargetStatus::ok);
    const std::vector<Eigen::Vector3d> p = rig_positions(rig, rig_pose->local_rotation.data());
    const auto room = [&](int bone) {
      return Eigen::Vector3d(avatar_to_room * rig_to_root(p[static_cast<std::size_t>(bone)]) + avatar_origin);
    };
    const Eigen::Vector3d tip = room(rig_tip), head = room(rig_head);
    out.tip.push_back((tip - e.fingertip_position_world.cast<double>()).norm());
    out.head.push_back((head - e.head_position_world.cast<double>()).norm());
    out.tip_vs_ik.push_back((tip - pose->position_world[static_cast<std::size_t>(s.tip)].cast<double>()).norm());
    out.head_vs_ik.push_back((head - pose->position_world[static_cast<std::size_t>(s.head)].cast<double>()).norm());
  }
  return out;
}

double pct(std::vector<double> v, int q) {
  std::sort(v.begin(), v.end());
  return v[v.size() * static_cast<std::size_t>(q) / 100];
}
double worst_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

void print_offsets(const char* what, const SessionOffsets& o) {
  std::printf("%s on the demo session (%zu frames, built-in model, CCD): rig fingertip to the network's p50 %.3f p90 %.3f "
              "max %.2f mm; rig head p50 %.3f p90 %.3f max %.3f mm; rig vs solved skeleton: fingertip max %.4f, head max "
              "%.4f mm\n",
              what, o.frames, pct(o.tip, 50) * 1e3, pct(o.tip, 90) * 1e3, worst_of(o.tip) * 1e3, pct(o.head, 50) * 1e3,
              pct(o.head, 90) * 1e3, worst_of(o.head) * 1e3, worst_of(o.tip_vs_ik) * 1e3, worst_of(o.head_vs_ik) * 1e3);
}

}  // namespace

TEST_CASE("the test rig, driven through its map by the built-in model on the demo session, puts its fingertip and head "
          "on the network's effectors", "[ik][rig][session]") {
  const Skeleton s = default_skeleton(1.70f);
  const auto rig = load_rig_or_fail(kData + "test_rig.json");
  const deixis::Result<RigMap> map = load_rig_map(kData + "test_rig_map.json", s, *rig);
  INFO(map.status.message());
  REQUIRE(map);
  // The rig's origin from its construction (not the map's placement).
  const SessionOffsets o = drive_rig_on_demo_session(s, *rig, map.value, rig->find("tr_index_tip_r"), rig->find("tr_head"),
                                                     test_rig_to_root);
  print_offsets("test rig", o);
  // The rig adds nothing to what the IK leaves: within 0.01 mm of the skeleton.
  CHECK(worst_of(o.tip_vs_ik) < 1e-5);
  CHECK(worst_of(o.head_vs_ik) < 1e-5);
  // The skeleton meets the built-in model's effectors (ik_default_model_test:
  // fingertip p90 0.2 mm); the rig, driven through the map, does the same.
  CHECK(pct(o.tip, 90) < 1e-3);
  CHECK(pct(o.head, 90) < 1e-3);
}

TEST_CASE("a rig of other proportions meets the effectors through a skeleton fitted to it", "[ik][rig][session]") {
  const auto rig = load_rig_or_fail(kData + "test_rig_long_arms.json");
  const deixis::Result<RigMapDesc> desc = load_rig_map_json(kData + "test_rig_map.json");
  REQUIRE(desc);
  const deixis::Result<SkeletonDesc> fitted = fit_skeleton_to_rig(default_skeleton_desc(1.70f), desc.value, "test_rig_map.json", *rig);
  INFO(fitted.status.message());
  REQUIRE(fitted);
  Skeleton s;
  std::string error;
  REQUIRE(build_skeleton(fitted.value, "fitted", s, error));
  const deixis::Result<RigMap> map = bind_rig_map(desc.value, "test_rig_map.json", s, *rig);
  REQUIRE(map);
  // The fitted skeleton has the rig's bone lengths (its rest pose, by the
  // test's own forward kinematics), not the default's.
  const Skeleton standard = default_skeleton(1.70f);
  const std::vector<Eigen::Vector3d> rest = rig_positions(*rig, rig->rest_rotation.data());
  double largest_change = 0.0;
  for (const char* joint : {"Spine1", "Neck", "RightForeArm", "RightHand", "RightHandIndex2", "RightHandIndex4", "LeftHand"}) {
    const int j = s.find(joint);
    const int b = map.value.bone_of_joint[static_cast<std::size_t>(j)];
    const int pb = map.value.bone_of_joint[static_cast<std::size_t>(s.parent[static_cast<std::size_t>(j)])];
    INFO(joint);
    CHECK(std::abs((rest[static_cast<std::size_t>(b)] - rest[static_cast<std::size_t>(pb)]).norm() / 100.0 -
                   s.bone_length[static_cast<std::size_t>(j)]) < 1e-6);
    largest_change = std::max(largest_change, double(std::abs(s.bone_length[static_cast<std::size_t>(j)] -
                                                              standard.bone_length[static_cast<std::size_t>(j)])));
  }
  CHECK(largest_change > 0.03);  // the rig really is another body
  const auto placed = [&](const Eigen::Vector3d& p_rig) -> Eigen::Vector3d {
    return map.value.rig_to_avatar_root(p_rig.cast<float>()).cast<double>();
  };
  const SessionOffsets o =
      drive_rig_on_demo_session(s, *rig, map.value, rig->find("tr_index_tip_r"), rig->find("tr_head"), placed);
  print_offsets("long-armed rig, fitted skeleton", o);
  CHECK(worst_of(o.tip_vs_ik) < 1e-5);
  CHECK(worst_of(o.head_vs_ik) < 1e-5);
  CHECK(pct(o.tip, 90) < 1e-3);
  CHECK(pct(o.head, 90) < 1e-3);
  // Without the fit (the default skeleton driving this rig) its fingertip misses.
  const deixis::Result<RigMap> unfitted = bind_rig_map(desc.value, "test_rig_map.json", standard, *rig);
  REQUIRE(unfitted);
  const auto placed_unfitted = [&](const Eigen::Vector3d& p_rig) -> Eigen::Vector3d {
    return unfitted.value.rig_to_avatar_root(p_rig.cast<float>()).cast<double>();
  };
  const SessionOffsets u = drive_rig_on_demo_session(standard, *rig, unfitted.value, rig->find("tr_index_tip_r"),
                                                     rig->find("tr_head"), placed_unfitted);
  print_offsets("long-armed rig, default skeleton", u);
  CHECK(pct(u.tip, 50) > 0.02);
}

TEST_CASE("rest corrections written out explicitly give the same rig pose as derived ones", "[ik][rig]") {
  const Skeleton s = default_skeleton();
  const auto rig = load_rig_or_fail(kData + "test_rig.json");
  const deixis::Result<RigMap> derived = load_rig_map(kData + "test_rig_map.json", s, *rig);
  REQUIRE(derived);
  // Rewrite the map with every correction as [x, y, z, w].
  std::string text = slurp(kData + "test_rig_map.json");
  for (int j = 0; j < s.joint_count; ++j) {
    const int b = derived.value.bone_of_joint[static_cast<std::size_t>(j)];
    if (b < 0) continue;
    const Eigen::Quaternionf q = derived.value.rest_correction[static_cast<std::size_t>(j)];
    char buf[160];
    std::snprintf(buf, sizeof buf, "\"bone\": \"%s\", \"rest_correction\": [%.9g, %.9g, %.9g, %.9g]",
                  rig->names[static_cast<std::size_t>(b)].c_str(), q.x(), q.y(), q.z(), q.w());
    const std::string from = "\"bone\": \"" + rig->names[static_cast<std::size_t>(b)] + "\"";
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    const std::size_t end = text.find('}', at);
    text = text.substr(0, at) + buf + " " + text.substr(end);
  }
  const deixis::Result<RigMapDesc> desc = parse_rig_map_json(text, "explicit.json");
  INFO(desc.status.message());
  REQUIRE(desc);
  const deixis::Result<RigMap> explicit_map = bind_rig_map(desc.value, "explicit.json", s, *rig);
  REQUIRE(explicit_map);
  std::mt19937 rng(5);
  auto a = std::make_unique<RigPose>(), b = std::make_unique<RigPose>();
  for (int i = 0; i < 20; ++i) {
    const SkeletonPose pose = test::natural_pose(s, rng);
    REQUIRE(retarget_to_rig(s, pose, *rig, derived.value, *a) == RigRetargetStatus::ok);
    REQUIRE(retarget_to_rig(s, pose, *rig, explicit_map.value, *b) == RigRetargetStatus::ok);
    for (int k = 0; k < rig->bone_count; ++k)
      CHECK(rotation_gap(a->local_rotation[static_cast<std::size_t>(k)], b->local_rotation[static_cast<std::size_t>(k)]) <
            1e-5f);
  }
}

TEST_CASE("retarget_to_rig refuses a map bound elsewhere and a non-finite pose, leaving its output", "[ik][rig]") {
  const Skeleton s = default_skeleton();
  const auto rig = load_rig_or_fail(kData + "test_rig.json");
  const deixis::Result<RigMap> map = load_rig_map(kData + "test_rig_map.json", s, *rig);
  REQUIRE(map);
  auto out = std::make_unique<RigPose>();
  out->local_rotation[3] = Eigen::Quaternionf(0.5f, 0.5f, 0.5f, 0.5f);
  const RigPose before = *out;
  SkeletonPose pose;
  pose.local_rotation[5].x() = std::numeric_limits<float>::quiet_NaN();
  CHECK(retarget_to_rig(s, pose, *rig, map.value, *out) == RigRetargetStatus::non_finite_pose);
  CHECK(retarget_to_rig(s, SkeletonPose{}, *rig, RigMap{}, *out) == RigRetargetStatus::not_bound);
  auto small = std::make_unique<Rig>(*rig);
  small->bone_count -= 1;
  CHECK(retarget_to_rig(s, SkeletonPose{}, *small, map.value, *out) == RigRetargetStatus::not_bound);
  for (int b = 0; b < rig->bone_count; ++b)
    CHECK(out->local_rotation[static_cast<std::size_t>(b)].coeffs() == before.local_rotation[static_cast<std::size_t>(b)].coeffs());
}

TEST_CASE("retarget_to_rig allocates nothing and throws nothing", "[ik][rig][realtime]") {
  const Skeleton s = default_skeleton();
  const auto rig = load_rig_or_fail(kData + "test_rig.json");
  const deixis::Result<RigMap> map = load_rig_map(kData + "test_rig_map.json", s, *rig);
  REQUIRE(map);
  auto out = std::make_unique<RigPose>();
  std::mt19937 rng(3);
  std::vector<SkeletonPose> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(test::natural_pose(s, rng));
  static_assert(noexcept(retarget_to_rig(s, poses[0], *rig, map.value, *out)), "the per-frame call is noexcept");
  deixis::testing::g_counting = true;
  const long before = deixis::testing::g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  bool all_ok = true;
  for (const SkeletonPose& p : poses) all_ok = all_ok && retarget_to_rig(s, p, *rig, map.value, *out) == RigRetargetStatus::ok;
  Eigen::internal::set_is_malloc_allowed(true);
  const long after = deixis::testing::g_allocations.load();
  CHECK(all_ok);
  CHECK(after - before == 0);
  // The counter counts.
  auto* probe = new int(1);
  CHECK(deixis::testing::g_allocations.load() - after == 1);
  delete probe;
}

namespace {

struct Broken {
  const char* what;
  std::string text;
  const char* expect;  // a piece of the message: the field, and the problem
};

std::string bone_line(const std::string& name, const std::string& parent_json, const std::string& offset,
                      const std::string& rotation) {
  return "{\"name\": \"" + name + "\", \"parent\": " + parent_json + ", \"offset\": " + offset + ", \"rotation\": " + rotation +
         "}";
}

}  // namespace

TEST_CASE("every field of a rig map, broken in turn, gives its own error naming file and field", "[ik][rig][errors]") {
  const Skeleton s = default_skeleton();
  const auto rig = load_rig_or_fail(kData + "test_rig.json");
  const std::string good = slurp(kData + "test_rig_map.json");
  REQUIRE(bind_rig_map(parse_rig_map_json(good, "map.json").value, "map.json", s, *rig));
  const auto r = [&](const std::string& from, const std::string& to) { return replace_once(good, from, to); };
  const std::string arm = "\"RightArm\": { \"bone\": \"tr_upperarm_r\" }";
  const std::vector<Broken> cases = {
      {"truncated", good.substr(0, good.size() / 2), "map.json: line "},
      {"not JSON", "deixis", "not valid JSON"},
      {"top level not an object", "[1, 2]", "map.json: the top level must be an object"},
      {"duplicate key", r("\"Hips\": { \"bone\": \"tr_pelvis\" },", "\"Hips\": { \"bone\": \"tr_pelvis\" }, \"Hips\": { \"bone\": \"tr_pelvis\" },"),
       "duplicate key 'Hips'"},
      {"unknown top-level key", r("\"version\": 1,", "\"version\": 1, \"colour\": 3,"), "map.json: unknown key 'colour'"},
      {"format", r("\"deixis-rig-map\"", "\"deixis-skeleton\""), "map.json: format: must be \"deixis-rig-map\""},
      {"version", r("\"version\": 1", "\"version\": 2"), "map.json: version: 2 is not supported"},
      {"version past 32 bits", r("\"version\": 1", "\"version\": 4294967297"), "map.json: version: 4294967297 is not supported"},
      {"version not an integer", r("\"version\": 1", "\"version\": \"1\""), "map.json: version: must be an integer"},
      {"version missing", r("\"version\": 1,", ""), "map.json: version: missing"},
      {"rig", r("\"rig\": \"deixis test rig\"", "\"rig\": 5"), "map.json: rig: must be"},
      {"axes missing", r("\"axes\"", "\"axis\""), "unknown key 'axis'"},
      {"axes not an object", r("{ \"right\": \"-y\", \"up\": \"+z\", \"forward\": \"+x\", \"handedness\": \"right\" }", "[]"),
       "map.json: axes: missing object"},
      {"axes unknown key", r("\"handedness\": \"right\"", "\"handedness\": \"right\", \"left\": \"+y\""),
       "map.json: axes: unknown key 'left'"},
      {"axes.right not an axis", r("\"right\": \"-y\"", "\"right\": \"-w\""), "map.json: axes.right: must be one of"},
      {"axes.up a number", r("\"up\": \"+z\"", "\"up\": 3"), "map.json: axes.up: must be one of"},
      {"axes.forward missing", r("\"forward\": \"+x\", ", ""), "map.json: axes.forward: must be one of"},
      {"axes.up repeats axes.right", r("\"up\": \"+z\"", "\"up\": \"+y\""), "map.json: axes.up: the same rig axis as axes.right"},
      {"axes.handedness contradicts", r("\"handedness\": \"right\"", "\"handedness\": \"left\""),
       "map.json: axes.handedness: \"left\" contradicts"},
      {"axes.handedness missing", r(", \"handedness\": \"right\"", ""), "map.json: axes.handedness: must be"},
      {"units_per_metre zero", r("\"units_per_metre\": 100", "\"units_per_metre\": 0"), "map.json: units_per_metre: must be between"},
      {"units_per_metre a word", r("\"units_per_metre\": 100", "\"units_per_metre\": \"cm\""), "map.json: units_per_metre: must be a number"},
      {"units_per_metre missing", r("\"units_per_metre\": 100,", ""), "map.json: units_per_metre: missing"},
      {"joints not an object", good.substr(0, good.find("\"joints\"")) + "\"joints\": [1] }", "map.json: joints: missing, or not an object"},
      {"joints empty", good.substr(0, good.find("\"joints\"")) + "\"joints\": {} }", "map.json: joints: empty"},
      {"a joint not an object", r(arm, "\"RightArm\": \"tr_upperarm_r\""), "map.json: joints.RightArm: must be an object"},
      {"a joint's unknown key", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_r\", \"bnoe\": 1 }"),
       "map.json: joints.RightArm: unknown key 'bnoe'"},
      {"a joint's bone missing", r(arm, "\"RightArm\": { }"), "map.json: joints.RightArm.bone: missing"},
      {"a joint's bone a number", r(arm, "\"RightArm\": { \"bone\": 5 }"), "map.json: joints.RightArm.bone: must be a bone name or null"},
      {"a bone not in the rig", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_x\" }"),
       "map.json: joints.RightArm.bone: 'tr_upperarm_x' is not a bone of the rig"},
      {"a bone named twice", r("\"RightForeArm\": { \"bone\": \"tr_forearm_r\" }", "\"RightForeArm\": { \"bone\": \"tr_upperarm_r\" }"),
       "map.json: joints.RightForeArm.bone: 'tr_upperarm_r' is already the bone of joint 'RightArm'"},
      {"a joint of the skeleton missing", r("\"Spine1\": { \"bone\": \"tr_spine_c\" },", ""), "map.json: joints.Spine1: missing"},
      {"the root without a bone", r("\"Hips\": { \"bone\": \"tr_pelvis\" }", "\"Hips\": { \"bone\": null }"),
       "map.json: joints.Hips.bone: the root joint needs a bone"},
      {"a bone outside its joint's chain", r("\"RightHand\": { \"bone\": \"tr_hand_r\" }", "\"RightHand\": { \"bone\": \"tr_thumb1_l\" }"),
       "map.json: joints.RightHand.bone: 'tr_thumb1_l' is not below 'tr_forearm_r'"},
      {"rest_correction not unit", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_r\", \"rest_correction\": [0, 0, 0, 2] }"),
       "map.json: joints.RightArm.rest_correction: not a unit quaternion"},
      {"rest_correction of 3 numbers", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_r\", \"rest_correction\": [0, 0, 1] }"),
       "map.json: joints.RightArm.rest_correction: must be a quaternion [x, y, z, w]"},
      {"rest_correction with a string inside", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_r\", \"rest_correction\": [0, 0, \"1\", 0] }"),
       "map.json: joints.RightArm.rest_correction[2]: not a number"},
      {"rest_correction overflowing a float", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_r\", \"rest_correction\": [0, 0, 0, 1e40] }"),
       "map.json: joints.RightArm.rest_correction[3]: 1e+40 is out of range for a float"},
      {"rest_correction an unknown word", r(arm, "\"RightArm\": { \"bone\": \"tr_upperarm_r\", \"rest_correction\": \"guess\" }"),
       "map.json: joints.RightArm.rest_correction: must be \"align\" or [x, y, z, w]"},
      {"rest_correction without a bone", r(arm, "\"RightArm\": { \"bone\": null, \"rest_correction\": [0, 0, 0, 1] }"),
       "map.json: joints.RightArm.rest_correction: given for a joint without a bone"},
  };
  std::set<std::string> messages;
  for (const Broken& c : cases) {
    INFO(c.what);
    const deixis::Result<RigMapDesc> d = parse_rig_map_json(c.text, "map.json");
    std::string message = d.status.message();
    if (d) {
      const deixis::Result<RigMap> m = bind_rig_map(d.value, "map.json", s, *rig);
      REQUIRE_FALSE(m);
      CHECK_FALSE(m.value.valid);
      message = m.status.message();
    }
    INFO(message);
    CHECK(message.find(c.expect) != std::string::npos);
    CHECK(message.rfind("map.json", 0) == 0);
    messages.insert(message);
  }
  CHECK(messages.size() == cases.size());  // each break has a message of its own
  // A missing file names the path.
  const deixis::Result<RigMap> none = load_rig_map(kData + "no-such-map.json", s, *rig);
  CHECK_FALSE(none);
  CHECK(none.status.message().find("no-such-map.json") != std::string::npos);
}

TEST_CASE("every field of a rig file, broken in turn, gives its own error naming file and field", "[ik][rig][errors]") {
  const std::string good = slurp(kData + "test_rig.json");
  {
    auto rig = std::make_unique<Rig>();
    REQUIRE(parse_rig_json(good, "rig.json", *rig));
  }
  const std::string b_line = "{\"name\": \"tr_spine_b\"";
  const auto spine_b = [&](const std::string& line) { return replace_bone_line(good, "tr_spine_b", line); };
  const std::string parent = "\"tr_spine_a\"", offset = "[0, 0, 6]", unit = "[0, 0, 0, 1]";
  const std::vector<Broken> cases = {
      {"truncated", good.substr(0, good.size() / 3), "rig.json: line "},
      {"top level not an object", "3", "rig.json: the top level must be an object"},
      {"unknown top-level key", replace_once(good, "\"version\": 1,", "\"version\": 1, \"units\": \"cm\","), "rig.json: unknown key 'units'"},
      {"format", replace_once(good, "\"deixis-rig\"", "\"deixis-rig-map\""), "rig.json: format: must be \"deixis-rig\""},
      {"version", replace_once(good, "\"version\": 1", "\"version\": 7"), "rig.json: version: 7 is not supported"},
      {"name not a string", replace_once(good, "\"name\": \"deixis test rig", "\"name\": 1, \"x\": \"deixis test rig"), "unknown key 'x'"},
      {"bones empty", good.substr(0, good.find("\"bones\"")) + "\"bones\": [] }", "rig.json: bones: missing, or not a non-empty array"},
      {"a bone not an object", spine_b("7"), "rig.json: bones[9]: not an object"},
      {"a bone's unknown key", spine_b(bone_line("tr_spine_b", parent, offset, unit).substr(0, 1) + "\"scale\": 1, " +
                                       bone_line("tr_spine_b", parent, offset, unit).substr(1)),
       "rig.json: bones[9]: unknown key 'scale'"},
      {"a duplicate key in a bone", spine_b("{\"name\": \"tr_spine_b\", \"name\": \"x\", \"parent\": " + parent + ", \"offset\": " + offset +
                                            ", \"rotation\": " + unit + "}"),
       "duplicate key 'name'"},
      {"a bone without a name", spine_b("{\"parent\": " + parent + ", \"offset\": " + offset + ", \"rotation\": " + unit + "}"),
       "rig.json: bones[9].name: must be a non-empty string"},
      {"a bone named twice", spine_b(bone_line("tr_spine_a", parent, offset, unit)), "rig.json: bones[9] ('tr_spine_a').name: a second bone"},
      {"parent missing", spine_b("{\"name\": \"tr_spine_b\", \"offset\": " + offset + ", \"rotation\": " + unit + "}"),
       "rig.json: bones[9] ('tr_spine_b').parent: missing"},
      {"parent unknown", spine_b(bone_line("tr_spine_b", "\"tr_nowhere\"", offset, unit)),
       "rig.json: bones[9] ('tr_spine_b').parent: 'tr_nowhere' is not a bone listed before it"},
      {"parent listed after", spine_b(bone_line("tr_spine_b", "\"tr_chest\"", offset, unit)),
       "rig.json: bones[9] ('tr_spine_b').parent: 'tr_chest' is not a bone listed before it"},
      {"parent a number", spine_b(bone_line("tr_spine_b", "4", offset, unit)), "rig.json: bones[9] ('tr_spine_b').parent: must be a bone name or null"},
      {"offset missing", spine_b("{\"name\": \"tr_spine_b\", \"parent\": " + parent + ", \"rotation\": " + unit + "}"),
       "rig.json: bones[9] ('tr_spine_b').offset: missing"},
      {"offset of 2 numbers", spine_b(bone_line("tr_spine_b", parent, "[0, 6]", unit)),
       "rig.json: bones[9] ('tr_spine_b').offset: must be an array of 3 numbers"},
      {"offset with null", spine_b(bone_line("tr_spine_b", parent, "[0, null, 6]", unit)),
       "rig.json: bones[9] ('tr_spine_b').offset[1]: not a number"},
      {"offset overflowing", spine_b(bone_line("tr_spine_b", parent, "[0, 0, 1e39]", unit)),
       "rig.json: bones[9] ('tr_spine_b').offset[2]: 1e+39 is out of range for a float"},
      {"rotation missing", spine_b("{\"name\": \"tr_spine_b\", \"parent\": " + parent + ", \"offset\": " + offset + "}"),
       "rig.json: bones[9] ('tr_spine_b').rotation: missing"},
      {"rotation not unit", spine_b(bone_line("tr_spine_b", parent, offset, "[0.5, 0, 0, 0.5]")),
       "rig.json: bones[9] ('tr_spine_b').rotation: not a unit quaternion"},
      {"rotation of 3 numbers", spine_b(bone_line("tr_spine_b", parent, offset, "[0, 0, 1]")),
       "rig.json: bones[9] ('tr_spine_b').rotation: must be a quaternion [x, y, z, w]"},
  };
  REQUIRE(good.find(b_line) != std::string::npos);
  std::set<std::string> messages;
  for (const Broken& c : cases) {
    INFO(c.what);
    auto rig = std::make_unique<Rig>();
    const deixis::Status st = parse_rig_json(c.text, "rig.json", *rig);
    INFO(st.message());
    CHECK_FALSE(st);
    CHECK(rig->bone_count == 0);  // nothing half-read is left behind
    CHECK(st.message().find(c.expect) != std::string::npos);
    CHECK(st.message().rfind("rig.json", 0) == 0);
    messages.insert(st.message());
  }
  CHECK(messages.size() == cases.size());
  auto rig = std::make_unique<Rig>();
  const deixis::Status missing = load_rig_json(kData + "no-such-rig.json", *rig);
  CHECK_FALSE(missing);
  CHECK(missing.message().find("no-such-rig.json") != std::string::npos);
}

namespace {

// The rigs' published bone names (not read from the maps): Mixamo's skeleton
// (as downloaded from mixamo.com), Unity's HumanBodyBones enumeration, and the
// UE5 Mannequin's (SK_Mannequin) body and hand bones.
std::set<std::string> mixamo_bones() {
  std::set<std::string> out;
  for (const char* n : {"Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "HeadTop_End", "LeftEye", "RightEye"})
    out.insert(std::string("mixamorig:") + n);
  for (const std::string side : {"Left", "Right"}) {
    for (const char* n : {"Shoulder", "Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "ToeBase", "Toe_End"})
      out.insert("mixamorig:" + side + n);
    for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
      for (int k = 1; k <= 4; ++k) out.insert("mixamorig:" + side + "Hand" + f + std::to_string(k));
  }
  return out;
}

std::set<std::string> unity_humanoid_bones() {
  std::set<std::string> out = {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head", "Jaw", "LeftEye", "RightEye"};
  for (const std::string side : {"Left", "Right"}) {
    for (const char* n : {"UpperLeg", "LowerLeg", "Foot", "Toes", "Shoulder", "UpperArm", "LowerArm", "Hand"}) out.insert(side + n);
    for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Little"})
      for (const char* k : {"Proximal", "Intermediate", "Distal"}) out.insert(side + f + k);
  }
  return out;
}

std::set<std::string> ue5_mannequin_bones() {
  std::set<std::string> out = {"root", "pelvis", "spine_01", "spine_02", "spine_03", "spine_04", "spine_05", "neck_01",
                               "neck_02", "head", "ik_foot_root", "ik_hand_root", "ik_hand_gun", "interaction", "center_of_mass"};
  for (const std::string s : {"_l", "_r"}) {
    for (const char* n : {"clavicle", "upperarm", "lowerarm", "hand", "thigh", "calf", "foot", "ball", "upperarm_twist_01",
                          "upperarm_twist_02", "lowerarm_twist_01", "lowerarm_twist_02", "thigh_twist_01", "thigh_twist_02",
                          "calf_twist_01", "calf_twist_02", "thumb_01", "thumb_02", "thumb_03", "ik_foot", "ik_hand"})
      out.insert(n + s);
    for (const char* f : {"index", "middle", "ring", "pinky"})
      for (const char* k : {"_metacarpal", "_01", "_02", "_03"}) out.insert(f + std::string(k) + s);
  }
  return out;
}

}  // namespace

TEST_CASE("the three shipped maps load, name only bones of their rig, and drive a rig of that naming", "[ik][rig][shipped]") {
  struct Shipped {
    const char* file;
    std::set<std::string> bones;
    bool right_handed;
    Eigen::Vector3f up_in_rig;
    float units_per_metre;
  };
  const std::vector<Shipped> shipped = {
      {"mixamo.json", mixamo_bones(), true, Eigen::Vector3f::UnitY(), 100.0f},
      {"unity_humanoid.json", unity_humanoid_bones(), false, Eigen::Vector3f::UnitY(), 1.0f},
      {"ue5_mannequin.json", ue5_mannequin_bones(), false, Eigen::Vector3f::UnitZ(), 100.0f},
  };
  for (const Shipped& m : shipped) {
    INFO(m.file);
    const deixis::Result<RigMapDesc> d = load_rig_map_json(kRigs + m.file);
    INFO(d.status.message());
    REQUIRE(d);
    CHECK(d.value.axes.right_handed() == m.right_handed);
    CHECK(d.value.axes.units_per_metre == m.units_per_metre);
    CHECK((d.value.axes.model_to_rig * Eigen::Vector3f::UnitY() - m.up_in_rig).norm() == 0.0f);
    std::set<std::string> named;
    for (const RigMapEntry& e : d.value.joints) {
      if (e.bone.empty()) continue;
      INFO("joint " << e.joint << " -> bone " << e.bone);
      CHECK(m.bones.count(e.bone) == 1);
      CHECK(named.insert(e.bone).second);
    }
    // Both hands: every joint of the right- and the left-handed default skeleton.
    for (const deixis::Hand hand : {deixis::Hand::right, deixis::Hand::left}) {
      const Skeleton s = default_skeleton(1.70f, hand);
      const auto rig = stand_in_rig(s, d.value);
      const deixis::Result<RigMap> map = bind_rig_map(d.value, m.file, s, *rig);
      INFO(map.status.message());
      REQUIRE(map);
      // Driven: the stand-in rig's bones go where the skeleton's joints go.
      std::mt19937 rng(hand == deixis::Hand::right ? 1 : 2);
      auto out = std::make_unique<RigPose>();
      double worst = 0.0;
      for (int i = 0; i < 20; ++i) {
        SkeletonPose pose;
        std::uniform_real_distribution<float> u(-0.6f, 0.6f);
        for (int j = 0; j < s.joint_count; ++j)
          if (!s.is_leaf(j)) pose.local_rotation[static_cast<std::size_t>(j)] = quaternion_from_rotation_vector(Eigen::Vector3f(u(rng), u(rng), u(rng)));
        forward_kinematics(s, Eigen::Quaternionf::Identity(), Eigen::Vector3f::Zero(), pose.local_rotation.data(),
                           pose.rotation_world.data(), pose.position_world.data());
        REQUIRE(retarget_to_rig(s, pose, *rig, map.value, *out) == RigRetargetStatus::ok);
        const std::vector<Eigen::Vector3d> p = rig_positions(*rig, out->local_rotation.data());
        for (int j = 0; j < s.joint_count; ++j) {
          const int b = map.value.bone_of_joint[static_cast<std::size_t>(j)];
          if (b < 0) continue;
          const Eigen::Vector3f in_root = map.value.rig_to_avatar_root(p[static_cast<std::size_t>(b)].cast<float>());
          worst = std::max(worst, double((in_root - pose.position_world[static_cast<std::size_t>(j)]).norm()));
        }
      }
      CHECK(worst < 1e-5);
    }
  }
}

TEST_CASE("a rig read from a BVH file takes the BVH writer's own rotations", "[ik][rig][bvh]") {
  // Independent reference: write_bvh's conversion to right-handed axes (z
  // negated) and the BVH reader's forward kinematics of each written frame.
  const Skeleton s = default_skeleton();
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<SkeletonPose> poses(12);
  for (SkeletonPose& pose : poses) {
    for (int j = 0; j < s.joint_count; ++j)
      if (!s.is_leaf(j)) pose.local_rotation[static_cast<std::size_t>(j)] = quaternion_from_rotation_vector(Eigen::Vector3f(u(rng), u(rng), u(rng)));
    forward_kinematics(s, Eigen::Quaternionf::Identity(), Eigen::Vector3f::Zero(), pose.local_rotation.data(),
                       pose.rotation_world.data(), pose.position_world.data());
  }
  const std::string path = std::string(DEIXIS_BINARY_DIR) + "/tests/ik/rig_map_test.bvh";
  BvhOptions options;
  options.axes = BvhAxes::right_handed;
  std::string error;
  REQUIRE(write_bvh(path, s, poses.data(), poses.size(), options, error));
  BvhFile bvh;
  REQUIRE(read_bvh(path, bvh, error));
  auto rig = std::make_unique<Rig>();
  const deixis::Status st = load_rig_bvh(path, *rig);
  INFO(st.message());
  REQUIRE(st);
  REQUIRE(rig->bone_count == static_cast<int>(bvh.joints.size()));
  const deixis::Result<RigMapDesc> desc = parse_rig_map_json(R"({
    "format": "deixis-rig-map", "version": 1, "rig": "BVH written right-handed",
    "axes": { "right": "+x", "up": "+y", "forward": "-z", "handedness": "right" },
    "units_per_metre": 1,
    "joints": { "Hips": { "bone": "Hips" }, "Spine": { "bone": "Spine" }, "Spine1": { "bone": "Spine1" },
      "Spine2": { "bone": "Spine2" }, "Neck": { "bone": "Neck" }, "Head": { "bone": "Head" },
      "RightShoulder": { "bone": "RightShoulder" }, "RightArm": { "bone": "RightArm" },
      "RightForeArm": { "bone": "RightForeArm" }, "RightHand": { "bone": "RightHand" },
      "RightHandIndex1": { "bone": "RightHandIndex1" }, "RightHandIndex2": { "bone": "RightHandIndex2" },
      "RightHandIndex3": { "bone": "RightHandIndex3" }, "LeftShoulder": { "bone": "LeftShoulder" },
      "LeftArm": { "bone": "LeftArm" }, "LeftForeArm": { "bone": "LeftForeArm" }, "LeftHand": { "bone": "LeftHand" } } })",
                                                             "bvh-map.json");
  INFO(desc.status.message());
  REQUIRE(desc);
  const deixis::Result<RigMap> map = bind_rig_map(desc.value, "bvh-map.json", s, *rig);
  INFO(map.status.message());
  REQUIRE(map);
  auto out = std::make_unique<RigPose>();
  double worst = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    REQUIRE(retarget_to_rig(s, poses[i], *rig, map.value, *out) == RigRetargetStatus::ok);
    const std::vector<Eigen::Vector3d> ours = rig_positions(*rig, out->local_rotation.data());
    const std::vector<Eigen::Vector3d> theirs = bvh_positions(bvh, static_cast<int>(i));
    for (int b = 0; b < rig->bone_count; ++b)  // relative to the root: the BVH's root channels place it in the room
      worst = std::max(worst, ((ours[static_cast<std::size_t>(b)] - ours[0]) - (theirs[static_cast<std::size_t>(b)] - theirs[0])).norm());
  }
  std::printf("rig from a right-handed BVH, %zu frames: every joint and end site within %.4f mm of the BVH's own FK\n",
              poses.size(), worst * 1e3);
  CHECK(worst < 1e-5);
  // A BVH that is not one names the file.
  const deixis::Status bad = load_rig_bvh(kData + "test_rig.json", *rig);
  CHECK_FALSE(bad);
  CHECK(bad.message().find("test_rig.json") != std::string::npos);
  CHECK(rig->bone_count == 0);
}

TEST_CASE("a rig whose mapped bones coincide at rest asks for an explicit rest correction", "[ik][rig][errors]") {
  const Skeleton s = default_skeleton();
  std::string text = slurp(kData + "test_rig.json");
  // tr_spine_b and tr_spine_c moved onto tr_spine_a: Spine's direction is lost.
  for (const char* bone : {"tr_spine_b", "tr_spine_c"}) {
    const std::size_t at = text.find(std::string("{\"name\": \"") + bone + "\"");
    REQUIRE(at != std::string::npos);
    const std::size_t offset = text.find("\"offset\": [", at);
    const std::size_t close = text.find(']', offset);
    text = text.substr(0, offset) + "\"offset\": [0, 0, 0" + text.substr(close);
  }
  auto rig = std::make_unique<Rig>();
  REQUIRE(parse_rig_json(text, "rig.json", *rig));
  const deixis::Result<RigMapDesc> desc = load_rig_map_json(kData + "test_rig_map.json");
  REQUIRE(desc);
  const deixis::Result<RigMap> map = bind_rig_map(desc.value, "map.json", s, *rig);
  INFO(map.status.message());
  CHECK_FALSE(map);
  CHECK(map.status.message().find("map.json: joints.Spine: bones 'tr_spine_a' and 'tr_spine_c' are at one place at rest") == 0);
}

TEST_CASE("damaged rig and map files never crash the loaders", "[ik][rig][errors]") {
  // Random byte changes, insertions, deletions and truncations of both files:
  // each load ends with a status (ok or a message naming the file); a map that
  // parses binds or says why. Run under ASan/UBSan by tests/run_all.sh.
  const Skeleton s = default_skeleton();
  const std::string rig_text = slurp(kData + "test_rig.json");
  const std::string map_text = slurp(kData + "test_rig_map.json");
  const auto good_rig = load_rig_or_fail(kData + "test_rig.json");
  std::mt19937 rng(99);
  const std::string alphabet = "{}[]\",:0123456789.-+eE nulltruefalse\\x\n\t\x01\xff";
  const auto damage = [&](std::string t) {
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !t.empty(); ++k) {
      const std::size_t at = rng() % t.size();
      switch (rng() % 4) {
        case 0: t[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: t.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        case 2: t.erase(at, 1 + rng() % 8); break;
        default: t.resize(at); break;
      }
    }
    return t;
  };
  int rig_ok = 0, map_ok = 0, bound = 0;
  auto rig = std::make_unique<Rig>();
  for (int i = 0; i < 1500; ++i) {
    const deixis::Status st = parse_rig_json(damage(rig_text), "rig.json", *rig);
    if (st) {
      ++rig_ok;
    } else {
      CHECK(st.message().rfind("rig.json", 0) == 0);
    }
    const deixis::Result<RigMapDesc> d = parse_rig_map_json(damage(map_text), "map.json");
    if (!d) {
      CHECK(d.status.message().rfind("map.json", 0) == 0);
      continue;
    }
    ++map_ok;
    const deixis::Result<RigMap> m = bind_rig_map(d.value, "map.json", s, *good_rig);
    if (m) {
      ++bound;
      CHECK(m.value.valid);
    } else {
      CHECK(m.status.message().rfind("map.json: ", 0) == 0);
    }
  }
  std::printf("damaged files: %d of 1500 rigs and %d maps still parsed (%d bound); every other load said why\n", rig_ok,
              map_ok, bound);
}
