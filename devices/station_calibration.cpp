#include "station_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <unistd.h>

#include <Eigen/Eigenvalues>

#include "capture_devices.hpp"
#include "gzip_file.hpp"
#include "io/file_io.hpp"
#include "libsurvive_log.hpp"
#include "light_tracker.hpp"
#include "lighthouse_model.hpp"

namespace deixis::devices {

namespace {

constexpr double kGravity = 9.80665;

Pose inverse(const Pose& p) {
  Pose out;
  out.rotation = p.rotation.conjugate().normalized();
  out.position = -(out.rotation * p.position);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The mean of unit quaternions (the principal eigenvector of sum q q^T).
Eigen::Quaterniond mean_rotation(const std::vector<Eigen::Quaterniond>& qs) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (const auto& q : qs) m += q.coeffs() * q.coeffs().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(m);
  const Eigen::Vector4d v = es.eigenvectors().col(3);
  Eigen::Quaterniond out;
  out.coeffs() = v;
  return out.normalized();
}

// The device's pose averaged over single-station solves, outliers removed.
struct Averaged {
  Pose pose;
  int kept = 0;
  double spread_m = 0.0, spread_rad = 0.0, mean_rms = 0.0;
};

Averaged robust_average(const std::vector<Pose>& station_model, const std::vector<double>& rms,
                        const StationCalibrationSettings& s) {
  // Station positions in the model frame: their depth is the noisy direction.
  std::vector<double> xs, ys, zs;
  for (const Pose& p : station_model) {
    xs.push_back(p.position.x());
    ys.push_back(p.position.y());
    zs.push_back(p.position.z());
  }
  const Eigen::Vector3d med(median(xs), median(ys), median(zs));
  // A reference orientation: the solve nearest the median position.
  std::size_t ref = 0;
  for (std::size_t i = 1; i < station_model.size(); ++i)
    if ((station_model[i].position - med).norm() < (station_model[ref].position - med).norm()) ref = i;
  const Eigen::Quaterniond q_ref = station_model[ref].rotation;
  std::vector<double> d_pos, d_rot;
  for (const Pose& p : station_model) {
    d_pos.push_back((p.position - med).norm());
    d_rot.push_back(p.rotation.angularDistance(q_ref));
  }
  const double limit_pos = std::max(s.outlier_floor_m, s.outlier_mads * 1.4826 * median(d_pos));
  const double limit_rot = std::max(s.outlier_floor_rad, s.outlier_mads * 1.4826 * median(d_rot));
  Averaged out;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Quaterniond> qs;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < station_model.size(); ++i) {
    if (d_pos[i] > limit_pos || d_rot[i] > limit_rot) continue;
    kept.push_back(i);
    sum += station_model[i].position;
    qs.push_back(station_model[i].rotation);
    out.mean_rms += rms[i];
  }
  out.kept = static_cast<int>(kept.size());
  if (kept.empty()) return out;
  out.pose.position = sum / static_cast<double>(kept.size());
  out.pose.rotation = mean_rotation(qs);
  out.mean_rms /= static_cast<double>(kept.size());
  for (std::size_t i : kept) {
    out.spread_m += (station_model[i].position - out.pose.position).squaredNorm();
    const double a = station_model[i].rotation.angularDistance(out.pose.rotation);
    out.spread_rad += a * a;
  }
  out.spread_m = std::sqrt(out.spread_m / static_cast<double>(kept.size()));
  out.spread_rad = std::sqrt(out.spread_rad / static_cast<double>(kept.size()));
  return out;
}

Pose axes_pose(const ViveConfig::Axes& a) { return a.present ? pose_from_axes(a.plus_x, a.plus_z, a.position) : Pose{}; }

}  // namespace

StationCalibrationRecorder::StationCalibrationRecorder(const ViveConfig& config, const StationCalibrationSettings& settings)
    : config_(config),
      settings_(settings),
      sensor_count_(static_cast<int>(std::min<std::size_t>(config.sensor_count(), kMaxSensors))),
      readings_(kLh2Channels) {
  raw_to_model_ = config.model_sensor_of_raw_channel(sensor_count_);
}

void StationCalibrationRecorder::begin_report(std::uint64_t host_ns) {
  host_ns_ = host_ns;
  if (!have_first_host_) {
    have_first_host_ = true;
    first_host_ns_ = host_ns;
  }
}

