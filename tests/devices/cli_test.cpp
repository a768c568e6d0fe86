// `deixis devices`: exit codes, the no-device message, and replay --json keys.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

struct Run {
  int status = -1;
  std::string out;
};

Run run(const std::string& args) {
  const std::string cmd = std::string(DEIXIS_BINARY_DIR) + "/cli/deixis " + args + " 2>&1";
  Run r;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// Just enough quaternion algebra for the offset check (this test links no Eigen).
struct Q {
  double w, x, y, z;
};
struct V {
  double x, y, z;
};
Q mul(const Q& a, const Q& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
Q unit(const Q& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}
V rotate(const Q& q, const V& v) {
  const Q r = mul(mul(q, {0.0, v.x, v.y, v.z}), {q.w, -q.x, -q.y, -q.z});
  return {r.x, r.y, r.z};
}
double distance(const V& a, const V& b) { return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z)); }
double angle_between(const Q& a, const Q& b) {
  const double d = std::fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return 2.0 * std::acos(std::min(1.0, d));
}

// A session CSV's rows as numbers (header skipped).
std::vector<std::vector<double>> read_rows(const fs::path& path) {
  std::vector<std::vector<double>> rows;
  std::FILE* f = std::fopen(path.c_str(), "r");
  REQUIRE(f);
  char line[1024];
  REQUIRE(std::fgets(line, sizeof line, f));
  while (std::fgets(line, sizeof line, f)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  std::fclose(f);
  return rows;
}

}  // namespace

TEST_CASE("deixis devices: usage errors exit 2 with a message") {
  for (const char* args : {"devices", "devices frobnicate", "devices replay", "devices record out.bin",
                           "devices record --vid zz --pid 2300 out.bin", "devices replay a b",
                           "devices list --bogus"}) {
    INFO(args);
    const Run r = run(args);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("deixis devices:"));
  }
  const Run missing = run("devices replay /nonexistent/capture.pcap.gz");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.out, Catch::Contains("cannot open"));
  CHECK(run("devices --help").status == 0);
  CHECK(run("devices record --vid 28de --pid 12345 out.bin").status == 2);  // more than 16 bits
}

TEST_CASE("deixis devices record: an absent device is reported, no file is left") {
  const std::string out = (fs::temp_directory_path() / "deixis_devices_record_test.dxrec").string();
  fs::remove(out);
  const Run r = run("devices record --vid 28de --pid 2300 --serial NO-SUCH-SERIAL --seconds 1 " + out);
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Catch::Contains("no HID device 28de:2300"));
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(fs::exists(out + ".tmp"));
}

TEST_CASE("deixis devices list works without devices") {
  const Run r = run("devices list");
  CHECK(r.status == 0);
  // Either devices are listed (vid:pid lines) or it says there are none.
  const bool none = r.out.find("no Lighthouse (Vive) devices found") != std::string::npos;
  const bool some = r.out.find("28de:") != std::string::npos || r.out.find("0bb4:") != std::string::npos;
  CHECK((none || some));
}

TEST_CASE("deixis devices replay --json prints the documented keys") {
  const fs::path capture = fs::path(DEIXIS_SHARED_DIR) / "fixtures" / "vive" / "tracker-gen2-wired-buttons.pcap.gz";
  if (!fs::exists(capture)) {
    WARN("no capture at " << capture << "; replay part not run");
    return;
  }
  const Run r = run("devices replay --json " + capture.string());
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.is_array());
  REQUIRE(j.size() == 1);
  for (const char* key : {"vid", "pid", "serial", "model_number", "sensors", "imu_samples", "imu_rate_hz",
                          "accel_g_median", "button_events", "light_pulses"})
    CHECK(j[0].contains(key));
  // The .usbdevs line says 10462 8960: 28de:2300.
  CHECK(j[0]["vid"] == 0x28de);
  CHECK(j[0]["pid"] == 0x2300);
  CHECK(j[0]["sensors"].get<int>() > 0);
  const Run text = run("devices replay " + capture.string());
  CHECK(text.status == 0);
  CHECK_THAT(text.out, Catch::Contains("device 28de:2300") && Catch::Contains("accel median"));
}

