// Hostile skeleton and BVH files (issue 15): unknown keys (a misspelt
// "limits" must not leave a joint unlimited), versions that would wrap,
// numbers beyond a float, control bytes, nesting, a directory, a file past
// the size cap, a BVH header that would reserve gigabytes; each error is
// asserted by its text, and `deixis retarget --skeleton` refuses with exit
// status 2 and leaves an earlier output file as it was.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "ik/bvh_reader.hpp"
#include "ik/rig_bvh.hpp"
#include "ik/skeleton_json.hpp"
#include "io/file_io.hpp"

#ifdef DEIXIS_CLI
#include "support/session_csv_writer.hpp"
#include "support/synthetic_session.hpp"
using namespace deixis::testing;
#endif

using namespace deixis;
using namespace deixis::ik;

namespace {

std::string temp_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/ik_hostile_" + name; }

void write(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// A small valid skeleton with `joint1_extra` spliced into the Chest joint's object.
std::string skeleton_text(const std::string& chest_extra = "", const std::string& version = "1",
                          const std::string& arm_offset = "[0.5, 0, 0]", const std::string& top_extra = "") {
  return "{\"format\": \"deixis-skeleton\", \"version\": " + version + ", \"units\": \"m\"" + top_extra +
         ", \"effectors\": {\"head\": \"Head\", \"wrist\": \"Hand\", \"tip\": \"Tip\"}, \"joints\": ["
         "{\"name\": \"Hips\", \"parent\": null, \"offset\": [0, -0.65, 0]},"
         "{\"name\": \"Chest\", \"parent\": \"Hips\", \"offset\": [0, 0.4, 0]" + chest_extra + "},"
         "{\"name\": \"Head\", \"parent\": \"Chest\", \"offset\": [0, 0.2, 0]},"
         "{\"name\": \"HeadTop\", \"parent\": \"Head\", \"offset\": [0, 0.1, 0]},"
         "{\"name\": \"Arm\", \"parent\": \"Chest\", \"offset\": [0.2, 0.1, 0]},"
         "{\"name\": \"Hand\", \"parent\": \"Arm\", \"offset\": " + arm_offset + "},"
         "{\"name\": \"Tip\", \"parent\": \"Hand\", \"offset\": [0.15, 0, 0]}]}";
}

std::string skeleton_error(const std::string& text) {
  Skeleton s;
  const Status st = parse_skeleton_json(text, "s.json", s);
  CHECK_FALSE(st);
  // The bool + message wrapper says the same.
  std::string error;
  Skeleton t;
  CHECK_FALSE(parse_skeleton_json(text, "s.json", t, error));
  CHECK(error == st.message());
  for (unsigned char c : st.message()) CHECK((c >= 0x20 && c < 0x7f));
  return st.message();
}

const char* kBvh =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Arm\n  {\n    OFFSET 0.2 0.4 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "    End Site\n    {\n      OFFSET 0.5 0 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.033333\n"
    "0 1 0 0 0 0 90 0 0\n0.1 1 0 1 2 3 45 45 0\n";

std::string bvh_error(const std::string& text) {
  BvhFile f;
  const Status st = parse_bvh(text, "b.bvh", f);
  CHECK_FALSE(st);
  CHECK(f.joints.empty());
  CHECK(f.motion.empty());
  for (unsigned char c : st.message()) CHECK((c >= 0x20 && c < 0x7f));
  return st.message();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("skeleton JSON: the small skeleton is valid and its limits are read", "[ik][hostile]") {
  Skeleton s;
  const Status st = parse_skeleton_json(
      skeleton_text(", \"limits\": {\"min_deg\": [-10, -10, -10], \"max_deg\": [10, 10, 10]}"), "s.json", s);
  INFO(st.message());
  REQUIRE(st);
  const int chest = s.find("Chest");
  REQUIRE(chest >= 0);
  CHECK(s.limits[static_cast<std::size_t>(chest)].max_rad.x() == Approx(10.0 * 3.14159265358979 / 180.0));
}

TEST_CASE("skeleton JSON: unknown keys are errors at every level", "[ik][hostile]") {
  CHECK(skeleton_error(skeleton_text(", \"limts\": {\"min_deg\": [-10, -10, -10], \"max_deg\": [10, 10, 10]}")) ==
        "s.json: joint 'Chest': unknown key 'limts' (expected name, parent, offset, limits)");
  CHECK(skeleton_error(skeleton_text(", \"limits\": {\"min_deg\": [-10, -10, -10], \"max_deg\": [10, 10, 10], "
                                     "\"max_degs\": [1, 1, 1]}")) ==
        "s.json: joint 'Chest': limits: unknown key 'max_degs' (expected min_deg, max_deg)");
  CHECK(skeleton_error(skeleton_text("", "1", "[0.5, 0, 0]", ", \"unit\": \"cm\"")) ==
        "s.json: unknown key 'unit' (expected format, version, units, side, effectors, head_frame, hand_frame, joints)");
  CHECK(skeleton_error(skeleton_text("", "1", "[0.5, 0, 0]", ", \"head_frame\": {\"forward\": [0, 0, 1], \"up\": [0, 1, 0], "
                                                             "\"right\": [1, 0, 0]}")) ==
        "s.json: head_frame: unknown key 'right' (expected forward, up)");
  CHECK(skeleton_error(skeleton_text(", \"\\u001b[31mred\": 1")) ==
        "s.json: joint 'Chest': unknown key '\\x1b[31mred' (expected name, parent, offset, limits)");
  CHECK(skeleton_error(replaced(skeleton_text(), "\"effectors\": {", "\"effectors\": {\"hip\": \"Hips\", ")) ==
        "s.json: effectors: unknown key 'hip' (expected head, wrist, tip)");
}

TEST_CASE("skeleton JSON: versions compared whole, numbers in range, names printable", "[ik][hostile]") {
  CHECK(skeleton_error(skeleton_text("", "4294967297")) == "s.json: 'version' is 4294967297, this build reads 1");
  CHECK(skeleton_error(skeleton_text("", "-4294967295")) == "s.json: 'version' is -4294967295, this build reads 1");
  CHECK(skeleton_error(skeleton_text("", "1.0")) == "s.json: 'version' is 1.0, this build reads 1");
  CHECK(skeleton_error(skeleton_text("", "1", "[1e39, 0, 0]")) ==
        "s.json: joint 'Hand': offset[0] = 1e+39 is out of range (at most 10.0 in magnitude)");
  CHECK(skeleton_error(skeleton_text("", "1", "[0, 11, 0]")) ==
        "s.json: joint 'Hand': offset[1] = 11 is out of range (at most 10.0 in magnitude)");
  CHECK(skeleton_error(skeleton_text(", \"limits\": {\"min_deg\": [-1e300, 0, 0], \"max_deg\": [0, 0, 0]}")) ==
        "s.json: joint 'Chest': limits.min_deg[0] = -1e+300 is out of range (at most 180.0 in magnitude)");
  const std::string overflow = skeleton_error(skeleton_text("", "1", "[1e400, 0, 0]"));
  CHECK(overflow.find("s.json: line 1, column ") == 0);
  CHECK(overflow.find(": number 1e400 is out of range") != std::string::npos);
  CHECK(skeleton_error(replaced(skeleton_text(), "\"name\": \"Tip\"", "\"name\": \"T\\u0007ip\"")) ==
        "s.json: joints[6]: name 'T\\x07ip' has a space or a control byte");
  CHECK(skeleton_error(replaced(skeleton_text(), "\"parent\": \"Hand\"", "\"parent\": \"Ha\\u0000nd\"")) ==
        "s.json: joint 'Tip': unknown parent 'Ha\\x00nd'");
  CHECK(skeleton_error("{\"joints\": [[[[[[[[[]]]]]]]]]}") == "s.json: line 1, column 19: nested deeper than 8 levels");
  CHECK(skeleton_error("{\"format\": \"deixis-skeleton\",\n \"format\": \"x\"}") ==
        "s.json: line 2, column 9: duplicate key 'format'");
}

TEST_CASE("skeleton files: size cap, a directory", "[ik][hostile]") {
  const std::string big = temp_path("big.json");
  write(big, skeleton_text());
  REQUIRE(::truncate(big.c_str(), off_t(kMaxSkeletonFileBytes) + 1) == 0);
  Skeleton s;
  Status st = load_skeleton_json(big, s);
  CHECK(st.message() == big + ": larger than the limit of 1048576 bytes");
  ::unlink(big.c_str());
  const std::string dir = temp_path("dir.json");
  ::mkdir(dir.c_str(), 0755);
  st = load_skeleton_json(dir, s);
  CHECK(st.message() == dir + ": is a directory, not a file");
  std::string error;
  CHECK_FALSE(load_skeleton_json(dir, s, error));
  CHECK(error == st.message());
}

TEST_CASE("BVH: the small file reads; hostile headers are refused with line and column", "[ik][hostile]") {
  BvhFile f;
  REQUIRE(parse_bvh(kBvh, "b.bvh", f));
  CHECK(f.frame_count == 2);
  CHECK(f.channel_count == 9);
  CHECK(f.value(1, 7) == 45.0);
  // Nine channels of 999999999 frames would be 72 GB of doubles.
  CHECK(bvh_error(replaced(kBvh, "Frames: 2", "Frames: 999999999")) ==
        "b.bvh:17:9: Frames: 999999999 x 9 channels is 8999999991 values, more than the 42 bytes left can hold");
  CHECK(bvh_error(replaced(kBvh, "Frames: 2", "Frames: 1e300")) ==
        "b.bvh:17:9: frame count '1e300' is not a whole number from 0 to 1e9");
  CHECK(bvh_error(replaced(kBvh, "OFFSET 0.2 0.4 0", "OFFSET 1e400 0.4 0")) ==
        "b.bvh:8:12: an OFFSET value '1e400' is out of range");
  CHECK(bvh_error(replaced(kBvh, "OFFSET 0.2 0.4 0", "OFFSET 1e39 0.4 0")) ==
        "b.bvh:8:12: OFFSET value '1e39' is out of range (at most 1e6 units)");
  CHECK(bvh_error(replaced(kBvh, "Xrotation Yrotation Zrotation", "Xrotation \x1b[2J Zrotation")) ==
        "b.bvh:9:26: unknown channel '\\x1b[2J'");
  CHECK(bvh_error(replaced(kBvh, "0.1 1 0 1 2 3 45 45 0", "0.1 1 0 1 2 3 45 45 1e999")) ==
        "b.bvh:20:21: bad motion value '1e999'");
  std::string deep = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int k = 0; k < 70; ++k) deep += "JOINT b\n{\nOFFSET 0 0 1\nCHANNELS 0\n";
  CHECK(bvh_error(deep).find("joints nested deeper than 64 levels") != std::string::npos);
  std::string wide = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int k = 0; k < 1100; ++k) wide += "JOINT b\n{\nOFFSET 0 0 1\nCHANNELS 0\n}\n";
  CHECK(bvh_error(wide).find("more than 1024 joints and End Sites") != std::string::npos);
}

TEST_CASE("BVH files: a directory, the Status and bool forms, rigs from BVH", "[ik][hostile]") {
  const std::string dir = temp_path("dir.bvh");
  ::mkdir(dir.c_str(), 0755);
  BvhFile f;
  const Status st = read_bvh(dir, f);
  CHECK(st.message() == dir + ": is a directory, not a file");
  std::string error;
  CHECK_FALSE(read_bvh(dir, f, error));
  CHECK(error == st.message());
  Rig rig;
  CHECK(load_rig_bvh(dir, rig).message() == st.message());
  const std::string file = temp_path("ok.bvh");
  write(file, kBvh);
  REQUIRE(load_rig_bvh(file, rig));
  CHECK(rig.bone_count == 3);
}

#ifdef DEIXIS_CLI
TEST_CASE("deixis retarget --skeleton: a hostile skeleton exits 2 and leaves the output file alone", "[ik][hostile][cli]") {
  RootFrame user;
  user.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  const std::string session = temp_path("session.csv");
  write_session_csv(session, synthetic_session({{cylinder_target(-35, 0.5, 1.5), cylinder_target(35, 0, 1.5), false}},
                                               user, RootFrame{}, 1.0f));
  const std::string out = temp_path("out.csv");
  const std::string before = "an earlier output that must survive\n";
  struct Case {
    std::string text, message;
  };
  for (const Case& c : {Case{skeleton_text(", \"limts\": {\"min_deg\": [-10, -10, -10], \"max_deg\": [10, 10, 10]}"),
                             "joint 'Chest': unknown key 'limts'"},
                        Case{skeleton_text("", "4294967297"), "'version' is 4294967297"},
                        Case{skeleton_text("", "1", "[1e400, 0, 0]"), "number 1e400 is out of range"}}) {
    const std::string skeleton = temp_path("cli.json");
    write(skeleton, c.text);
    write(out, before);
    const std::string err = temp_path("cli.err");
    const std::string cmd = std::string(DEIXIS_CLI) + " retarget --skeleton " + skeleton + " --out " + out + " " + session +
                            " 2> " + err;
    const int status = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    std::string text, message;
    REQUIRE(read_file(out, text));
    CHECK(text == before);
    REQUIRE(read_file(err, message));
    INFO(message);
    CHECK(message.find("deixis retarget: " + skeleton + ": ") == 0);
    CHECK(message.find(c.message) != std::string::npos);
  }
}
#endif
