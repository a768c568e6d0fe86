// deixis devices list | record | replay | track | calibrate: Vive / HID
// device tools (issues 5 and 12).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "devices/capture_summary.hpp"
#include "devices/hidapi_device.hpp"
#include "devices/pose_replay.hpp"
#include "devices/tracking_source.hpp"
#include "features/convention.hpp"
#include "io/file_io.hpp"
#include "devices/raw_recording.hpp"
#include "devices/station_calibration.hpp"
#include "devices/vive_driver.hpp"

namespace {

using namespace deixis::devices;

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: deixis devices list [--all]\n"
               "       deixis devices record --vid V --pid P [--serial S] [--seconds N] OUT\n"
               "       deixis devices replay CAPTURE [--json]\n"
               "       deixis devices replay --poses OUT.csv [--stations FILE.json] CAPTURE\n"
               "       deixis devices replay --session OUT.csv --head SERIAL --wrist SERIAL\n"
               "                             --user-target X,Y,Z --avatar-target X,Y,Z [--stations FILE]\n"
               "                             [--wrist-offset X,Y,Z[,QX,QY,QZ,QW]] [--head-offset ...] CAPTURE\n"
               "       deixis devices track --stations FILE.json --poses OUT.csv [--seconds N]\n"
               "       deixis devices calibrate [--seconds N] [--from S] [--device SERIAL] [--stations FILE.json]\n"
               "                                OUT.json CAPTURE\n"
               "       deixis devices calibrate --live [--seconds N] [--device SERIAL] [--stations FILE.json] OUT.json\n"
               "  list     connected Lighthouse devices (ids, serials, models); --all: every HID device\n"
               "  record   raw input reports of any HID device to OUT (deixis raw HID recording);\n"
               "           V and P in hexadecimal as lsusb prints them (28de or 0x28de); stops after N s\n"
               "           or on Ctrl-C\n"
               "  replay   decode a usbmon pcap(.gz) capture, a raw recording or a libsurvive .rec\n"
               "           log and print, per device, ids, serial, model, sensors, IMU samples /\n"
               "           rate / median |accel|, button and light events; --json: a JSON array\n"
               "           --poses: every device's pose stream (devices/README.md, 'Pose CSV'), solved\n"
               "           from the light against the base stations of FILE (default CAPTURE.json)\n"
               "           --session: a session CSV for 'deixis retarget' (head and wrist devices by\n"
               "           serial, 30 fps, model convention; targets fixed, in the model convention);\n"
               "           --wrist-offset: the wrist in the wrist tracker's frame, --head-offset: the head\n"
               "           (between the eyes) in the head device's frame; metres, within 0.5 m, and an\n"
               "           optional unit quaternion (default identity)\n"
               "  track    the same pose stream live from the connected Lighthouse devices, until N s\n"
               "           or Ctrl-C\n"
               "  calibrate  base-station poses from one device lying still (a tracker or the headset):\n"
               "           the first still segment of N s (default 3) of the device SERIAL (default the\n"
               "           first with light); world origin at the device, z up from its accelerometer,\n"
               "           y its forward axis on the floor; Lighthouse 2 stations by channel, or for a\n"
               "           device that saw only Lighthouse 1 light, its stations by mode; calibration\n"
               "           terms from the stations' OOTX,\n"
               "           else FILE.json (default CAPTURE.json if it exists); OUT.json is the format\n"
               "           --stations reads; --from: the segment starts S s or more into the capture.\n"
               "           --live: from the connected device (N s still, plus up to\n"
               "           20 s more for the stations' OOTX)\n");
}

int bad_usage(const std::string& why) {
  std::fprintf(stderr, "deixis devices: %s\n", why.c_str());
  usage(stderr);
  return 2;
}

// USB ids are hexadecimal, as lsusb prints them; "0x" is optional.
/// An option's number: all of `text` a number in [lo, hi] (false for none,
/// trailing characters or a NaN).
bool parse_number(const char* text, double lo, double hi, double& out) {
  if (text == nullptr) return false;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= lo && v <= hi)) return false;
  out = v;
  return true;
}

