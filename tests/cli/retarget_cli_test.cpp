// `deixis retarget` end to end with a seeded random model: output layout,
// columns by name, and every kind of bad input ending with a message that
// names file, line and column, exit status 2 and no output file.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "cli_run.hpp"
#include "engine/retargeter.hpp"
#include "ik/bvh_reader.hpp"
#include "support/random_model.hpp"
#include "support/session_csv_writer.hpp"
#include "weights/load.hpp"

using namespace deixis;
using namespace deixis::testing;

namespace {
std::string path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/tests/cli-" + name; }

std::vector<SyntheticFrame> session(const RootFrame& avatar = RootFrame{}) {
  RootFrame user;
  user.origin_world = Eigen::Vector3f(0.4f, 1.65f, -0.3f);
  user.yaw = 0.4f;
  return synthetic_session({{cylinder_target(-35, 0.5, 1.5), cylinder_target(35, 0, 1.5), false},
                            {cylinder_target(35, -0.3, 0.45), cylinder_target(0, -0.6, 0.4), true}},
                           user, avatar, 1.0f);
}

const std::string& weights_file() {
  static const std::string p = [] {
    const std::string file = path("random.weights");
    REQUIRE(weights::save_binary_weights(*random_model(51), file));
    return file;
  }();
  return p;
}

std::string read_text(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes a session, then replaces one cell (data row `row`, column `column`).
std::string broken_session(const std::string& name, int row, const std::string& column, const std::string& value) {
  const std::string p = path(name + ".csv");
  write_session_csv(p, session());
  std::stringstream in(read_text(p));
  std::string line, out;
  const auto cols = session_columns();
  const std::size_t c = std::find(cols.begin(), cols.end(), column) - cols.begin();
  for (int k = 0; std::getline(in, line); ++k) {
    if (k == row + 1) {
      std::vector<std::string> cells;
      std::stringstream ls(line);
      for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
      cells[c] = value;
      line.clear();
      for (std::size_t j = 0; j < cells.size(); ++j) line += (j ? "," : "") + cells[j];
    }
    out += line + "\n";
  }
  std::ofstream(p) << out;
  return p;
}

void expect_refused(const std::string& args, const std::string& tag, const std::string& fragment) {
  const std::string out = path(tag + ".out.csv");
  std::remove(out.c_str());
  const CliResult r = run_deixis(args + " --out \"" + out + "\"", tag);
  INFO("stderr: " << r.err);
  CHECK(r.status == 2);
  CHECK(r.err.find(fragment) != std::string::npos);
  CHECK_FALSE(file_exists(out));
  CHECK_FALSE(file_exists(out + ".partial"));
}
}  // namespace

TEST_CASE("retarget writes one row per frame with the documented columns, equal to the engine", "[cli]") {
  const auto frames = session();
  const std::string in = path("good.csv"), out = path("good.out.csv");
  write_session_csv(in, frames);
  const CliResult r = run_deixis("retarget --weights \"" + weights_file() + "\" --out \"" + out + "\" \"" + in + "\"", "good");
  INFO(r.err);
  REQUIRE(r.status == 0);
  auto table = read_numeric_csv(out);
  const std::string header = read_text(out).substr(0, read_text(out).find('\n'));
  CHECK(header.rfind("frame,time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,hand_px", 0) == 0);
  CHECK(header.find("tip_px,tip_py,tip_pz,y0,y1") != std::string::npos);
  CHECK(header.find(",y19,y20,ik_tip_px,ik_tip_py,ik_tip_pz,ik_head_px,ik_head_py,ik_head_pz") ==
        header.size() - std::string(",y19,y20,ik_tip_px,ik_tip_py,ik_tip_pz,ik_head_px,ik_head_py,ik_head_pz").size());
  REQUIRE(table["frame"].size() == frames.size());
  // The same frames through the engine with the CLI's defaults.
  RetargeterConfig c;
  c.user_root_world = calibrate_root(frames[0].user.head_position, frames[0].user.head_rotation);
  Retargeter engine(weights::load_weights_file(weights_file()).model, c);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    engine.step(frames[k].user, frames[k].user_target_world, frames[k].avatar_target_world);
    const auto& e = engine.effectors();
    CHECK(table["tip_px"][k] == Approx(e.fingertip_position_world.x()).margin(1e-5));
    CHECK(table["head_qw"][k] == Approx(e.head_rotation_world.w()).margin(1e-5));
    CHECK(table["y17"][k] == Approx(e.y(17)).margin(1e-5));
  }
}