TEST_CASE("deixis devices replay --poses / --session and track: usage and errors") {
  for (const char* args : {"devices replay --poses", "devices replay --session s.csv x.pcap",
                           "devices replay --session s.csv --head A --wrist B --user-target 1,2 --avatar-target 0,0,0 x",
                           "devices replay --json --poses p.csv x", "devices replay --stations f.json x",
                           "devices track", "devices track --stations f.json", "devices track --poses p.csv --seconds -1",
                           "devices replay --poses p.csv --wrist-offset 0,0,0.1 x"}) {
    INFO(args);
    const Run r = run(args);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("deixis devices:"));
  }
  const Run missing = run("devices track --stations /nonexistent/deixis.json --poses p.csv");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.out, Catch::Contains("/nonexistent/deixis.json"));
}

TEST_CASE("deixis devices replay --poses writes the pose stream; --session feeds deixis retarget") {
  const fs::path capture = fs::path(DEIXIS_SHARED_DIR) / "fixtures" / "vive" / "tracker-cal-attempt.pcap.gz";
  if (!fs::exists(capture)) {
    WARN("no capture at " << capture << "; replay part not run");
    return;
  }
  const fs::path dir = fs::temp_directory_path() / "deixis_cli_poses";
  fs::create_directories(dir);
  const fs::path poses = dir / "poses.csv", session = dir / "session.csv", avatar = dir / "avatar.csv";
  const Run r = run("devices replay --poses " + poses.string() + " " + capture.string());
  REQUIRE(r.status == 0);
  std::FILE* f = std::fopen(poses.c_str(), "r");
  REQUIRE(f);
  char line[512];
  REQUIRE(std::fgets(line, sizeof line, f));
  CHECK(std::string(line) ==
        "serial,kind,device_ticks,device_time_s,host_time_s,px,py,pz,qx,qy,qz,qw,stations,residual_rad,used,rejected,"
        "light_age_s\n");
  int light = 0, fused = 0;
  while (std::fgets(line, sizeof line, f)) {
    const std::string l(line);
    light += l.find(",light,") != std::string::npos;
    fused += l.find(",fused,") != std::string::npos;
  }
  std::fclose(f);
  CHECK(light > 10000);
  CHECK(fused > 10000);
  // A missing stations file names itself.
  const Run bad = run("devices replay --poses " + poses.string() + " --stations /nonexistent/s.json " + capture.string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.out, Catch::Contains("/nonexistent/s.json"));
  // The one tracker as both head and wrist: a session retarget reads.
  const Run s = run("devices replay --session " + session.string() +
                    " --head LHR-BAB3D7B1 --wrist LHR-BAB3D7B1 --user-target 0,1,2 --avatar-target 1,1,2 " +
                    capture.string());
  REQUIRE(s.status == 0);
  const Run a = run("retarget --out " + avatar.string() + " " + session.string());
  CHECK(a.status == 0);
  CHECK(fs::exists(avatar));
  const Run unknown = run("devices replay --session " + session.string() +
                          " --head NOPE --wrist LHR-BAB3D7B1 --user-target 0,1,2 --avatar-target 1,1,2 " + capture.string());
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.out, Catch::Contains("NOPE"));
  fs::remove_all(dir);
}