constexpr double kPositive = std::numeric_limits<double>::denorm_min();
constexpr double kNoLimit = std::numeric_limits<double>::infinity();

bool parse_id(const char* text, std::uint16_t& out) {
  if (!text || !*text) return false;
  const char* p = text;
  if (p[0] == '0' && (p[1] == 'x' || p[1] == 'X')) p += 2;
  if (!*p) return false;
  char* end = nullptr;
  const unsigned long v = std::strtoul(p, &end, 16);
  if (*end != '\0' || v > 0xffff) return false;
  out = static_cast<std::uint16_t>(v);
  return true;
}

std::string hex4(std::uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof(b), "%04x", v);
  return b;
}

int run_list(int argc, char** argv) {
  bool all = false;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--all") == 0) all = true;
    else return bad_usage(std::string("list: unknown option '") + argv[i] + "'");
  }
  std::string error;
  const auto devices = enumerate_hid(0, 0, &error);
  if (!error.empty()) {
    std::fprintf(stderr, "deixis devices list: %s\n", error.c_str());
    return 1;
  }
  std::size_t shown = 0;
  for (const auto& d : devices) {
    const KnownDevice* known = find_known_device(d.vendor_id, d.product_id);
    if (!known && !all) continue;
    ++shown;
    std::string model = "-";
    if (known) {
      std::string why;
      if (auto dev = HidapiDevice::open(d, why)) {
        ViveDriver driver(*dev);
        const std::string cfg = driver.initialise(5);
        model = driver.config() ? driver.config()->model_number + " (" + driver.config()->serial + ")" : "? (" + cfg + ")";
      } else {
        model = "? (" + why + ")";
      }
    }
    std::printf("%s:%s  %-42s serial %-14s interface %d  model %s  path %s\n", hex4(d.vendor_id).c_str(),
                hex4(d.product_id).c_str(), known ? known->name : (d.manufacturer + " " + d.product).c_str(),
                d.serial.empty() ? "-" : d.serial.c_str(), d.interface_number, model.c_str(), d.path.c_str());
  }
  if (shown == 0) {
    std::printf("no %sdevices found (hidapi sees %zu HID interface%s)\n", all ? "HID " : "Lighthouse (Vive) ",
                devices.size(), devices.size() == 1 ? "" : "s");
  }
  return 0;
}

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

