// devices/: cost of decoding one report, one orientation update, one frame,
// and of replaying a whole capture (devices/README.md, "Performance").
#include <filesystem>

#include <benchmark/benchmark.h>

#include "devices/capture_summary.hpp"
#include "devices/orientation_filter.hpp"
#include "devices/scripted_device.hpp"
#include "devices/tracking_frame.hpp"
#include "devices/vive_driver.hpp"

using namespace deixis::devices;

namespace {

struct NullSink final : ViveEventSink {
  std::uint64_t n = 0;
  void on_imu(const ImuSample&) override { ++n; }
  void on_light(const LightPulse&) override { ++n; }
};

HidReport imu_report(std::uint8_t seq) {
  HidReport r;
  r.size = 52;
  r.bytes[0] = 0x20;
  for (int k = 0; k < 3; ++k) {
    const std::size_t o = 1 + 17 * static_cast<std::size_t>(k);
    r.bytes[o + 4] = 0x10;  // accel z = 4096
    const std::uint32_t t = 48000u * static_cast<std::uint32_t>(seq + k);
    for (int b = 0; b < 4; ++b) r.bytes[o + 12 + static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(t >> (8 * b));
    r.bytes[o + 16] = static_cast<std::uint8_t>(seq + k);
  }
  return r;
}

void BM_ImuReport(benchmark::State& state) {
  ScriptedHidDevice dev;
  ViveDriver driver(dev);
  driver.initialise(0);
  NullSink sink;
  std::uint8_t seq = 0;
  for (auto _ : state) {
    HidReport r = imu_report(seq);
    seq = static_cast<std::uint8_t>(seq + 3);
    r.time_ns = seq * 3000000ull;
    driver.handle_input(r, sink);
  }
  benchmark::DoNotOptimize(sink.n);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ImuReport);

void BM_LightReport25(benchmark::State& state) {
  ScriptedHidDevice dev;
  ViveDriver driver(dev);
  driver.initialise(0);
  NullSink sink;
  HidReport r;
  r.size = 64;
  r.bytes.fill(0xff);
  r.bytes[0] = 0x25;
  for (std::size_t i = 0; i < 9; ++i) {
    r.bytes[1 + 7 * i] = static_cast<std::uint8_t>(i);
    r.bytes[2 + 7 * i] = 100;
    r.bytes[3 + 7 * i] = 0;
  }
  for (auto _ : state) driver.handle_input(r, sink);
  benchmark::DoNotOptimize(sink.n);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LightReport25);

void BM_OrientationUpdate(benchmark::State& state) {
  OrientationFilter f;
  ImuSample s;
  s.accel_imu = Eigen::Vector3d(0.1, 9.8, -0.2);
  s.gyro_imu = Eigen::Vector3d(0.01, 0.2, -0.03);
  for (auto _ : state) {
    s.time_s += 1e-3;
    f.update(s);
  }
  benchmark::DoNotOptimize(f.world_from_imu());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OrientationUpdate);

void BM_TrackingFrame(benchmark::State& state) {
  TrackingFrameAssembler a;
  TrackingFrame f;
  Pose p;
  double t = 0.0;
  for (auto _ : state) {
    // One frame's worth of sources: 3 head samples (90 Hz), 8 tracker samples (250 Hz).
    for (int i = 0; i < 8; ++i) {
      t += 1.0 / 240.0;
      p.position.x() = t;
      a.push_wrist_tracker(t, p);
      if (i % 3 == 0) a.push_head(t, p);
    }
    while (a.next_frame(t, f)) benchmark::DoNotOptimize(f.index_tip_world);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TrackingFrame);

void BM_ReplayCapture(benchmark::State& state) {
  const std::string path = std::string(DEIXIS_SHARED_DIR) + "/fixtures/vive/vive_cal.pcap.gz";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("no capture in DEIXIS_SHARED_DIR");
    return;
  }
  std::size_t records = 0;
  for (auto _ : state) {
    const CaptureSummary s = summarise_capture(path);
    records = s.records;
    benchmark::DoNotOptimize(s.devices.size());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * records));
}
BENCHMARK(BM_ReplayCapture)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
