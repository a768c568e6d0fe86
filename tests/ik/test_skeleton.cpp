// Skeletons: the built-in default (proportions, height scaling, mirroring), the
// checks on a description, joint limits (swing-twist), and the JSON file format.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "ik/default_skeleton.hpp"
#include "ik/joint_limits.hpp"
#include "ik/pose.hpp"
#include "ik/skeleton_json.hpp"
#include "ik_test_support.hpp"

using namespace deixis;
using namespace deixis::ik;

namespace {
SkeletonPose rest_pose(const Skeleton& s) {
  SkeletonPose p;
  forward_kinematics(s, RootFrame{}, p);
  return p;
}
bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }
std::string temp_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/ik_test_" + name; }
}  // namespace

TEST_CASE("default skeleton: head at the root origin, eyes 1.60 m up for 1.70 m, scaled with height", "[ik][skeleton]") {
  for (float height : {1.50f, 1.70f, 1.95f}) {
    const Skeleton s = default_skeleton(height);
    REQUIRE(s.valid);
    CHECK(s.joint_count == 20);
    CHECK(s.names[0] == "Hips");
    const SkeletonPose p = rest_pose(s);
    CHECK(p.position_world[static_cast<size_t>(s.head)].norm() < 1e-6f);  // root origin = head at rest
    // The floor lies 1.60 m * height / 1.70 m below the eyes; the pelvis is above it, below the root.
    const float eye_height = kDefaultEyeHeightM * height / kDefaultHeightM;
    CHECK(p.position_world[0].y() < -0.3f * height);
    CHECK(p.position_world[0].y() > -eye_height + 0.4f * height);
    // Arm span proportional to height: shoulder to fingertip scales linearly.
    const float arm = (p.position_world[static_cast<size_t>(s.tip)] - p.position_world[static_cast<size_t>(s.find("RightArm"))]).norm();
    const Skeleton ref = default_skeleton();
    const SkeletonPose pr = rest_pose(ref);
    const float arm_ref = (pr.position_world[static_cast<size_t>(ref.tip)] - pr.position_world[static_cast<size_t>(ref.find("RightArm"))]).norm();
    CHECK(arm == Approx(arm_ref * height / kDefaultHeightM).epsilon(1e-5));
  }
  // The structure: chest branches into neck and clavicles; the finger under the wrist.
  const Skeleton s = default_skeleton();
  CHECK(s.names[static_cast<size_t>(s.sub_base)] == "Spine2");
  CHECK(s.trunk.size == 4);
  CHECK(s.head_branch.size == 3);
  CHECK(s.arm_branch.size == 5);
  CHECK(s.finger.size == 5);
  CHECK(s.is_leaf(s.tip));
  CHECK_FALSE(default_skeleton(0.2f).valid);  // out of range: not built, never thrown
  CHECK_FALSE(default_skeleton(2.6f).valid);
}

TEST_CASE("left-handed default is the mirror image of the right-handed one", "[ik][skeleton]") {
  const Skeleton r = default_skeleton(1.7f, Hand::right), l = default_skeleton(1.7f, Hand::left);
  REQUIRE(l.valid);
  CHECK(l.side == Hand::left);
  CHECK(l.names[static_cast<size_t>(l.wrist)] == "LeftHand");
  CHECK(l.names[static_cast<size_t>(l.tip)] == "LeftHandIndex4");
  // Posing both with mirrored rotations (S q S: quaternion (w, x, -y, -z)) gives mirrored positions.
  std::mt19937 rng(2);
  const SkeletonPose pr = test::random_pose(r, rng, 0.6f);
  SkeletonPose pl;
  for (int j = 0; j < r.joint_count; ++j) {
    const std::string name = r.names[static_cast<size_t>(j)];
    std::string mirrored = name;
    if (name.rfind("Right", 0) == 0) mirrored = "Left" + name.substr(5);
    else if (name.rfind("Left", 0) == 0) mirrored = "Right" + name.substr(4);
    const int jl = l.find(mirrored);
    REQUIRE(jl >= 0);
    const Eigen::Quaternionf q = pr.local_rotation[static_cast<size_t>(j)];
    pl.local_rotation[static_cast<size_t>(jl)] = Eigen::Quaternionf(q.w(), q.x(), -q.y(), -q.z());
  }
  forward_kinematics(l, RootFrame{}, pl);
  const Eigen::Vector3f flip(-1.0f, 1.0f, 1.0f);
  CHECK((pl.position_world[static_cast<size_t>(l.tip)] - pr.position_world[static_cast<size_t>(r.tip)].cwiseProduct(flip)).norm() < 1e-5f);
  CHECK((pl.position_world[static_cast<size_t>(l.head)] - pr.position_world[static_cast<size_t>(r.head)].cwiseProduct(flip)).norm() < 1e-5f);
  // Mirrored limits accept exactly the mirrored rotations.
  for (int j = 0; j < r.joint_count; ++j) {
    const std::string name = r.names[static_cast<size_t>(j)];
    std::string mirrored = name;
    if (name.rfind("Right", 0) == 0) mirrored = "Left" + name.substr(5);
    else if (name.rfind("Left", 0) == 0) mirrored = "Right" + name.substr(4);
    const int jl = l.find(mirrored);
    CHECK(within_limits(pl.local_rotation[static_cast<size_t>(jl)], l.limits[static_cast<size_t>(jl)], 1e-4f) ==
          within_limits(pr.local_rotation[static_cast<size_t>(j)], r.limits[static_cast<size_t>(j)], 1e-4f));
  }
}

