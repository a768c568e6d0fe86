// Per-frame paths allocate nothing and take no lock: report decoding,
// orientation updates, TrackingFrame assembly. A counting global operator
// new and a counting pthread_mutex_lock watch them.

#include <pthread.h>

#include <algorithm>

#include <catch2/catch.hpp>

#include "devices/light_tracker.hpp"
#include "devices/orientation_filter.hpp"
#include "devices/tracking_frame.hpp"
#include "devices/vive_driver.hpp"
#include "lighthouse_synth.hpp"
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

namespace {
struct CountingPoses final : PoseSink {
  long light = 0, fused = 0;
  bool finite = true;
  void on_pose(const TrackedPose& p) override {
    (p.kind == TrackedPose::Kind::light ? light : fused) += 1;
    finite = finite && p.head_world.position.allFinite() && p.head_world.rotation.coeffs().allFinite();
  }
};
}  // namespace

TEST_CASE("Light solving, IMU fusion and the tracker allocate nothing and lock nothing per event") {
  const auto stations = synth::stations();
  const ViveConfig config = synth::tracker_config();
  LightPoseSolver model(LighthouseModelKind::lh2, stations, config.sensor_positions, config.sensor_normals);
  CountingPoses poses;
  LightTracker tracker(config, stations, poses);

  // Two seconds of a slowly turning object: both stations' turns interleaved with 250 Hz IMU samples.
  struct Event {
    std::uint32_t ticks;
    int kind;  // 0 sync, 1 pulse, 2 imu
    LightSync sync;
    LightPulse pulse;
    ImuSample imu;
  };
  std::vector<Event> events;
  const double rate = 0.3;  // rad/s about world z
  for (std::size_t si = 0; si < stations.size(); ++si) {
    const double period = 48e6 / lh2_channel_rate_hz(stations[si].channel);
    for (int k = 0; k < 100; ++k) {
      const auto ticks = static_cast<std::uint32_t>(1000000 + si * 300000 + k * period);
      Pose object;
      object.position = Eigen::Vector3d(0.1, 0.0, 1.0);
      object.rotation = Eigen::AngleAxisd(rate * ticks / 48e6, Eigen::Vector3d::UnitZ());
      const synth::Turn t = synth::turn(model, static_cast<int>(si), stations[si], config, object, ticks);
      events.push_back({ticks, 0, t.sync, {}, {}});
      for (const LightPulse& p : t.pulses) events.push_back({p.start_ticks, 1, {}, p, {}});
    }
  }
  for (int i = 0; i < 500; ++i) {
    ImuSample s;
    s.ticks = 1000000u + static_cast<std::uint64_t>(i) * 192000u;
    s.time_s = s.ticks / 48e6;
    s.gyro_imu = Eigen::Vector3d(0, 0, rate);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(rate * s.time_s, Eigen::Vector3d::UnitZ()));
    s.accel_imu = q.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity);
    events.push_back({static_cast<std::uint32_t>(s.ticks), 2, {}, {}, s});
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.ticks < b.ticks; });

  // The first second outside the counter (seeding is allowed to be slow, not to allocate, but the
  // solver's working set is fixed anyway); the second second counted.
  std::size_t half = events.size() / 2;
  auto feed = [&](std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      const Event& e = events[i];
      if (e.kind == 0) tracker.on_sync(e.sync);
      else if (e.kind == 1) tracker.on_light(e.pulse);
      else tracker.on_imu(e.imu);
    }
  };
  feed(0, half);
  const long light_before = poses.light, fused_before = poses.fused;
  deixis::testing::g_allocations = 0;
  deixis::testing::g_locks = 0;
  deixis::testing::g_counting = true;
  feed(half, events.size());
  // A seed from nothing (no prior) is in the per-event path too: make one happen while counting.
  LightSolution sol;
  std::vector<LightMeasurement> m;
  deixis::testing::g_counting = false;
  Pose object;
  object.position = Eigen::Vector3d(0.1, 0.0, 1.0);
  for (int s = 0; s < 2; ++s)
    for (std::size_t k = 0; k < config.sensor_positions.size(); ++k)
      for (int plane = 0; plane < 2; ++plane)
        if (config.sensor_normals[k].dot((stations[static_cast<std::size_t>(s)].station_world.position -
                                          object.apply(config.sensor_positions[k])).normalized()) > 0.1)
        m.push_back({s, static_cast<int>(k), plane, model.predict(s, plane, object.apply(config.sensor_positions[k])), false, 0.0});
  deixis::testing::g_counting = true;
  const bool seeded = model.solve(m.data(), m.size(), nullptr, sol);
  deixis::testing::g_counting = false;
  CHECK(deixis::testing::g_allocations == 0);
  CHECK(deixis::testing::g_locks == 0);
  CHECK(seeded);
  CHECK(poses.light - light_before > 50);
  CHECK(poses.fused - fused_before > 200);
  CHECK(poses.finite);
}

