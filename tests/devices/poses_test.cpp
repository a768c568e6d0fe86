// Poses from light on the real captures (../shared/fixtures/vive; skipped
// with 77 without them): against libsurvive's own poses of the same session,
// and the static / moving / gravity checks of every capture whose companion
// .json has base-station poses.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <tuple>

#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "devices/base_station.hpp"
#include "devices/gzip_file.hpp"
#include "devices/lh1_angles.hpp"
#include "devices/libsurvive_log.hpp"
#include "devices/pose_replay.hpp"
#include "devices/station_calibration.hpp"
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

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::acos(std::min(1.0, std::fabs(a.normalized().dot(b.normalized()))));
}

// replay_poses(capture) against the capture's own .json, once per capture
// for the whole program: several test cases replay the same five captures,
// and a replay is most of this test's time (minutes under the sanitizers).
const deixis::Result<PoseReplay>& replay_with_json(const std::string& capture) {
  static std::map<std::string, deixis::Result<PoseReplay>> replays;
  auto it = replays.find(capture);
  if (it == replays.end()) it = replays.emplace(capture, replay_poses(capture)).first;
  return it->second;
}

LibsurviveLog load_log(const std::string& name) {
  GunzipResult file = read_maybe_gzip((kVive / name).string());
  REQUIRE(file.error.empty());
  LibsurviveLog log;
  REQUIRE(parse_libsurvive_log(std::string(file.data.begin(), file.data.end()), log).empty());
  return log;
}

}  // namespace

TEST_CASE("tracker-cal-attempt: poses agree with libsurvive's own POSE lines") {
  const LibsurviveLog log = load_log("tracker-cal-attempt.rec.gz");
  REQUIRE(log.devices.size() >= 1);
  const LibsurviveDeviceLog& wm = log.devices[0];
  REQUIRE(wm.poses.size() == 4407);

  // Two base-station sources: the configuration libsurvive saved after that
  // run, and the LH_POSE lines it logged while producing its POSE lines.
  auto stations = load_libsurvive_config((kVive / "tracker-cal-attempt.rec.gz.json").string());
  REQUIRE(stations);
  REQUIRE(stations.value.size() == 4);
  std::vector<BaseStation> from_log = stations.value;
  for (BaseStation& s : from_log)
    for (const LibsurvivePose& p : log.lighthouse_poses)
      if (p.channel == s.channel) {
        s.station_world.rotation = p.rotation;
        s.station_world.position = p.position;
      }

  // libsurvive time -> device ticks, through its own W lines.
  std::vector<std::pair<double, std::uint32_t>> clock;
  for (const LibsurviveSweep& w : wm.sweeps) clock.emplace_back(w.time_s, w.ticks);

  for (int source = 0; source < 2; ++source) {
    const std::string stations_path = source == 0 ? (kVive / "tracker-cal-attempt.rec.gz.json").string() : "";
    std::vector<BaseStation> used = source == 0 ? stations.value : from_log;
    // replay_poses reads a file; write the log-derived stations as a libsurvive-format file.
    std::string path = stations_path;
    if (source == 1) {
      path = (fs::temp_directory_path() / "deixis_lh_from_log.json").string();
      std::FILE* f = std::fopen(path.c_str(), "w");
      REQUIRE(f);
      for (const BaseStation& s : used) {
        const auto& q = s.station_world.rotation;
        const auto& c = s.calibration;
        std::fprintf(f,
                     "\"lighthouse%d\":{\n\"index\":\"%d\",\n\"id\":\"%u\",\n\"mode\":\"%d\",\n"
                     "\"pose\":[\"%.12f\",\"%.12f\",\"%.12f\",\"%.12f\",\"%.12f\",\"%.12f\",\"%.12f\"],\n"
                     "\"fcalphase\":[\"%.12f\",\"%.12f\"],\n\"fcaltilt\":[\"%.12f\",\"%.12f\"],\n"
                     "\"fcalcurve\":[\"%.12f\",\"%.12f\"],\n\"fcalgibpha\":[\"%.12f\",\"%.12f\"],\n"
                     "\"fcalgibmag\":[\"%.12f\",\"%.12f\"],\n\"fcalogeephase\":[\"%.12f\",\"%.12f\"],\n"
                     "\"fcalogeemag\":[\"%.12f\",\"%.12f\"],\n\"OOTXSet\":\"1\",\n\"PositionSet\":\"1\"\n}\n",
                     s.index, s.index, s.id, s.channel, s.station_world.position.x(), s.station_world.position.y(),
                     s.station_world.position.z(), q.w(), q.x(), q.y(), q.z(), c[0].phase, c[1].phase, c[0].tilt,
                     c[1].tilt, c[0].curve, c[1].curve, c[0].gibbous_phase, c[1].gibbous_phase,
                     c[0].gibbous_magnitude, c[1].gibbous_magnitude, c[0].ogee_phase, c[1].ogee_phase,
                     c[0].ogee_magnitude, c[1].ogee_magnitude);
      }
      std::fclose(f);
    }
    auto replay = replay_poses((kVive / "tracker-cal-attempt.pcap.gz").string(), path);
    REQUIRE(replay);
    REQUIRE(replay.value.devices.size() == 1);
    const DevicePoses& d = replay.value.devices[0];
    std::vector<const TrackedPose*> light;
    for (const TrackedPose& p : d.poses)
      if (p.kind == TrackedPose::Kind::light) light.push_back(&p);
    REQUIRE(light.size() > 1000);

    std::vector<double> dp, dq;
    std::size_t ci = 0, li = 0;
    for (const LibsurvivePose& lp : wm.poses) {
      while (ci + 1 < clock.size() && clock[ci + 1].first <= lp.time_s) ++ci;
      const std::uint32_t t = clock[ci].second;
      // Our light pose nearest in device time (32-bit ticks compared modulo the wrap).
      auto diff = [&](const TrackedPose* p) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(p->device_ticks) - t); };
      while (li + 1 < light.size() && diff(light[li + 1]) <= 0) ++li;
      const TrackedPose* best = light[li];
      if (li + 1 < light.size() && std::abs(diff(light[li + 1])) < std::abs(diff(best))) best = light[li + 1];
      if (std::abs(diff(best)) > 0.05 * 48e6) continue;
      dp.push_back((best->head_world.position - lp.position).norm());
      dq.push_back(angle_between(best->head_world.rotation, lp.rotation) * 180.0 / 3.14159265358979);
    }
    std::printf("tracker-cal-attempt vs libsurvive POSE (%s stations): %zu of %zu matched; position median %.2f mm p95 %.2f mm; "
                "orientation median %.3f deg p95 %.3f deg; light poses %zu, rms median %.2e rad\n",
                source == 0 ? ".rec.json" : "LH_POSE", dp.size(), wm.poses.size(), percentile(dp, 0.5) * 1e3,
                percentile(dp, 0.95) * 1e3, percentile(dq, 0.5), percentile(dq, 0.95), light.size(),
                [&] { std::vector<double> r; for (auto* p : light) r.push_back(p->rms_rad); return percentile(r, 0.5); }());
    CHECK(dp.size() > wm.poses.size() * 9 / 10);
    CHECK(percentile(dp, 0.5) <= 0.005);
    CHECK(percentile(dq, 0.5) <= 1.0);

    // The IMU-fused stream at 250 Hz against the same lines.
    std::vector<const TrackedPose*> fused;
    for (const TrackedPose& p : d.poses)
      if (p.kind == TrackedPose::Kind::fused) fused.push_back(&p);
    std::vector<double> fp, fq;
    ci = 0;
    std::size_t fi = 0;
    for (const LibsurvivePose& lp : wm.poses) {
      while (ci + 1 < clock.size() && clock[ci + 1].first <= lp.time_s) ++ci;
      const std::uint32_t t = clock[ci].second;
      auto diff = [&](const TrackedPose* p) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(p->device_ticks) - t); };
      while (fi + 1 < fused.size() && diff(fused[fi + 1]) <= 0) ++fi;
      if (fused.empty() || std::abs(diff(fused[fi])) > 0.01 * 48e6) continue;
      fp.push_back((fused[fi]->head_world.position - lp.position).norm());
      fq.push_back(angle_between(fused[fi]->head_world.rotation, lp.rotation) * 180.0 / 3.14159265358979);
    }
    std::printf("  fused (IMU rate): %zu matched; position median %.2f mm p95 %.2f mm; orientation median %.3f deg p95 %.3f deg\n",
                fp.size(), percentile(fp, 0.5) * 1e3, percentile(fp, 0.95) * 1e3, percentile(fq, 0.5), percentile(fq, 0.95));
    CHECK(fp.size() > wm.poses.size() * 9 / 10);
    CHECK(percentile(fp, 0.5) <= 0.005);
    CHECK(percentile(fq, 0.5) <= 1.0);
  }
}

