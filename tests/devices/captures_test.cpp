// Every capture in ../shared/fixtures/vive replays, and what it decodes to
// agrees with what the data itself shows. Skipped (exit 77) without the folder.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>

#include <catch2/catch.hpp>

#include "devices/capture_summary.hpp"
#include "devices/gzip_file.hpp"
#include "devices/libsurvive_log.hpp"
#include "devices/orientation_filter.hpp"
#include "devices/usbmon_capture.hpp"
#include "devices/vive_driver.hpp"

using namespace deixis::devices;
namespace fs = std::filesystem;

namespace {

const fs::path kVive = fs::path(DEIXIS_SHARED_DIR) / "fixtures" / "vive";

struct SkipWithoutFixtures {
  SkipWithoutFixtures() {
    if (!fs::is_directory(kVive)) {
      std::printf("skipped: no device captures at %s\n", kVive.c_str());
      std::exit(77);
    }
  }
} skip_without_fixtures;

std::vector<std::string> captures() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(kVive)) {
    const std::string p = e.path().string();
    if (p.size() > 8 && p.substr(p.size() - 8) == ".pcap.gz") out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Decodes one captured device, keeping what the checks need.
struct Collected final : ViveEventSink {
  std::vector<ImuSample> imu;
  std::vector<std::uint64_t> imu_host_ns;
  std::vector<LightPulse> light;
  std::uint64_t host_ns = 0;
  void on_imu(const ImuSample& s) override {
    imu.push_back(s);
    imu_host_ns.push_back(host_ns);
  }
  void on_light(const LightPulse& p) override { light.push_back(p); }
};

}  // namespace

TEST_CASE("Every capture replays; devices match their .usbdevs line") {
  const auto files = captures();
  REQUIRE_FALSE(files.empty());
  for (const auto& path : files) {
    INFO(path);
    const CaptureSummary s = summarise_capture(path);
    REQUIRE(s.error.empty());
    CHECK(s.records > 0);
    std::ifstream in(path + ".usbdevs");
    REQUIRE(in);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string bad;
    const auto lines = parse_usbdevs(text, &bad);
    CHECK(bad.empty());
    for (const auto& u : lines) {
      const auto it = std::find_if(s.devices.begin(), s.devices.end(),
                                   [&](const DeviceSummary& d) { return d.bus == u.bus && d.devnum == u.devnum; });
      REQUIRE(it != s.devices.end());
      CHECK(it->vendor_id == u.vendor_id);
      CHECK(it->product_id == u.product_id);
      CHECK(find_known_device(it->vendor_id, it->product_id) != nullptr);
    }
  }
}

