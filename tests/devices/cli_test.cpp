// `deixis devices`: exit codes, the no-device message, and replay --json keys.
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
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
                           "devices track", "devices track --stations f.json", "devices track --poses p.csv --seconds -1"}) {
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