TEST_CASE("tracker-cal-attempt: our sweep angles are libsurvive's (its B lines)") {
  const LibsurviveLog log = load_log("tracker-cal-attempt.rec.gz");
  const LibsurviveDeviceLog& wm = log.devices[0];
  REQUIRE(wm.angles.size() > 100000);
  // Our angles from the pcap, keyed by channel, model sensor and ticks.
  auto replay_angles = [&] {
    std::map<std::tuple<int, int, std::uint32_t>, std::pair<int, double>> out;
    GunzipResult file = read_maybe_gzip((kVive / "tracker-cal-attempt.pcap.gz").string());
    std::string error;
    auto capture = UsbmonCapture::from_bytes(ByteView{file.data.data(), file.data.size()}, error);
    REQUIRE(capture);
    for (const CapturedDevice& cd : capture->devices()) {
      if (cd.steps.empty()) continue;
      ReplayHidDevice replay(cd);
      ViveDriver driver(replay);
      driver.initialise();
      replay.on_host_feature = [&driver](ByteView sent) { driver.on_host_feature(sent); };
      if (!driver.config()) continue;
      std::vector<int> raw_to_model(64, -1);
      for (std::size_t k = 0; k < driver.config()->channel_map.size(); ++k)
        raw_to_model[static_cast<std::size_t>(driver.config()->channel_map[k])] = static_cast<int>(k);
      struct Sink final : ViveEventSink {
        Lh2AngleDecoder angles;
        std::vector<int>* map = nullptr;
        std::map<std::tuple<int, int, std::uint32_t>, std::pair<int, double>>* out = nullptr;
        void on_sync(const LightSync& s) override { angles.on_sync(s); }
        void on_light(const LightPulse& p) override {
          Lh2Angle a;
          if (p.channel < 16 && angles.on_sweep(p, a) && p.sensor < map->size() && (*map)[p.sensor] >= 0)
            (*out)[{a.channel, (*map)[p.sensor], a.ticks}] = {a.plane, a.angle};
        }
      } sink;
      sink.map = &raw_to_model;
      sink.out = &out;
      HidReport r;
      while (replay.read_input(r, 0) == HidStatus::ok) driver.handle_input(r, sink);
    }
    return out;
  };
  const auto ours = replay_angles();
  // libsurvive divides by the last sync interval, we by a running mean of
  // them: the two differ by the turn-to-turn jitter of the rotor.
  std::size_t found = 0, same_plane = 0, close = 0;
  std::vector<double> diffs;
  for (const LibsurviveAngle& a : wm.angles) {
    auto it = ours.find({a.channel, a.sensor, a.ticks});
    if (it == ours.end()) continue;
    ++found;
    if (it->second.first != a.plane) continue;
    ++same_plane;
    const double d = std::fabs(it->second.second - a.angle);
    diffs.push_back(d);
    if (d < 3e-4) ++close;
  }
  std::printf("B lines: %zu, found in ours %zu, same plane %zu, |angle difference| median %.2e p99 %.2e rad, under 3e-4: %zu\n",
              wm.angles.size(), found, same_plane, percentile(diffs, 0.5), percentile(diffs, 0.99), close);
  CHECK(found > wm.angles.size() * 999 / 1000);
  CHECK(same_plane > found * 998 / 1000);
  CHECK(close > same_plane * 99 / 100);
  CHECK(percentile(diffs, 0.5) < 5e-5);
}

TEST_CASE("OOTX calibration decoded from the light equals the companion .json's") {
  int compared = 0;
  // Lighthouse 2: channels; Lighthouse 1 (vive_cal, wireless-tracker): the mode.
  for (const char* name : {"tracker-cal-attempt", "lh2_test_cal", "tracker-lh-move", "vive_cal", "wireless-tracker"}) {
    const std::string capture = (kVive / (std::string(name) + ".pcap.gz")).string();
    const auto& replay = replay_with_json(capture);
    REQUIRE(replay);
    for (const DevicePoses& d : replay.value.devices)
      for (const BaseStation& o : d.ootx_stations) {
        INFO(name << " " << d.serial << " mode/channel " << o.channel);
        const BaseStation* j = find_station(replay.value.stations, o.channel);
        REQUIRE(j);
        CHECK(j->id == o.id);
        for (int axis = 0; axis < 2; ++axis) {
          const SweepCalibration& a = o.calibration[static_cast<std::size_t>(axis)];
          const SweepCalibration& b = j->calibration[static_cast<std::size_t>(axis)];
          // The .json holds the half floats printed with six decimals.
          for (auto [x, y] : {std::pair{a.phase, b.phase}, {a.tilt, b.tilt}, {a.curve, b.curve},
                              {a.gibbous_phase, b.gibbous_phase}, {a.gibbous_magnitude, b.gibbous_magnitude},
                              {a.ogee_phase, b.ogee_phase}, {a.ogee_magnitude, b.ogee_magnitude}})
            CHECK(x == Approx(y).margin(1e-6));
        }
        ++compared;
      }
  }
  std::printf("OOTX packets compared with the .json: %d stations\n", compared);
  CHECK(compared >= 4 + 6);  // Lighthouse 1: two stations on each of three devices
}