TEST_CASE("Lighthouse 1: flash and sweep decoding, solving and fusion allocate nothing and lock nothing per event") {
  std::array<std::array<float, 2>, 2> tilt_angle{};
  const auto stations = synth::lh1_stations(tilt_angle);
  const ViveConfig config = synth::tracker_config();
  LightPoseSolver model(LighthouseModelKind::lh1, stations, config.sensor_positions, config.sensor_normals);
  CountingPoses poses;
  LightTracker tracker(config, stations, poses);
  // Two seconds (240 cycles) of a slowly turning object as a Watchman reports
  // it (newest first, late views of each flash), with 250 Hz IMU samples;
  // data bits alternate (no OOTX packet: the stations come from their modes).
  const double rate = 0.3;  // rad/s about world z
  std::vector<std::vector<LightPulse>> reports;
  std::vector<ImuSample> imu;
  for (int c = 0; c < 240; ++c) {
    const std::uint32_t ticks = 1000000u + static_cast<std::uint32_t>(c) * kLh1CycleTicks;
    Pose object;
    object.position = Eigen::Vector3d(0.1, 0.0, 1.0);
    object.rotation = Eigen::AngleAxisd(rate * ticks / 48e6, Eigen::Vector3d::UnitZ());
    reports.push_back(synth::lh1_cycle(model, stations, config, object, c, ticks, {c % 2 == 0, c % 3 == 0}, 300.0));
    for (int k = 0; k < 2; ++k) {
      ImuSample s;
      s.ticks = ticks + static_cast<std::uint64_t>(k) * 200000u;
      s.time_s = s.ticks / 48e6;
      s.gyro_imu = Eigen::Vector3d(0, 0, rate);
      const Eigen::Quaterniond q(Eigen::AngleAxisd(rate * s.time_s, Eigen::Vector3d::UnitZ()));
      s.accel_imu = q.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity);
      imu.push_back(s);
    }
  }
  auto feed = [&](std::size_t from, std::size_t to) {
    for (std::size_t c = from; c < to; ++c) {
      // A report is sent after its cycle: the IMU samples of the cycle first.
      tracker.on_imu(imu[2 * c]);
      tracker.on_imu(imu[2 * c + 1]);
      for (const LightPulse& p : reports[c]) tracker.on_light(p);
    }
  };
  feed(0, 120);
  const long light_before = poses.light, fused_before = poses.fused;
  deixis::testing::g_allocations = 0;
  deixis::testing::g_locks = 0;
  deixis::testing::g_counting = true;
  feed(120, reports.size());
  deixis::testing::g_counting = false;
  CHECK(deixis::testing::g_allocations == 0);
  CHECK(deixis::testing::g_locks == 0);
  CHECK(poses.light - light_before > 100);
  CHECK(poses.fused - fused_before > 200);
  CHECK(poses.finite);
  CHECK(tracker.counts().lh1_unidentified == 0);
}