TEST_CASE("columns are found by name in any order; unknown ones are ignored", "[cli]") {
  const auto frames = session();
  auto cols = session_columns();
  std::reverse(cols.begin(), cols.end());
  cols.insert(cols.begin() + 3, "battery_level");
  const std::string a = path("order-a.csv"), b = path("order-b.csv");
  write_session_csv(a, frames);
  write_session_csv(b, frames, cols);
  REQUIRE(run_deixis("retarget --weights \"" + weights_file() + "\" --out \"" + a + ".out\" \"" + a + "\"", "oa").status == 0);
  REQUIRE(run_deixis("retarget --weights \"" + weights_file() + "\" --out \"" + b + ".out\" \"" + b + "\"", "ob").status == 0);
  CHECK(read_text(a + ".out") == read_text(b + ".out"));
}

TEST_CASE("options change what they say", "[cli]") {
  const std::string in = path("opts.csv"), in_moved = path("opts-moved.csv");
  write_session_csv(in, session());
  RootFrame moved_root;
  moved_root.origin_world = Eigen::Vector3f(2, 0, 1);
  moved_root.yaw = 3.14159265f / 2;
  write_session_csv(in_moved, session(moved_root));  // the avatar's targets move with its root
  const std::string w = "--weights \"" + weights_file() + "\" ";
  REQUIRE(run_deixis("retarget " + w + "--out \"" + in + ".base\" \"" + in + "\"", "o1").status == 0);
  REQUIRE(run_deixis("retarget " + w + "--avatar-root 2,0,1,90 --out \"" + in + ".moved\" \"" + in_moved + "\"", "o2").status == 0);
  auto base = read_numeric_csv(in + ".base"), moved = read_numeric_csv(in + ".moved");
  // Moving and turning the avatar's root moves its output rigidly: yaw 90
  // maps root (x, z) to world (z, -x), then the offset (2, 0, 1).
  for (std::size_t k = 0; k < base["tip_px"].size(); k += 17) {
    CHECK(moved["tip_px"][k] == Approx(2.0 + base["tip_pz"][k]).margin(1e-4));
    CHECK(moved["tip_pz"][k] == Approx(1.0 - base["tip_px"][k]).margin(1e-4));
    CHECK(moved["tip_py"][k] == Approx(base["tip_py"][k]).margin(1e-4));
    CHECK(moved["y15"][k] == Approx(base["y15"][k]).margin(1e-5));
  }
  REQUIRE(run_deixis("retarget " + w + "--mode pointing --avatar-height 1.87 --out \"" + in + ".tall\" \"" + in + "\"", "o3").status == 0);
  REQUIRE(run_deixis("retarget " + w + "--mode pointing --out \"" + in + ".point\" \"" + in + "\"", "o4").status == 0);
  auto tall = read_numeric_csv(in + ".tall"), point = read_numeric_csv(in + ".point");
  // Pointing: same network output, positions scaled by 1.87 / 1.70.
  CHECK(tall["y6"][40] == Approx(point["y6"][40] * 1.1).epsilon(1e-4));
  CHECK(tall["y0"][40] == Approx(point["y0"][40]).margin(1e-3));
  CHECK(run_deixis("retarget --help", "help").status == 0);
}

TEST_CASE("bad input ends with file, line and column, exit 2, and no output file", "[cli]") {
  const std::string w = "retarget --weights \"" + weights_file() + "\" ";
  expect_refused(w + "\"" + broken_session("nan", 4, "tip_py", "nan") + "\"", "nan", "cli-nan.csv:6:18: column 'tip_py': 'nan' is not finite");
  expect_refused(w + "\"" + broken_session("word", 0, "head_pz", "abc") + "\"", "word", "cli-word.csv:2:5: column 'head_pz': 'abc' is not a number");
  expect_refused(w + "\"" + broken_session("quat", 9, "hand_qw", "3") + "\"", "quat", "cli-quat.csv:11:13: columns 'hand_qx'..'hand_qw': quaternion of length");
  expect_refused(w + "\"" + broken_session("time", 7, "time", "0") + "\"", "time", "cli-time.csv:9:2: column 'time'");
  expect_refused(w + "\"" + broken_session("empty", 3, "user_target_x", "") + "\"", "empty", "cli-empty.csv:5:20: column 'user_target_x': '' is not a number");
  {
    const std::string p = path("missing.csv");
    auto cols = session_columns();
    cols.erase(std::find(cols.begin(), cols.end(), "avatar_target_y"));
    write_session_csv(p, session(), cols);
    expect_refused(w + "\"" + p + "\"", "missing", "cli-missing.csv:1: missing column 'avatar_target_y'");
  }
  {
    const std::string p = path("ragged.csv");
    write_session_csv(p, session());
    std::ofstream(p, std::ios::app) << "1,2,3\n";
    expect_refused(w + "\"" + p + "\"", "ragged", "cells, the header has 25");
  }
  const std::string good = path("good2.csv");
  write_session_csv(good, session());
  {
    std::ofstream(path("junk.weights")) << "{\"format\": \"deixis-weights\", \"version\": 1";
    expect_refused("retarget --weights \"" + path("junk.weights") + "\" \"" + good + "\"", "junk", "cli-junk.weights: line 1, column 42: not valid JSON");
  }
  expect_refused("retarget --weights \"" + path("nope.weights") + "\" \"" + good + "\"", "nope", "cli-nope.weights: cannot open");
  expect_refused(w + "\"" + path("absent.csv") + "\"", "absent", "cli-absent.csv: cannot open");
  expect_refused(w + "--mode wave \"" + good + "\"", "mode", "--mode 'wave'");
  expect_refused(w + "--user-root 1,2 \"" + good + "\"", "root", "--user-root '1,2'");
  expect_refused(w + "--user-height 17 \"" + good + "\"", "height", "--user-height");
}