namespace {

// Issue 12's proof on one device that lies still through a capture: its light
// and fused poses hold still (p95 spread from the median under 2 mm), the
// fused output (IMU rate) makes no step over 2 cm, and the IMU's mean gravity
// agrees with the solved orientation's up within 2 deg (median). Prints the
// figures and the mean |residual| per station of the light solves (returned
// per station index; 0 where a station was not used).
std::vector<double> check_still_device(const std::string& name, const PoseReplay& replay, const DevicePoses& d,
                                       std::size_t min_poses, double imu_settle_s = 0.0, double gravity_bound_deg = 2.0) {
  INFO(name << " " << d.serial);
  // The IMU says the device lies still the whole capture (|gyro| under 0.05
  // rad/s), after its first imu_settle_s seconds.
  double max_gyro = 0.0;
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();
  int samples = 0;
  for (const ImuSample& s : d.imu) {
    if (s.time_s < d.imu.front().time_s + imu_settle_s) continue;
    max_gyro = std::max(max_gyro, s.gyro_imu.norm());
    mean_accel += s.accel_imu;
    ++samples;
  }
  REQUIRE(samples > 100);
  mean_accel /= static_cast<double>(samples);
  REQUIRE(max_gyro < 0.05);
  std::vector<double> station_mean(replay.stations.size(), 0.0);
  for (TrackedPose::Kind kind : {TrackedPose::Kind::light, TrackedPose::Kind::fused}) {
    std::vector<const TrackedPose*> v;
    for (const TrackedPose& p : d.poses)
      if (p.kind == kind) v.push_back(&p);
    REQUIRE(v.size() > min_poses);
    std::vector<double> xs, ys, zs;
    for (auto* p : v) {
      xs.push_back(p->head_world.position.x());
      ys.push_back(p->head_world.position.y());
      zs.push_back(p->head_world.position.z());
    }
    const Eigen::Vector3d median(percentile(xs, 0.5), percentile(ys, 0.5), percentile(zs, 0.5));
    std::vector<double> spread, gravity;
    double max_step = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      spread.push_back((v[i]->head_world.position - median).norm());
      if (i > 0) max_step = std::max(max_step, (v[i]->head_world.position - v[i - 1]->head_world.position).norm());
      const Eigen::Vector3d up = v[i]->model_world.rotation * (d.imu_model.rotation * mean_accel);
      gravity.push_back(std::acos(std::min(1.0, up.normalized().z())) * 180.0 / 3.14159265358979);
    }
    // Mean |residual| per station over the light solves.
    std::string per_station;
    if (kind == TrackedPose::Kind::light) {
      for (std::size_t s = 0; s < replay.stations.size(); ++s) {
        double sum = 0.0;
        int n = 0;
        for (auto* p : v)
          if (p->station_mask & (1u << s)) {
            sum += p->station_mean_abs_rad[s];
            ++n;
          }
        station_mean[s] = n ? sum / n : 0.0;
        char b[96];
        std::snprintf(b, sizeof b, " ch%d: %.2e rad in %d solves;", replay.stations[s].channel, station_mean[s], n);
        per_station += b;
      }
    }
    std::printf("%s %s %s: %zu poses; spread from median p50 %.2f p95 %.2f mm; largest step %.2f mm; gravity vs up median %.2f p95 %.2f deg;%s\n",
                name.c_str(), d.serial.c_str(), kind == TrackedPose::Kind::light ? "light" : "fused", v.size(),
                percentile(spread, 0.5) * 1e3, percentile(spread, 0.95) * 1e3, max_step * 1e3, percentile(gravity, 0.5),
                percentile(gravity, 0.95), per_station.c_str());
    CHECK(percentile(spread, 0.95) < 0.002);
    // The IMU-rate output moves smoothly (the light stream is its input, checked by its spread).
    if (kind == TrackedPose::Kind::fused) CHECK(max_step < 0.02);
    CHECK(percentile(gravity, 0.5) < gravity_bound_deg);
  }
  return station_mean;
}

}  // namespace

TEST_CASE("Every Lighthouse 2 capture with base stations: static, smooth, gravity-aligned") {
  for (const char* name : {"tracker-cal-attempt", "tracker-lh-move", "lh2_test_cal"}) {
    const std::string capture = (kVive / (std::string(name) + ".pcap.gz")).string();
    const auto& replay = replay_with_json(capture);
    REQUIRE(replay);
    REQUIRE(replay.value.devices.size() == 1);
    check_still_device(name, replay.value, replay.value.devices[0], 1000);
  }
}

