// Synthetic Lighthouse 2 light for tests and benchmarks: stations around the
// origin, a tracker-sized object, and the sync and sweep events the device
// would report for a given pose (the inverse of lh2_angles.hpp, through the
// measurement model). Header-only; allocates (test set-up only).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "devices/base_station.hpp"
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

}  // namespace deixis::devices::synth