TEST_CASE("Capture facts: configuration, IMU and light agree with the data") {
  for (const auto& path : captures()) {
    std::string error;
    auto cap = UsbmonCapture::load(path, error);
    REQUIRE(cap);
    for (const CapturedDevice& d : cap->devices()) {
      if (d.steps.empty()) continue;
      INFO(path << " device " << int(d.devnum));
      ReplayHidDevice replay(d);
      ViveDriver driver(replay);
      driver.initialise();
      replay.on_host_feature = [&](ByteView b) { driver.on_host_feature(b); };
      Collected c;
      HidReport r;
      while (replay.read_input(r, 0) == HidStatus::ok) {
        c.host_ns = r.time_ns;
        driver.handle_input(r, c);
      }
      const auto& counts = driver.counts();
      // Malformed reports are rare in real traffic (around protocol switches;
      // at most 1.4% in these captures).
      CHECK(counts.rejected_reports * 50 <= counts.input_reports);

      if (!driver.config()) {
        CHECK(c.imu.empty());  // a receiver with no paired device sends nothing to decode
        continue;
      }
      const ViveConfig& cfg = *driver.config();
      CHECK_FALSE(cfg.serial.empty());
      CHECK_FALSE(cfg.model_number.empty());
      // The sensor count is the configuration's list, and its three per-sensor lists agree.
      REQUIRE(cfg.sensor_count() > 0);
      CHECK(cfg.sensor_normals.size() == cfg.sensor_count());
      CHECK(cfg.channel_map.size() == cfg.sensor_count());
      for (const auto& n : cfg.sensor_normals) CHECK(n.norm() == Approx(1.0).margin(1e-3));

      // Every light event names a sensor channel the configuration lists.
      const std::set<int> channels(cfg.channel_map.begin(), cfg.channel_map.end());
      REQUIRE_FALSE(c.light.empty());
      std::size_t unknown_sensor = 0;
      for (const auto& p : c.light) unknown_sensor += channels.count(p.sensor) == 0;
      CHECK(unknown_sensor == 0);

      // Lighthouse 1 pulses are of two kinds: sweeps (a few microseconds) and
      // sync flashes, whose length codes three bits in 62.5 + 10.4 k us
      // (3000-6500 ticks). A mis-decoded stream would spread lengths evenly.
      // (In Lighthouse 2 captures, Lighthouse 1-format pulses are LH2 light
      // read before the host switched the light mode: no flashes there.)
      std::size_t lh1 = 0, lh2 = 0, sweeps = 0, flashes = 0;
      for (const auto& p : c.light) {
        if (p.channel != 255) {
          ++lh2;
          continue;
        }
        ++lh1;
        sweeps += p.length_ticks < 1000;
        flashes += p.length_ticks >= 2500 && p.length_ticks < 7000;
      }
      if (lh1 >= 50 && lh2 == 0) {
        CHECK(static_cast<double>(sweeps + flashes) >= 0.95 * static_cast<double>(lh1));
        CHECK(sweeps * 20 >= lh1);
        CHECK(flashes * 20 >= lh1);
      }

      // IMU: distinct samples, ticks advancing, 1 g at rest (median), and a
      // rate from the 48 MHz device clock that the host's clock confirms.
      REQUIRE(c.imu.size() > 100);
      CHECK(counts.imu_out_of_order == 0);
      CHECK(counts.clock_resets <= 1);
      std::size_t not_advancing = 0;
      for (std::size_t i = 1; i < c.imu.size(); ++i) not_advancing += c.imu[i].ticks <= c.imu[i - 1].ticks;
      CHECK(not_advancing == 0);
      std::vector<double> g;
      for (const auto& s : c.imu) g.push_back(s.accel_imu.norm() / kStandardGravity);
      std::nth_element(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(g.size() / 2), g.end());
      CHECK(g[g.size() / 2] == Approx(1.0).margin(0.03));
      const double device_s = (c.imu.back().ticks - c.imu.front().ticks) / kTicksPerSecond;
      const double host_s = (c.imu_host_ns.back() - c.imu_host_ns.front()) * 1e-9;
      if (counts.clock_resets == 0) CHECK(device_s == Approx(host_s).epsilon(0.02));

      // At rest the gyro reads almost nothing: the median rate is small.
      std::vector<double> w;
      for (const auto& s : c.imu) w.push_back(s.gyro_imu.norm());
      std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
      CHECK(w[w.size() / 2] < 0.5);

      // The orientation filter ends with gravity on +y.
      OrientationFilter f;
      for (const auto& s : c.imu) f.update(s);
      Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();
      const std::size_t tail = std::min<std::size_t>(50, c.imu.size());
      for (std::size_t i = c.imu.size() - tail; i < c.imu.size(); ++i) mean_accel += c.imu[i].accel_imu;
      const Eigen::Vector3d up = (f.world_from_imu() * mean_accel).normalized();
      CHECK(up.y() > std::cos(5.0 * M_PI / 180.0));
    }
  }
}

TEST_CASE("Button captures: every press has its release") {
  for (const char* name : {"tracker-gen2-buttons.pcap.gz", "tracker-gen2-wired-buttons.pcap.gz"}) {
    INFO(name);
    const CaptureSummary s = summarise_capture((kVive / name).string());
    REQUIRE(s.error.empty());
    REQUIRE(s.devices.size() == 1);
    CHECK(s.devices[0].button_events > 0);
    CHECK(s.devices[0].button_events % 2 == 0);
  }
}