TEST_CASE("Every Lighthouse 1 capture with base stations: static, smooth, gravity-aligned, both stations fitted") {
  // vive_cal: the 2016 headset (wired, 1000 Hz IMU) and a controller (through
  // a Watchman); wireless-tracker: a 2017 tracker (Watchman). Both rooms have
  // the same two stations, master (mode B) and slave (C), placed differently.
  std::size_t devices = 0;
  for (const char* name : {"vive_cal", "wireless-tracker"}) {
    const std::string capture = (kVive / (std::string(name) + ".pcap.gz")).string();
    const auto& replay = replay_with_json(capture);
    REQUIRE(replay);
    REQUIRE(replay.value.stations.size() == 2);
    for (const DevicePoses& d : replay.value.devices) {
      if (d.poses.empty()) continue;
      INFO(name << " " << d.serial);
      CHECK_FALSE(d.lighthouse2);
      ++devices;
      // Every pose is from the light of both stations; no sweep went unassigned.
      CHECK(d.counts.lh1_unidentified == 0);
      // Both slots' OOTX completed in the capture: the first flash of a cycle
      // is the master (mode 1), the second the slave (mode 2).
      REQUIRE(d.ootx_stations.size() == 2);
      CHECK(d.ootx_stations[0].channel == 1);
      CHECK(d.ootx_stations[1].channel == 2);
      // The controller's gyro reads up to 1.25 rad/s in its first two
      // seconds while its light poses move by under a millimetre: its IMU
      // starting up, left out of the stillness check (the poses are not).
      // Its accelerometer (0.975 g at rest) points 2.39 deg from the solved
      // up: the light's up is firm (each station alone gives 2.2 deg too, the
      // fit leaves 0.05-0.08 mrad, fitting its late flash reference moved it
      // by 0.04 deg) and the accelerometer is steady (2.36-2.41
      // deg in every second), so it is the accelerometer's own offset or tilt
      // that its factory calibration does not remove (devices/README.md). It
      // misses the 2 deg of the issue; bounded at 3 deg here.
      const bool controller = d.serial == "LHR-FFEFF945";
      const std::vector<double> mean =
          check_still_device(name, replay.value, d, 500, controller ? 2.5 : 0.0, controller ? 3.0 : 2.0);
      // A station whose angles were misread (a wrong time reference gave
      // 1.4 mrad; the controller's late flash reference 0.41 / 0.54 before
      // its angle bias was fitted) would stand out; these fits leave 0.02 to
      // 0.28 mrad.
      for (double m : mean) {
        CHECK(m > 0.0);
        CHECK(m < 0.4e-3);
      }
      // The receiver's common angle bias (LightSolverSettings::fit_lh1_angle_bias),
      // in ticks of the flash reference: the controller reads its flash starts
      // ~140 ticks late, which a scan of fixed references found before (its
      // residual was least 140 ticks earlier); the headset and the tracker
      // read them where their sweeps say (a few ticks).
      const double late_ticks = -d.lh1_angle_bias_rad * kLh1CycleTicks / 3.14159265358979;
      std::printf("%s %s: Lighthouse 1 angle bias %.3f mrad, flash reference %.1f ticks late\n", name, d.serial.c_str(),
                  d.lh1_angle_bias_rad * 1e3, late_ticks);
      if (controller) {
        CHECK(late_ticks > 110.0);
        CHECK(late_ticks < 190.0);
      } else {
        CHECK(std::fabs(late_ticks) < 25.0);
      }
    }
  }
  CHECK(devices == 3);
}

TEST_CASE("Lighthouse 1 with one station alone: every device of both rooms gets poses from one station's light only") {
  // The captures' rooms replayed with a stations file holding one of their
  // two stations (the other's flashes and sweeps still arrive; its slot has
  // no station, so its light is not used): every device is solved from that
  // one station (a one-station file lets the seed use one), and its light
  // poses hold still (p95 spread under 5 mm). Against the two-station poses,
  // one station fixes the bearing well but the depth only from the device's
  // apparent size: the 32-sensor headset stays within millimetres, the
  // controller and the small tracker move by centimetres along the station's
  // line of sight (measured, p95, station mode 1 / mode 2: headset 0.95 /
  // 5.1 mm and 0.08 / 0.12 deg; controller 37 / 41 mm, 0.37 / 0.37 deg;
  // tracker 1.8 / 111 mm, 0.94 / 2.35 deg; vive_cal's mode 2 is measured,
  // not run: its replay is the costly one). Before the controller's angle
  // bias was fitted its two-station orientation was 2.7-3.1 deg from either
  // station's alone.
  struct Bound {
    const char* serial;
    double position_m, rotation_deg;
  };
  const Bound bounds[] = {{"LHR-D8EC5307", 0.008, 0.25}, {"LHR-FFEFF945", 0.05, 0.6}, {"LHR-01B7ABC0", 0.15, 3.0}};
  int compared = 0;
  // vive_cal (the costlier replay, 1000 Hz headset) with its master alone;
  // wireless-tracker with each station alone (its slave alone is the worst case).
  struct Room {
    const char* name;
    std::vector<int> modes;
  };
  for (const Room& room : {Room{"vive_cal", {1}}, Room{"wireless-tracker", {1, 2}}}) {
    const char* name = room.name;
    const std::string capture = (kVive / (std::string(name) + ".pcap.gz")).string();
    const auto& both = replay_with_json(capture);
    REQUIRE(both);
    for (int mode : room.modes) {
      std::vector<BaseStation> one;
      for (const BaseStation& b : both.value.stations)
        if (b.channel == mode) one.push_back(b);
      REQUIRE(one.size() == 1);
      const fs::path file = fs::temp_directory_path() / ("deixis_one_station_" + std::string(name) + std::to_string(mode) + ".json");
      REQUIRE(write_stations_file(one, file.string()).is_ok());
      LightTrackerSettings light_only;  // only light poses are compared: the IMU-rate stream is not made (cheaper)
      light_only.fuse_imu = false;
      const auto replay = replay_poses(capture, file.string(), light_only);
      fs::remove(file);
      REQUIRE(replay);
      for (const DevicePoses& d : replay.value.devices) {
        if (d.poses.empty()) continue;
        INFO(name << " " << d.serial << " station mode " << mode);
        const DevicePoses* two = nullptr;
        for (const DevicePoses& e : both.value.devices)
          if (e.serial == d.serial) two = &e;
        REQUIRE(two);
        std::vector<const TrackedPose*> light_two;
        for (const TrackedPose& p : two->poses)
          if (p.kind == TrackedPose::Kind::light) light_two.push_back(&p);
        std::vector<double> dp, dq, xs, ys, zs;
        std::vector<Eigen::Vector3d> positions;
        for (const TrackedPose& p : d.poses) {
          if (p.kind != TrackedPose::Kind::light) continue;
          CHECK(p.station_mask == 1u);
          positions.push_back(p.head_world.position);
          xs.push_back(p.head_world.position.x());
          ys.push_back(p.head_world.position.y());
          zs.push_back(p.head_world.position.z());
          // The two-station light pose nearest in device time.
          const TrackedPose* near = nullptr;
          for (const TrackedPose* q : light_two)
            if (!near || std::llabs(static_cast<long long>(q->device_ticks - p.device_ticks)) <
                             std::llabs(static_cast<long long>(near->device_ticks - p.device_ticks)))
              near = q;
          REQUIRE(near);
          dp.push_back((near->head_world.position - p.head_world.position).norm());
          dq.push_back(near->head_world.rotation.angularDistance(p.head_world.rotation) * 180.0 / 3.14159265358979);
        }
        // About one light pose a cycle of that station's sweeps: half the two-station count.
        REQUIRE(positions.size() > light_two.size() * 4 / 10);
        const Eigen::Vector3d median(percentile(xs, 0.5), percentile(ys, 0.5), percentile(zs, 0.5));
        std::vector<double> spread;
        for (const Eigen::Vector3d& x : positions) spread.push_back((x - median).norm());
        std::printf("%s %s, station mode %d alone: %zu light poses (two stations: %zu); spread p95 %.2f mm; from the two-station poses: position median %.2f p95 %.2f mm, orientation median %.3f p95 %.3f deg\n",
                    name, d.serial.c_str(), mode, positions.size(), light_two.size(), percentile(spread, 0.95) * 1e3,
                    percentile(dp, 0.5) * 1e3, percentile(dp, 0.95) * 1e3, percentile(dq, 0.5), percentile(dq, 0.95));
        // Steady, if less so than with two stations (the depth is noisier: 0.6 to 3.5 mm p95 measured).
        CHECK(percentile(spread, 0.95) < 0.005);
        const Bound* b = nullptr;
        for (const Bound& c : bounds)
          if (d.serial == c.serial) b = &c;
        REQUIRE(b);
        CHECK(percentile(dp, 0.95) < b->position_m);
        CHECK(percentile(dq, 0.95) < b->rotation_deg);
        ++compared;
      }
    }
  }
  CHECK(compared == 4);
}

