// BVH: a retargeted motion written and read back (our own reader) gives the same
// joint positions within 0.1 mm; the file follows the format; bad files are refused.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ik/bvh_reader.hpp"
#include "ik/bvh_writer.hpp"
#include "ik/solver.hpp"
#include "ik_test_support.hpp"

using namespace deixis;
using namespace deixis::ik;

namespace {

std::string temp_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/ik_test_" + name; }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A retargeted session: a motion through natural poses, solved frame by frame
// (warm start), the avatar standing somewhere in its room.
std::vector<SkeletonPose> session(const Skeleton& s, const RootFrame& root, int frames) {
  std::mt19937 rng(17);
  std::vector<SkeletonPose> out(static_cast<size_t>(frames));
  SkeletonPose a = test::natural_pose(s, rng), b = test::natural_pose(s, rng);
  for (int f = 0; f < frames; ++f) {
    if (f % 20 == 0 && f > 0) {
      a = b;
      b = test::natural_pose(s, rng);
    }
    IkJob job;
    job.skeleton = &s;
    job.effectors = test::effectors_of(s, test::blend(s, a, b, static_cast<float>(f % 20) / 20.0f));
    job.root = root;
    job.settings.algorithm = Algorithm::ccd;
    job.warm_start = f > 0 ? &out[static_cast<size_t>(f - 1)] : nullptr;
    job.output = &out[static_cast<size_t>(f)];
    REQUIRE(job.Run());
  }
  return out;
}

// Skeleton joints in BVH order (our writer emits them depth-first, which for a
// topologically sorted skeleton is not file order): match by name / end site.
int bvh_index(const BvhFile& f, const Skeleton& s, int j) {
  const std::string name = s.is_leaf(j) ? s.names[static_cast<size_t>(s.parent[static_cast<size_t>(j)])] + "/End Site"
                                        : s.names[static_cast<size_t>(j)];
  for (size_t i = 0; i < f.joints.size(); ++i)
    if (f.joints[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

TEST_CASE("BVH round trip: same joint positions within 0.1 mm, both axis conventions", "[ik][bvh]") {
  const Skeleton s = default_skeleton(1.64f);
  RootFrame root;
  root.origin_world = Eigen::Vector3f(-0.8f, 1.55f, 2.1f);
  root.yaw = deg_to_rad(-150.0f);
  const std::vector<SkeletonPose> frames = session(s, root, 90);
  const BvhAxes axes = GENERATE(BvhAxes::model, BvhAxes::right_handed);
  const std::string path = temp_path(axes == BvhAxes::model ? "session.bvh" : "session_rh.bvh");
  BvhOptions options;
  options.axes = axes;
  std::string error;
  REQUIRE(write_bvh(path, s, frames.data(), frames.size(), options, error));

  BvhFile f;
  REQUIRE(read_bvh(path, f, error));
  CHECK(f.frame_count == 90);
  CHECK(f.frame_time_s == Approx(1.0 / 30.0).epsilon(1e-5));
  CHECK(f.joints.size() == static_cast<size_t>(s.joint_count));
  const float z_sign = axes == BvhAxes::model ? 1.0f : -1.0f;
  double worst = 0.0;
  for (int frame = 0; frame < f.frame_count; ++frame) {
    const std::vector<Eigen::Vector3d> p = bvh_positions(f, frame);
    for (int j = 0; j < s.joint_count; ++j) {
      const int b = bvh_index(f, s, j);
      REQUIRE(b >= 0);
      Eigen::Vector3d expected = frames[static_cast<size_t>(frame)].position_world[static_cast<size_t>(j)].cast<double>();
      expected.z() *= z_sign;
      worst = std::max(worst, (p[static_cast<size_t>(b)] - expected).norm());
    }
  }
  std::printf("BVH round trip (%s): worst joint position error %.4f mm\n", axes == BvhAxes::model ? "model" : "right-handed",
              worst * 1000.0);
  CHECK(worst < 1e-4);
  std::remove(path.c_str());
}

TEST_CASE("BVH follows the format: channel order, frame count and frame time lines", "[ik][bvh]") {
  const Skeleton s = default_skeleton();
  const std::vector<SkeletonPose> frames = session(s, RootFrame{}, 7);
  const std::string path = temp_path("format.bvh");
  std::string error;
  REQUIRE(write_bvh(path, s, frames.data(), frames.size(), BvhOptions{}, error));
  const std::string text = slurp(path);
  std::istringstream lines(text);
  std::vector<std::string> all;
  for (std::string line; std::getline(lines, line);) all.push_back(line);
  REQUIRE(all.size() > 10);
  CHECK(all[0] == "HIERARCHY");
  CHECK(all[1] == "ROOT Hips");
  CHECK(all[3] == "\tOFFSET 0.000000 0.000000 0.000000");
  CHECK(all[4] == "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
  int joints = 0, end_sites = 0, three = 0;
  size_t motion = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    if (all[i].find("JOINT ") != std::string::npos) ++joints;
    if (all[i].find("End Site") != std::string::npos) ++end_sites;
    if (all[i].find("CHANNELS 3 Zrotation Xrotation Yrotation") != std::string::npos) ++three;
    if (all[i] == "MOTION") motion = i;
  }
  CHECK(joints == 16);  // 20 joints: the root, 3 end sites, 16 others
  CHECK(end_sites == 3);
  CHECK(three == joints);
  REQUIRE(motion > 0);
  CHECK(all[motion + 1] == "Frames: 7");
  CHECK(all[motion + 2] == "Frame Time: 0.033333");
  REQUIRE(all.size() == motion + 3 + 7);
  for (size_t i = motion + 3; i < all.size(); ++i) {
    std::istringstream values(all[i]);
    int n = 0;
    for (double v; values >> v;) ++n;
    CHECK(n == 6 + 3 * 16);
  }
  // Written through a temporary file, none left behind.
  CHECK(slurp(path + ".tmp." + std::to_string(static_cast<long>(::getpid()))).empty());
  std::remove(path.c_str());
}

TEST_CASE("BVH reader refuses bad files, naming file and line", "[ik][bvh]") {
  const Skeleton s = default_skeleton();
  const std::vector<SkeletonPose> frames = session(s, RootFrame{}, 3);
  std::string text, error;
  REQUIRE(bvh_text(s, frames.data(), frames.size(), BvhOptions{}, text, error));
  BvhFile f;
  REQUIRE(parse_bvh(text, "ok.bvh", f, error));
  auto refuse = [&](const std::string& bad, const std::string& what) {
    BvhFile g;
    std::string e;
    CHECK_FALSE(parse_bvh(bad, "bad.bvh", g, e));
    INFO(e);
    CHECK(e.find("bad.bvh:") == 0);
    CHECK(e.find(what) != std::string::npos);
  };
  refuse(text.substr(0, text.size() - 40), "motion data ends");
  refuse(text.substr(0, text.find("MOTION") - 5), "unexpected end of file");
  refuse(text + " 1.0", "more motion values");
  std::string t = text;
  t.replace(t.find("Zrotation"), 9, "Qrotation");
  refuse(t, "unknown channel 'Qrotation'");
  t = text;
  t.replace(t.find("Frames: 3"), 9, "Frames: x");
  refuse(t, "frame count");
  refuse("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 nan\n", "OFFSET");
  CHECK_FALSE(read_bvh(temp_path("missing.bvh"), f, error));
  CHECK(error.find("missing.bvh") != std::string::npos);
}

TEST_CASE("BVH writer refuses non-finite poses and unwritable paths", "[ik][bvh]") {
  const Skeleton s = default_skeleton();
  std::vector<SkeletonPose> frames = session(s, RootFrame{}, 2);
  frames[1].local_rotation[9].coeffs().setConstant(std::numeric_limits<float>::quiet_NaN());
  std::string error;
  CHECK_FALSE(write_bvh(temp_path("nan.bvh"), s, frames.data(), frames.size(), BvhOptions{}, error));
  CHECK(error.find("frame 1") != std::string::npos);
  CHECK(error.find("RightForeArm") != std::string::npos);
  frames = session(s, RootFrame{}, 1);
  CHECK_FALSE(write_bvh("/nonexistent-dir/x.bvh", s, frames.data(), frames.size(), BvhOptions{}, error));
  CHECK(error.find("/nonexistent-dir/x.bvh") != std::string::npos);
}