TEST_CASE("Lighthouse 2 light agrees with libsurvive's own decode of the same capture") {
  // tracker-cal-attempt.rec.gz is libsurvive's event log of tracker-cal-attempt.pcap.gz.
  const fs::path rec = kVive / "tracker-cal-attempt.rec.gz";
  const fs::path pcap = kVive / "tracker-cal-attempt.pcap.gz";
  if (!fs::exists(rec) || !fs::exists(pcap)) {
    WARN("capture pair not present");
    return;
  }
  const GunzipResult text = read_maybe_gzip(rec.string());
  REQUIRE(text.error.empty());
  LibsurviveLog log;
  REQUIRE(parse_libsurvive_log(std::string(text.data.begin(), text.data.end()), log).empty());
  REQUIRE(log.devices.size() == 1);
  const auto& theirs = log.devices[0];
  REQUIRE(theirs.config);

  std::string error;
  auto cap = UsbmonCapture::load(pcap.string(), error);
  REQUIRE(cap);
  REQUIRE(cap->devices().size() == 1);
  ReplayHidDevice replay(cap->devices()[0]);
  ViveDriver driver(replay);
  REQUIRE(driver.initialise().empty());
  replay.on_host_feature = [&](ByteView b) { driver.on_host_feature(b); };
  struct Light final : ViveEventSink {
    std::vector<LightPulse> pulses;
    std::uint64_t syncs = 0;
    void on_light(const LightPulse& p) override { pulses.push_back(p); }
    void on_sync(const LightSync&) override { ++syncs; }
  } ours;
  HidReport r;
  while (replay.read_input(r, 0) == HidStatus::ok) driver.handle_input(r, ours);

  // The same device, and every sweep libsurvive logged (channel, sensor, time)
  // found among ours, with the sensor mapped through the channel map.
  CHECK(driver.config()->serial == theirs.config->serial);
  const auto& map = driver.config()->channel_map;
  std::multiset<std::tuple<int, int, std::uint32_t>> decoded;
  for (const auto& p : ours.pulses) {
    const auto it = std::find(map.begin(), map.end(), p.sensor);
    decoded.insert({p.channel, it == map.end() ? -1 : static_cast<int>(it - map.begin()), p.start_ticks});
  }
  std::size_t matched = 0;
  for (const auto& w : theirs.sweeps) matched += decoded.count({w.channel, w.sensor, w.ticks}) > 0;
  REQUIRE(theirs.sweeps.size() > 100000);
  CHECK(static_cast<double>(matched) >= 0.999 * static_cast<double>(theirs.sweeps.size()));
  CHECK(static_cast<double>(ours.pulses.size()) == Approx(static_cast<double>(theirs.sweeps.size())).epsilon(0.002));
  CHECK(static_cast<double>(ours.syncs) == Approx(static_cast<double>(theirs.syncs)).epsilon(0.002));
}

TEST_CASE("A libsurvive log replays as configuration and light") {
  const CaptureSummary s = summarise_capture((kVive / "tracker-cal-attempt.rec.gz").string());
  if (!fs::exists(kVive / "tracker-cal-attempt.rec.gz")) return;
  REQUIRE(s.error.empty());
  CHECK(s.from_libsurvive_log);
  REQUIRE(s.devices.size() == 1);
  CHECK(s.devices[0].sensors == 22);
  CHECK(s.devices[0].max_light_sensor < 22);  // logged sensors are model indices
  CHECK(s.devices[0].imu_samples == 0);
}

TEST_CASE("A file that is neither capture nor log is refused with a reason") {
  const fs::path dir = fs::temp_directory_path() / "deixis_devices_not_a_capture";
  fs::create_directories(dir);
  const fs::path p = dir / "noise.bin";
  {
    std::ofstream f(p, std::ios::binary);
    for (int i = 0; i < 1000; ++i) f.put(static_cast<char>((i * 7919) & 0xff));
  }
  const CaptureSummary s = summarise_capture(p.string());
  CHECK_THAT(s.error, Catch::Contains("neither a usbmon pcap capture nor"));
  fs::remove_all(dir);
}
