// Per-frame paths allocate nothing and take no lock: report decoding,
// orientation updates, TrackingFrame assembly. A counting global operator
// new and a counting pthread_mutex_lock watch them.

#include <pthread.h>

#include <catch2/catch.hpp>

#include "devices/orientation_filter.hpp"
#include "devices/tracking_frame.hpp"
#include "devices/vive_driver.hpp"
#include "report_builders.hpp"

#include "support/alloc_counter.hpp"

using namespace deixis::devices;
using namespace deixis::testing;

namespace {

// A device that only answers nothing: the driver then runs uncalibrated.
struct SilentDevice final : HidDevice {
  HidDeviceInfo i;
  HidStatus read_input(HidReport&, int) override { return HidStatus::end_of_stream; }
  HidStatus get_feature(std::uint8_t, HidReport&) override { return HidStatus::no_answer; }
  HidStatus send_feature(ByteView) override { return HidStatus::ok; }
  const HidDeviceInfo& info() const override { return i; }
};

struct CountingSink final : ViveEventSink {
  long imu = 0, light = 0, buttons = 0;
  void on_imu(const ImuSample&) override { ++imu; }
  void on_light(const LightPulse&) override { ++light; }
  void on_buttons(const ButtonState&, std::uint64_t) override { ++buttons; }
};

HidReport as_report(const Bytes& b, std::uint64_t t) {
  HidReport r;
  r.assign(view(b));
  r.time_ns = t;
  return r;
}

}  // namespace

TEST_CASE("The counters see an allocation and a lock (this test can fail)") {
  deixis::testing::g_allocations = 0;
  deixis::testing::g_locks = 0;
  deixis::testing::g_counting = true;
  void* volatile p = ::operator new(32);
  ::operator delete(p);
  pthread_mutex_t m = PTHREAD_MUTEX_INITIALIZER;
  pthread_mutex_lock(&m);
  pthread_mutex_unlock(&m);
  deixis::testing::g_counting = false;
  CHECK(deixis::testing::g_allocations == 1);
  CHECK(deixis::testing::g_locks == 1);
}

TEST_CASE("Decoding reports allocates nothing") {
  SilentDevice dev;
  ViveDriver driver(dev);
  driver.initialise(1);
  CountingSink sink;

  std::vector<HidReport> reports;
  for (std::uint8_t s = 0; s < 60; s += 3)
    reports.push_back(as_report(imu_report({imu_slot(s), imu_slot(static_cast<std::uint8_t>(s + 1)),
                                            imu_slot(static_cast<std::uint8_t>(s + 2))}),
                                1000000ull * s));
  Bytes ev{0xe8};
  const Bytes imu = imu_block(1, 0, 0, 4096, 0, 0, 0);
  ev.insert(ev.end(), imu.begin(), imu.end());
  const Bytes light = encode_lh1_light({{3, 1000, 1200}, {5, 1500, 1800}});
  ev.insert(ev.end(), light.begin(), light.end());
  reports.push_back(as_report(report23(watchman_message(0x0001, ev)), 2));
  Bytes r25{0x25, 4};
  put16(r25, 100);
  put32(r25, 5000);
  r25.resize(64, 0xff);
  reports.push_back(as_report(r25, 3));
  Bytes buttons{0x01, 0x00, 0x01, 0x3c, 0, 0, 0, 0, 0x04};
  buttons.resize(64, 0);
  reports.push_back(as_report(buttons, 4));
  reports.push_back(as_report(Bytes(64, 0x28), 5));  // malformed: counted, not decoded

  OrientationFilter filter;
  TrackingFrameAssembler assembler;
  TrackingFrame frame;
  ImuSample s;
  s.accel_imu = Eigen::Vector3d(0, 9.8, 0);

  deixis::testing::g_allocations = 0;
  deixis::testing::g_locks = 0;
  deixis::testing::g_counting = true;
  for (int pass = 0; pass < 50; ++pass) {
    for (const auto& r : reports) driver.handle_input(r, sink);
    for (int k = 0; k < 10; ++k) {
      s.time_s = pass * 0.01 + k * 0.001;
      filter.update(s);
      Pose p;
      p.position.x() = s.time_s;
      assembler.push_head(s.time_s, p);
      assembler.push_wrist_tracker(s.time_s, p);
      while (assembler.next_frame(s.time_s, frame)) {
      }
    }
  }
  deixis::testing::g_counting = false;
  CHECK(deixis::testing::g_allocations == 0);
  CHECK(deixis::testing::g_locks == 0);
  CHECK(sink.imu >= 60);
  CHECK(sink.light > 0);
  CHECK(sink.buttons > 0);
  CHECK(driver.counts().rejected_reports > 0);
}
