// The Lighthouse pose path on analytic and synthetic cases (no captures):
// the measurement model against its closed form, OOTX framing and half
// floats, libsurvive's configuration format, LH2 angles from ticks, the
// solver on synthetic stations (exact recovery, outliers, a moved station),
// the fusion filter, and the tracker end to end on synthetic light.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <zlib.h>

#include <catch2/catch.hpp>

#include "devices/base_station.hpp"
#include "devices/lh1_angles.hpp"
#include "devices/lh2_angles.hpp"
#include "devices/light_solver.hpp"
#include "devices/light_tracker.hpp"
#include "devices/lighthouse_model.hpp"
#include "devices/ootx.hpp"
#include "devices/pose_filter.hpp"
#include "devices/station_calibration.hpp"
#include "devices/tracking_source.hpp"
#include "lighthouse_synth.hpp"

using namespace deixis::devices;

namespace {

// A station standing at `position`, looking at `target` (its -z axis), y up as near world +z as possible.
BaseStation station_at(int channel, const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                       bool calibrated_terms) {
  BaseStation s;
  s.index = channel;
  s.channel = channel;
  const Eigen::Vector3d back = (position - target).normalized();  // station +z
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(back).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = back.cross(x);
  r.col(2) = back;
  s.station_world.rotation = Eigen::Quaterniond(r);
  s.station_world.position = position;
  s.has_pose = true;
  s.has_calibration = true;
  if (calibrated_terms) {
    // Terms of the size the captures' stations carry.
    s.calibration[0] = {0.0, -0.05, 0.06, 1.7, -0.006, 1.4, 0.2};
    s.calibration[1] = {-0.006, 0.045, 0.3, 0.12, 0.003, 2.0, -0.3};
  }
  return s;
}

// A tracker-sized object: sensors on a 5 cm hemisphere-ish cap, normals outward.
void make_object(std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (points.size() < 22) {
    Eigen::Vector3d n(u(rng), u(rng), u(rng));
    if (n.norm() < 0.3 || n.norm() > 1.0) continue;
    n.normalize();
    points.push_back(0.05 * n + Eigen::Vector3d(0, 0, 0.01));
    normals.push_back(n);
  }
}

std::vector<LightMeasurement> observe(const LightPoseSolver& solver, const std::vector<BaseStation>& stations,
                                      const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<Eigen::Vector3d>& normals, const Pose& object_world) {
  std::vector<LightMeasurement> out;
  for (int s = 0; s < static_cast<int>(stations.size()); ++s)
    for (int k = 0; k < static_cast<int>(points.size()); ++k) {
      const Eigen::Vector3d x = object_world.apply(points[static_cast<std::size_t>(k)]);
      const Eigen::Vector3d n = object_world.rotation * normals[static_cast<std::size_t>(k)];
      if (n.dot((stations[static_cast<std::size_t>(s)].station_world.position - x).normalized()) < 0.1) continue;
      for (int plane = 0; plane < 2; ++plane) out.push_back({s, k, plane, solver.predict(s, plane, x), false, 0.0});
    }
  return out;
}

Pose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pose p;
  p.rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  p.position = Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 1.0 + 0.3 * u(rng));
  return p;
}

// Bits of an OOTX frame carrying `payload` (preamble, words with sync bits, CRC).
std::vector<bool> ootx_bits(const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> bytes;
  bytes.push_back(static_cast<std::uint8_t>(payload.size() & 0xff));
  bytes.push_back(static_cast<std::uint8_t>(payload.size() >> 8));
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  if (payload.size() % 2) bytes.push_back(0);
  const auto crc = static_cast<std::uint32_t>(crc32(0L, payload.data(), static_cast<uInt>(payload.size())));
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
  std::vector<bool> bits(17, false);
  bits.push_back(true);
  for (std::size_t w = 0; w < bytes.size(); w += 2) {
    for (std::size_t b = w; b < w + 2; ++b)
      for (int i = 7; i >= 0; --i) bits.push_back(((bytes[b] >> i) & 1) != 0);
    bits.push_back(true);
  }
  return bits;
}

std::uint16_t to_half(float f) {
  // Exact for the values used (normal numbers with <= 10 mantissa bits).
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const int exponent = static_cast<int>((x >> 23) & 0xff) - 127 + 15;
  if ((x & 0x7fffffffu) == 0) return static_cast<std::uint16_t>(sign);
  return static_cast<std::uint16_t>(sign | (static_cast<std::uint32_t>(exponent) << 10) | ((x >> 13) & 0x3ffu));
}

}  // namespace

TEST_CASE("LH2 model: an ideal station gives the closed form of two planes tilted +-30 deg") {
  const SweepCalibration ideal{};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), 0.8 * u(rng), -1.5 - u(rng));  // in front: z < 0
    const double depth = -p.z();
    const double azimuth = std::atan2(depth, p.x());
    for (int plane = 0; plane < 2; ++plane) {
      const double t = plane == 0 ? kPi / 6 : -kPi / 6;
      // The plane through the rotor axis (y), tilted by t, reaches the point when the rotor has turned
      // azimuth - asin(tan t * y / hypot(x, depth)); both readings are zero straight ahead.
      const double expected = azimuth - std::asin(std::tan(t) * p.y() / std::hypot(p.x(), depth)) - kPi / 2;
      CHECK(lh2_angle<double>(ideal, plane, p) == Approx(expected).margin(1e-12));
    }
  }
  CHECK(lh2_angle<double>(ideal, 0, Eigen::Vector3d(0, 0, -2)) == Approx(0.0).margin(1e-12));
  CHECK(lh2_angle<double>(ideal, 1, Eigen::Vector3d(0, 0, -2)) == Approx(0.0).margin(1e-12));
  // Phase shifts the reading one for one.
  SweepCalibration shifted{};
  shifted.phase = 0.01;
  CHECK(lh2_angle<double>(shifted, 0, Eigen::Vector3d(0.3, 0.2, -2)) ==
        Approx(lh2_angle<double>(ideal, 0, Eigen::Vector3d(0.3, 0.2, -2)) - 0.01).margin(1e-12));
}

