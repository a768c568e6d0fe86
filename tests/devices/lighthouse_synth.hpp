// Synthetic Lighthouse light for tests and benchmarks: stations around the
// origin, a tracker-sized object, and the sync and sweep events the device
// would report for a given pose (the inverse of lh2_angles.hpp and
// lh1_angles.hpp, through the measurement model). Header-only; allocates
// (test set-up only).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "devices/base_station.hpp"
#include "devices/lh1_angles.hpp"
#include "devices/lh2_angles.hpp"
#include "devices/light_solver.hpp"
#include "devices/vive_config.hpp"
#include "devices/vive_light.hpp"

namespace deixis::devices::synth {

inline BaseStation station_at(int channel, const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  BaseStation s;
  s.index = channel;
  s.channel = channel;
  const Eigen::Vector3d back = (position - target).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(back).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = back.cross(x);
  r.col(2) = back;
  s.station_world.rotation = Eigen::Quaterniond(r);
  s.station_world.position = position;
  s.has_pose = s.has_calibration = true;
  s.calibration[0] = {0.0, -0.05, 0.06, 1.7, -0.006, 1.4, 0.2};
  s.calibration[1] = {-0.006, 0.045, 0.3, 0.12, 0.003, 2.0, -0.3};
  return s;
}

inline std::vector<BaseStation> stations() {
  return {station_at(3, {2.0, 2.0, 2.2}, {0, 0, 1}), station_at(11, {-2.0, -1.5, 2.0}, {0, 0, 1})};
}

/// 22 sensors on a 5 cm cap, normals outward, identity channel map.
inline ViveConfig tracker_config() {
  ViveConfig c;
  c.serial = "SYNTH";
  c.model_number = "synthetic tracker";
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (c.sensor_positions.size() < 22) {
    Eigen::Vector3d n(u(rng), u(rng), u(rng));
    if (n.norm() < 0.3 || n.norm() > 1.0) continue;
    n.normalize();
    c.sensor_positions.push_back(0.05 * n + Eigen::Vector3d(0, 0, 0.01));
    c.sensor_normals.push_back(n);
    c.channel_map.push_back(static_cast<int>(c.channel_map.size()));
  }
  return c;
}

/// One rotor turn of one station seen by the object at `object_world`:
/// the turn's sync at `sync_ticks`, then each visible sensor's two hits.
struct Turn {
  LightSync sync;
  std::vector<LightPulse> pulses;
};

inline Turn turn(const LightPoseSolver& model, int station_index, const BaseStation& s, const ViveConfig& c,
                 const Pose& object_world, std::uint32_t sync_ticks) {
  Turn t;
  t.sync = {static_cast<std::uint8_t>(s.channel), sync_ticks, false, false};
  const double period = 48e6 / lh2_channel_rate_hz(s.channel);
  for (std::size_t k = 0; k < c.sensor_positions.size(); ++k) {
    const Eigen::Vector3d x = object_world.apply(c.sensor_positions[k]);
    const Eigen::Vector3d n = object_world.rotation * c.sensor_normals[k];
    if (n.dot((s.station_world.position - x).normalized()) < 0.1) continue;
    for (int plane = 0; plane < 2; ++plane) {
      const double angle = model.predict(station_index, plane, x);
      const double phase = angle + (plane == 0 ? 2.0 : 4.0) * 3.14159265358979323846 / 3.0;
      if (phase <= 0.0 || phase >= 2.0 * 3.14159265358979323846) continue;
      LightPulse p;
      p.channel = static_cast<std::uint8_t>(s.channel);
      p.sensor = static_cast<std::uint8_t>(c.channel_map[k]);
      p.start_ticks = sync_ticks + static_cast<std::uint32_t>(std::lround(phase / (2.0 * 3.14159265358979323846) * period));
      t.pulses.push_back(p);
    }
  }
  return t;
}

/// One Lighthouse 1 cycle as a Watchman reports it. Two stations: index 0
/// the master, flashing at `cycle_ticks`, 1 the slave, 20,000 ticks later;
/// the one without the skip bit sweeps (cycle % 4: slave x, slave y, master
/// x, master y). One station (mode A, alone in its room): its one flash at
/// `cycle_ticks`, never skipping, and its sweep every cycle (x, y in turn).
/// Each flash reaches three sensors, two of them late (short views ending
/// with the full one), its length 2750 + length_offset + 500 x code ticks;
/// `data[s]` is station s's OOTX bit; pulses newest first (by falling edge).
/// `model` is a Lighthouse 1 solver over `stations`. Without `master_seen`
/// the first flash reaches no sensor (its sweep still does). A receiver
/// with `flash_late_ticks` reads every flash that much late (start and end).
inline std::vector<LightPulse> lh1_cycle(const LightPoseSolver& model, const std::vector<BaseStation>& stations,
                                         const ViveConfig& c, const Pose& object_world, int cycle,
                                         std::uint32_t cycle_ticks, const std::array<bool, 2>& data,
                                         double length_offset, bool master_seen = true,
                                         std::uint32_t flash_late_ticks = 0) {
  constexpr double pi = 3.14159265358979323846;
  const int count = stations.size() == 1 ? 1 : 2;
  const int phase = cycle % 4, axis = phase & 1, sweeper = count == 1 ? 0 : phase < 2 ? 1 : 0;
  std::vector<LightPulse> report;
  std::uint32_t flash_start[2];
  for (int s = 0; s < count; ++s) {
    const int code = axis | (data[static_cast<std::size_t>(s)] ? 2 : 0) | (s == sweeper ? 0 : 4);
    flash_start[s] = cycle_ticks + static_cast<std::uint32_t>(s) * 20000u;
    const auto length = static_cast<std::uint32_t>(2750.0 + length_offset + 500.0 * code);
    for (std::uint32_t late : {0u, 700u, 1900u}) {
      if (s == 0 && !master_seen) break;
      LightPulse p;
      p.sensor = static_cast<std::uint8_t>(3 + late / 100);
      p.start_ticks = flash_start[s] + late + flash_late_ticks;
      p.length_ticks = length - late;
      report.push_back(p);
    }
  }
  const BaseStation& st = stations[static_cast<std::size_t>(sweeper)];
  for (std::size_t k = 0; k < c.sensor_positions.size(); ++k) {
    const Eigen::Vector3d x = object_world.apply(c.sensor_positions[k]);
    if ((object_world.rotation * c.sensor_normals[k]).dot((st.station_world.position - x).normalized()) < 0.1) continue;
    const double angle = model.predict(sweeper, axis, x);
    const double t = (angle + pi / 2.0) * kLh1CycleTicks / pi;  // centre, after the sweeper's own flash
    LightPulse p;
    p.sensor = static_cast<std::uint8_t>(c.channel_map[k]);
    p.length_ticks = 200;
    p.start_ticks = flash_start[sweeper] + static_cast<std::uint32_t>(std::lround(t)) - 100u;
    report.push_back(p);
  }
  std::sort(report.begin(), report.end(), [](const LightPulse& a, const LightPulse& b) {
    return static_cast<std::int32_t>(a.start_ticks + a.length_ticks - b.start_ticks - b.length_ticks) > 0;
  });
  return report;
}

/// First-generation stations with terms of the size such stations carry,
/// all exact half floats; tilts are tan of the half-float angles in
/// `tilt_angle` (what an OOTX packet of them gives). Two: mode 1 (the
/// master) and mode 2, the two-station room; one: the same first station
/// alone, mode 0 (A). The Lighthouse 1 set-up of every synthetic test.
inline std::vector<BaseStation> lh1_stations(std::array<std::array<float, 2>, 2>& tilt_angle, int count = 2) {
  tilt_angle = {{{-0.0081176758f, 0.0041809082f}, {0.0012969971f, -0.00070190430f}}};
  std::vector<BaseStation> s = {station_at(1, {2.0, 2.0, 2.2}, {0, 0, 1}), station_at(2, {-2.0, -1.5, 2.0}, {0, 0, 1})};
  s[0].calibration[0] = {0.031005859, 0.0, 0.0027008057, 1.6201172, 0.017028809, 0.0, 0.0};
  s[0].calibration[1] = {0.043994141, 0.0, -0.0018997192, -1.0996094, -0.0090026855, 0.0, 0.0};
  s[1].calibration[0] = {0.052001953, 0.0, -0.0023994446, 2.6992188, 0.0061035156, 0.0, 0.0};
  s[1].calibration[1] = {0.067993164, 0.0, -0.0031013489, 0.20996094, -0.0038013458, 0.0, 0.0};
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t a = 0; a < 2; ++a) s[i].calibration[a].tilt = std::tan(static_cast<double>(tilt_angle[i][a]));
  s[0].id = 0x0a1b2c3du;
  s[1].id = 0xf1e2d3c4u;
  if (count == 1) {
    s.resize(1);
    s[0].index = s[0].channel = 0;
  }
  return s;
}

}  // namespace deixis::devices::synth