int run_record(int argc, char** argv) {
  std::uint16_t vid = 0, pid = 0;
  bool have_vid = false, have_pid = false;
  std::string serial, out;
  double seconds = 0.0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)name;
      return argv[++i];
    };
    if (a == "--vid") {
      if (!parse_id(value("--vid"), vid)) return bad_usage("record: --vid needs a 16-bit hexadecimal id");
      have_vid = true;
    } else if (a == "--pid") {
      if (!parse_id(value("--pid"), pid)) return bad_usage("record: --pid needs a 16-bit hexadecimal id");
      have_pid = true;
    } else if (a == "--serial") {
      const char* v = value("--serial");
      if (!v) return bad_usage("record: --serial needs a value");
      serial = v;
    } else if (a == "--seconds") {
      if (!parse_number(value("--seconds"), kPositive, kNoLimit, seconds))
        return bad_usage("record: --seconds needs a positive number");
    } else if (!a.empty() && a[0] == '-') {
      return bad_usage("record: unknown option '" + a + "'");
    } else if (out.empty()) {
      out = a;
    } else {
      return bad_usage("record: more than one output file given");
    }
  }
  if (!have_vid || !have_pid) return bad_usage("record: --vid and --pid are required");
  if (out.empty()) return bad_usage("record: no output file given");

  ReconnectingHidDevice device(hidapi_opener(vid, pid, serial), [](const std::string& e) {
    std::fprintf(stderr, "deixis devices record: %s\n", e.c_str());
  });
  if (!device.try_open()) {
    std::fprintf(stderr, "deixis devices record: no HID device %s:%s%s is connected\n", hex4(vid).c_str(),
                 hex4(pid).c_str(), serial.empty() ? "" : (" with serial " + serial).c_str());
    return 1;
  }
  RawRecordingWriter writer;
  RawRecordingHeader header{vid, pid, device.info().serial};
  if (const std::string e = writer.open(out, header); !e.empty()) {
    std::fprintf(stderr, "deixis devices record: %s\n", e.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t first_ns = 0;
  HidReport r;
  while (!g_stop) {
    if (seconds > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds)
      break;
    if (device.read_input(r, 100) != HidStatus::ok) continue;
    if (first_ns == 0) first_ns = r.time_ns;
    if (!writer.write(RecordKind::input, r.time_ns - first_ns, r.view())) {
      std::fprintf(stderr, "deixis devices record: write to '%s' failed\n", out.c_str());
      break;
    }
  }
  const std::uint64_t n = writer.records();
  if (const std::string e = writer.close(); !e.empty()) {
    std::fprintf(stderr, "deixis devices record: %s\n", e.c_str());
    return 1;
  }
  std::printf("recorded %llu reports from %s:%s to %s\n", static_cast<unsigned long long>(n), hex4(vid).c_str(),
              hex4(pid).c_str(), out.c_str());
  return 0;
}

nlohmann::json to_json(const DeviceSummary& d) {
  return {{"vid", d.vendor_id},             {"pid", d.product_id},
          {"serial", d.serial},             {"model_number", d.model_number},
          {"sensors", d.sensors},           {"imu_samples", d.imu_samples},
          {"imu_rate_hz", d.imu_rate_hz},   {"accel_g_median", d.accel_g_median},
          {"button_events", d.button_events}, {"light_pulses", d.light_pulses}};
}

bool parse_vec3(const char* text, Eigen::Vector3f& out) {
  if (!text) return false;
  char* end = nullptr;
  const char* p = text;
  for (int i = 0; i < 3; ++i) {
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) return false;
    out[i] = static_cast<float>(v);
    if (i < 2) {
      if (*end != ',') return false;
      p = end + 1;
    }
  }
  return *end == '\0';
}

// A mounting offset "X,Y,Z[,QX,QY,QZ,QW]": metres, within 0.5 m (the service
// config's limit for head_offset / wrist_offset), a unit quaternion (norm
// within 1e-3 of 1, then normalised; default identity). Empty on success,
// else why, for a message naming the option.
std::string parse_offset(const char* text, Pose& out) {
  if (!text || !*text) return "needs X,Y,Z[,QX,QY,QZ,QW] (metres, quaternion x y z w)";
  double v[7] = {0, 0, 0, 0, 0, 0, 1};
  int n = 0;
  const char* p = text;
  for (;;) {
    char* end = nullptr;
    const double x = std::strtod(p, &end);
    if (end == p || n >= 7) return "needs X,Y,Z[,QX,QY,QZ,QW] (metres, quaternion x y z w)";
    if (!std::isfinite(x)) return "values must be finite";
    v[n++] = x;
    if (*end == '\0') break;
    if (*end != ',') return "needs X,Y,Z[,QX,QY,QZ,QW] (metres, quaternion x y z w)";
    p = end + 1;
  }
  if (n != 3 && n != 7) return "needs 3 numbers (X,Y,Z) or 7 (X,Y,Z,QX,QY,QZ,QW), not " + std::to_string(n);
  const Eigen::Vector3d position(v[0], v[1], v[2]);
  if (position.norm() > 0.5) return "an offset of more than 0.5 m is not a mounting";
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::fabs(q.norm() - 1.0) > 1e-3) {
    char b[96];
    std::snprintf(b, sizeof b, "not a unit quaternion (norm %.6g)", q.norm());
    return b;
  }
  out.position = position;
  out.rotation = q.normalized();
  return {};
}

const DevicePoses* find_device(const PoseReplay& r, const std::string& serial) {
  for (const DevicePoses& d : r.devices)
    if (d.serial == serial) return &d;
  return nullptr;
}

