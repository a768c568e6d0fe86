// Raw HID recordings and glove-frame files: round trips and rejected input.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "devices/glove.hpp"
#include "devices/gzip_file.hpp"
#include "devices/raw_recording.hpp"
#include "report_builders.hpp"

using namespace deixis::devices;
using namespace deixis::testing;
namespace fs = std::filesystem;

namespace {
fs::path scratch_dir(const char* name) {
  fs::path p = fs::temp_directory_path() / ("deixis_devices_" + std::string(name) + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
}  // namespace

TEST_CASE("Raw recording: written via a temporary name, read back byte for byte") {
  const fs::path dir = scratch_dir("rec");
  const std::string path = (dir / "glove.dxrec").string();
  RawRecordingWriter w;
  REQUIRE(w.open(path, RawRecordingHeader{0x1234, 0xabcd, "SER-1"}).empty());
  const Bytes a{0x01, 0x10, 0x20}, b(64, 0x55), c{0xff, 0x87};
  REQUIRE(w.write(RecordKind::input, 5, view(a)));
  REQUIRE(w.write(RecordKind::feature_answer, 6, view(b)));
  REQUIRE(w.write(RecordKind::host_feature, 7, view(c)));
  REQUIRE(w.write(RecordKind::input, 9, view(b)));
  CHECK_FALSE(w.write(RecordKind::input, 10, view(Bytes(65, 0))));
  const auto temporaries = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir))
      n += e.path().filename().string().rfind("glove.dxrec.", 0) == 0 && e.path().extension() == ".partial";
    return n;
  };
  CHECK(temporaries() == 1);  // io/file_io.hpp's exclusive temporary beside the target
  CHECK_FALSE(fs::exists(path));
  REQUIRE(w.close().empty());
  CHECK(fs::exists(path));
  CHECK(temporaries() == 0);

  RecordingHidDevice dev;
  REQUIRE(dev.load(path).empty());
  CHECK(dev.info().vendor_id == 0x1234);
  CHECK(dev.info().product_id == 0xabcd);
  CHECK(dev.info().serial == "SER-1");
  int host = 0;
  dev.on_host_feature = [&](ByteView s) { host += s[0] == 0xff; };
  HidReport r;
  REQUIRE(dev.read_input(r, 0) == HidStatus::ok);
  CHECK(Bytes(r.bytes.begin(), r.bytes.begin() + static_cast<std::ptrdiff_t>(r.size)) == a);
  CHECK(r.time_ns == 5);
  REQUIRE(dev.read_input(r, 0) == HidStatus::ok);
  CHECK(r.size == 64);
  CHECK(r.time_ns == 9);
  CHECK(host == 1);
  CHECK(dev.read_input(r, 0) == HidStatus::end_of_stream);
  REQUIRE(dev.get_feature(0x55, r) == HidStatus::ok);
  CHECK(r.size == 64);
  CHECK(dev.get_feature(0x55, r) == HidStatus::no_answer);

  // Truncation and corruption are reported with the record and byte.
  std::vector<std::uint8_t> bytes;
  std::string error;
  REQUIRE(read_file(path, bytes, error));
  RawRecordingHeader h;
  int n = 0;
  std::vector<std::uint8_t> cut(bytes.begin(), bytes.end() - 3);
  std::string e = parse_raw_recording(ByteView{cut.data(), cut.size()}, h, [&](const RawRecord&) { ++n; });
  CHECK_THAT(e, Catch::Contains("record 4") && Catch::Contains("truncated"));
  CHECK(n == 3);
  std::vector<std::uint8_t> bad_kind = bytes;
  bad_kind[18 + 5 + 8] = 9;
  e = parse_raw_recording(ByteView{bad_kind.data(), bad_kind.size()}, h, [](const RawRecord&) {});
  CHECK_THAT(e, Catch::Contains("unknown kind 9"));
  std::vector<std::uint8_t> not_rec{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', 0, 0, 0, 0, 0, 0};
  e = parse_raw_recording(ByteView{not_rec.data(), not_rec.size()}, h, [](const RawRecord&) {});
  CHECK_THAT(e, Catch::Contains("DXHIDREC"));
  fs::remove_all(dir);
}