TEST_CASE("LH1 model: an ideal station measures atan2 of x (negated) and y over depth") {
  const SweepCalibration ideal{};
  const Eigen::Vector3d p(0.4, -0.3, -2.0);
  CHECK(lh1_angle<double>(ideal, 0, p) == Approx(-std::atan2(0.4, 2.0)).margin(1e-12));
  CHECK(lh1_angle<double>(ideal, 1, p) == Approx(std::atan2(-0.3, 2.0)).margin(1e-12));
}

TEST_CASE("LH1 model: phase and tilt give the closed form of a rotor plane leaned about its sweep direction") {
  // Rotor 0's plane contains the station's y axis at rotor angle a (x cos a +
  // depth sin a = 0, so a = -atan2(x, depth)); rotor 1's contains the x axis
  // (y cos b - depth sin b = 0). Leaning a plane by tau about its in-plane
  // horizontal (vertical) direction adds sin(tau) y (-sin(tau) x) to cos(tau)
  // times that; phase is subtracted from the rotor angle. The model stores
  // the tilt as tan(tau) (as the OOTX terms are used).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(1.2 * u(rng), 1.0 * u(rng), -1.5 - u(rng));
    const double depth = -p.z();
    const double tau = 0.02 * u(rng), phase = 0.06 * u(rng);
    SweepCalibration c{};
    c.phase = phase;
    c.tilt = std::tan(tau);
    const double a = lh1_angle<double>(c, 0, p) + phase, b = lh1_angle<double>(c, 1, p) + phase;
    CHECK(std::cos(tau) * (p.x() * std::cos(a) + depth * std::sin(a)) + std::sin(tau) * p.y() == Approx(0.0).margin(1e-12));
    CHECK(std::cos(tau) * (p.y() * std::cos(b) - depth * std::sin(b)) - std::sin(tau) * p.x() == Approx(0.0).margin(1e-12));
    // The reading is the one on the front half turn (the plane, not its back).
    CHECK(std::fabs(a) < kPi / 2);
    CHECK(std::fabs(b) < kPi / 2);
  }
}

TEST_CASE("LH1 solver: synthetic angles from calibrated stations give back the pose") {
  std::vector<Eigen::Vector3d> points, normals;
  make_object(points, normals);
  std::array<std::array<float, 2>, 2> tilt_angle{};
  const std::vector<BaseStation> stations = synth::lh1_stations(tilt_angle);  // the tracker tests' room
  LightPoseSolver solver(LighthouseModelKind::lh1, stations, points, normals);
  std::mt19937 rng(9);
  int solved = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose truth = random_pose(rng);
    const auto m = observe(solver, stations, points, normals, truth);
    if (m.size() < 16) continue;
    LightSolution sol;
    REQUIRE(solver.solve(m.data(), m.size(), nullptr, sol));  // from the seed, no prior
    CHECK((sol.model_world.position - truth.position).norm() < 1e-6);
    CHECK(sol.model_world.rotation.angularDistance(truth.rotation) < 1e-6);
    CHECK(sol.rms_rad < 1e-8);
    CHECK(sol.station_mask == 3u);
    ++solved;
  }
  CHECK(solved >= 15);
}