// The session CSV of `deixis retarget` from TrackingFrames (tracking space -> model convention).
std::string session_csv(const std::vector<TrackingFrame>& frames, const Eigen::Vector3f& user_target,
                        const Eigen::Vector3f& avatar_target, std::size_t& written) {
  std::string s =
      "frame,time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,hand_px,hand_py,hand_pz,hand_qx,hand_qy,"
      "hand_qz,hand_qw,tip_px,tip_py,tip_pz,user_target_x,user_target_y,user_target_z,avatar_target_x,"
      "avatar_target_y,avatar_target_z\n";
  char line[640];
  written = 0;
  double t0 = 0.0;
  for (const TrackingFrame& f : frames) {
    if (!f.head_valid || !f.wrist_valid) continue;  // retarget needs both; gaps are left out
    if (written == 0) t0 = f.time_s;
    auto to_model = [](const Pose& p) {
      deixis::Pose q;
      q.position = p.position.cast<float>();
      q.rotation = p.rotation.cast<float>();
      return deixis::from_openxr(q);
    };
    const deixis::Pose head = to_model(f.head_world), hand = to_model(f.right_wrist_world);
    const Eigen::Vector3f tip = deixis::point_from_openxr(f.index_tip_world.cast<float>());
    std::snprintf(line, sizeof line,
                  "%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
                  "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
                  written, f.time_s - t0, head.position.x(), head.position.y(), head.position.z(), head.rotation.x(),
                  head.rotation.y(), head.rotation.z(), head.rotation.w(), hand.position.x(), hand.position.y(),
                  hand.position.z(), hand.rotation.x(), hand.rotation.y(), hand.rotation.z(), hand.rotation.w(),
                  tip.x(), tip.y(), tip.z(), user_target.x(), user_target.y(), user_target.z(), avatar_target.x(),
                  avatar_target.y(), avatar_target.z());
    s += line;
    ++written;
  }
  return s;
}

int run_pose_replay(const std::string& path, const std::string& stations, const std::string& poses_out,
                    const std::string& session_out, const std::string& head_serial, const std::string& wrist_serial,
                    const Eigen::Vector3f& user_target, const Eigen::Vector3f& avatar_target, const Pose& wrist_offset,
                    const Pose& head_offset) {
  auto replay = replay_poses(path, stations);
  if (!replay) {
    std::fprintf(stderr, "deixis devices replay: %s\n", replay.status.message().c_str());
    return 2;
  }
  const PoseReplay& r = replay.value;
  if (!poses_out.empty()) {
    if (deixis::Status st = write_poses_csv(r, poses_out); !st) {
      std::fprintf(stderr, "deixis devices replay: %s\n", st.message().c_str());
      return 1;
    }
    std::size_t n = 0;
    for (const DevicePoses& d : r.devices) n += d.poses.size();
    std::printf("%s: %zu devices, %zu poses written to %s\n", path.c_str(), r.devices.size(), n, poses_out.c_str());
    for (const DevicePoses& d : r.devices)
      std::printf("  %s (%s): %llu light solves, %llu failed, %llu fused IMU-rate poses\n", d.serial.c_str(),
                  d.model_number.c_str(), static_cast<unsigned long long>(d.counts.solves),
                  static_cast<unsigned long long>(d.counts.solve_failures),
                  static_cast<unsigned long long>(d.counts.fused));
  }
  if (!session_out.empty()) {
    const DevicePoses* head = find_device(r, head_serial);
    const DevicePoses* wrist = find_device(r, wrist_serial);
    if (!head || !wrist) {
      std::fprintf(stderr, "deixis devices replay: no tracked device with serial '%s' in %s\n",
                   (!head ? head_serial : wrist_serial).c_str(), path.c_str());
      return 2;
    }
    TrackingSourceSettings settings;
    settings.frames.tracker_to_wrist = wrist_offset;
    settings.device_to_head = head_offset;
    const auto frames = frames_from_poses(head->poses, wrist->poses, settings);
    std::size_t written = 0;
    const std::string text = session_csv(frames, user_target, avatar_target, written);
    if (written == 0) {
      std::fprintf(stderr, "deixis devices replay: no frame has both a head and a wrist pose; no session written\n");
      return 1;
    }
    if (deixis::Status st = deixis::write_file_atomically(session_out, text); !st) {
      std::fprintf(stderr, "deixis devices replay: %s\n", st.message().c_str());
      return 1;
    }
    std::printf("%zu frames (30 fps) written to %s\n", written, session_out.c_str());
  }
  return 0;
}