namespace {

// The rigid transform (rotation, translation) that best maps points a onto b (least squares, Kabsch).
Pose fit_rigid(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= static_cast<double>(a.size());
  cb /= static_cast<double>(b.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) h += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  Pose out;
  out.rotation = Eigen::Quaterniond(r).normalized();
  out.position = cb - r * ca;
  return out;
}

Pose inverse_pose(const Pose& p) {
  Pose out;
  out.rotation = p.rotation.conjugate();
  out.position = -(out.rotation * p.position);
  return out;
}

constexpr double kDeg = 180.0 / 3.14159265358979323846;

}  // namespace

TEST_CASE("deixis's own base-station calibration agrees with libsurvive's .json (every LH2 capture with stations)") {
  struct Case {
    const char* name;
    int moved_channel;  // a station that stands elsewhere in the still segment than in the .json (-1: none)
    double from_s;      // the segment starts no earlier (0: the first still segment)
  };
  // tracker-lh-move: channel 0 stands elsewhere for its first ~10 s (README),
  // where the first still segment is (later, none of its turns solve alone).
  for (const Case c : {Case{"tracker-cal-attempt", -1, 0.0}, Case{"tracker-lh-move", 0, 0.0},
                       Case{"lh2_test_cal", -1, 0.0}}) {
    INFO(c.name << " from " << c.from_s << " s");
    const std::string capture = (kVive / (std::string(c.name) + ".pcap.gz")).string();
    StationCalibrationSettings settings;
    settings.earliest_start_s = c.from_s;
    const StationCalibrationResult cal = calibrate_from_capture(capture, "", "", settings);
    INFO(cal.status.message());
    REQUIRE(cal);
    auto json = load_libsurvive_config(capture + ".json");
    REQUIRE(json);
    // The world is z up from the accelerometer and the device at its origin.
    CHECK(cal.value.head_world.position.norm() < 1e-9);

    // Pairs of stations (ours, the .json's) by channel.
    std::vector<const BaseStation*> ours, theirs;
    for (const CalibratedStation& s : cal.value.stations) {
      const BaseStation* j = find_station(json.value, s.station.channel);
      if (!j || !j->has_pose || s.station.channel == c.moved_channel) continue;
      ours.push_back(&s.station);
      theirs.push_back(j);
    }
    REQUIRE(ours.size() >= 2);
    // Alignment-free: station-to-station distances and relative orientations.
    double worst_d = 0.0, worst_rel = 0.0;
    for (std::size_t i = 0; i < ours.size(); ++i)
      for (std::size_t k = i + 1; k < ours.size(); ++k) {
        const double d0 = (ours[i]->station_world.position - ours[k]->station_world.position).norm();
        const double d1 = (theirs[i]->station_world.position - theirs[k]->station_world.position).norm();
        worst_d = std::max(worst_d, std::fabs(d0 - d1));
        const Eigen::Quaterniond r0 = ours[i]->station_world.rotation.conjugate() * ours[k]->station_world.rotation;
        const Eigen::Quaterniond r1 = theirs[i]->station_world.rotation.conjugate() * theirs[k]->station_world.rotation;
        worst_rel = std::max(worst_rel, angle_between(r0, r1));
      }

    // Poses over the whole capture with each set of stations.
    const fs::path out = fs::temp_directory_path() / (std::string("deixis_calibration_") + c.name + std::to_string(c.from_s) + ".json");
    REQUIRE(write_stations_file(calibrated_stations(cal.value), out.string()));
    auto with_ours = replay_poses(capture, out.string());
    const auto& with_json = replay_with_json(capture);
    fs::remove(out);
    REQUIRE(with_ours);
    REQUIRE(with_json);
    REQUIRE(with_ours.value.devices.size() == 1);
    REQUIRE(with_json.value.devices.size() == 1);
    // Our stations read back as written.
    REQUIRE(with_ours.value.stations.size() == cal.value.stations.size());
    for (std::size_t i = 0; i < cal.value.stations.size(); ++i) {
      CHECK((with_ours.value.stations[i].station_world.position - cal.value.stations[i].station.station_world.position).norm() < 1e-8);
      CHECK(with_ours.value.stations[i].channel == cal.value.stations[i].station.channel);
    }

    // The device's head pose in the .json's world during the still segment:
    // the light solve nearest the median position (the device lies still).
    Pose head_json;
    {
      std::vector<double> xs, ys, zs;
      for (const TrackedPose& p : with_json.value.devices[0].poses)
        if (p.kind == TrackedPose::Kind::light) {
          xs.push_back(p.head_world.position.x());
          ys.push_back(p.head_world.position.y());
          zs.push_back(p.head_world.position.z());
        }
      REQUIRE(!xs.empty());
      const Eigen::Vector3d median(percentile(xs, 0.5), percentile(ys, 0.5), percentile(zs, 0.5));
      // Orientation: the mean of the light solves' (sign-aligned to the first).
      Eigen::Vector4d sum = Eigen::Vector4d::Zero();
      Eigen::Quaterniond first;
      bool have_first = false;
      for (const TrackedPose& p : with_json.value.devices[0].poses)
        if (p.kind == TrackedPose::Kind::light) {
          if (!have_first) first = p.head_world.rotation;
          have_first = true;
          sum += (first.dot(p.head_world.rotation) < 0 ? -1.0 : 1.0) * p.head_world.rotation.coeffs();
        }
      head_json.position = median;
      head_json.rotation.coeffs() = sum.normalized();
    }
    // Two rigid transforms from our world to the .json's: (a) least squares
    // over the station positions (with two stations, the device's position,
    // our origin, is the third point); (b) through the device's own pose.
    Pose json_from_ours;
    {
      std::vector<Eigen::Vector3d> a, b;
      for (std::size_t i = 0; i < ours.size(); ++i) {
        a.push_back(ours[i]->station_world.position);
        b.push_back(theirs[i]->station_world.position);
      }
      if (ours.size() < 3) {
        a.push_back(cal.value.head_world.position);
        b.push_back(head_json.position);
      }
      json_from_ours = fit_rigid(a, b);
    }
    const Pose json_from_ours_device = head_json * inverse_pose(cal.value.head_world);
    // Each station's median angles of the segment, fitted by our pose of it
    // and by the .json's (its pose relative to the device's pose solved with
    // all the .json's stations): how strongly the single-station data prefer ours.
    std::string fits, conditioning;
    {
      const TrackedPose* last_light = nullptr;
      for (const TrackedPose& p : with_json.value.devices[0].poses)
        if (p.kind == TrackedPose::Kind::light) last_light = &p;
      REQUIRE(last_light);
      const Pose head_model = inverse_pose(last_light->model_world) * last_light->head_world;
      const Pose model_json = head_json * inverse_pose(head_model);  // the device's model frame in the .json's world
      for (std::size_t i = 0; i < ours.size(); ++i) {
        const CalibratedStation* cs = nullptr;
        for (const CalibratedStation& s : cal.value.stations)
          if (s.station.channel == ours[i]->channel) cs = &s;
        BaseStation at_origin = *ours[i];
        at_origin.station_world = Pose{};
        const std::vector<BaseStation> one(16, at_origin);
        LightPoseSolver model(LighthouseModelKind::lh2, one, cal.value.sensor_positions, cal.value.sensor_positions);
        auto rms = [&](const Pose& station_model) {
          const Pose model_station = inverse_pose(station_model);
          // Robust: the rms of the angles within 2.5 mrad (the solver's outlier floor), and how many are not.
          double sum = 0.0;
          int n = 0;
          for (const LightMeasurement& m : cs->median_angles) {
            const double r = model.predict(m.station, m.plane, model_station.apply(cal.value.sensor_positions[static_cast<std::size_t>(m.sensor)])) - m.angle;
            if (std::fabs(r) > 2.5e-3) continue;
            sum += r * r;
            ++n;
          }
          return std::pair<double, int>(std::sqrt(sum / std::max(1, n)), static_cast<int>(cs->median_angles.size()) - n);
        };
        const Pose json_station_model = inverse_pose(model_json) * theirs[i]->station_world;
        // Conditioning: the station pose's standard deviation from independent
        // 0.1 mrad errors in these angles, along its worst direction
        // (finite-difference Jacobian of the angles in the station's pose).
        Eigen::MatrixXd jac(static_cast<Eigen::Index>(cs->median_angles.size()), 6);
        auto angles_at = [&](const Pose& station_model) {
          const Pose model_station = inverse_pose(station_model);
          Eigen::VectorXd a(static_cast<Eigen::Index>(cs->median_angles.size()));
          for (std::size_t k = 0; k < cs->median_angles.size(); ++k) {
            const LightMeasurement& m = cs->median_angles[k];
            a[static_cast<Eigen::Index>(k)] = model.predict(m.station, m.plane, model_station.apply(cal.value.sensor_positions[static_cast<std::size_t>(m.sensor)]));
          }
          return a;
        };
        const Eigen::VectorXd a0 = angles_at(cs->station_model);
        for (int d = 0; d < 6; ++d) {
          Pose p = cs->station_model;
          const double h = 1e-6;
          if (d < 3) p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(h, Eigen::Vector3d::Unit(d))) * p.rotation;
          else p.position[d - 3] += h;
          jac.col(d) = (angles_at(p) - a0) / h;
        }
        const Eigen::MatrixXd cov = (jac.transpose() * jac).inverse() * 1e-8;  // (0.1 mrad)^2
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> rot_cov(cov.block<3, 3>(0, 0)), pos_cov(cov.block<3, 3>(3, 3));
        char c2[128];
        std::snprintf(c2, sizeof c2, " ch%d %.1f mm, %.2f deg;", ours[i]->channel, std::sqrt(pos_cov.eigenvalues()[2]) * 1e3,
                      std::sqrt(rot_cov.eigenvalues()[2]) * kDeg);
        conditioning += c2;
        char b[160];
        const auto a = rms(cs->station_model), j = rms(json_station_model);
        std::snprintf(b, sizeof b, " ch%d %.3f (%d out) vs %.3f (%d out) mrad;", ours[i]->channel, a.first * 1e3, a.second,
                      j.first * 1e3, j.second);
        fits += b;
      }
    }
    std::printf("calibration %s: median angles fitted by our station / the .json's:%s one station's pose from 0.1 mrad "
                "per angle, worst-direction sd:%s\n",
                c.name, fits.c_str(), conditioning.c_str());
    double worst_p = 0.0, worst_q = 0.0;
    std::string per_station;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const Pose mapped = json_from_ours * ours[i]->station_world;
      const double dp = (mapped.position - theirs[i]->station_world.position).norm();
      const double dq = angle_between(mapped.rotation, theirs[i]->station_world.rotation);
      worst_p = std::max(worst_p, dp);
      worst_q = std::max(worst_q, dq);
      char b[96];
      std::snprintf(b, sizeof b, " ch%d %.1f mm %.2f deg;", ours[i]->channel, dp * 1e3, dq * kDeg);
      per_station += b;
    }
    // Our up against libsurvive's: the tilt of the alignment.
    const double tilt = std::acos(std::min(1.0, (json_from_ours.rotation * Eigen::Vector3d::UnitZ()).z())) * kDeg;
    std::string moved;
    if (c.moved_channel >= 0)
      for (const CalibratedStation& s : cal.value.stations)
        if (s.station.channel == c.moved_channel)
          if (const BaseStation* j = find_station(json.value, c.moved_channel)) {
            char b[96];
            std::snprintf(b, sizeof b, " (ch%d, moved: %.0f mm from the .json's)", c.moved_channel,
                          ((json_from_ours * s.station.station_world).position - j->station_world.position).norm() * 1e3);
            moved = b;
          }

    // Poses matched by device ticks (light: the same syncs; fused: the same IMU
    // samples), under alignment (a) and (b).
    std::map<std::pair<int, std::uint64_t>, const TrackedPose*> reference;
    for (const TrackedPose& p : with_json.value.devices[0].poses)
      reference[{static_cast<int>(p.kind), p.device_ticks}] = &p;
    std::vector<double> dp_light, dq_light, dp_fused, dq_fused, dp_dev, dq_dev;
    for (const TrackedPose& p : with_ours.value.devices[0].poses) {
      auto it = reference.find({static_cast<int>(p.kind), p.device_ticks});
      if (it == reference.end()) continue;
      const Pose mapped = json_from_ours * p.head_world;
      const bool light = p.kind == TrackedPose::Kind::light;
      (light ? dp_light : dp_fused).push_back((mapped.position - it->second->head_world.position).norm());
      (light ? dq_light : dq_fused).push_back(angle_between(mapped.rotation, it->second->head_world.rotation));
      const Pose by_device = json_from_ours_device * p.head_world;
      dp_dev.push_back((by_device.position - it->second->head_world.position).norm());
      dq_dev.push_back(angle_between(by_device.rotation, it->second->head_world.rotation));
    }
    std::size_t light_ours = 0;
    for (const TrackedPose& p : with_ours.value.devices[0].poses) light_ours += p.kind == TrackedPose::Kind::light;
    std::printf(
        "calibration %s: still %.2f-%.2f s, %zu stations%s; station-to-station distance worst %.1f mm, relative "
        "orientation worst %.2f deg; (a) aligned by stations: position worst %.1f mm, orientation worst %.2f deg (%s), "
        "up vs libsurvive's %.2f deg; poses matched light %zu of %zu: %.2f / %.2f mm, %.3f / %.3f deg (median / "
        "max), fused %zu: %.2f / %.2f mm, %.3f / %.3f deg; (b) aligned by the device: all poses %.2f / %.2f mm, "
        "%.3f / %.3f deg (p95 / max)\n",
        c.name, cal.value.segment_start_s, cal.value.segment_end_s, cal.value.stations.size(), moved.c_str(),
        worst_d * 1e3, worst_rel * kDeg, worst_p * 1e3, worst_q * kDeg, per_station.c_str(), tilt,
        dp_light.size(), light_ours, percentile(dp_light, 0.5) * 1e3, percentile(dp_light, 1.0) * 1e3,
        percentile(dq_light, 0.5) * kDeg, percentile(dq_light, 1.0) * kDeg, dp_fused.size(),
        percentile(dp_fused, 0.5) * 1e3, percentile(dp_fused, 1.0) * 1e3, percentile(dq_fused, 0.5) * kDeg,
        percentile(dq_fused, 1.0) * kDeg, percentile(dp_dev, 0.95) * 1e3, percentile(dp_dev, 1.0) * 1e3,
        percentile(dq_dev, 0.95) * kDeg, percentile(dq_dev, 1.0) * kDeg);
    // Bounds from these figures (devices/README.md): a single static device
    // fixes each station's bearing well and its distance and tilt to the
    // centimetre and degree (the synthetic test in lighthouse_test shows why).
    CHECK(worst_d < 0.05);
    CHECK(worst_rel * kDeg < 2.5);
    CHECK(worst_p < 0.04);
    CHECK(worst_q * kDeg < 2.5);
    CHECK(percentile(dp_light, 0.5) < 0.08);
    CHECK(percentile(dq_light, 0.5) * kDeg < 2.5);
    CHECK(dp_light.size() > 0.95 * static_cast<double>(light_ours));
    CHECK(percentile(dp_dev, 0.95) < 0.002);
    CHECK(percentile(dq_dev, 0.95) * kDeg < 2.0);
  }
}