TEST_CASE("--bvh writes the solved upper body; it reads back to the CSV's IK joints", "[cli][ik]") {
  const std::string in = path("bvh.csv"), out = path("bvh.out.csv"), bvh = path("bvh.bvh");
  const auto frames = session();
  write_session_csv(in, frames);
  // Both solvers with the model axes, and CCD with right-handed axes (z negated).
  for (const std::string run : {"fabrik", "ccd", "ccd right-handed"}) {
    const bool right_handed = run == "ccd right-handed";
    const std::string solver = right_handed ? "ccd" : run;
    std::remove(bvh.c_str());
    const CliResult r = run_deixis("retarget --weights \"" + weights_file() + "\" --ik " + solver + " --bvh \"" + bvh +
                                       "\"" + (right_handed ? " --bvh-axes right-handed" : "") + " --out \"" + out +
                                       "\" \"" + in + "\"",
                                   "bvh-" + solver + (right_handed ? "-rh" : ""));
    INFO(r.err);
    REQUIRE(r.status == 0);
    auto table = read_numeric_csv(out);
    REQUIRE(table["ik_tip_px"].size() == frames.size());
    ik::BvhFile file;
    std::string error;
    REQUIRE(ik::read_bvh(bvh, file, error));
    CHECK(file.frame_count == static_cast<int>(frames.size()));
    CHECK(file.frame_time_s == Approx(1.0 / 30.0).epsilon(1e-4));
    int head = -1, tip = -1;
    for (std::size_t j = 0; j < file.joints.size(); ++j) {
      if (file.joints[j].name == "Head") head = static_cast<int>(j);
      if (file.joints[j].name == "RightHandIndex4" || file.joints[j].name == "RightHandIndex3/End Site")
        tip = static_cast<int>(j);
    }
    REQUIRE(head >= 0);
    REQUIRE(tip >= 0);
    double worst = 0.0;
    for (int f = 0; f < file.frame_count; f += 7) {
      auto p = ik::bvh_positions(file, f);
      if (right_handed)
        for (auto& q : p) q.z() = -q.z();
      const Eigen::Vector3d csv_tip(table["ik_tip_px"][std::size_t(f)], table["ik_tip_py"][std::size_t(f)],
                                    table["ik_tip_pz"][std::size_t(f)]);
      const Eigen::Vector3d csv_head(table["ik_head_px"][std::size_t(f)], table["ik_head_py"][std::size_t(f)],
                                     table["ik_head_pz"][std::size_t(f)]);
      worst = std::max({worst, (p[std::size_t(tip)] - csv_tip).norm(), (p[std::size_t(head)] - csv_head).norm()});
    }
    CHECK(worst < 1e-4);
  }
  expect_refused("retarget --weights \"" + weights_file() + "\" --skeleton \"" + path("no-skeleton.json") + "\" \"" +
                     in + "\"",
                 "noskel", "no-skeleton.json");
  expect_refused("retarget --weights \"" + weights_file() + "\" --ik jacobian \"" + in + "\"", "ikopt", "--ik 'jacobian'");
  expect_refused("retarget --weights \"" + weights_file() + "\" --bvh-axes left \"" + in + "\"", "bvhaxes",
                 "--bvh-axes: 'left'");
}