namespace {

// A Lighthouse 1 OOTX payload (v6) carrying these terms; tilt is sent as an angle.
std::vector<std::uint8_t> lh1_payload(std::uint32_t id, int mode, const std::array<SweepCalibration, 2>& c,
                                      const std::array<float, 2>& tilt_angle) {
  std::vector<std::uint8_t> p(33, 0);
  auto put16 = [&](std::size_t at, std::uint16_t v) {
    p[at] = static_cast<std::uint8_t>(v & 0xff);
    p[at + 1] = static_cast<std::uint8_t>(v >> 8);
  };
  for (int i = 0; i < 4; ++i) p[2 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(id >> (8 * i));
  for (std::size_t a = 0; a < 2; ++a) {
    put16(6 + 2 * a, to_half(static_cast<float>(c[a].phase)));
    put16(10 + 2 * a, to_half(tilt_angle[a]));
    put16(16 + 2 * a, to_half(static_cast<float>(c[a].curve)));
    put16(23 + 2 * a, to_half(static_cast<float>(c[a].gibbous_phase)));
    put16(27 + 2 * a, to_half(static_cast<float>(c[a].gibbous_magnitude)));
  }
  p[21] = 127;  // up
  p[31] = static_cast<std::uint8_t>(mode);
  return p;
}

struct PoseList final : PoseSink {
  std::vector<TrackedPose> poses;
  void on_pose(const TrackedPose& p) override { poses.push_back(p); }
};

}  // namespace

TEST_CASE("LH1 tracker: Watchman-like flashes and sweeps of two stations give back the pose; OOTX names both") {
  // Two stations in the two-station cycle (master flashes first, slave
  // 20,000 ticks later; the one without the skip bit sweeps: slave x, slave
  // y, master x, master y). Each flash reaches several sensors, two of them
  // late (short views ending with the full one); lengths carry the
  // receiver's offset (380 ticks, a wireless tracker's); each report holds
  // one cycle's pulses newest first, as a Watchman sends them. Terms are
  // exact half floats, so the OOTX terms equal the file's.
  const ViveConfig config = synth::tracker_config();
  std::array<std::array<float, 2>, 2> tilt_angle{};
  const std::vector<BaseStation> stations = synth::lh1_stations(tilt_angle);
  const std::vector<bool> bits[2] = {ootx_bits(lh1_payload(stations[0].id, 1, stations[0].calibration, tilt_angle[0])),
                                     ootx_bits(lh1_payload(stations[1].id, 2, stations[1].calibration, tilt_angle[1]))};
  LightPoseSolver model(LighthouseModelKind::lh1, stations, config.sensor_positions, config.sensor_normals);
  PoseList out;
  LightTracker tracker(config, stations, out);
  Pose truth;
  truth.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  truth.position = Eigen::Vector3d(0.2, -0.1, 1.1);

  const double offset = 380.0;
  std::uint32_t cycle_ticks = 4294967296u - 60u * kLh1CycleTicks;  // across the 32-bit wrap
  const std::uint32_t first_cycle = cycle_ticks;
  // The same pulses through a decoder of their own: every sweep is the true sweeper's, every flash in its slot.
  Lh1AngleDecoder decoder;
  Lh1AngleDecoder::Events events{};
  int sweeps = 0, wrong_slot = 0, flashes = 0, wrong_flash = 0;
  auto check_events = [&](std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      const Lh1Event& e = events[i];
      const std::uint32_t into = e.ticks - first_cycle;
      const int cycle = static_cast<int>(into / kLh1CycleTicks);
      if (e.kind == Lh1Event::Kind::sweep) {
        ++sweeps;
        wrong_slot += e.slot != (cycle % 4 < 2 ? 1 : 0) || e.axis != (cycle & 1);
      } else if (e.kind == Lh1Event::Kind::flash) {
        ++flashes;
        wrong_flash += e.slot != (into % kLh1CycleTicks >= 20000u ? 1 : 0);
      }
    }
  };
  const int cycles = 480;  // each station's OOTX packet (358 bits, one per flash) completes within
  for (int c = 0; c < cycles; ++c, cycle_ticks += kLh1CycleTicks) {
    const std::array<bool, 2> data = {bits[0][static_cast<std::size_t>(c) % bits[0].size()],
                                      bits[1][static_cast<std::size_t>(c) % bits[1].size()]};
    // Late on (both packets are in by cycle 358), every fifth master flash is not seen: the slave's
    // flash must still be told the second of its cycle by its place (else its sweeps go to the master).
    const bool master_seen = c < 400 || c % 5 != 0;
    for (const LightPulse& p : synth::lh1_cycle(model, stations, config, truth, c, cycle_ticks, data, offset, master_seen)) {
      tracker.on_light(p);
      check_events(decoder.on_pulse(p, events));
    }
  }
  CHECK(sweeps > cycles * 5);  // about 8 visible sensors a cycle
  CHECK(wrong_slot == 0);
  CHECK(flashes > cycles * 19 / 10);
  CHECK(wrong_flash == 0);
  // Both slots' OOTX arrived and named the file's stations; before it the modes did.
  CHECK(tracker.lh1_angles().counts().ootx_packets >= 2);
  CHECK(tracker.lh1_angles().ootx_station(0).id == stations[0].id);
  CHECK(tracker.lh1_angles().ootx_station(1).id == stations[1].id);
  CHECK(tracker.lh1_angles().ootx_station(1).calibration[0].tilt == stations[1].calibration[0].tilt);
  CHECK(tracker.lh1_station_of_slot(0) == 0);
  CHECK(tracker.lh1_station_of_slot(1) == 1);
  CHECK(tracker.lh1_angles().length_offset_ticks() == Approx(offset).margin(10.0));
  CHECK(tracker.lh1_angles().counts().unclassified == 0);
  CHECK(tracker.counts().lh1_unidentified == 0);
  // Poses from the start (the modes, before any OOTX), one per cycle, after a
  // first pose seen by two stations has been held back 0.5 s (60 cycles);
  // a cycle whose master flash is not seen may bring nothing new (16 of them).
  REQUIRE(out.poses.size() > static_cast<std::size_t>(cycles - 70 - 16));
  double worst_m = 0.0, worst_rad = 0.0;
  for (const TrackedPose& p : out.poses) {
    CHECK(p.station_mask == 3u);
    worst_m = std::max(worst_m, (p.model_world.position - truth.position).norm());
    worst_rad = std::max(worst_rad, p.model_world.rotation.angularDistance(truth.rotation));
  }
  // Hits are rounded to whole ticks (7.9 urad, a fixed error per sensor that
  // a 5 cm object turns into up to ~0.5 mrad at 3 m); measured 0.07 mm, 0.3 mrad.
  std::printf("LH1 tracker, synthetic: %zu poses, worst %.3f mm, %.4f deg\n", out.poses.size(), worst_m * 1e3,
              worst_rad * 180.0 / kPi);
  CHECK(worst_m < 2e-4);
  CHECK(worst_rad < 1e-3);
}

TEST_CASE("LH1 tracker: a receiver that reads its flashes late; the common angle bias is fitted and removed") {
  // vive_cal's controller reads its flash starts ~140 ticks later than its
  // sweeps imply (devices/README.md): every angle is then 140 ticks x pi /
  // 400,000 = 1.1 mrad short, the two stations disagree and a pose-only fit
  // compromises. Here the same on synthetic light with a known truth.
  const ViveConfig config = synth::tracker_config();
  std::array<std::array<float, 2>, 2> tilt_angle{};
  const std::vector<BaseStation> stations = synth::lh1_stations(tilt_angle);
  LightPoseSolver model(LighthouseModelKind::lh1, stations, config.sensor_positions, config.sensor_normals);
  Pose truth;
  truth.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  truth.position = Eigen::Vector3d(0.2, -0.1, 1.1);
  const std::uint32_t late = 140;
  struct Outcome {
    std::size_t poses = 0;
    double worst_m = 0.0, worst_rad = 0.0, worst_rms = 0.0, bias = 0.0;
  };
  auto run = [&](bool fit) {
    LightTrackerSettings settings;
    settings.solver.fit_lh1_angle_bias = fit;
    PoseList out;
    LightTracker tracker(config, stations, out, settings);
    std::uint32_t cycle_ticks = 1000000u;
    const int cycles = 360;
    for (int c = 0; c < cycles; ++c, cycle_ticks += kLh1CycleTicks)
      for (const LightPulse& p : synth::lh1_cycle(model, stations, config, truth, c, cycle_ticks, {false, false}, 380.0, true, late))
        tracker.on_light(p);
    Outcome o;
    o.bias = tracker.lh1_angle_bias_rad();
    // The last second's poses (the bias has converged by then).
    for (std::size_t i = out.poses.size() > 120 ? out.poses.size() - 120 : 0; i < out.poses.size(); ++i) {
      const TrackedPose& p = out.poses[i];
      ++o.poses;
      o.worst_m = std::max(o.worst_m, (p.model_world.position - truth.position).norm());
      o.worst_rad = std::max(o.worst_rad, p.model_world.rotation.angularDistance(truth.rotation));
      o.worst_rms = std::max(o.worst_rms, p.rms_rad);
    }
    return o;
  };
  const Outcome fitted = run(true), fixed = run(false);
  std::printf("LH1 flashes read %u ticks late: bias fitted %.4f mrad (%.1f ticks), worst %.3f mm, %.3f mrad, rms %.3f mrad; "
              "pose only: worst %.3f mm, %.3f mrad, rms %.3f mrad\n",
              late, fitted.bias * 1e3, -fitted.bias * kLh1CycleTicks / kPi, fitted.worst_m * 1e3, fitted.worst_rad * 1e3,
              fitted.worst_rms * 1e3, fixed.worst_m * 1e3, fixed.worst_rad * 1e3, fixed.worst_rms * 1e3);
  REQUIRE(fitted.poses >= 100);
  REQUIRE(fixed.poses >= 100);
  // The bias read back: measured = model + bias, the angles short by the late ticks.
  CHECK(fitted.bias == Approx(-static_cast<double>(late) * kPi / kLh1CycleTicks).margin(5e-5));
  CHECK(fixed.bias == 0.0);
  // With it the pose is as good as from a receiver with no lag (the test above: 0.07 mm, 0.3 mrad).
  CHECK(fitted.worst_m < 2e-4);
  CHECK(fitted.worst_rad < 1e-3);
  CHECK(fitted.worst_rms < 5e-5);
  // Without it the fit compromises between the stations.
  CHECK(fixed.worst_rms > 10.0 * fitted.worst_rms);
  CHECK(fixed.worst_rad > 2.0 * fitted.worst_rad);
}