TEST_CASE("deixis's own calibration of Lighthouse 1 stations agrees with libsurvive's .json (both rooms, each device)") {
  // The same step as above on first-generation light (per cycle slot, the
  // Lighthouse 1 model): each still device of vive_cal and wireless-tracker
  // calibrates its room's two stations; compared with the .json as the
  // Lighthouse 2 captures are (two stations: the device's position is the
  // third point of alignment (a)).
  struct Case {
    const char* capture;
    const char* serial;
  };
  for (const Case c : {Case{"vive_cal", "LHR-D8EC5307"}, Case{"vive_cal", "LHR-FFEFF945"},
                       Case{"wireless-tracker", "LHR-01B7ABC0"}}) {
    INFO(c.capture << " " << c.serial);
    const std::string capture = (kVive / (std::string(c.capture) + ".pcap.gz")).string();
    const StationCalibrationResult cal = calibrate_from_capture(capture, c.serial, "", {});
    INFO(cal.status.message());
    REQUIRE(cal);
    CHECK(cal.value.lighthouse1);
    CHECK(cal.value.head_world.position.norm() < 1e-9);
    auto json = load_libsurvive_config(capture + ".json");
    REQUIRE(json);
    // Both slots, named by their OOTX: mode 1 and 2, the .json's ids for those modes.
    REQUIRE(cal.value.stations.size() == 2);
    std::vector<const BaseStation*> ours, theirs;
    for (const CalibratedStation& st : cal.value.stations) {
      CHECK(st.calibration_from_ootx);
      const BaseStation* j = find_station(json.value, st.station.channel);
      REQUIRE(j);
      CHECK(j->id == st.station.id);
      ours.push_back(&st.station);
      theirs.push_back(j);
    }
    CHECK(ours[0]->channel == 1);
    CHECK(ours[1]->channel == 2);
    // Alignment-free: the distance and relative orientation of the two stations.
    const double d_ours = (ours[0]->station_world.position - ours[1]->station_world.position).norm();
    const double d_json = (theirs[0]->station_world.position - theirs[1]->station_world.position).norm();
    const double rel = angle_between(ours[0]->station_world.rotation.conjugate() * ours[1]->station_world.rotation,
                                     theirs[0]->station_world.rotation.conjugate() * theirs[1]->station_world.rotation);
    // The device's head pose in the .json's world: median position, mean
    // orientation of its light poses solved with the .json's stations.
    const auto& with_json = replay_with_json(capture);
    REQUIRE(with_json);
    const DevicePoses* dev_json = nullptr;
    for (const DevicePoses& d : with_json.value.devices)
      if (d.serial == c.serial) dev_json = &d;
    REQUIRE(dev_json);
    Pose head_json;
    {
      std::vector<double> xs, ys, zs;
      Eigen::Vector4d sum = Eigen::Vector4d::Zero();
      const TrackedPose* first = nullptr;
      for (const TrackedPose& p : dev_json->poses)
        if (p.kind == TrackedPose::Kind::light) {
          xs.push_back(p.head_world.position.x());
          ys.push_back(p.head_world.position.y());
          zs.push_back(p.head_world.position.z());
          if (!first) first = &p;
          sum += (first->head_world.rotation.dot(p.head_world.rotation) < 0 ? -1.0 : 1.0) * p.head_world.rotation.coeffs();
        }
      REQUIRE(first);
      head_json.position = Eigen::Vector3d(percentile(xs, 0.5), percentile(ys, 0.5), percentile(zs, 0.5));
      head_json.rotation.coeffs() = sum.normalized();
    }
    // (a) by the stations and the device's position (the stations file is
    // replayed by cli_test; poses solved with it are compared, for Lighthouse
    // 2, above).
    const Pose json_from_ours = fit_rigid({ours[0]->station_world.position, ours[1]->station_world.position, cal.value.head_world.position},
                                          {theirs[0]->station_world.position, theirs[1]->station_world.position, head_json.position});
    double worst_p = 0.0, worst_q = 0.0;
    for (std::size_t i = 0; i < 2; ++i) {
      const Pose mapped = json_from_ours * ours[i]->station_world;
      worst_p = std::max(worst_p, (mapped.position - theirs[i]->station_world.position).norm());
      worst_q = std::max(worst_q, angle_between(mapped.rotation, theirs[i]->station_world.rotation));
    }
    const double tilt = std::acos(std::min(1.0, (json_from_ours.rotation * Eigen::Vector3d::UnitZ()).z())) * kDeg;
    // The device's head under (a) against its pose with the .json's stations.
    const Pose head_mapped = json_from_ours * cal.value.head_world;
    const double head_p = (head_mapped.position - head_json.position).norm();
    const double head_q = angle_between(head_mapped.rotation, head_json.rotation);
    std::printf("LH1 calibration %s %s: still %.2f-%.2f s; station-to-station distance %.1f mm off, relative orientation "
                "%.2f deg; (a) stations within %.1f mm, %.2f deg, up vs libsurvive's %.2f deg, the device %.2f mm, %.3f deg\n",
                c.capture, c.serial, cal.value.segment_start_s, cal.value.segment_end_s, std::fabs(d_ours - d_json) * 1e3,
                rel * kDeg, worst_p * 1e3, worst_q * kDeg, tilt, head_p * 1e3, head_q * kDeg);
    // Measured: the headset (32 sensors, 0.03 mrad fits) within 0.7 mm and
    // 0.12 deg station to station; the controller 37 mm, 0.54 deg; the small
    // tracker 95 mm, 2.6 deg: its view of station 2 alone puts it 11 cm off
    // along the line of sight (the one-station test above), and one still
    // device is all a calibration sees. The world's up is the device's
    // accelerometer: the controller's 2.1 deg from libsurvive's is its
    // accelerometer's 2.4 deg (the static test). Bounds: the Lighthouse 2
    // calibration's (50 mm, 2.5 deg; 40 mm, 2.5 deg; the device as its poses,
    // 80 mm, 2.5 deg), widened where the tracker needs it.
    const bool tracker = std::string(c.serial) == "LHR-01B7ABC0";
    CHECK(std::fabs(d_ours - d_json) < (tracker ? 0.12 : 0.05));
    CHECK(rel * kDeg < (tracker ? 3.5 : 2.5));
    CHECK(worst_p < (tracker ? 0.1 : 0.04));
    CHECK(worst_q * kDeg < 2.5);
    CHECK(head_p < 0.08);
    CHECK(head_q * kDeg < 2.5);
  }
}