TEST_CASE("deixis devices replay --session: --wrist-offset and --head-offset move the wrist and head columns") {
  // Limits as the service config applies them, errors naming the option.
  const char* base = "devices replay --session s.csv --head A --wrist B --user-target 0,0,0 --avatar-target 0,0,0 ";
  const std::pair<const char*, const char*> bad[] = {
      {"--wrist-offset 0.6,0,0", "--wrist-offset: an offset of more than 0.5 m is not a mounting"},
      {"--head-offset 0,0.4,0.4", "--head-offset: an offset of more than 0.5 m is not a mounting"},
      {"--wrist-offset 0,0,0,0,0,0,2", "--wrist-offset: not a unit quaternion"},
      {"--head-offset 0,0,0,1,1,0,0", "--head-offset: not a unit quaternion"},
      {"--wrist-offset 0,0", "--wrist-offset: needs 3 numbers"},
      {"--wrist-offset 0,0,0,0,0", "--wrist-offset: needs 3 numbers"},
      {"--wrist-offset 0,0,x", "--wrist-offset: needs X,Y,Z"},
      {"--wrist-offset nan,0,0", "--wrist-offset: values must be finite"},
      {"--wrist-offset", "--wrist-offset: needs X,Y,Z"}};
  for (const auto& [args, message] : bad) {
    INFO(args);
    const Run r = run(std::string(base) + args + " x.pcap");
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains(message));
  }

  const fs::path capture = fs::path(DEIXIS_SHARED_DIR) / "fixtures" / "vive" / "tracker-cal-attempt.pcap.gz";
  if (!fs::exists(capture)) {
    WARN("no capture at " << capture << "; offset part not run");
    return;
  }
  const fs::path dir = fs::temp_directory_path() / "deixis_cli_offsets";
  fs::create_directories(dir);
  const std::string common = " --head LHR-BAB3D7B1 --wrist LHR-BAB3D7B1 --user-target 0,1,2 --avatar-target 1,1,2 ";
  auto session = [&](const std::string& name, const std::string& options) {
    const fs::path out = dir / name;
    const Run r = run("devices replay --session " + out.string() + common + options + " " + capture.string());
    INFO(r.out);
    REQUIRE(r.status == 0);
    return read_rows(out);
  };
  const auto plain = session("plain.csv", "");
  // Tracking-space offsets (OpenVR, right-handed); the session is in the model
  // convention, which negates z (and the x, y of quaternions): M = diag(1, 1, -1).
  const V m_o{0.1, 0.02, 0.05};  // M (0.1, 0.02, -0.05)
  // A quarter turn about the tracker's x axis, and the same in the model convention (M R M).
  const double h = std::sqrt(0.5);
  const Q m_r_off{h, -h, 0.0, 0.0};
  const auto shifted = session("wrist.csv", "--wrist-offset 0.1,0.02,-0.05");
  const auto turned = session("wrist_rot.csv", "--wrist-offset 0.1,0.02,-0.05,0.70710678,0,0,0.70710678");
  const auto head = session("head.csv", "--head-offset 0.1,0.02,-0.05");
  REQUIRE(plain.size() > 100);
  REQUIRE(shifted.size() == plain.size());
  REQUIRE(turned.size() == plain.size());
  REQUIRE(head.size() == plain.size());
  // Columns: 0 frame, 1 time, 2-4 head p, 5-8 head q (x y z w), 9-11 hand p, 12-15 hand q, 16-18 tip.
  auto quat = [](const std::vector<double>& row, int c) { return unit(Q{row[c + 3], row[c], row[c + 1], row[c + 2]}); };
  auto vec = [](const std::vector<double>& row, int c) { return V{row[c], row[c + 1], row[c + 2]}; };
  auto plus = [](const V& a, const V& b) { return V{a.x + b.x, a.y + b.y, a.z + b.z}; };
  double worst_p = 0.0, worst_q = 0.0, worst_head = 0.0, worst_still = 0.0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    const Q q_hand = quat(plain[i], 12);
    // A pure translation: the wrist moves by the tracker's rotation times it; its rotation stays.
    const V expected = plus(vec(plain[i], 9), rotate(q_hand, m_o));
    worst_p = std::max(worst_p, distance(vec(shifted[i], 9), expected));
    worst_q = std::max(worst_q, angle_between(quat(shifted[i], 12), q_hand));
    // With a rotation too: the same position, the rotation composed on the tracker's side.
    worst_p = std::max(worst_p, distance(vec(turned[i], 9), expected));
    worst_q = std::max(worst_q, angle_between(quat(turned[i], 12), mul(q_hand, m_r_off)));
    // The head offset moves the head columns the same way and leaves the wrist alone.
    const V head_expected = plus(vec(plain[i], 2), rotate(quat(plain[i], 5), m_o));
    worst_head = std::max(worst_head, distance(vec(head[i], 2), head_expected));
    worst_still = std::max(worst_still, distance(vec(head[i], 9), vec(plain[i], 9)));
  }
  CHECK(worst_still < 1e-5);
  // The CSV prints 6 decimals; the frames interpolate between still poses.
  CHECK(worst_p < 2e-5);
  CHECK(worst_q < 1e-4);
  CHECK(worst_head < 2e-5);
  fs::remove_all(dir);
}