TEST_CASE("LH1 tracker: one station alone (mode A) decodes and solves") {
  // A room with one first-generation station (mode A): one flash a cycle, no
  // skip bit, its rotors sweeping in turn every cycle. Every flash is slot 0,
  // every sweep its own; its OOTX names it; and the tracker solves from its
  // light alone (a stations file of one station lets the seed use one; with
  // min_seed_stations = 2 kept, no pose came).
  const ViveConfig config = synth::tracker_config();
  std::array<std::array<float, 2>, 2> tilt_angle{};
  const std::vector<BaseStation> stations = synth::lh1_stations(tilt_angle, 1);
  REQUIRE(stations.size() == 1);
  const std::vector<bool> bits = ootx_bits(lh1_payload(stations[0].id, 0, stations[0].calibration, tilt_angle[0]));
  LightPoseSolver model(LighthouseModelKind::lh1, stations, config.sensor_positions, config.sensor_normals);
  PoseList out;
  LightTracker tracker(config, stations, out);
  Pose truth;
  truth.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  truth.position = Eigen::Vector3d(0.2, -0.1, 1.1);
  Lh1AngleDecoder decoder;
  Lh1AngleDecoder::Events events{};
  std::uint32_t cycle_ticks = 4294967296u - 60u * kLh1CycleTicks;  // across the 32-bit wrap
  const std::uint32_t first_cycle = cycle_ticks;
  int sweeps = 0, wrong_sweep = 0, flashes = 0, wrong_flash = 0;
  const int cycles = 420;  // the OOTX packet, one bit per flash, completes within (358 bits)
  for (int c = 0; c < cycles; ++c, cycle_ticks += kLh1CycleTicks) {
    const std::array<bool, 2> data = {bits[static_cast<std::size_t>(c) % bits.size()], false};
    for (const LightPulse& p : synth::lh1_cycle(model, stations, config, truth, c, cycle_ticks, data, 380.0)) {
      tracker.on_light(p);
      const std::size_t n = decoder.on_pulse(p, events);
      for (std::size_t i = 0; i < n; ++i) {
        const Lh1Event& e = events[i];
        const int cycle = static_cast<int>((e.ticks - first_cycle) / kLh1CycleTicks);
        if (e.kind == Lh1Event::Kind::sweep) {
          ++sweeps;
          wrong_sweep += e.slot != 0 || e.axis != (cycle & 1);
        } else if (e.kind == Lh1Event::Kind::flash) {
          ++flashes;
          wrong_flash += e.slot != 0 || !e.cycle_start || e.skip || e.axis != (cycle & 1);
        }
      }
    }
  }
  CHECK(sweeps > cycles * 5);
  CHECK(wrong_sweep == 0);
  CHECK(flashes > cycles * 9 / 10);
  CHECK(wrong_flash == 0);
  CHECK(decoder.counts().sweeps_without_cycle <= 2);  // at most the hits before the first flash
  CHECK(tracker.lh1_angles().counts().ootx_packets >= 1);
  CHECK(tracker.lh1_angles().ootx_station(0).id == stations[0].id);
  CHECK(tracker.lh1_station_of_slot(0) == 0);
  CHECK(tracker.counts().lh1_unidentified == 0);
  REQUIRE(out.poses.size() > static_cast<std::size_t>(cycles / 2));
  double worst_m = 0.0, worst_rad = 0.0;
  for (const TrackedPose& p : out.poses) {
    CHECK(p.station_mask == 1u);
    worst_m = std::max(worst_m, (p.model_world.position - truth.position).norm());
    worst_rad = std::max(worst_rad, p.model_world.rotation.angularDistance(truth.rotation));
  }
  std::printf("LH1 tracker, one station (mode A): %zu poses, worst %.3f mm, %.4f deg\n", out.poses.size(),
              worst_m * 1e3, worst_rad * 180.0 / kPi);
  // Whole-tick hits as above; one station's depth is weaker: measured 0.11 mm, 0.5 mrad.
  CHECK(worst_m < 3e-4);
  CHECK(worst_rad < 1e-3);
}