int run_replay(int argc, char** argv) {
  bool json = false;
  std::string path, poses_out, stations, session_out, head_serial, wrist_serial;
  Eigen::Vector3f user_target = Eigen::Vector3f::Zero(), avatar_target = Eigen::Vector3f::Zero();
  bool have_user_target = false, have_avatar_target = false, have_offset = false;
  Pose wrist_offset, head_offset;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (a == "--json") {
      json = true;
    } else if (a == "--poses" || a == "--stations" || a == "--session" || a == "--head" || a == "--wrist") {
      const char* v = value();
      if (!v || !*v) return bad_usage("replay: " + a + " needs a value");
      (a == "--poses" ? poses_out : a == "--stations" ? stations : a == "--session" ? session_out
                                                       : a == "--head"   ? head_serial
                                                                         : wrist_serial) = v;
    } else if (a == "--user-target" || a == "--avatar-target") {
      const bool user = a == "--user-target";
      if (!parse_vec3(value(), user ? user_target : avatar_target))
        return bad_usage("replay: " + a + " needs X,Y,Z in metres");
      (user ? have_user_target : have_avatar_target) = true;
    } else if (a == "--wrist-offset" || a == "--head-offset") {
      if (const std::string why = parse_offset(value(), a == "--wrist-offset" ? wrist_offset : head_offset); !why.empty())
        return bad_usage("replay: " + a + ": " + why);
      have_offset = true;
    } else if (!a.empty() && a[0] == '-') {
      return bad_usage("replay: unknown option '" + a + "'");
    } else if (path.empty()) {
      path = a;
    } else {
      return bad_usage("replay: more than one capture given");
    }
  }
  if (path.empty()) return bad_usage("replay: no capture given");
  if (!session_out.empty() && (head_serial.empty() || wrist_serial.empty() || !have_user_target || !have_avatar_target))
    return bad_usage("replay: --session needs --head, --wrist, --user-target and --avatar-target");
  if (json && (!poses_out.empty() || !session_out.empty()))
    return bad_usage("replay: --json cannot be combined with --poses or --session");
  if (!stations.empty() && poses_out.empty() && session_out.empty())
    return bad_usage("replay: --stations is used with --poses or --session");
  if (have_offset && session_out.empty()) return bad_usage("replay: --wrist-offset and --head-offset are used with --session");
  if (!poses_out.empty() || !session_out.empty())
    return run_pose_replay(path, stations, poses_out, session_out, head_serial, wrist_serial, user_target,
                           avatar_target, wrist_offset, head_offset);
  const CaptureSummary s = summarise_capture(path);
  if (!s.error.empty()) {
    std::fprintf(stderr, "deixis devices replay: %s\n", s.error.c_str());
    return 2;
  }
  if (json) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& d : s.devices) arr.push_back(to_json(d));
    // The readers refuse names that are not text; should one slip through, it
    // is printed with U+FFFD rather than aborting on nlohmann's exception.
    std::printf("%s\n", arr.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return 0;
  }
  std::printf("%s: %zu records, %zu devices", path.c_str(), s.records, s.devices.size());
  if (s.trailing_bytes) std::printf(" (%zu bytes after the gzip stream ignored)", s.trailing_bytes);
  if (s.from_libsurvive_log) std::printf(" (libsurvive event log: configuration and light only, no IMU)");
  std::printf("\n");
  for (const auto& d : s.devices) {
    std::printf("device %s:%s %s", hex4(d.vendor_id).c_str(), hex4(d.product_id).c_str(), d.name.c_str());
    if (d.devnum != 0) std::printf(" (bus %u dev %u)", static_cast<unsigned>(d.bus), static_cast<unsigned>(d.devnum));
    std::printf("\n  serial          %s\n", d.serial.empty() ? "-" : d.serial.c_str());
    std::printf("  model number    %s\n", d.model_number.empty() ? "-" : d.model_number.c_str());
    if (!d.config_error.empty()) std::printf("  configuration   none: %s\n", d.config_error.c_str());
    std::printf("  sensors         %zu\n", d.sensors);
    std::printf("  IMU samples     %llu distinct\n", static_cast<unsigned long long>(d.imu_samples));
    std::printf("  IMU rate        %.2f Hz (device ticks)\n", d.imu_rate_hz);
    std::printf("  accel median    %.4f g", d.accel_g_median);
    if (d.imu_samples > 0)
      std::printf(" (IMU ranges %s)", d.ranges_from_device ? "from report 0x01" : "assumed, no 0x01 answer");
    std::printf("\n  button events   %llu\n", static_cast<unsigned long long>(d.button_events));
    std::printf("  light pulses    %llu", static_cast<unsigned long long>(d.light_pulses));
    if (d.light_syncs) std::printf(" (+%llu LH2 syncs)", static_cast<unsigned long long>(d.light_syncs));
    std::printf("\n");
    if (!s.from_libsurvive_log)
      std::printf("  input reports   %llu (%llu rejected)\n", static_cast<unsigned long long>(d.input_reports),
                  static_cast<unsigned long long>(d.rejected_reports));
  }
  return 0;
}