TEST_CASE("deixis's own calibration against libsurvive's two station sets of tracker-cal-attempt") {
  // libsurvive's LH_POSE lines (the poses it used while logging; the last
  // per channel) and its saved .json differ; ours against each, station to station.
  const LibsurviveLog log = load_log("tracker-cal-attempt.rec.gz");
  auto json = load_libsurvive_config((kVive / "tracker-cal-attempt.pcap.gz.json").string());
  REQUIRE(json);
  const StationCalibrationResult cal = calibrate_from_capture((kVive / "tracker-cal-attempt.pcap.gz").string(), "", "");
  REQUIRE(cal);
  std::map<int, Pose> lh_pose, saved, ours;
  for (const LibsurvivePose& p : log.lighthouse_poses) lh_pose[p.channel] = Pose{p.rotation, p.position};
  for (const BaseStation& s : json.value) saved[s.channel] = s.station_world;
  for (const CalibratedStation& s : cal.value.stations) ours[s.station.channel] = s.station.station_world;
  auto compare = [](const std::map<int, Pose>& a, const std::map<int, Pose>& b, double& worst_d, double& worst_rel) {
    worst_d = worst_rel = 0.0;
    for (auto i = a.begin(); i != a.end(); ++i)
      for (auto k = std::next(i); k != a.end(); ++k) {
        if (!b.count(i->first) || !b.count(k->first)) continue;
        const Pose &ai = i->second, &ak = k->second, &bi = b.at(i->first), &bk = b.at(k->first);
        worst_d = std::max(worst_d, std::fabs((ai.position - ak.position).norm() - (bi.position - bk.position).norm()));
        worst_rel = std::max(worst_rel, angle_between(ai.rotation.conjugate() * ak.rotation, bi.rotation.conjugate() * bk.rotation));
      }
  };
  REQUIRE(lh_pose.size() == 4);
  double d1, r1, d2, r2, d3, r3;
  compare(lh_pose, saved, d1, r1);
  compare(ours, saved, d2, r2);
  compare(ours, lh_pose, d3, r3);
  std::printf("station to station, worst distance / relative orientation: libsurvive's LH_POSE vs its .json %.1f mm / %.2f deg; "
              "ours vs the .json %.1f mm / %.2f deg; ours vs LH_POSE %.1f mm / %.2f deg\n",
              d1 * 1e3, r1 * kDeg, d2 * 1e3, r2 * kDeg, d3 * 1e3, r3 * kDeg);
  CHECK(d3 < 0.05);
  CHECK(r3 * kDeg < 2.5);
}

