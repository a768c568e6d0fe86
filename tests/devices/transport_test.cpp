// The driver on a scripted device, and unplug / re-plug handling.
#include <catch2/catch.hpp>

#include "devices/reconnecting_device.hpp"
#include "devices/scripted_device.hpp"
#include "devices/vive_driver.hpp"
#include "report_builders.hpp"

using namespace deixis::devices;
using namespace deixis::testing;

namespace {
struct Sink final : ViveEventSink {
  std::vector<ImuSample> imu;
  void on_imu(const ImuSample& s) override { imu.push_back(s); }
};
const char* kJson = R"({"model_number":"Scripted","device_serial_number":"LHR-S","device_class":"hmd",)"
                    R"("lighthouse_config":{"modelPoints":[[0,0,0]],"modelNormals":[[0,0,1]],"channelMap":[0]},)"
                    R"("acc_scale":[1,1,1],"acc_bias":[0,0,0]})";
}  // namespace

TEST_CASE("Driver on a scripted device: configuration after stalls, range modes, calibrated IMU") {
  ScriptedHidDevice dev;
  dev.push_feature_answer(0x10, view(Bytes{}));  // stalls first, like a waking device
  dev.push_feature_answer(0x10, view(Bytes{0x10, 0, 0}));
  for (const auto& c : config_chunks(zlib_compress(kJson))) {
    dev.push_feature_answer(0x11, view(Bytes{}));
    dev.push_feature_answer(0x11, view(c));
  }
  dev.push_feature_answer(0x01, view(Bytes{0x01, 0x00, 0x03}));  // +/-250 deg/s, +/-16 g
  dev.push_input(view(imu_report({imu_slot(5), imu_slot(6), imu_slot(7)})), 1000);
  ViveDriver driver(dev);
  REQUIRE(driver.initialise(3).empty());
  REQUIRE(driver.config());
  CHECK(driver.config()->model_number == "Scripted");
  CHECK(driver.scaler().ranges().from_device);
  CHECK(driver.scaler().ranges().accel_full_scale_g == 16.0);
  Sink sink;
  HidReport r;
  while (dev.read_input(r, 0) == HidStatus::ok) driver.handle_input(r, sink);
  REQUIRE(sink.imu.size() == 3);
  // 4096 counts at +/-16 g full scale is 2 g.
  CHECK(sink.imu[0].accel_imu.z() == Approx(2.0 * kStandardGravity));

  // Live Watchman receivers are switched to Lighthouse 2 light by a feature write.
  ScriptedHidDevice dongle;
  ViveDriver wm(dongle);
  CHECK(wm.select_watchman_light_mode(WatchmanLightMode::raw_mode1) == HidStatus::ok);
  REQUIRE(dongle.sent().size() == 1);
  CHECK(dongle.sent()[0] == std::vector<std::uint8_t>{0xff, 0x87, 0x06, 0x01, 0x01, 0x00, 0x02, 0x00, 0x00});
  CHECK(wm.watchman_decoder().light_mode() == WatchmanLightMode::raw_mode1);
}

TEST_CASE("Driver without a configuration still decodes, with the fallback ranges") {
  ScriptedHidDevice dev;
  ViveDriver driver(dev);
  CHECK_THAT(driver.initialise(2), Catch::Contains("0x10"));
  CHECK_FALSE(driver.scaler().ranges().from_device);
  CHECK(driver.scaler().ranges().accel_full_scale_g == 8.0);
}

TEST_CASE("Unplugged devices are reported and re-opened; reads keep returning") {
  std::vector<std::string> events;
  int opens = 0;
  bool present = true;
  auto opener = [&](std::string& what) -> std::unique_ptr<HidDevice> {
    if (!present) return nullptr;
    ++opens;
    auto d = std::make_unique<ScriptedHidDevice>();
    d->push_input(view(Bytes{0x20, static_cast<std::uint8_t>(opens)}));
    d->push_disconnect();
    what = "scripted #" + std::to_string(opens);
    return d;
  };
  ReconnectingHidDevice dev(opener, [&](const std::string& e) { events.push_back(e); }, std::chrono::milliseconds(0));
  HidReport r;
  REQUIRE(dev.read_input(r, 0) == HidStatus::ok);
  CHECK(r.bytes[1] == 1);
  present = false;
  CHECK(dev.read_input(r, 0) == HidStatus::disconnected);  // unplugged
  CHECK_FALSE(dev.connected());
  for (int i = 0; i < 3; ++i) CHECK(dev.read_input(r, 0) == HidStatus::disconnected);  // still away
  present = true;
  REQUIRE(dev.read_input(r, 0) == HidStatus::ok);  // back
  CHECK(r.bytes[1] == 2);
  CHECK(dev.reconnects() == 1);
  REQUIRE(events.size() == 3);
  CHECK_THAT(events[0], Catch::StartsWith("opened scripted #1"));
  CHECK_THAT(events[1], Catch::Contains("unplugged"));
  CHECK_THAT(events[2], Catch::StartsWith("re-opened scripted #2"));
}