TEST_CASE("swing-twist limits: decomposition round trip, clamping lands inside and keeps what is inside", "[ik][limits]") {
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  JointLimits lim;
  lim.min_rad = Eigen::Vector3f(-1.0f, -0.4f, -0.2f);
  lim.max_rad = Eigen::Vector3f(0.5f, 0.4f, 1.2f);
  lim.twist_axis = 1;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Quaternionf q = Eigen::Quaternionf(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3f a = swing_twist_angles(q, lim.twist_axis);
    CHECK(angle_between(from_swing_twist_angles(a, lim.twist_axis), q) < 1e-3f);
    // The independent decomposition (shortest swing of the twist axis) agrees.
    CHECK((test::independent_swing_twist(q, lim.twist_axis) - a).norm() < 2e-3f);
    const Eigen::Quaternionf c = clamp_to_limits(q, lim);
    CHECK(within_limits(c, lim, 1e-4f));
    if (within_limits(q, lim, 0.0f)) CHECK(angle_between(c, q) < 1e-5f);
    CHECK(angle_between(clamp_to_limits(c, lim), c) < 1e-4f);  // idempotent
  }
}

namespace {
SkeletonDesc small_desc() {
  SkeletonDesc d = default_skeleton_desc();
  return d;
}
std::string build_error(const SkeletonDesc& d) {
  Skeleton s;
  std::string error;
  CHECK_FALSE(build_skeleton(d, "avatar.json", s, error));
  CHECK_FALSE(s.valid);
  return error;
}
}  // namespace

TEST_CASE("inconsistent skeleton descriptions are refused with a clear error", "[ik][skeleton]") {
  SECTION("unknown parent") {
    SkeletonDesc d = small_desc();
    d.joints[9].parent = "RightArmm";
    const std::string e = build_error(d);
    CHECK(contains(e, "avatar.json"));
    CHECK(contains(e, "RightForeArm"));
    CHECK(contains(e, "unknown parent 'RightArmm'"));
  }
  SECTION("cycle") {
    SkeletonDesc d = small_desc();
    d.joints[1].parent = "Spine2";  // Spine -> Spine2 -> Spine1 -> Spine
    const std::string e = build_error(d);
    CHECK(contains(e, "cycle"));
    CHECK(contains(e, "Spine"));
  }
  SECTION("self parent") {
    SkeletonDesc d = small_desc();
    d.joints[4].parent = "Neck";
    CHECK(contains(build_error(d), "'Neck' is its own parent"));
  }
  SECTION("zero bone") {
    SkeletonDesc d = small_desc();
    d.joints[9].offset.setZero();
    const std::string e = build_error(d);
    CHECK(contains(e, "RightForeArm"));
    CHECK(contains(e, "zero-length bone"));
  }
  SECTION("limits out of range") {
    SkeletonDesc d = small_desc();
    d.joints[8].limit_max_deg.y() = 200.0f;
    CHECK(contains(build_error(d), "'RightArm': limits out of range on y"));
    d = small_desc();
    d.joints[8].limit_min_deg.x() = 10.0f;  // rest pose excluded
    CHECK(contains(build_error(d), "limits out of range on x"));
    d = small_desc();
    d.joints[8].limit_min_deg.z() = 50.0f;
    d.joints[8].limit_max_deg.z() = 40.0f;
    CHECK(contains(build_error(d), "limits out of range on z"));
  }
  SECTION("duplicate names, two roots, missing effectors, tip not under the wrist") {
    SkeletonDesc d = small_desc();
    d.joints[5].name = "Neck";
    CHECK(contains(build_error(d), "'Neck' is defined twice"));
    d = small_desc();
    d.joints[7].parent = "";
    CHECK(contains(build_error(d), "two root joints"));
    d = small_desc();
    d.wrist = "RightPalm";
    CHECK(contains(build_error(d), "effector 'wrist': joint 'RightPalm' is not in the file"));
    d = small_desc();
    d.tip = "LeftHand_End";
    CHECK(contains(build_error(d), "not a descendant of the wrist"));
    d = small_desc();
    d.joints.clear();
    CHECK(contains(build_error(d), "no joints"));
  }
  SECTION("joints may come in any order") {
    SkeletonDesc d = small_desc();
    std::reverse(d.joints.begin(), d.joints.end());
    Skeleton s;
    std::string error;
    REQUIRE(build_skeleton(d, "reversed", s, error));
    for (int j = 1; j < s.joint_count; ++j) CHECK(s.parent[static_cast<size_t>(j)] < j);
    const SkeletonPose a = rest_pose(s), b = rest_pose(default_skeleton());
    CHECK((a.position_world[static_cast<size_t>(s.tip)] - b.position_world[static_cast<size_t>(default_skeleton().tip)]).norm() < 1e-6f);
  }
}

