// deixis devices list | record | replay: Vive / HID device tools (issue 5).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "devices/capture_summary.hpp"
#include "devices/hidapi_device.hpp"
#include "devices/raw_recording.hpp"
#include "devices/vive_driver.hpp"

namespace {

using namespace deixis::devices;

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: deixis devices list [--all]\n"
               "       deixis devices record --vid V --pid P [--serial S] [--seconds N] OUT\n"
               "       deixis devices replay CAPTURE [--json]\n"
               "  list     connected Lighthouse devices (ids, serials, models); --all: every HID device\n"
               "  record   raw input reports of any HID device to OUT (deixis raw HID recording);\n"
               "           V and P in hexadecimal as lsusb prints them (28de or 0x28de); stops after N s\n"
               "           or on Ctrl-C\n"
               "  replay   decode a usbmon pcap(.gz) capture, a raw recording or a libsurvive .rec\n"
               "           log and print, per device, ids, serial, model, sensors, IMU samples /\n"
               "           rate / median |accel|, button and light events; --json: a JSON array\n");
}

int bad_usage(const std::string& why) {
  std::fprintf(stderr, "deixis devices: %s\n", why.c_str());
  usage(stderr);
  return 2;
}

// USB ids are hexadecimal, as lsusb prints them; "0x" is optional.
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
      const char* v = value("--seconds");
      char* end = nullptr;
      seconds = v ? std::strtod(v, &end) : -1.0;
      if (!v || *end != '\0' || !(seconds > 0.0)) return bad_usage("record: --seconds needs a positive number");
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

int run_replay(int argc, char** argv) {
  bool json = false;
  std::string path;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") json = true;
    else if (!a.empty() && a[0] == '-') return bad_usage("replay: unknown option '" + a + "'");
    else if (path.empty()) path = a;
    else return bad_usage("replay: more than one capture given");
  }
  if (path.empty()) return bad_usage("replay: no capture given");
  const CaptureSummary s = summarise_capture(path);
  if (!s.error.empty()) {
    std::fprintf(stderr, "deixis devices replay: %s\n", s.error.c_str());
    return 2;
  }
  if (json) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& d : s.devices) arr.push_back(to_json(d));
    std::printf("%s\n", arr.dump(2).c_str());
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
  return bad_usage("unknown subcommand '" + sub + "'");
}