void StationCalibrationRecorder::on_imu(const ImuSample& s) {
  if (!s.accel_imu.allFinite() || !s.gyro_imu.allFinite()) return;
  imu_.push_back({host_ns_, s.accel_imu, s.gyro_imu});
}

void StationCalibrationRecorder::on_light(const LightPulse& p) {
  if (p.channel == 255) {  // Lighthouse 1: flashes and sweeps by cycle slot
    const std::size_t n = lh1_.on_pulse(p, lh1_events_);
    for (std::size_t i = 0; i < n; ++i) {
      const Lh1Event& e = lh1_events_[i];
      const auto slot = static_cast<std::size_t>(e.slot & 1);
      if (e.kind == Lh1Event::Kind::sweep) {
        const int raw = e.sensor;
        const int sensor = raw < static_cast<int>(raw_to_model_.size()) ? raw_to_model_[static_cast<std::size_t>(raw)] : -1;
        if (sensor < 0 || sensor >= sensor_count_) continue;
        lh1_slots_seen_ |= 1u << slot;
        Reading& r = lh1_readings_[slot][static_cast<std::size_t>(sensor)][static_cast<std::size_t>(e.axis)];
        r.have = true;
        r.ticks = clock_.unwrap(e.ticks);
        r.plane = e.axis;
        r.angle = r.other_angle = e.angle;
        r.ambiguous = false;
      } else if (e.kind == Lh1Event::Kind::flash && e.cycle_start) {
        // Each cycle: every slot's angles of its last sweeps of both rotors (a
        // station sweeps each rotor every fourth cycle with two stations).
        const std::uint64_t now = clock_.unwrap(e.ticks);
        const auto window = static_cast<std::uint64_t>(settings_.window_turns * 4.0 * kLh1CycleTicks);
        for (int st = 0; st < 2; ++st) {
          if (!((lh1_slots_seen_ >> st) & 1u)) continue;
          Batch b;
          b.lh1 = true;
          b.channel = st;
          b.host_ns = host_ns_;
          for (int k = 0; k < sensor_count_; ++k)
            for (int axis = 0; axis < 2; ++axis) {
              const Reading& r = lh1_readings_[static_cast<std::size_t>(st)][static_cast<std::size_t>(k)][static_cast<std::size_t>(axis)];
              if (!r.have || r.ticks + window < now || r.ticks > now + window) continue;
              b.m.push_back({st, k, axis, r.angle, false, r.angle});
            }
          if (static_cast<int>(b.m.size()) >= settings_.solver.min_measurements) batches_.push_back(std::move(b));
        }
      }
    }
    return;
  }
  if (p.channel >= kLh2Channels) return;
  Lh2Angle a;
  if (!angles_.on_sweep(p, a)) return;
  const int raw = p.sensor;
  const int sensor = raw < static_cast<int>(raw_to_model_.size()) ? raw_to_model_[static_cast<std::size_t>(raw)] : -1;
  if (sensor < 0 || sensor >= sensor_count_) return;
  channels_seen_ |= 1u << p.channel;
  Reading& r = readings_[p.channel][static_cast<std::size_t>(sensor)][static_cast<std::size_t>(a.plane)];
  r = sweep_reading(a, clock_.unwrap(p.start_ticks));
}

void StationCalibrationRecorder::on_sync(const LightSync& s) {
  if (s.channel >= kLh2Channels) return;
  const std::uint64_t now = clock_.unwrap(s.ticks);
  angles_.on_sync(s);
  if (!((channels_seen_ >> s.channel) & 1u)) return;
  const auto window = static_cast<std::uint64_t>(settings_.window_turns * angles_.period_ticks(s.channel));
  Batch b;
  b.channel = s.channel;
  b.host_ns = host_ns_;
  for (int k = 0; k < sensor_count_; ++k)
    for (int plane = 0; plane < 2; ++plane) {
      const Reading& r = readings_[s.channel][static_cast<std::size_t>(k)][static_cast<std::size_t>(plane)];
      if (!r.have || r.ticks + window < now || r.ticks > now + window) continue;
      b.m.push_back({s.channel, k, plane, r.angle, r.ambiguous, r.other_angle});
    }
  if (static_cast<int>(b.m.size()) >= settings_.solver.min_measurements) batches_.push_back(std::move(b));
}