TEST_CASE("OOTX: a framed v15 packet decodes to the terms it carries; a flipped bit fails the CRC") {
  std::vector<std::uint8_t> payload(43, 0);
  auto put16 = [&](std::size_t at, std::uint16_t v) {
    payload[at] = static_cast<std::uint8_t>(v & 0xff);
    payload[at + 1] = static_cast<std::uint8_t>(v >> 8);
  };
  const std::uint32_t id = 0x40966420u;
  for (int i = 0; i < 4; ++i) payload[2 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(id >> (8 * i));
  const float phase1 = -0.0063782f, tilt0 = -0.050262f, curve1 = 0.19043f, gib0 = 1.6055f, ogee_mag1 = 0.1875f;
  put16(8, to_half(phase1));
  put16(10, to_half(tilt0));
  put16(18, to_half(curve1));
  put16(23, to_half(gib0));
  put16(39, to_half(ogee_mag1));
  payload[20] = 9;
  payload[21] = 127;
  payload[22] = static_cast<std::uint8_t>(-7);
  payload[31] = 0x83;  // mode 3 with the top bit set

  OotxDecoder d;
  // Noise first: the decoder must find the preamble in the stream.
  for (int i = 0; i < 40; ++i) d.push_bit(i % 3 == 0);
  int packets = 0;
  for (bool b : ootx_bits(payload))
    if (d.push_bit(b) == OotxDecoder::Event::packet) ++packets;
  REQUIRE(packets == 1);
  BaseStation s;
  REQUIRE(parse_ootx_lh2(d.payload(), s));
  CHECK(s.id == id);
  CHECK(s.channel == 3);
  CHECK(s.calibration[1].phase == Approx(phase1).epsilon(1e-3));
  CHECK(s.calibration[0].tilt == Approx(tilt0).epsilon(1e-3));
  CHECK(s.calibration[1].curve == Approx(curve1).epsilon(1e-3));
  CHECK(s.calibration[0].gibbous_phase == Approx(gib0).epsilon(1e-3));
  CHECK(s.calibration[1].ogee_magnitude == Approx(ogee_mag1).epsilon(1e-3));
  CHECK(s.up_station.isApprox(Eigen::Vector3d(9, 127, -7)));

  auto bits = ootx_bits(payload);
  bits[18 + 40] = !bits[18 + 40];  // a payload bit
  OotxDecoder bad;
  int bad_crc = 0, good = 0;
  for (bool b : bits) {
    const auto e = bad.push_bit(b);
    bad_crc += e == OotxDecoder::Event::bad_crc;
    good += e == OotxDecoder::Event::packet;
  }
  CHECK(good == 0);
  CHECK(bad_crc == 1);
}

TEST_CASE("Half floats decode exactly") {
  CHECK(half_to_double(0x3c00) == 1.0);
  CHECK(half_to_double(0xc000) == -2.0);
  CHECK(half_to_double(0x3555) == Approx(0.33325195).epsilon(1e-7));
  CHECK(half_to_double(0x0001) == Approx(5.960464477539063e-08));
  CHECK(std::isinf(half_to_double(0x7c00)));
  CHECK(std::isnan(half_to_double(0x7e00)));
}

TEST_CASE("libsurvive's configuration: stations read, bad values refused with their line") {
  const std::string text =
      "\"lighthouse-gen\":\"0\",\n\"v\":\"0\"\n"
      "\"lighthouse1\":{\n\"index\":\"1\",\n\"id\":\"-896227658\",\n\"mode\":\"7\",\n"
      "\"pose\":[\"1.5\",\"-2\",\"1.25\",\"0.5\",\"0.5\",\"-0.5\",\"0.5\"],\n"
      "\"fcalphase\":[\"0.000000\",\"-0.006275\"],\n\"fcaltilt\":[\"-0.047882\",\"0.047363\"],\n"
      "\"fcalcurve\":[\"0.116089\",\"0.193237\"],\n\"fcalgibpha\":[\"2.046875\",\"2.251953\"],\n"
      "\"fcalgibmag\":[\"-0.007393\",\"-0.005386\"],\n\"fcalogeephase\":[\"2.216797\",\"2.642578\"],\n"
      "\"fcalogeemag\":[\"0.282715\",\"0.172363\"],\n\"OOTXSet\":\"1\",\n\"PositionSet\":\"1\"\n}\n"
      "\"lighthouse0\":{\n\"index\":\"0\",\n\"mode\":\"3\",\n\"OOTXSet\":\"0\",\n\"PositionSet\":\"0\"\n}\n";
  auto r = parse_libsurvive_config(text);
  REQUIRE(r);
  REQUIRE(r.value.size() == 2);
  CHECK(r.value[0].index == 0);
  CHECK_FALSE(r.value[0].has_pose);
  CHECK_FALSE(r.value[0].has_calibration);
  const BaseStation& s = r.value[1];
  CHECK(s.channel == 7);
  CHECK(s.id == 3398739638u);  // the signed spelling of the same 32 bits
  CHECK(s.has_pose);
  CHECK(s.station_world.position.isApprox(Eigen::Vector3d(1.5, -2, 1.25)));
  CHECK(s.station_world.rotation.w() == Approx(0.5));
  CHECK(s.station_world.rotation.y() == Approx(-0.5));
  CHECK(s.calibration[1].phase == Approx(-0.006275));
  CHECK(s.calibration[0].ogee_magnitude == Approx(0.282715));
  CHECK(s.calibration[1].gibbous_magnitude == Approx(-0.005386));
  REQUIRE(find_station(r.value, 7) == &r.value[1]);

  std::string bad = text;
  bad.replace(bad.find("\"1.25\""), 6, "\"x1.2\"");
  auto e = parse_libsurvive_config(bad);
  REQUIRE_FALSE(e);
  CHECK(e.status.message().find("line 7") != std::string::npos);
  CHECK(e.status.message().find("lighthouse1.pose[2]") != std::string::npos);
  CHECK_FALSE(parse_libsurvive_config("\"lighthouse0\":{\n\"pose\":[\"1\"\n"));
  CHECK_FALSE(parse_libsurvive_config("\"lighthouse0\":{\"pose\":[\"1\",\"2\"]}"));
  CHECK_FALSE(load_libsurvive_config("/nonexistent/deixis.json"));
  // An index beyond int was converted unchecked (undefined behaviour; fuzz_base_stations found it).
  auto huge = parse_libsurvive_config("\"lighthouse0\":{\n\"index\":\"8.9e50\"\n}");
  REQUIRE_FALSE(huge);
  CHECK(huge.status.message() == "line 1: lighthouse0.index is not a number 0..255");
  auto far = parse_libsurvive_config("\"lighthouse99999999999\":{\"mode\":\"3\"}");
  REQUIRE_FALSE(far);
  CHECK(far.status.message() == "line 1: lighthouse99999999999: station number beyond 255");
}

TEST_CASE("LH2 angles: the rotor phase of a hit after its sync, plane by half turn") {
  Lh2AngleDecoder d;
  const int channel = 5;
  const double period = 48e6 / lh2_channel_rate_hz(channel);
  std::uint32_t t = 4294000000u;  // across the 32-bit wrap
  for (int i = 0; i < 5; ++i) {
    d.on_sync({static_cast<std::uint8_t>(channel), t, false, false});
    t += static_cast<std::uint32_t>(std::lround(period));
  }
  const std::uint32_t sync = t - static_cast<std::uint32_t>(std::lround(period));
  Lh2Angle a;
  LightPulse p;
  p.channel = channel;
  p.sensor = 4;
  p.start_ticks = sync + static_cast<std::uint32_t>(std::lround(period * 0.3));
  REQUIRE(d.on_sweep(p, a));
  CHECK(a.plane == 0);
  CHECK(a.phase == Approx(2 * kPi * 0.3).margin(1e-5));
  CHECK(a.angle == Approx(2 * kPi * 0.3 - 2 * kPi / 3).margin(1e-5));
  p.start_ticks = sync + static_cast<std::uint32_t>(std::lround(period * 0.7));
  REQUIRE(d.on_sweep(p, a));
  CHECK(a.plane == 1);
  CHECK(a.angle == Approx(2 * kPi * 0.7 - 4 * kPi / 3).margin(1e-5));
  CHECK_FALSE(a.ambiguous);
  p.start_ticks = sync + static_cast<std::uint32_t>(std::lround(period * 0.49));
  REQUIRE(d.on_sweep(p, a));
  CHECK(a.ambiguous);
  // A channel that never synced gives nothing.
  p.channel = 6;
  CHECK_FALSE(d.on_sweep(p, a));
  // A sync off the rotor's period is refused.
  CHECK_FALSE(d.on_sync({static_cast<std::uint8_t>(channel), sync + 12345u, false, false}));
  CHECK(d.counts().bad_syncs == 1);
}

TEST_CASE("Solver: synthetic angles from calibrated stations give back the pose") {
  std::vector<Eigen::Vector3d> points, normals;
  make_object(points, normals);
  const std::vector<BaseStation> stations = {station_at(0, {2.0, 2.0, 2.2}, {0, 0, 1}, true),
                                             station_at(1, {-2.0, -1.5, 2.0}, {0, 0, 1}, true),
                                             station_at(2, {2.0, -2.0, 2.4}, {0, 0, 1}, true)};
  LightPoseSolver solver(LighthouseModelKind::lh2, stations, points, normals);
  std::mt19937 rng(7);
  int solved = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose truth = random_pose(rng);
    const auto m = observe(solver, stations, points, normals, truth);
    if (m.size() < 16) continue;
    LightSolution sol;
    REQUIRE(solver.solve(m.data(), m.size(), nullptr, sol));  // from the seed, no prior
    CHECK((sol.model_world.position - truth.position).norm() < 1e-6);
    CHECK(sol.model_world.rotation.angularDistance(truth.rotation) < 1e-6);
    CHECK(sol.rms_rad < 1e-8);
    ++solved;
  }
  CHECK(solved >= 15);
}