// Live tracking: every connected Lighthouse device, one thread polling each in turn.
int run_track(int argc, char** argv) {
  std::string stations_path, poses_out;
  double seconds = 0.0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--stations" || a == "--poses") {
      if (!v || !*v) return bad_usage("track: " + a + " needs a value");
      (a == "--stations" ? stations_path : poses_out) = v;
      ++i;
    } else if (a == "--seconds") {
      if (!parse_number(v, kPositive, kNoLimit, seconds)) return bad_usage("track: --seconds needs a positive number");
      ++i;
    } else {
      return bad_usage("track: unknown argument '" + a + "'");
    }
  }
  if (stations_path.empty() || poses_out.empty()) return bad_usage("track: --stations and --poses are required");
  auto stations = load_libsurvive_config(stations_path);
  if (!stations) {
    std::fprintf(stderr, "deixis devices track: %s\n", stations.status.message().c_str());
    return 2;
  }
  std::string error;
  const auto infos = enumerate_hid(0, 0, &error);
  struct Live {
    std::unique_ptr<HidapiDevice> device;
    std::unique_ptr<ViveDriver> driver;
    std::unique_ptr<LightTracker> tracker;
    struct Sink final : PoseSink {
      std::vector<TrackedPose>* out = nullptr;
      void on_pose(const TrackedPose& p) override { out->push_back(p); }
    } sink;
    std::size_t slot = 0;
  };
  PoseReplay result;
  result.stations = stations.value;
  std::vector<std::unique_ptr<Live>> live;
  for (const auto& info : infos) {
    if (!find_known_device(info.vendor_id, info.product_id)) continue;
    std::string why;
    auto dev = HidapiDevice::open(info, why);
    if (!dev) {
      std::fprintf(stderr, "deixis devices track: %s:%s: %s\n", hex4(info.vendor_id).c_str(),
                   hex4(info.product_id).c_str(), why.c_str());
      continue;
    }
    auto l = std::make_unique<Live>();
    l->device = std::move(dev);
    l->driver = std::make_unique<ViveDriver>(*l->device);
    l->driver->initialise();
    if (!l->driver->config() || l->driver->config()->sensor_count() == 0) continue;  // a receiver with nothing paired
    if (info.product_id == 0x2101 || info.product_id == 0x2102)
      l->driver->select_watchman_light_mode(WatchmanLightMode::raw_mode1);
    DevicePoses d;
    d.serial = l->driver->config()->serial;
    d.model_number = l->driver->config()->model_number;
    d.vendor_id = info.vendor_id;
    d.product_id = info.product_id;
    result.devices.push_back(std::move(d));
    l->slot = result.devices.size() - 1;
    live.push_back(std::move(l));
  }
  if (live.empty()) {
    std::fprintf(stderr, "deixis devices track: no Lighthouse device with a light-sensor configuration is connected\n");
    return 1;
  }
  for (auto& l : live) {
    l->sink.out = &result.devices[l->slot].poses;
    l->tracker = std::make_unique<LightTracker>(*l->driver->config(), stations.value, l->sink);
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto start = std::chrono::steady_clock::now();
  HidReport r;
  while (!g_stop) {
    if (seconds > 0.0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds)
      break;
    for (auto& l : live) {
      if (l->device->read_input(r, 1) != HidStatus::ok) continue;
      l->tracker->begin_report(r.time_ns);
      l->driver->handle_input(r, *l->tracker);
    }
  }
  if (deixis::Status st = write_poses_csv(result, poses_out); !st) {
    std::fprintf(stderr, "deixis devices track: %s\n", st.message().c_str());
    return 1;
  }
  for (const DevicePoses& d : result.devices)
    std::printf("%s (%s): %zu poses\n", d.serial.c_str(), d.model_number.c_str(), d.poses.size());
  return 0;
}