std::uint32_t StationCalibrationRecorder::channels_with_ootx() const {
  std::uint32_t m = 0;
  for (int c = 0; c < kLh2Channels; ++c)
    if (angles_.ootx_station(c).has_calibration) m |= 1u << c;
  return m;
}

std::uint32_t StationCalibrationRecorder::lh1_slots_with_ootx() const {
  std::uint32_t m = 0;
  for (int s = 0; s < 2; ++s)
    if (lh1_.ootx_station(s).has_calibration) m |= 1u << s;
  return m;
}

double StationCalibrationRecorder::seconds() const {
  return have_first_host_ ? static_cast<double>(host_ns_ - first_host_ns_) * 1e-9 : 0.0;
}

StationCalibrationResult StationCalibrationRecorder::solve(const std::vector<BaseStation>& fallback) const {
  StationCalibrationResult res;
  StationCalibration& out = res.value;
  out.serial = config_.serial;
  out.model_number = config_.model_number;
  out.sensor_positions = config_.sensor_positions;
  auto fail = [&](CalibrationFailure f, const std::string& why) {
    res.failure = f;
    res.status = Status::error(why);
    return res;
  };
  if (imu_.empty()) return fail(CalibrationFailure::no_imu, config_.serial + ": no IMU samples (gravity defines up)");
  if (channels_seen_ == 0 && lh1_slots_seen_ == 0)
    return fail(CalibrationFailure::no_station, config_.serial + ": no base station's light seen");
  // Lighthouse 2 when the device saw any; else its Lighthouse 1 stations.
  const bool lh1 = channels_seen_ == 0;
  out.lighthouse1 = lh1;

  // Still blocks (host time), then the first run of them that lasts
  // still_seconds and starts once light has been seen.
  const std::uint64_t t0 = first_host_ns_;
  const auto block_ns = static_cast<std::uint64_t>(settings_.block_s * 1e9);
  std::uint64_t first_light = batches_.empty() ? ~0ull : batches_.front().host_ns;
  if (settings_.earliest_start_s > 0.0)
    first_light = std::max(first_light, t0 + static_cast<std::uint64_t>(settings_.earliest_start_s * 1e9));
  std::size_t i = 0;
  std::uint64_t run_start = 0, last_block = 0;
  bool in_run = false;
  bool found = false;
  std::uint64_t seg_begin = 0, seg_end = 0;
  const auto needed_ns = static_cast<std::uint64_t>(settings_.still_seconds * 1e9);
  while (i < imu_.size() && !found) {
    const std::uint64_t b0 = t0 + (imu_[i].host_ns - t0) / block_ns * block_ns;
    std::size_t j = i;
    Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
    while (j < imu_.size() && imu_[j].host_ns < b0 + block_ns) {
      ma += imu_[j].accel;
      mg += imu_[j].gyro;
      ++j;
    }
    const double n = static_cast<double>(j - i);
    ma /= n;
    mg /= n;
    bool still = n >= 5 && mg.norm() < settings_.max_gyro_radps &&
                 std::fabs(ma.norm() / kGravity - 1.0) < settings_.accel_tolerance && b0 >= first_light;
    for (std::size_t k = i; still && k < j; ++k)
      still = (imu_[k].gyro - mg).norm() < settings_.max_gyro_spread_radps &&
              (imu_[k].accel - ma).norm() < settings_.max_accel_spread_mps2;
    if (still) {
      // A block without IMU samples between two still ones breaks the run (motion could hide there).
      if (!in_run || b0 != last_block + block_ns) run_start = b0;
      in_run = true;
      last_block = b0;
      if (b0 + block_ns - run_start >= needed_ns) {
        found = true;
        seg_begin = run_start;
        seg_end = run_start + needed_ns;
      }
    } else {
      in_run = false;
    }
    i = j;
  }
  if (!found) {
    char b[200];
    std::snprintf(b, sizeof b, "%s: no still segment of %.2f s with light (the device must lie still)",
                  config_.serial.c_str(), settings_.still_seconds);
    return fail(CalibrationFailure::no_still_segment, b);
  }
  out.segment_start_s = static_cast<double>(seg_begin - t0) * 1e-9;
  out.segment_end_s = static_cast<double>(seg_end - t0) * 1e-9;

  // Up: the mean accelerometer of the segment, into the model frame.
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  int na = 0;
  for (const Imu& s : imu_)
    if (s.host_ns >= seg_begin && s.host_ns < seg_end) {
      accel += s.accel;
      ++na;
    }
  const Pose imu_model = axes_pose(config_.imu_axes);
  out.head_model = axes_pose(config_.head);
  out.up_model = (imu_model.rotation * (accel / std::max(1, na))).normalized();

  // Stations: Lighthouse 2, one per channel seen; Lighthouse 1, one per cycle
  // slot seen (its mode from its OOTX, else 1 for the first flash and 2 for
  // the second, the tracker's reading). Calibration from OOTX or the fallback.
  const int slots = lh1 ? 2 : kLh2Channels;
  const std::uint32_t seen_mask = lh1 ? lh1_slots_seen_ : channels_seen_;
  std::vector<BaseStation> solver_stations(static_cast<std::size_t>(slots));
  std::array<bool, kLh2Channels> from_ootx{};
  for (int c = 0; c < slots; ++c) {
    BaseStation& s = solver_stations[static_cast<std::size_t>(c)];
    const BaseStation& ootx = lh1 ? lh1_.ootx_station(c) : angles_.ootx_station(c);
    s.channel = lh1 ? (ootx.has_calibration ? ootx.channel : c + 1) : c;
    s.has_pose = true;  // the station's own frame: the solve gives the device in it
    const BaseStation* file = find_station(fallback, s.channel);
    if (file) {
      s.id = file->id;
      s.index = file->index;
    }
    if (ootx.has_calibration) {
      s.calibration = ootx.calibration;
      s.has_calibration = true;
      s.id = ootx.id;
      s.up_station = ootx.up_station;
      from_ootx[static_cast<std::size_t>(c)] = true;
    } else if (file && file->has_calibration) {
      s.calibration = file->calibration;
      s.has_calibration = true;
    }
  }
  const LighthouseModelKind kind = lh1 ? LighthouseModelKind::lh1 : LighthouseModelKind::lh2;
  LightSolverSettings ss = settings_.solver;
  ss.min_seed_stations = 1;
  LightPoseSolver solver(kind, solver_stations, config_.sensor_positions, config_.sensor_normals, ss);
  LightSolverSettings fs = ss;
  fs.max_iterations = 500;
  LightPoseSolver final_solver(kind, solver_stations, config_.sensor_positions, config_.sensor_normals, fs);

  std::vector<CalibratedStation> solved;
  for (int c = 0; c < slots; ++c) {
    if (!((seen_mask >> c) & 1u)) continue;
    const BaseStation& st = solver_stations[static_cast<std::size_t>(c)];
    const std::string label =
        lh1 ? "Lighthouse 1 slot " + std::to_string(c) + " (mode " + std::to_string(st.channel) + ")" : "channel " + std::to_string(c);
    if (!st.has_calibration) {
      out.notes.push_back(label + ": skipped, no calibration terms (its OOTX did not complete and the fallback file has none)");
      continue;
    }
    std::vector<Pose> station_model;
    std::vector<double> rms;
    bool have_prior = false;
    Pose prior;
    int solves = 0;
    // Every unambiguous angle of the segment per (sensor, plane), for the final fit.
    std::vector<std::vector<double>> per_angle(static_cast<std::size_t>(2 * sensor_count_));
    for (const Batch& b : batches_) {
      if (b.lh1 != lh1 || b.channel != c || b.host_ns < seg_begin || b.host_ns >= seg_end) continue;
      for (const LightMeasurement& m : b.m)
        if (!m.ambiguous) per_angle[static_cast<std::size_t>(2 * m.sensor + m.plane)].push_back(m.angle);
      LightSolution sol;
      ++solves;
      if (!solver.solve(b.m.data(), b.m.size(), have_prior ? &prior : nullptr, sol) &&
          !(have_prior && solver.solve(b.m.data(), b.m.size(), nullptr, sol)))
        continue;
      prior = sol.model_world;
      have_prior = true;
      station_model.push_back(inverse(sol.model_world));  // the station (its frame) in the model frame
      rms.push_back(sol.rms_rad);
    }
    if (static_cast<int>(station_model.size()) < settings_.min_solves) {
      out.notes.push_back(label + ": skipped, " + std::to_string(station_model.size()) +
                          " solves in the still segment (fewer than " + std::to_string(settings_.min_solves) + ")");
      continue;
    }
    const Averaged avg = robust_average(station_model, rms, settings_);
    if (avg.kept < settings_.min_solves) {
      out.notes.push_back(label + ": skipped, solves disagree (" + std::to_string(avg.kept) + " consistent)");
      continue;
    }
    // The device is still: one fit of the segment's median angle per (sensor,
    // plane) from the averaged pose. A single station's depth lies along a
    // flat valley of the cost, which short fits of noisy angles leave early.
    std::vector<LightMeasurement> medians;
    for (int k = 0; k < sensor_count_; ++k)
      for (int plane = 0; plane < 2; ++plane) {
        const auto& v = per_angle[static_cast<std::size_t>(2 * k + plane)];
        if (static_cast<int>(v.size()) < settings_.min_solves) continue;
        medians.push_back({c, k, plane, median(v), false, 0.0});
      }
    Pose station_model_final = avg.pose;
    LightSolution final_fit;
    const Pose start = inverse(avg.pose);
    if (final_solver.solve(medians.data(), medians.size(), &start, final_fit)) station_model_final = inverse(final_fit.model_world);
    CalibratedStation cs;
    cs.station = st;
    cs.calibration_from_ootx = from_ootx[static_cast<std::size_t>(c)];
    cs.solves = solves;
    cs.kept = avg.kept;
    cs.spread_m = avg.spread_m;
    cs.spread_rad = avg.spread_rad;
    cs.mean_rms_rad = avg.mean_rms;
    cs.station_model = station_model_final;
    cs.median_angles = medians;
    cs.final_rms_rad = final_fit.ok ? final_fit.rms_rad : 0.0;
    cs.final_angles = final_fit.ok ? final_fit.used : 0;
    solved.push_back(cs);
  }
  if (solved.empty()) {
    std::string why = config_.serial + ": no station could be solved in the still segment";
    for (const std::string& n : out.notes) why += "; " + n;
    return fail(CalibrationFailure::no_station, why);
  }

  // The world from the device: z up, y the forward axis on the floor, origin at the head frame.
  const Eigen::Vector3d z = out.up_model;
  const Eigen::Matrix3d r_head = out.head_model.rotation.toRotationMatrix();
  Eigen::Vector3d forward = -r_head.col(2);
  if (std::fabs(forward.dot(z)) > std::cos(30.0 * kPi / 180.0)) {
    forward = r_head.col(1);
    out.forward_from_y = true;
  }
  const Eigen::Vector3d y = (forward - forward.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d model_to_world;  // rows: the world axes in the model frame
  model_to_world.row(0) = x.transpose();
  model_to_world.row(1) = y.transpose();
  model_to_world.row(2) = z.transpose();
  out.world_model.rotation = Eigen::Quaterniond(model_to_world).normalized();
  out.world_model.position = -(out.world_model.rotation * out.head_model.position);
  out.head_world = out.world_model * out.head_model;
  int next_index = 0;
  for (CalibratedStation& cs : solved) {
    cs.station.station_world = out.world_model * cs.station_model;
    cs.station.has_pose = true;
    cs.station.index = next_index++;
  }
  out.stations = std::move(solved);
  return res;
}

std::vector<BaseStation> calibrated_stations(const StationCalibration& c) {
  std::vector<BaseStation> out;
  for (const CalibratedStation& s : c.stations) out.push_back(s.station);
  return out;
}

std::string stations_file_text(const std::vector<BaseStation>& stations, int generation) {
  std::string s = "\"lighthouse-gen\":\"" + std::to_string(generation == 1 ? 1 : 2) +
                  "\",\n\"written-by\":\"deixis devices calibrate\"\n";
  char b[512];
  for (const BaseStation& st : stations) {
    const Pose& p = st.station_world;
    std::snprintf(b, sizeof b,
                  "\"lighthouse%d\":{\n\"index\":\"%d\",\n\"id\":\"%u\",\n\"mode\":\"%d\",\n"
                  "\"pose\":[\"%.9f\",\"%.9f\",\"%.9f\",\"%.9f\",\"%.9f\",\"%.9f\",\"%.9f\"],\n",
                  st.index, st.index, static_cast<unsigned>(st.id), st.channel, p.position.x(), p.position.y(),
                  p.position.z(), p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z());
    s += b;
    const SweepCalibration& a = st.calibration[0];
    const SweepCalibration& c = st.calibration[1];
    std::snprintf(b, sizeof b,
                  "\"fcalphase\":[\"%.9g\",\"%.9g\"],\n\"fcaltilt\":[\"%.9g\",\"%.9g\"],\n"
                  "\"fcalcurve\":[\"%.9g\",\"%.9g\"],\n\"fcalgibpha\":[\"%.9g\",\"%.9g\"],\n"
                  "\"fcalgibmag\":[\"%.9g\",\"%.9g\"],\n\"fcalogeephase\":[\"%.9g\",\"%.9g\"],\n"
                  "\"fcalogeemag\":[\"%.9g\",\"%.9g\"],\n\"OOTXSet\":\"%d\",\n\"PositionSet\":\"%d\"\n}\n",
                  a.phase, c.phase, a.tilt, c.tilt, a.curve, c.curve, a.gibbous_phase, c.gibbous_phase,
                  a.gibbous_magnitude, c.gibbous_magnitude, a.ogee_phase, c.ogee_phase, a.ogee_magnitude,
                  c.ogee_magnitude, st.has_calibration ? 1 : 0, st.has_pose ? 1 : 0);
    s += b;
  }
  return s;
}

Status write_stations_file(const std::vector<BaseStation>& stations, const std::string& path, int generation) {
  return write_file_atomically(path, stations_file_text(stations, generation));
}

namespace {

// Runs one device of a capture through the driver into a recorder; false if it
// is not the device asked for (or has no light-sensor configuration).
bool record_device(CaptureDevices& capture, std::size_t index, const std::string& serial,
                   const StationCalibrationSettings& settings, std::vector<BaseStation>& fallback,
                   StationCalibrationResult& out, std::vector<std::string>& seen) {
  HidDevice& replay = capture.device(index);
  ViveDriver driver(replay);
  driver.initialise();
  capture.on_host_feature(index, [&driver](ByteView sent) { driver.on_host_feature(sent); });
  if (!driver.config() || driver.config()->sensor_count() == 0) return false;
  seen.push_back(driver.config()->serial);
  if (!serial.empty() && driver.config()->serial != serial) return false;
  StationCalibrationRecorder rec(*driver.config(), settings);
  HidReport r;
  while (replay.read_input(r, 0) == HidStatus::ok) {
    rec.begin_report(r.time_ns);
    driver.handle_input(r, rec);
  }
  if (serial.empty() && rec.channels_seen() == 0 && rec.lh1_slots_seen() == 0) return false;  // no light: the next device
  out = rec.solve(fallback);
  return true;
}

}  // namespace

StationCalibrationResult calibrate_from_capture(const std::string& capture_path, const std::string& serial,
                                                const std::string& fallback_path,
                                                const StationCalibrationSettings& settings) {
  StationCalibrationResult out;
  std::vector<BaseStation> fallback;
  const std::string json_path = fallback_path.empty() ? capture_path + ".json" : fallback_path;
  if (!fallback_path.empty() || ::access(json_path.c_str(), F_OK) == 0) {
    auto f = load_libsurvive_config(json_path);
    if (!f) {
      out.status = f.status;
      return out;
    }
    fallback = f.value;
  }
  std::vector<std::string> seen;
  GunzipResult head = read_head_maybe_gzip(capture_path, 4096);
  if (!head.error.empty()) {
    out.status = Status::error(head.error);
    return out;
  }
  bool done = false;
  if (looks_like_libsurvive_log(std::string(head.data.begin(), head.data.end()))) {
    out.status = Status::error(capture_path + ": a libsurvive event log carries no IMU samples (gravity defines up); "
                               "calibrate from the USB capture or a raw recording");
    out.failure = CalibrationFailure::no_imu;
    return out;
  }
  Result<std::unique_ptr<CaptureDevices>> capture = CaptureDevices::open(capture_path);
  if (!capture) {
    out.status = capture.status;
    return out;
  }
  for (std::size_t i = 0; i < capture.value->size() && !done; ++i)
    done = record_device(*capture.value, i, serial, settings, fallback, out, seen);
  if (!done) {
    std::string why = capture_path + ": ";
    if (serial.empty()) {
      why += "no device with a light-sensor configuration and base stations' light";
    } else {
      why += "no device with serial '" + serial + "'";
      if (!seen.empty()) {
        why += " (devices:";
        for (const std::string& s : seen) why += " " + s;
        why += ")";
      }
    }
    out.status = Status::error(why);
    out.failure = CalibrationFailure::device_not_found;
  }
  return out;
}

}  // namespace deixis::devices
