// devices/: cost of decoding one report, one orientation update, one frame,
// of replaying a whole capture (devices/README.md, "Performance"), and of the
// pose path: one light solve from the last pose, one seed, one IMU filter
// step (bench/README.md, "Devices: poses from light").
#include <filesystem>

#include <benchmark/benchmark.h>

#include "devices/capture_summary.hpp"
#include "devices/light_solver.hpp"
#include "devices/orientation_filter.hpp"
#include "devices/pose_filter.hpp"
#include "devices/scripted_device.hpp"
#include "devices/tracking_frame.hpp"
#include "devices/vive_driver.hpp"
#include "tests/devices/lighthouse_synth.hpp"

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

// Two stations' angles of a 22-sensor tracker with 0.1 mrad of noise:
// Lighthouse 2 (as tracker-cal-attempt's first two stations) or Lighthouse 1
// (the two-station room of vive_cal: master and slave, first-generation terms).
struct SolveCase {
  std::array<std::array<float, 2>, 2> tilt_angle{};
  LighthouseModelKind kind;
  std::vector<BaseStation> stations;
  ViveConfig config = synth::tracker_config();
  LightPoseSolver solver;
  std::vector<LightMeasurement> m;
  Pose truth;
  explicit SolveCase(LighthouseModelKind k)
      : kind(k),
        stations(k == LighthouseModelKind::lh2 ? synth::stations() : synth::lh1_stations(tilt_angle)),
        solver(k, stations, config.sensor_positions, config.sensor_normals) {
    truth.position = Eigen::Vector3d(0.1, 0.05, 1.0);
    truth.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized());
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 1e-4);
    for (int s = 0; s < 2; ++s)
      for (std::size_t k = 0; k < config.sensor_positions.size(); ++k) {
        const Eigen::Vector3d x = truth.apply(config.sensor_positions[k]);
        if ((truth.rotation * config.sensor_normals[k]).dot((stations[static_cast<std::size_t>(s)].station_world.position - x).normalized()) < 0.1)
          continue;
        for (int plane = 0; plane < 2; ++plane)
          m.push_back({s, static_cast<int>(k), plane, solver.predict(s, plane, x) + noise(rng), false, 0.0});
      }
  }
};

void light_solve_from_prior(benchmark::State& state, LighthouseModelKind kind) {
  SolveCase c(kind);
  Pose prior = c.truth;
  prior.position += Eigen::Vector3d(0.002, -0.001, 0.001);  // the last pose, one turn (20 ms) of hand motion away
  LightSolution sol;
  for (auto _ : state) {
    c.solver.solve(c.m.data(), c.m.size(), &prior, sol);
    benchmark::DoNotOptimize(sol.model_world);
  }
  state.counters["angles"] = static_cast<double>(c.m.size());
  state.counters["iterations"] = sol.iterations;
  if (!sol.ok) state.SkipWithError("solve failed");
}

void light_seed(benchmark::State& state, LighthouseModelKind kind) {
  SolveCase c(kind);
  LightSolution sol;
  for (auto _ : state) {
    c.solver.solve(c.m.data(), c.m.size(), nullptr, sol);
    benchmark::DoNotOptimize(sol.model_world);
  }
  state.counters["angles"] = static_cast<double>(c.m.size());
  if (!sol.ok) state.SkipWithError("seed failed");
}

void BM_LightSolveFromPrior(benchmark::State& state) { light_solve_from_prior(state, LighthouseModelKind::lh2); }
BENCHMARK(BM_LightSolveFromPrior)->Unit(benchmark::kMicrosecond);
void BM_LightSeed(benchmark::State& state) { light_seed(state, LighthouseModelKind::lh2); }
BENCHMARK(BM_LightSeed)->Unit(benchmark::kMicrosecond);
void BM_Lh1LightSolveFromPrior(benchmark::State& state) { light_solve_from_prior(state, LighthouseModelKind::lh1); }
BENCHMARK(BM_Lh1LightSolveFromPrior)->Unit(benchmark::kMicrosecond);
void BM_Lh1LightSeed(benchmark::State& state) { light_seed(state, LighthouseModelKind::lh1); }
BENCHMARK(BM_Lh1LightSeed)->Unit(benchmark::kMicrosecond);

void BM_PoseFilterImuStep(benchmark::State& state) {
  PoseFilter f;
  Pose light;
  light.position = Eigen::Vector3d(0, 0, 1);
  f.correct(light, 0.0);
  ImuSample s;
  s.accel_imu = Eigen::Vector3d(0.1, 0.2, 9.8);
  s.gyro_imu = Eigen::Vector3d(0.01, 0.2, -0.03);
  Pose out;
  for (auto _ : state) {
    s.time_s += 1e-3;
    if (s.time_s > 0.4) {  // stay within the ride-through
      s.time_s = 0.0;
      f = PoseFilter();
      f.correct(light, 0.0);
    }
    f.predict(s, out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_PoseFilterImuStep);

void BM_PoseFilterLightCorrection(benchmark::State& state) {
  PoseFilter f;
  Pose light;
  light.position = Eigen::Vector3d(0, 0, 1);
  double t = 0.0;
  f.correct(light, t);
  for (auto _ : state) {
    t += 5e-3;
    light.position.x() = 1e-4 * std::sin(t);
    f.correct(light, t);
    benchmark::DoNotOptimize(f.velocity_world());
  }
}
BENCHMARK(BM_PoseFilterLightCorrection);

}  // namespace

BENCHMARK_MAIN();