TEST_CASE("Solver: reflections are rejected, not averaged in; a moved station is left out") {
  std::vector<Eigen::Vector3d> points, normals;
  make_object(points, normals);
  std::vector<BaseStation> stations = {station_at(0, {2.0, 2.0, 2.2}, {0, 0, 1}, true),
                                       station_at(1, {-2.0, -1.5, 2.0}, {0, 0, 1}, true),
                                       station_at(2, {2.0, -2.0, 2.4}, {0, 0, 1}, true)};
  LightPoseSolver solver(LighthouseModelKind::lh2, stations, points, normals);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (int trial = 0; trial < 10; ++trial) {
    const Pose truth = random_pose(rng);
    auto m = observe(solver, stations, points, normals, truth);
    if (m.size() < 24) continue;
    for (auto& x : m) x.angle += noise(rng);
    // The reference: the same noisy angles without the reflections.
    LightSolution clean;
    Pose prior = truth;
    prior.position += Eigen::Vector3d(0.01, -0.01, 0.005);
    REQUIRE(solver.solve(m.data(), m.size(), &prior, clean));
    // Every seventh angle a reflection: 20 to 60 mrad off. The reference is
    // the fit of the same noisy angles with exactly those left out.
    std::vector<LightMeasurement> kept;
    int corrupted = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (i % 7 == 0) {
        m[i].angle += (i % 2 ? 1 : -1) * (0.02 + 0.02 * (i % 3));
        ++corrupted;
      } else {
        kept.push_back(m[i]);
      }
    }
    LightSolution sol;
    REQUIRE(solver.solve(kept.data(), kept.size(), &prior, clean));
    REQUIRE(solver.solve(m.data(), m.size(), &prior, sol));
    CHECK(sol.rejected >= corrupted);
    CHECK((sol.model_world.position - clean.model_world.position).norm() < 1e-4);
    CHECK(sol.model_world.rotation.angularDistance(clean.model_world.rotation) < 0.02 * kPi / 180);
    CHECK((sol.model_world.position - truth.position).norm() < 2e-3);
  }
  // Station 2 moved 30 cm since its pose was measured: its angles are of the moved station.
  std::vector<BaseStation> moved = stations;
  moved[2].station_world.position += Eigen::Vector3d(0.3, 0.0, 0.0);
  LightPoseSolver truth_solver(LighthouseModelKind::lh2, moved, points, normals);
  const Pose truth = random_pose(rng);
  const auto m = observe(truth_solver, moved, points, normals, truth);
  LightSolution sol;
  REQUIRE(solver.solve(m.data(), m.size(), nullptr, sol));
  INFO("used " << sol.used << " rejected " << sol.rejected << " rms " << sol.rms_rad << " per station " << sol.station_used[0] << "/" << sol.station_used[1] << "/" << sol.station_used[2] << " n " << m.size());
  CHECK(sol.left_out_station == 2);
  CHECK((sol.model_world.position - truth.position).norm() < 1e-5);
}