void print_calibration(const StationCalibration& c, const std::string& out) {
  std::printf("%s (%s): still segment %.2f-%.2f s, up in the model frame (%.4f, %.4f, %.4f), forward from the "
              "head frame's %s\n",
              c.serial.c_str(), c.model_number.c_str(), c.segment_start_s, c.segment_end_s, c.up_model.x(),
              c.up_model.y(), c.up_model.z(), c.forward_from_y ? "+y" : "-z");
  for (const CalibratedStation& s : c.stations) {
    const Pose& p = s.station.station_world;
    std::printf("  %s %2d id %10u: position (%.4f, %.4f, %.4f) m, %d of %d solves kept, spread %.2f mm / %.3f deg, "
                "residual %.3f mrad, fcal from %s\n",
                c.lighthouse1 ? "mode" : "channel", s.station.channel, static_cast<unsigned>(s.station.id), p.position.x(), p.position.y(), p.position.z(),
                s.kept, s.solves, s.spread_m * 1e3, s.spread_rad * 180.0 / 3.14159265358979323846,
                s.mean_rms_rad * 1e3, s.calibration_from_ootx ? "OOTX" : "the .json");
  }
  for (const std::string& n : c.notes) std::printf("  %s\n", n.c_str());
  std::printf("%zu station%s written to %s\n", c.stations.size(), c.stations.size() == 1 ? "" : "s", out.c_str());
}

int calibration_exit(const StationCalibrationResult& r) {
  std::fprintf(stderr, "deixis devices calibrate: %s\n", r.status.message().c_str());
  // Unreadable input or no such device: 2, as the other subcommands; a
  // recording that cannot calibrate (not still, no station): 1.
  return r.failure == CalibrationFailure::none || r.failure == CalibrationFailure::device_not_found ? 2 : 1;
}