namespace {
GloveFrame test_frame(double t) {
  GloveFrame f;
  f.time_s = t;
  for (std::size_t j = 0; j < f.joint_rotations.size(); ++j)
    f.joint_rotations[j] = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * static_cast<double>(j) + t, Eigen::Vector3d::UnitX()));
  f.index_tip_hand = Eigen::Vector3d(0.01, -0.02, 0.16 + t * 0.001);
  return f;
}
}  // namespace

TEST_CASE("Glove frames: a file written is read back unchanged") {
  const fs::path dir = scratch_dir("glove");
  const std::string path = (dir / "frames.txt").string();
  GloveFile file;
  file.right_hand = false;
  for (int i = 0; i < 5; ++i) file.frames.push_back(test_frame(i / 90.0));
  REQUIRE(write_glove_frames(path, file).empty());
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  GloveFile back;
  std::string error;
  REQUIRE(parse_glove_frames(text, back, error));
  CHECK_FALSE(back.right_hand);
  REQUIRE(back.frames.size() == 5);
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(back.frames[i].time_s == Approx(file.frames[i].time_s));
    CHECK(back.frames[i].index_tip_hand.isApprox(file.frames[i].index_tip_hand, 1e-12));
    CHECK(back.frames[i].joint(Finger::little, 2).angularDistance(file.frames[i].joint(Finger::little, 2)) < 1e-9);
  }
  GloveFileSource source(back);
  GloveFrame f;
  int count = 0;
  while (source.next(f)) ++count;
  CHECK(count == 5);
  fs::remove_all(dir);
}

TEST_CASE("Glove frames: malformed files are rejected with the line") {
  const std::string header = "deixis-glove-frames 1 right\n";
  std::string line = "0.5";
  for (int j = 0; j < 15; ++j) line += " 1 0 0 0";
  line += " 0 0 0.15";
  GloveFile out;
  std::string error;
  REQUIRE(parse_glove_frames("# comment\n" + header + line + "\n", out, error));
  CHECK(out.frames.size() == 1);
  CHECK_FALSE(parse_glove_frames(line + "\n", out, error));
  CHECK_THAT(error, Catch::Contains("header"));
  CHECK_FALSE(parse_glove_frames("deixis-glove-frames 2 right\n", out, error));
  CHECK_THAT(error, Catch::Contains("version 2"));
  CHECK_FALSE(parse_glove_frames(header + line.substr(0, line.size() - 5) + "\n", out, error));
  CHECK_THAT(error, Catch::Contains("line 2") && Catch::Contains("missing"));
  CHECK_FALSE(parse_glove_frames(header + line + " 7\n", out, error));
  CHECK_THAT(error, Catch::Contains("more than 64"));
  std::string nan_line = line;
  nan_line.replace(0, 3, "nan");
  CHECK_FALSE(parse_glove_frames(header + nan_line + "\n", out, error));
  std::string unnormalised = "0.5 2 0 0 0";
  for (int j = 1; j < 15; ++j) unnormalised += " 1 0 0 0";
  unnormalised += " 0 0 0.15";
  CHECK_FALSE(parse_glove_frames(header + unnormalised + "\n", out, error));
  CHECK_THAT(error, Catch::Contains("norm"));
  std::string earlier = line;
  earlier.replace(0, 3, "0.1");
  CHECK_FALSE(parse_glove_frames(header + line + "\n" + earlier + "\n", out, error));
  CHECK_THAT(error, Catch::Contains("line 3") && Catch::Contains("backwards"));
  std::string far = line.substr(0, line.size() - 4) + "0.90";
  CHECK_FALSE(parse_glove_frames(header + far + "\n", out, error));
  CHECK_THAT(error, Catch::Contains("m from the wrist"));
}

TEST_CASE("Hand model: extended index finger scaled by height") {
  HandModelSettings s;
  s.height_m = 1.61;
  const Eigen::Vector3d tip = model_index_tip_hand(s);
  CHECK(tip.x() == 0.0);
  CHECK(tip.y() == 0.0);
  CHECK(tip.z() == Approx(1.61 * 0.108 * 0.94));
  // Placed by a wrist pose: 90 degrees about +y turns the hand's f axis to +x.
  Pose wrist;
  wrist.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
  wrist.position = Eigen::Vector3d(0.2, 1.1, -0.3);
  const Eigen::Vector3d world = model_index_tip(wrist, s);
  CHECK(world.x() == Approx(0.2 + tip.z()));
  CHECK(world.y() == Approx(1.1));
  CHECK(world.z() == Approx(-0.3).margin(1e-12));
}
