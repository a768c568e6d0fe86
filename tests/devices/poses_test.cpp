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

#include <catch2/catch.hpp>

#include "devices/base_station.hpp"
#include "devices/gzip_file.hpp"
#include "devices/libsurvive_log.hpp"
#include "devices/pose_replay.hpp"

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
  }
}
