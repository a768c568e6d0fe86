#include "light_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "lighthouse_model.hpp"

namespace deixis::devices {

Pose pose_from_axes(const Eigen::Vector3d& plus_x, const Eigen::Vector3d& plus_z, const Eigen::Vector3d& position) {
  const Eigen::Vector3d x = plus_x.normalized();
  const Eigen::Vector3d z = (plus_z - plus_z.dot(x) * x).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  Pose p;
  p.rotation = Eigen::Quaterniond(r).normalized();
  p.position = position;
  return p;
}

namespace {
Pose axes_pose(const ViveConfig::Axes& a) { return a.present ? pose_from_axes(a.plus_x, a.plus_z, a.position) : Pose{}; }
// A room of one station (a Lighthouse 1 station in mode A, or one Lighthouse 2
// station) can only seed from that station: its depth is weaker and its
// having moved cannot be seen, but there is nothing to compare it with.
LightSolverSettings solver_settings(const LightSolverSettings& s, const std::vector<BaseStation>& stations) {
  int usable = 0;
  for (const BaseStation& b : stations) usable += b.has_pose ? 1 : 0;
  LightSolverSettings out = s;
  if (usable == 1) out.min_seed_stations = std::min(out.min_seed_stations, 1);
  return out;
}
}  // namespace

LightTracker::LightTracker(const ViveConfig& config, const std::vector<BaseStation>& stations, PoseSink& sink,
                           const LightTrackerSettings& settings)
    : stations_(stations.size() > kMaxStations ? std::vector<BaseStation>(stations.begin(), stations.begin() + kMaxStations)
                                               : stations),
      sensor_count_(static_cast<int>(std::min<std::size_t>(config.sensor_count(), kMaxSensors))),
      head_model_(axes_pose(config.head)),
      imu_model_(axes_pose(config.imu_axes)),
      sink_(sink),
      settings_(settings),
      solver_(LighthouseModelKind::lh2, stations_, config.sensor_positions, config.sensor_normals,
              solver_settings(settings.solver, stations_)),
      solver_lh1_(LighthouseModelKind::lh1, stations_, config.sensor_positions, config.sensor_normals,
                  solver_settings(settings.solver, stations_)),
      filter_(settings.filter, imu_model_),
      readings_(stations_.size()) {
  raw_to_model_ = config.model_sensor_of_raw_channel(sensor_count_);
  station_of_channel_.fill(-1);
  for (std::size_t i = 0; i < stations_.size(); ++i) {
    const int mode = stations_[i].channel;
    if ((mode == 1 || (mode == 0 && lh1_station_of_slot_by_mode_[0] < 0)) && stations_[i].has_pose)
      lh1_station_of_slot_by_mode_[0] = static_cast<int>(i);
    if (mode == 2 && stations_[i].has_pose) lh1_station_of_slot_by_mode_[1] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < stations_.size(); ++i)
    if (stations_[i].channel >= 0 && stations_[i].channel < kLh2Channels)
      station_of_channel_[static_cast<std::size_t>(stations_[i].channel)] = static_cast<int>(i);
}

int LightTracker::mapped_sensor(int raw) {
  const int sensor = raw >= 0 && raw < static_cast<int>(raw_to_model_.size()) ? raw_to_model_[static_cast<std::size_t>(raw)] : -1;
  if (sensor < 0 || sensor >= sensor_count_) {
    ++counts_.unmapped_sensor;
    return -1;
  }
  return sensor;
}

void LightTracker::on_light(const LightPulse& p) {
  if (p.channel == 255) {
    on_lh1_pulse(p);
    return;
  }
  Lh2Angle a;
  if (p.channel >= kLh2Channels || !angles_.on_sweep(p, a)) return;
  const int station = station_of_channel_[p.channel];
  if (station < 0 || ((lh1_slot_mask() >> station) & 1u)) {  // none, or a Lighthouse 1 station's mode
    ++counts_.unknown_channel;
    return;
  }
  const int sensor = mapped_sensor(p.sensor);
  if (sensor < 0) return;
  Reading& r = readings_[static_cast<std::size_t>(station)][static_cast<std::size_t>(sensor)][static_cast<std::size_t>(a.plane)];
  r = sweep_reading(a, clock_.unwrap(p.start_ticks));
}

void LightTracker::on_lh1_pulse(const LightPulse& p) {
  const std::size_t n = lh1_.on_pulse(p, lh1_events_);
  for (std::size_t i = 0; i < n; ++i) on_lh1_event(lh1_events_[i]);
}

void LightTracker::on_lh1_event(const Lh1Event& e) {
  if (e.kind == Lh1Event::Kind::flash) {
    const std::uint64_t now = clock_.unwrap(e.ticks);
    const auto slot = static_cast<std::size_t>(e.slot);
    auto& station = lh1_slot_station_[slot];
    const BaseStation& ootx = lh1_.ootx_station(e.slot);
    if (!lh1_slot_by_ootx_[slot] && ootx.has_calibration) {
      // The station of the configuration with this id; its OOTX calibration replaces the file's.
      for (std::size_t i = 0; i < stations_.size(); ++i)
        if (stations_[i].id == ootx.id) {
          if (station >= 0 && station != static_cast<int>(i)) clear_lh1_readings(station);
          station = static_cast<int>(i);
          lh1_slot_by_ootx_[slot] = true;
          solver_lh1_.set_calibration(station, ootx.calibration);
        }
    }
    // Until its OOTX has arrived (2.5 s or more), a slot is the configuration's
    // station of the matching mode: the master (B, or A alone) flashes first,
    // the slave (C) second (the captures' OOTX modes say the same).
    if (station < 0) station = lh1_station_of_slot_by_mode_[slot];
    if (e.cycle_start) solve(now, true);
    return;
  }
  if (e.kind != Lh1Event::Kind::sweep) return;
  const int station = lh1_slot_station_[static_cast<std::size_t>(e.slot)];
  if (station < 0) {
    ++counts_.lh1_unidentified;
    return;
  }
  const int sensor = mapped_sensor(e.sensor);
  if (sensor < 0) return;
  Reading& r = readings_[static_cast<std::size_t>(station)][static_cast<std::size_t>(sensor)][static_cast<std::size_t>(e.axis)];
  r.have = true;
  r.ticks = clock_.unwrap(e.ticks);
  r.plane = e.axis;
  r.angle = e.angle;
  r.ambiguous = false;
  r.other_angle = e.angle;
}

void LightTracker::clear_lh1_readings(int station) {
  for (auto& sensor : readings_[static_cast<std::size_t>(station)])
    for (Reading& r : sensor) r.have = false;
}

void LightTracker::on_sync(const LightSync& s) {
  if (s.channel >= kLh2Channels) return;
  const std::uint64_t now = clock_.unwrap(s.ticks);
  if (angles_.on_sync(s)) {
    const int station = station_of_channel_[s.channel];
    if (station >= 0) solver_.set_calibration(station, angles_.ootx_station(s.channel).calibration);
  }
  if (station_of_channel_[s.channel] >= 0) solve(now, false);
}

void LightTracker::solve(std::uint64_t now, bool lh1) {
  std::size_t n = 0;
  std::uint64_t newest = 0;
  for (std::size_t st = 0; st < readings_.size(); ++st) {
    // A station serving a Lighthouse 1 slot is only read by Lighthouse 1 solves, and the others only by Lighthouse 2 ones.
    if (((lh1_slot_mask() >> st) & 1u) != (lh1 ? 1u : 0u)) continue;
    // Lighthouse 1: a station sweeps each rotor every fourth cycle (two stations take turns).
    const auto window = static_cast<std::uint64_t>(
        lh1 ? settings_.window_turns * 4.0 * kLh1CycleTicks : settings_.window_turns * angles_.period_ticks(stations_[st].channel));
    for (int k = 0; k < sensor_count_; ++k)
      for (int plane = 0; plane < 2; ++plane) {
        const Reading& r = readings_[st][static_cast<std::size_t>(k)][static_cast<std::size_t>(plane)];
        if (!r.have || r.ticks + window < now || r.ticks > now + window || n >= batch_.size()) continue;
        // Lighthouse 1: less the receiver's angle bias found so far (below).
        const double bias = lh1 ? lh1_angle_bias_rad_ : 0.0;
        batch_[n++] = {static_cast<int>(st), k, plane, r.angle - bias, r.ambiguous, r.other_angle - bias};
        newest = std::max(newest, r.ticks);
      }
  }
  if (newest <= last_solve_ticks_ || static_cast<int>(n) < settings_.solver.min_measurements) return;
  last_solve_ticks_ = newest;
  ++counts_.solves;
  // Until a pose is confirmed (three stations agree, or confirm_s of solves
  // went by) every solve seeds afresh: two stations alone cannot show that one
  // of them moved, and a wrong first pose must not become the prior.
  const bool from_prior = have_pose_ && confirmed_;
  if (!from_prior) {
    // Seeds cost ~0.5 ms: while lost, at most one per seed_interval_s of device time.
    if (have_seed_time_ && now - last_seed_ticks_ < static_cast<std::uint64_t>(settings_.seed_interval_s * kTicksPerSecond) &&
        now >= last_seed_ticks_)
      return;
    have_seed_time_ = true;
    last_seed_ticks_ = now;
    ++counts_.seeds;
  }
  LightSolution sol;
  // A station found inconsistent stays out; every 200 solves it is given another chance.
  if (excluded_ != 0 && ++solves_since_exclusion_ >= 200) excluded_ = 0;
  LightPoseSolver& solver = lh1 ? solver_lh1_ : solver_;
  if (!solver.solve(batch_.data(), n, from_prior ? &last_.model_world : nullptr, sol, excluded_)) {
    ++counts_.solve_failures;
    // A failed solve from the last pose: seed afresh next time.
    have_pose_ = confirmed_ = false;
    return;
  }
  if (!have_pose_) first_seed_ticks_ = now;
  // A pose the device could not have reached since the last one (a bad fit of
  // few angles, a reflection the outlier test could not see) is dropped; after
  // several in a row the last pose is the suspect and the next solve seeds afresh.
  if (from_prior) {
    const double dt = std::max(1e-3, (now - last_light_ticks_) / kTicksPerSecond);
    const double moved = (sol.model_world.position - last_.model_world.position).norm();
    const double turned = sol.model_world.rotation.angularDistance(last_.model_world.rotation);
    // With the IMU filter running, the prediction knows the motion: a pose far from it is a bad fit.
    Pose predicted;
    const bool gated = settings_.fuse_imu && have_imu_ && filter_.current(predicted) && filter_.light_age_s() < 0.1 &&
                       (sol.model_world.position - predicted.position).norm() > settings_.filter_gate_m;
    if (gated || moved > settings_.max_speed_mps * dt + settings_.jump_margin_m ||
        turned > settings_.max_turn_radps * dt + 0.1) {
      ++counts_.jumps_rejected;
      if (++consecutive_jumps_ >= 8) {
        have_pose_ = confirmed_ = false;
        consecutive_jumps_ = 0;
      }
      return;
    }
  }
  consecutive_jumps_ = 0;
  if (sol.left_out_station >= 0) {
    excluded_ |= 1u << sol.left_out_station;
    solves_since_exclusion_ = 0;
    ++counts_.stations_left_out;
  }
  have_pose_ = true;
  last_ = sol;
  last_light_ticks_ = now;
  // The receiver's Lighthouse 1 angle bias (a flash-time reference off by a
  // fixed number of ticks) follows the fits' estimates, so later angles come
  // corrected: about 20 solves' time constant, bounded (5 mrad: 640 ticks).
  if (lh1 && sol.angle_bias_fitted)
    lh1_angle_bias_rad_ = std::clamp(lh1_angle_bias_rad_ + 0.05 * sol.angle_bias_rad, -5e-3, 5e-3);
  if (!confirmed_) {
    int stations = 0;
    for (int st = 0; st < kMaxStations; ++st) stations += (sol.station_mask >> st) & 1u;
    confirmed_ = stations >= 3 || (now - first_seed_ticks_) / kTicksPerSecond >= settings_.confirm_s;
    if (!confirmed_) return;
  }
  TrackedPose out;
  out.kind = TrackedPose::Kind::light;
  out.device_ticks = now;
  out.host_ns = host_ns_;
  out.model_world = sol.model_world;
  out.head_world = sol.model_world * head_model_;
  out.station_mask = sol.station_mask;
  out.rms_rad = sol.rms_rad;
  for (int st = 0; st < kMaxStations; ++st)
    out.station_mean_abs_rad[static_cast<std::size_t>(st)] = static_cast<float>(sol.station_mean_abs_rad[static_cast<std::size_t>(st)]);
  out.used = sol.used;
  out.rejected = sol.rejected;
  sink_.on_pose(out);
  if (settings_.fuse_imu && have_imu_) filter_.correct(sol.model_world, imu_time_s_);
}

void LightTracker::on_imu(const ImuSample& s) {
  if (!settings_.fuse_imu) return;
  have_imu_ = true;
  imu_time_s_ = s.time_s;
  Pose fused;
  if (!filter_.predict(s, fused)) return;
  ++counts_.fused;
  TrackedPose out;
  out.kind = TrackedPose::Kind::fused;
  out.device_ticks = s.ticks;
  out.host_ns = host_ns_;
  out.model_world = fused;
  out.head_world = fused * head_model_;
  out.station_mask = last_.station_mask;
  out.rms_rad = last_.rms_rad;
  out.used = last_.used;
  out.rejected = last_.rejected;
  out.light_age_s = filter_.light_age_s();
  sink_.on_pose(out);
}

}  // namespace deixis::devices