TEST_CASE("skeleton JSON: the default round-trips through a file", "[ik][skeleton][json]") {
  const Skeleton s = default_skeleton(1.62f, Hand::left);
  const std::string path = temp_path("skeleton.json");
  std::string error;
  REQUIRE(write_skeleton_json(path, describe(s), error));
  Skeleton back;
  REQUIRE(load_skeleton_json(path, back, error));
  REQUIRE(back.joint_count == s.joint_count);
  CHECK(back.side == Hand::left);
  for (int j = 0; j < s.joint_count; ++j) {
    const size_t k = static_cast<size_t>(j);
    CHECK(back.names[k] == s.names[k]);
    CHECK(back.parent[k] == s.parent[k]);
    CHECK((back.offset_parent[k] - s.offset_parent[k]).norm() < 1e-6f);
    CHECK((back.limits[k].min_rad - s.limits[k].min_rad).norm() < 1e-5f);
    CHECK((back.limits[k].max_rad - s.limits[k].max_rad).norm() < 1e-5f);
  }
  CHECK(angle_between(back.hand_frame_in_joint, s.hand_frame_in_joint) < 1e-5f);
  std::remove(path.c_str());
}

TEST_CASE("skeleton JSON: bad files are refused naming the file and the problem", "[ik][skeleton][json]") {
  const std::string good = skeleton_json_text(default_skeleton_desc());
  auto error_for = [](const std::string& text) {
    Skeleton s;
    std::string error;
    CHECK_FALSE(parse_skeleton_json(text, "bad.json", s, error));
    CHECK(contains(error, "bad.json"));
    return error;
  };
  CHECK(contains(error_for(good.substr(0, good.size() / 2)), "not valid JSON"));  // truncated
  CHECK(contains(error_for("[1, 2]"), "top level"));
  CHECK(contains(error_for("{}"), "'format'"));
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    return t;
  };
  CHECK(contains(error_for(edit("\"version\": 1", "\"version\": 2")), "'version'"));
  CHECK(contains(error_for(edit("\"parent\": \"RightArm\"", "\"parent\": \"Nope\"")), "unknown parent 'Nope'"));
  CHECK(contains(error_for(edit("\"parent\": \"RightArm\"", "\"parent\": 5")), "'parent' must be"));
  CHECK(contains(error_for(edit("\"units\": \"m\"", "\"units\": \"cm\"")), "'units'"));
  CHECK(contains(error_for(edit("\"tip\": \"RightHandIndex4\"", "\"tip\": 3")), "effectors.tip"));
  Skeleton s;
  std::string error;
  CHECK_FALSE(load_skeleton_json(temp_path("does-not-exist.json"), s, error));
  CHECK(contains(error, "does-not-exist.json"));
  CHECK(contains(error, "cannot open"));
}