// Live: the one device (by serial, or the first Lighthouse device with light)
// for N s of stillness plus time for the OOTX of every station seen.
int run_calibrate_live(const std::string& serial, const std::string& stations_path, const std::string& out,
                       const StationCalibrationSettings& settings) {
  std::vector<BaseStation> fallback;
  if (!stations_path.empty()) {
    auto f = load_libsurvive_config(stations_path);
    if (!f) {
      std::fprintf(stderr, "deixis devices calibrate: %s\n", f.status.message().c_str());
      return 2;
    }
    fallback = f.value;
  }
  std::string error;
  const auto infos = enumerate_hid(0, 0, &error);
  std::unique_ptr<HidapiDevice> device;
  std::unique_ptr<ViveDriver> driver;
  for (const auto& info : infos) {
    if (!find_known_device(info.vendor_id, info.product_id)) continue;
    std::string why;
    auto dev = HidapiDevice::open(info, why);
    if (!dev) continue;
    auto drv = std::make_unique<ViveDriver>(*dev);
    drv->initialise();
    if (!drv->config() || drv->config()->sensor_count() == 0) continue;
    if (!serial.empty() && drv->config()->serial != serial) continue;
    if (info.product_id == 0x2101 || info.product_id == 0x2102) drv->select_watchman_light_mode(WatchmanLightMode::raw_mode1);
    device = std::move(dev);
    driver = std::move(drv);
    break;
  }
  if (!driver) {
    std::fprintf(stderr, "deixis devices calibrate: no Lighthouse device%s with a light-sensor configuration is connected\n",
                 serial.empty() ? "" : (" with serial " + serial).c_str());
    return 1;
  }
  std::printf("calibrating with %s (%s): keep it still\n", driver->config()->serial.c_str(),
              driver->config()->model_number.c_str());
  StationCalibrationRecorder rec(*driver->config(), settings);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto start = std::chrono::steady_clock::now();
  const double limit = settings.still_seconds + 20.0;
  HidReport r;
  while (!g_stop) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Enough once N s have passed and every station seen has sent its OOTX (or the limit).
    const std::uint32_t seen = rec.channels_seen(), seen1 = rec.lh1_slots_seen();
    const bool all_ootx = (seen | seen1) != 0 && (rec.channels_with_ootx() & seen) == seen &&
                          (rec.lh1_slots_with_ootx() & seen1) == seen1;
    if (t >= limit || (t >= settings.still_seconds + 1.0 && all_ootx)) break;
    if (device->read_input(r, 10) != HidStatus::ok) continue;
    rec.begin_report(r.time_ns);
    driver->handle_input(r, rec);
  }
  const StationCalibrationResult res = rec.solve(fallback);
  if (!res) return calibration_exit(res);
  if (deixis::Status st = write_stations_file(calibrated_stations(res.value), out, res.value.lighthouse1 ? 1 : 2); !st) {
    std::fprintf(stderr, "deixis devices calibrate: %s\n", st.message().c_str());
    return 1;
  }
  print_calibration(res.value, out);
  return 0;
}

int run_calibrate(int argc, char** argv) {
  StationCalibrationSettings settings;
  std::string serial, stations_path, out, capture;
  bool live = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--live") {
      live = true;
    } else if (a == "--device" || a == "--stations") {
      if (!v || !*v) return bad_usage("calibrate: " + a + " needs a value");
      (a == "--device" ? serial : stations_path) = v;
      ++i;
    } else if (a == "--seconds") {
      if (!parse_number(v, 0.5, 60.0, settings.still_seconds))
        return bad_usage("calibrate: --seconds needs a number of seconds from 0.5 to 60");
      ++i;
    } else if (a == "--from") {
      if (!parse_number(v, 0.0, 86400.0, settings.earliest_start_s))
        return bad_usage("calibrate: --from needs a number of seconds (0 or more)");
      ++i;
    } else if (!a.empty() && a[0] == '-') {
      return bad_usage("calibrate: unknown option '" + a + "'");
    } else if (out.empty()) {
      out = a;
    } else if (capture.empty()) {
      capture = a;
    } else {
      return bad_usage("calibrate: more than OUT.json and CAPTURE given");
    }
  }
  if (out.empty()) return bad_usage("calibrate: no output file given");
  if (live && !capture.empty()) return bad_usage("calibrate: --live takes no capture");
  if (!live && capture.empty()) return bad_usage("calibrate: no capture given (or --live)");
  if (live) return run_calibrate_live(serial, stations_path, out, settings);
  const StationCalibrationResult res = calibrate_from_capture(capture, serial, stations_path, settings);
  if (!res) return calibration_exit(res);
  if (deixis::Status st = write_stations_file(calibrated_stations(res.value), out, res.value.lighthouse1 ? 1 : 2); !st) {
    std::fprintf(stderr, "deixis devices calibrate: %s\n", st.message().c_str());
    return 1;
  }
  print_calibration(res.value, out);
  return 0;
}

}  // namespace

int run_devices(int argc, char** argv) {
  if (argc < 2) return bad_usage("no subcommand given");
  const std::string sub = argv[1];
  if (sub == "--help" || sub == "-h" || sub == "help") {
    usage(stdout);
    return 0;
  }
  if (sub == "list") return run_list(argc, argv);
  if (sub == "record") return run_record(argc, argv);
  if (sub == "replay") return run_replay(argc, argv);
  if (sub == "track") return run_track(argc, argv);
  if (sub == "calibrate") return run_calibrate(argc, argv);
  return bad_usage("unknown subcommand '" + sub + "'");
}