TEST_CASE("Solver: invalid measurements are refused, not used") {
  std::vector<Eigen::Vector3d> points, normals;
  make_object(points, normals);
  const std::vector<BaseStation> stations = {station_at(0, {2.0, 2.0, 2.2}, {0, 0, 1}, false)};
  LightPoseSolver solver(LighthouseModelKind::lh2, stations, points, normals);
  std::vector<LightMeasurement> m(10, LightMeasurement{0, 0, 0, 0.1, false, 0.0});
  LightSolution sol;
  m[3].angle = NAN;
  CHECK_FALSE(solver.solve(m.data(), m.size(), nullptr, sol));
  m[3].angle = 0.1;
  m[4].sensor = 99;
  CHECK_FALSE(solver.solve(m.data(), m.size(), nullptr, sol));
  m[4].sensor = 1;
  m[5].station = 3;
  CHECK_FALSE(solver.solve(m.data(), m.size(), nullptr, sol));
  // A finite angle no decoder gives (beyond a turn) is refused too, at once
  // (wrapping 1e15 rad by turns took minutes).
  m[5].station = 0;
  m[6].angle = 1.8e15;
  CHECK_FALSE(solver.solve(m.data(), m.size(), nullptr, sol));
  m[6].angle = 0.1;
  m[7].other_angle = -7.0;
  CHECK_FALSE(solver.solve(m.data(), m.size(), nullptr, sol));
}

TEST_CASE("Filter: the gyro carries the orientation between light poses; light pulls it back; coasting ends") {
  PoseFilterSettings fs;
  PoseFilter f(fs);
  const double rate = 1.0;  // rad/s about world z (the IMU frame is the model frame here)
  ImuSample s;
  Pose out;
  Pose light;
  int fused = 0;
  double worst = 0.0;
  for (int i = 0; i <= 1000; ++i) {  // 4 s at 250 Hz
    const double t = i / 250.0;
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(rate * t, Eigen::Vector3d::UnitZ()));
    if (i % 5 == 0 && t < 2.0) {  // light at 50 Hz for 2 s, then occluded
      light.rotation = truth;
      light.position = Eigen::Vector3d(0.1 * t, 0, 1);
      f.correct(light, t);
    }
    s.time_s = t;
    s.ticks = static_cast<std::uint64_t>(t * 48e6);
    s.gyro_imu = Eigen::Vector3d(0, 0, rate);
    // At constant velocity the accelerometer reads only gravity, in the body frame.
    s.accel_imu = truth.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity);
    if (f.predict(s, out)) {
      ++fused;
      if (t > 0.5) worst = std::max(worst, out.rotation.angularDistance(truth));
      if (t > 1.0 && t < 2.0 + fs.max_coast_s - 0.01) CHECK(std::fabs(out.position.x() - 0.1 * t) < 0.003);
    }
  }
  CHECK(worst < 0.01);
  // Output stops max_coast_s after the last light pose.
  CHECK(fused == Approx((2.0 - 0.02 + fs.max_coast_s) * 250).margin(3));
  ImuSample bad = s;
  bad.gyro_imu.x() = NAN;
  CHECK_FALSE(f.predict(bad, out));
}

TEST_CASE("Tracking space: the z-up world becomes y-up; frames assemble from real pose streams") {
  Pose p;
  p.position = Eigen::Vector3d(1, 2, 3);
  const Pose t = world_to_tracking_space(p);
  CHECK(t.position.isApprox(Eigen::Vector3d(1, 3, -2)));
  CHECK((t.rotation * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY()));  // world up -> tracking up
  std::vector<TrackedPose> head, wrist;
  for (int i = 0; i < 250; ++i) {
    TrackedPose h;
    h.kind = TrackedPose::Kind::fused;
    h.host_ns = 1000000000ull + static_cast<std::uint64_t>(i) * 4000000ull;
    h.head_world.position = Eigen::Vector3d(0, 0, 1.6);
    head.push_back(h);
    TrackedPose w = h;
    w.host_ns += 1000000;
    w.head_world.position = Eigen::Vector3d(0.3, 0.2, 1.1 + 0.001 * i);
    wrist.push_back(w);
  }
  const auto frames = frames_from_poses(head, wrist);
  REQUIRE(frames.size() >= 28);
  for (const TrackingFrame& f : frames) {
    if (!f.head_valid) continue;
    CHECK(f.head_world.position.isApprox(Eigen::Vector3d(0, 1.6, 0), 1e-9));
  }
  const TrackingFrame& f = frames[15];
  REQUIRE(f.wrist_valid);
  // Linear motion, interpolated at the frame time: 1.1 + 0.001 * (t - t0 - 1 ms) / 4 ms.
  const double expected_up = 1.1 + 0.001 * ((f.time_s - 1.0) - 0.001) / 0.004;
  CHECK(f.right_wrist_world.position.y() == Approx(expected_up).margin(1e-6));
  CHECK(f.right_wrist_world.position.z() == Approx(-0.2).margin(1e-9));
}