TEST_CASE("deixis devices calibrate: usage, errors and a stations file that replay --stations takes") {
  for (const char* args : {"devices calibrate", "devices calibrate out.json", "devices calibrate --live out.json x.pcap",
                           "devices calibrate --seconds 0 out.json x.pcap", "devices calibrate --seconds abc out.json x",
                           "devices calibrate --from -1 out.json x", "devices calibrate --from", 
                           "devices calibrate --device", "devices calibrate --bogus out.json x", "devices calibrate a b c"}) {
    INFO(args);
    const Run r = run(args);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("deixis devices:"));
  }
  const Run missing = run("devices calibrate out.json /nonexistent/capture.pcap.gz");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.out, Catch::Contains("/nonexistent/capture.pcap.gz"));
  // Live with nothing connected (or no such serial): exit 1 with a message.
  const Run live = run("devices calibrate --live --device NO-SUCH-SERIAL --seconds 1 out.json");
  CHECK(live.status == 1);
  CHECK_THAT(live.out, Catch::Contains("NO-SUCH-SERIAL"));

  const fs::path vive = fs::path(DEIXIS_SHARED_DIR) / "fixtures" / "vive";
  const fs::path capture = vive / "tracker-cal-attempt.pcap.gz";
  if (!fs::exists(capture)) {
    WARN("no capture at " << capture << "; capture part not run");
    return;
  }
  const fs::path dir = fs::temp_directory_path() / "deixis_cli_calibrate";
  fs::create_directories(dir);
  const fs::path out = dir / "stations.json", poses = dir / "poses.csv";
  // No such device in the capture: 2, naming it and the devices there are.
  const Run nope = run("devices calibrate --device NOPE " + out.string() + " " + capture.string());
  CHECK(nope.status == 2);
  CHECK_THAT(nope.out, Catch::Contains("no device with serial 'NOPE'") && Catch::Contains("LHR-BAB3D7B1"));
  // A capture shorter than the still segment asked for: 1.
  const Run short_capture = run("devices calibrate --seconds 60 " + out.string() + " " +
                                (vive / "tracker-gen2-wired-buttons.pcap.gz").string());
  CHECK(short_capture.status == 1);
  CHECK_THAT(short_capture.out, Catch::Contains("no still segment of 60.00 s"));
  // A Lighthouse 1 device whose stations sent no complete OOTX and have no terms in the .json: 1, saying so.
  const Run lh1 = run("devices calibrate --device LHR-A824C054 " + out.string() + " " + (vive / "index-lhv1.pcap.gz").string());
  CHECK(lh1.status == 1);
  CHECK_THAT(lh1.out, Catch::Contains("Lighthouse 1 slot 0 (mode 1): skipped, no calibration terms"));
  // libsurvive's event log of the same session: no IMU, so no up: 1.
  const Run log = run("devices calibrate " + out.string() + " " + (vive / "tracker-cal-attempt.rec.gz").string());
  CHECK(log.status == 1);
  CHECK_THAT(log.out, Catch::Contains("carries no IMU samples"));
  CHECK_FALSE(fs::exists(out));
  // The real thing: four stations, and the file is what --stations reads.
  const Run r = run("devices calibrate " + out.string() + " " + capture.string());
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("4 stations written to"));
  const Run replay = run("devices replay --poses " + poses.string() + " --stations " + out.string() + " " + capture.string());
  INFO(replay.out);
  CHECK(replay.status == 0);
  CHECK(fs::exists(poses));
  // Lighthouse 1: vive_cal's headset calibrates its room's two stations by mode, and replay takes the file.
  fs::remove(poses);
  const fs::path vive_cal = vive / "vive_cal.pcap.gz";
  const Run r1 = run("devices calibrate --device LHR-D8EC5307 " + out.string() + " " + vive_cal.string());
  INFO(r1.out);
  REQUIRE(r1.status == 0);
  CHECK_THAT(r1.out, Catch::Contains("mode  1 id") && Catch::Contains("mode  2 id") && Catch::Contains("2 stations written to"));
  const Run replay1 = run("devices replay --poses " + poses.string() + " --stations " + out.string() + " " + vive_cal.string());
  INFO(replay1.out);
  CHECK(replay1.status == 0);
  CHECK(fs::exists(poses));
  fs::remove_all(dir);
}