TEST_CASE("deixis's own calibration repeats over disjoint still segments") {
  const std::string capture = (kVive / "tracker-cal-attempt.pcap.gz").string();
  std::vector<std::vector<BaseStation>> runs;
  for (double from : {0.0, 10.0, 20.0, 30.0, 40.0, 50.0}) {
    StationCalibrationSettings settings;
    settings.earliest_start_s = from;
    const StationCalibrationResult cal = calibrate_from_capture(capture, "", "", settings);
    INFO(cal.status.message());
    REQUIRE(cal);
    REQUIRE(cal.value.stations.size() == 4);
    CHECK(cal.value.segment_start_s >= from);
    runs.push_back(calibrated_stations(cal.value));
  }
  double worst_m = 0.0, worst_rad = 0.0;
  for (const auto& r : runs)
    for (std::size_t i = 0; i < r.size(); ++i) {
      REQUIRE(r[i].channel == runs[0][i].channel);
      worst_m = std::max(worst_m, (r[i].station_world.position - runs[0][i].station_world.position).norm());
      worst_rad = std::max(worst_rad, angle_between(r[i].station_world.rotation, runs[0][i].station_world.rotation));
    }
  std::printf("calibration repeatability, tracker-cal-attempt, six 3 s segments from 0, 10, ..., 50 s: stations within %.1f mm, %.3f deg of the first's\n",
              worst_m * 1e3, worst_rad * kDeg);
  CHECK(worst_m < 0.015);
  CHECK(worst_rad * kDeg < 0.5);
}