namespace {

// A still device seen by `truth` for `seconds`: syncs, hits (angle noise: a
// random part per hit of sigma `noise_rad`, and a fixed part per sensor and
// plane of sigma `bias_rad`) and 250 Hz IMU samples, into a calibration recorder.
StationCalibrationResult calibrate_synthetic(const std::vector<BaseStation>& truth, const ViveConfig& config,
                                             const Pose& object_world, double noise_rad, double bias_rad,
                                             double seconds, double gyro_radps = 0.0, bool with_terms = true) {
  LightPoseSolver model(LighthouseModelKind::lh2, truth, config.sensor_positions, config.sensor_normals);
  StationCalibrationRecorder rec(config);
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> bias(config.sensor_positions.size() * 2 * truth.size());
  for (double& b : bias) b = bias_rad * gauss(rng);
  struct Event {
    std::uint64_t ticks;
    int kind;  // 0 sync, 1 hit, 2 imu
    LightSync sync;
    LightPulse pulse;
  };
  std::vector<Event> events;
  const double pi = 3.14159265358979323846;
  for (std::size_t si = 0; si < truth.size(); ++si) {
    const BaseStation& s = truth[si];
    const double period = 48e6 / lh2_channel_rate_hz(s.channel);
    for (double start = 1000.0 + 7919.0 * static_cast<double>(si); start < seconds * 48e6; start += period) {
      const auto sync_ticks = static_cast<std::uint64_t>(start);
      events.push_back({sync_ticks, 0, {static_cast<std::uint8_t>(s.channel), static_cast<std::uint32_t>(sync_ticks), false, false}, {}});
      for (std::size_t k = 0; k < config.sensor_positions.size(); ++k) {
        const Eigen::Vector3d x = object_world.apply(config.sensor_positions[k]);
        const Eigen::Vector3d n = object_world.rotation * config.sensor_normals[k];
        if (n.dot((s.station_world.position - x).normalized()) < 0.1) continue;
        for (int plane = 0; plane < 2; ++plane) {
          const double angle = model.predict(static_cast<int>(si), plane, x) + noise_rad * gauss(rng) +
                               bias[(si * config.sensor_positions.size() + k) * 2 + static_cast<std::size_t>(plane)];
          const double phase = angle + (plane == 0 ? 2.0 : 4.0) * pi / 3.0;
          if (phase <= 0.0 || phase >= 2.0 * pi) continue;
          LightPulse p;
          p.channel = static_cast<std::uint8_t>(s.channel);
          p.sensor = static_cast<std::uint8_t>(k);
          const auto t = sync_ticks + static_cast<std::uint64_t>(std::llround(phase / (2.0 * pi) * period));
          p.start_ticks = static_cast<std::uint32_t>(t);
          events.push_back({t, 1, {}, p});
        }
      }
    }
  }
  for (double t = 0.0; t < seconds; t += 1.0 / 250.0) events.push_back({static_cast<std::uint64_t>(t * 48e6), 2, {}, {}});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.ticks < b.ticks; });
  ImuSample imu;
  imu.accel_imu = object_world.rotation.conjugate() * Eigen::Vector3d(0, 0, 9.80665);  // at rest: up, IMU = model frame
  for (const Event& e : events) {
    rec.begin_report(e.ticks * 1000 / 48);
    if (e.kind == 0) rec.on_sync(e.sync);
    else if (e.kind == 1) rec.on_light(e.pulse);
    else {
      imu.ticks = e.ticks;
      imu.time_s = e.ticks / 48e6;
      // A device being turned (the light says otherwise; the IMU decides what is still).
      imu.gyro_imu = Eigen::Vector3d(gyro_radps * std::sin(7.0 * imu.time_s), 0.0, gyro_radps * std::cos(7.0 * imu.time_s));
      rec.on_imu(imu);
    }
  }
  // The fallback supplies the terms (no OOTX in this light).
  return rec.solve(with_terms ? truth : std::vector<BaseStation>{});
}

}  // namespace

TEST_CASE("Calibration: a still synthetic tracker gives back each station's pose relative to it") {
  std::vector<BaseStation> truth = {station_at(3, {2.0, 2.0, 2.2}, {0, 0, 1}, true),
                                    station_at(11, {-2.0, -1.5, 2.0}, {0, 0, 1}, true),
                                    station_at(7, {1.5, -2.5, 2.4}, {0, 0, 1}, true)};
  ViveConfig config;
  config.serial = "SYNTH";
  make_object(config.sensor_positions, config.sensor_normals);
  Pose object_world;
  object_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()) *
                                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  object_world.position = {0.2, -0.1, 1.0};
  const Eigen::Quaterniond model_from_world = object_world.rotation.conjugate();

  struct Case {
    double noise, bias, max_m, max_rad;
  };
  // Noise-free light still carries the device clock's tick (6.5 urad at 50 Hz) as a fixed error per sensor.
  // With noisy light the result depends on the last bits of the arithmetic (GCC Release: 6.1 mm with
  // random noise alone, Clang's sanitizer build: 20.3 mm, same draws; devices/README.md), so those
  // bounds are what the noise allows, not one build's figure.
  for (const Case c : {Case{0.0, 0.0, 2e-3, 1e-3}, Case{2e-4, 0.0, 3e-2, 1e-2}, Case{2e-4, 1e-4, 0.1, 0.035}}) {
    const StationCalibrationResult r = calibrate_synthetic(truth, config, object_world, c.noise, c.bias, 4.0);
    INFO(r.status.message());
    REQUIRE(r);
    REQUIRE(r.value.stations.size() == truth.size());
    // Up: gravity in the model frame.
    CHECK((r.value.up_model - model_from_world * Eigen::Vector3d::UnitZ()).norm() < 1e-9);
    double worst_m = 0.0, worst_rad = 0.0, worst_height = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const CalibratedStation& s = r.value.stations[i];
      const BaseStation* t = find_station(truth, s.station.channel);
      REQUIRE(t);
      // The station in the device's model frame, against the truth.
      const Eigen::Vector3d p = model_from_world * (t->station_world.position - object_world.position);
      const Eigen::Quaterniond q = model_from_world * t->station_world.rotation;
      worst_m = std::max(worst_m, (s.station_model.position - p).norm());
      worst_rad = std::max(worst_rad, s.station_model.rotation.angularDistance(q));
      // The new world is z up: heights above the device are the truth's.
      worst_height = std::max(worst_height, std::fabs(s.station.station_world.position.z() -
                                                      (t->station_world.position.z() - object_world.position.z())));
    }
    std::printf("synthetic calibration, noise %.1e rad per hit, bias %.1e rad per sensor: station worst %.2f mm, %.3f deg; height worst %.2f mm\n",
                c.noise, c.bias, worst_m * 1e3, worst_rad * 180.0 / 3.14159265358979, worst_height * 1e3);
    CHECK(worst_m < c.max_m);
    CHECK(worst_rad < c.max_rad);
  }
  // Turning at 0.3 rad/s: no still segment, said so.
  const StationCalibrationResult moving = calibrate_synthetic(truth, config, object_world, 0.0, 0.0, 4.0, 0.3);
  CHECK_FALSE(moving);
  CHECK(moving.failure == CalibrationFailure::no_still_segment);
  CHECK_THAT(moving.status.message(), Catch::Contains("no still segment of 3.00 s"));
  // Stations without calibration terms (no OOTX, no fallback): none solved, each named.
  const StationCalibrationResult no_terms = calibrate_synthetic(truth, config, object_world, 0.0, 0.0, 4.0, 0.0, false);
  CHECK_FALSE(no_terms);
  CHECK(no_terms.failure == CalibrationFailure::no_station);
  CHECK_THAT(no_terms.status.message(), Catch::Contains("channel 3: skipped, no calibration terms") &&
                                            Catch::Contains("channel 11: skipped"));
}
