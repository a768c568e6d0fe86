#include "light_solver.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <unsupported/Eigen/AutoDiff>

#include "lighthouse_model.hpp"

namespace deixis::devices {

namespace {

using Jet = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;

// Into [-pi, pi] in constant time (a loop would spin for ages on a huge finite angle).
double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

template <typename T>
T model_angle(LighthouseModelKind kind, const SweepCalibration& cal, int plane, const Eigen::Matrix<T, 3, 1>& p) {
  return kind == LighthouseModelKind::lh2 ? lh2_angle<T>(cal, plane, p) : lh1_angle<T>(cal, plane, p);
}

// Orientations spread evenly over SO(3) (a super-Fibonacci spiral): the seed's candidates.
std::vector<Eigen::Quaterniond> spread_orientations(int n) {
  std::vector<Eigen::Quaterniond> out;
  out.reserve(static_cast<std::size_t>(n));
  const double phi = std::sqrt(2.0), psi = 1.533751168755204288118041;
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5;
    const double r = std::sqrt(s / n), big_r = std::sqrt(1.0 - s / n);
    const double alpha = 2.0 * kPi * s / phi, beta = 2.0 * kPi * s / psi;
    out.emplace_back(big_r * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha), big_r * std::sin(beta));
  }
  return out;
}

Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

}  // namespace

LightPoseSolver::LightPoseSolver(LighthouseModelKind kind, const std::vector<BaseStation>& stations,
                                 const std::vector<Eigen::Vector3d>& sensor_positions_model,
                                 const std::vector<Eigen::Vector3d>& sensor_normals_model,
                                 const LightSolverSettings& settings)
    : kind_(kind), settings_(settings), candidates_(spread_orientations(720)) {
  station_count_ = static_cast<int>(std::min<std::size_t>(stations.size(), kMaxStations));
  for (int i = 0; i < station_count_; ++i) {
    Station& s = stations_[static_cast<std::size_t>(i)];
    s.info = stations[static_cast<std::size_t>(i)];
    s.usable = s.info.has_pose && s.info.has_calibration;
    const Eigen::Matrix3d r = s.info.station_world.rotation.normalized().toRotationMatrix();
    s.world_to_station_r = r.transpose();
    s.world_to_station_t = -(r.transpose() * s.info.station_world.position);
    s.origin_world = s.info.station_world.position;
  }
  sensor_count_ = static_cast<int>(std::min<std::size_t>(sensor_positions_model.size(), kMaxSensors));
  for (int k = 0; k < sensor_count_; ++k) {
    points_[static_cast<std::size_t>(k)] = sensor_positions_model[static_cast<std::size_t>(k)];
    normals_[static_cast<std::size_t>(k)] =
        k < static_cast<int>(sensor_normals_model.size()) ? sensor_normals_model[static_cast<std::size_t>(k)]
                                                          : Eigen::Vector3d::Zero();
  }
}

void LightPoseSolver::set_calibration(int station, const std::array<SweepCalibration, 2>& calibration) {
  if (station < 0 || station >= station_count_) return;
  Station& s = stations_[static_cast<std::size_t>(station)];
  s.info.calibration = calibration;
  s.info.has_calibration = true;
  s.usable = s.info.has_pose;
}

double LightPoseSolver::predict(int station, int plane, const Eigen::Vector3d& point_world) const {
  const Station& s = stations_[static_cast<std::size_t>(station)];
  const Eigen::Vector3d p = s.world_to_station_r * point_world + s.world_to_station_t;
  return model_angle<double>(kind_, s.info.calibration[static_cast<std::size_t>(plane)], plane, p);
}

bool LightPoseSolver::ray_from_angles(int station, double a0, double a1, Eigen::Vector3d& direction) const {
  const Station& s = stations_[static_cast<std::size_t>(station)];
  // Newton on (x, y) of the point at unit depth in front of the station.
  Eigen::Vector2d xy(0.0, 0.0);
  auto angles = [&](const Eigen::Vector2d& v) {
    const Eigen::Vector3d p(v.x(), v.y(), -1.0);
    return Eigen::Vector2d(model_angle<double>(kind_, s.info.calibration[0], 0, p),
                           model_angle<double>(kind_, s.info.calibration[1], 1, p));
  };
  const Eigen::Vector2d target(a0, a1);
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d f = angles(xy);
    const Eigen::Vector2d e(wrap(f.x() - target.x()), wrap(f.y() - target.y()));
    if (e.norm() < 1e-10) break;
    Eigen::Matrix2d j;
    const double h = 1e-6;
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d d = xy;
      d[c] += h;
      const Eigen::Vector2d fd = angles(d);
      j(0, c) = wrap(fd.x() - f.x()) / h;
      j(1, c) = wrap(fd.y() - f.y()) / h;
    }
    if (std::fabs(j.determinant()) < 1e-12) return false;
    Eigen::Vector2d step = j.inverse() * e;
    if (step.norm() > 0.5) step *= 0.5 / step.norm();
    xy -= step;
    if (!xy.allFinite() || xy.norm() > 10.0) return false;
  }
  const Eigen::Vector2d f = angles(xy);
  if (std::fabs(wrap(f.x() - a0)) > 1e-6 || std::fabs(wrap(f.y() - a1)) > 1e-6) return false;
  direction = Eigen::Vector3d(xy.x(), xy.y(), -1.0).normalized();
  return true;
}

bool LightPoseSolver::visible(const LightMeasurement& m, const Pose& pose) const {
  const Station& s = stations_[static_cast<std::size_t>(m.station)];
  const Eigen::Vector3d x = pose.apply(points_[static_cast<std::size_t>(m.sensor)]);
  const Eigen::Vector3d n = pose.rotation * normals_[static_cast<std::size_t>(m.sensor)];
  const Eigen::Vector3d to_station = (s.origin_world - x).normalized();
  return n.dot(to_station) > settings_.visibility_cos;
}

double LightPoseSolver::residual(const Active& a, const LightMeasurement& m, const Pose& pose) const {
  return wrap(predict(m.station, a.plane, pose.apply(points_[static_cast<std::size_t>(m.sensor)])) + bias_ - a.angle);
}

double LightPoseSolver::cost(const Pose& pose, double robust) const {
  double c = 0.0;
  for (int i = 0; i < active_count_; ++i) {
    const Active& a = active_[static_cast<std::size_t>(i)];
    const double r = residual(a, m_[a.index], pose);
    // Cauchy loss when robust > 0: gross errors weigh in only logarithmically.
    c += robust > 0.0 ? robust * robust * std::log1p(r * r / (robust * robust)) : r * r;
  }
  // The bias's prior: worth one angle of residual equal to it.
  return fit_bias_ ? c + bias_ * bias_ : c;
}

template <int N>
double LightPoseSolver::refine_n(Pose& pose, int& iterations, double robust) {
  double current = cost(pose, robust);
  double lambda = 1e-3;
  for (int it = 0; it < settings_.max_iterations; ++it) {
    ++iterations;
    Eigen::Matrix<double, N, N> h = Eigen::Matrix<double, N, N>::Zero();
    Eigen::Matrix<double, N, 1> g = Eigen::Matrix<double, N, 1>::Zero();
    const Eigen::Matrix3d r_model = pose.rotation.toRotationMatrix();
    for (int i = 0; i < active_count_; ++i) {
      const Active& a = active_[static_cast<std::size_t>(i)];
      const LightMeasurement& m = m_[a.index];
      const Station& s = stations_[static_cast<std::size_t>(m.station)];
      // World point as a function of the update (d_theta, d_t) at zero: q + d_theta x q + t + d_t.
      const Eigen::Vector3d q = r_model * points_[static_cast<std::size_t>(m.sensor)];
      Eigen::Matrix<Jet, 3, 1> pw;
      for (int c = 0; c < 3; ++c) {
        pw[c].value() = q[c] + pose.position[c];
        pw[c].derivatives().setZero();
        pw[c].derivatives()[3 + c] = 1.0;
      }
      pw[0].derivatives()[1] = q.z();
      pw[0].derivatives()[2] = -q.y();
      pw[1].derivatives()[0] = -q.z();
      pw[1].derivatives()[2] = q.x();
      pw[2].derivatives()[0] = q.y();
      pw[2].derivatives()[1] = -q.x();
      Eigen::Matrix<Jet, 3, 1> ps;
      for (int row = 0; row < 3; ++row)
        ps[row] = s.world_to_station_r(row, 0) * pw[0] + s.world_to_station_r(row, 1) * pw[1] +
                  s.world_to_station_r(row, 2) * pw[2] + s.world_to_station_t[row];
      const Jet predicted = model_angle<Jet>(kind_, s.info.calibration[static_cast<std::size_t>(a.plane)], a.plane, ps);
      const double r = wrap(predicted.value() + bias_ - a.angle);
      Eigen::Matrix<double, N, 1> j;
      j.template head<6>() = predicted.derivatives();
      if constexpr (N == 7) j[6] = 1.0;  // d residual / d bias
      // Iteratively reweighted: the Cauchy weight of this residual.
      const double w = robust > 0.0 ? 1.0 / (1.0 + r * r / (robust * robust)) : 1.0;
      h.template selfadjointView<Eigen::Lower>().rankUpdate(j, w);
      g += w * r * j;
    }
    if constexpr (N == 7) {
      h(6, 6) += 1.0;  // the prior (cost())
      g[6] += bias_;
    }
    h = h.template selfadjointView<Eigen::Lower>();
    bool improved = false;
    while (lambda < 1e10) {
      Eigen::Matrix<double, N, N> a = h;
      for (int d = 0; d < N; ++d) a(d, d) += lambda * (h(d, d) + 1e-9);
      const Eigen::Matrix<double, N, 1> step = -a.ldlt().solve(g);
      if (!step.allFinite()) return current;
      Pose next;
      next.rotation = (exp_rotation(step.template head<3>()) * pose.rotation).normalized();
      next.position = pose.position + step.template segment<3>(3);
      const double bias_before = bias_;
      if constexpr (N == 7) bias_ += step[6];
      const double c = cost(next, robust);
      if (c >= current) bias_ = bias_before;
      if (c < current) {
        const double gain = current - c;
        pose = next;
        current = c;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain < 1e-14 + 1e-10 * current || step.norm() < 1e-10) return current;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
  }
  return current;
}

bool LightPoseSolver::seed(std::size_t n, Pose& out) {
  const LightMeasurement* m = m_;
  // Rays from the last reading of both planes of each (station, sensor).
  struct Ray {
    int sensor;
    int station;
    Eigen::Vector3d origin, direction;
  };
  std::array<Ray, kMaxMeasurements / 2> rays;
  int ray_count = 0;
  for (std::size_t ci = 0; ci < n && ray_count < static_cast<int>(rays.size()); ++ci) {
    const auto i = static_cast<std::size_t>(chosen_[ci]);
    if (m[i].plane != 0) continue;
    for (std::size_t cj = 0; cj < n; ++cj) {
      const auto j = static_cast<std::size_t>(chosen_[cj]);
      if (m[j].plane != 1 || m[j].station != m[i].station || m[j].sensor != m[i].sensor) continue;
      const Station& s = stations_[static_cast<std::size_t>(m[i].station)];
      Eigen::Vector3d d;
      if (!ray_from_angles(m[i].station, m[i].angle, m[j].angle, d)) break;
      const Eigen::Matrix3d r = s.world_to_station_r.transpose();
      rays[static_cast<std::size_t>(ray_count++)] = {m[i].sensor, m[i].station, s.origin_world, r * d};
      break;
    }
  }
  if (ray_count < 4) return false;
  std::uint32_t seen = 0;
  int seen_count = 0;
  for (int i = 0; i < ray_count; ++i) {
    const std::uint32_t bit = 1u << rays[static_cast<std::size_t>(i)].station;
    if (!(seen & bit)) ++seen_count;
    seen |= bit;
  }
  if (seen_count < settings_.min_seed_stations) return false;

  // Best orientations, each with its position in closed form (least squares
  // distance of the sensors to their rays).
  struct Scored {
    double cost = 1e300;
    Pose pose;
  };
  std::array<Scored, 3> best{};
  for (const Eigen::Quaterniond& q : candidates_) {
    const Eigen::Matrix3d r = q.toRotationMatrix();
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int i = 0; i < ray_count; ++i) {
      const Ray& ray = rays[static_cast<std::size_t>(i)];
      const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - ray.direction * ray.direction.transpose();
      a += p;
      b += p * (ray.origin - r * points_[static_cast<std::size_t>(ray.sensor)]);
    }
    const Eigen::Vector3d t = a.ldlt().solve(b);
    if (!t.allFinite()) continue;
    double c = 0.0;
    for (int i = 0; i < ray_count; ++i) {
      const Ray& ray = rays[static_cast<std::size_t>(i)];
      const Eigen::Vector3d x = r * points_[static_cast<std::size_t>(ray.sensor)] + t;
      const Eigen::Vector3d v = x - ray.origin;
      const double along = v.dot(ray.direction);
      if (along <= 0.05) {
        c += 1.0;
        continue;
      }
      c += (v - along * ray.direction).squaredNorm() / (along * along);
      const Eigen::Vector3d n = r * normals_[static_cast<std::size_t>(ray.sensor)];
      if (n.dot(-v) / v.norm() <= settings_.visibility_cos) c += 0.01;
    }
    for (std::size_t k = 0; k < best.size(); ++k) {
      if (c < best[k].cost) {
        for (std::size_t j = best.size() - 1; j > k; --j) best[j] = best[j - 1];
        best[k].cost = c;
        best[k].pose.rotation = q;
        best[k].pose.position = t;
        break;
      }
    }
  }
  // Refine each against the rays' angles and keep the best.
  double best_cost = 1e300;
  for (const Scored& s : best) {
    if (s.cost >= 1e300) continue;
    Pose p = s.pose;
    active_count_ = 0;
    for (std::size_t c = 0; c < n; ++c) {
      const auto i = static_cast<std::size_t>(chosen_[c]);
      active_[static_cast<std::size_t>(active_count_++)] = {static_cast<int>(i), m[i].plane, m[i].angle};
    }
    int iterations = 0;
    const double c = refine(p, iterations, settings_.robust_scale_rad);
    if (c < best_cost) {
      best_cost = c;
      out = p;
    }
  }
  return best_cost < 1e300;
}

bool LightPoseSolver::solve(const LightMeasurement* m, std::size_t count, const Pose* prior, LightSolution& out,
                            std::uint32_t exclude_stations) {
  out = LightSolution{};
  m_ = m;
  count = std::min<std::size_t>(count, kMaxMeasurements);
  for (std::size_t i = 0; i < count; ++i) {
    const LightMeasurement& x = m[i];
    // Invalid entries are a caller's bug or hostile input: refuse the batch rather than guess.
    if (x.station < 0 || x.station >= station_count_ || x.sensor < 0 || x.sensor >= sensor_count_ ||
        (x.plane != 0 && x.plane != 1) || !(std::fabs(x.angle) <= 2.0 * kPi) || !(std::fabs(x.other_angle) <= 2.0 * kPi) ||
        !stations_[static_cast<std::size_t>(x.station)].usable)
      return false;
  }
  if (static_cast<int>(count) < settings_.min_measurements) return false;
  const Pose* start = prior && prior->rotation.coeffs().allFinite() && prior->position.allFinite() ? prior : nullptr;

  std::uint32_t present = 0;
  for (std::size_t i = 0; i < count; ++i) present |= 1u << m[i].station;
  present &= ~exclude_stations;
  int stations = 0;
  for (int s = 0; s < station_count_; ++s) stations += (present >> s) & 1u;
  const bool all_ok = attempt(count, start, present, out) && !out.inconsistent_station;
  // From a prior, a good fit of all stations stands. A seed can settle on a
  // compromise that fits a moved station half-way, so there the fits without
  // each station are tried too, and one wins only by a clear margin.
  if (all_ok && (start || stations < 3)) return true;
  if (stations < 3) return out.ok = false;
  // A station whose angles disagree with the others (moved since its pose was
  // measured, or a misassigned channel): leave each one out in turn and keep
  // the best consistent fit of the rest.
  LightSolution best;
  if (all_ok) best = out;
  for (int s = 0; s < station_count_; ++s) {
    if (!((present >> s) & 1u)) continue;
    LightSolution trial;
    const double margin = all_ok && best.left_out_station < 0 ? settings_.leave_out_gain : 1.0;
    if (attempt(count, start, present & ~(1u << s), trial) && !trial.inconsistent_station &&
        (!best.ok || trial.rms_rad < margin * best.rms_rad)) {
      best = trial;
      best.left_out_station = s;
    }
  }
  out = best;
  return out.ok;
}

bool LightPoseSolver::attempt(std::size_t count, const Pose* prior, std::uint32_t stations, LightSolution& out) {
  out = LightSolution{};
  const LightMeasurement* m = m_;
  // Measurements of the chosen stations, in a compact list the seed and the rounds use.
  std::size_t n = 0;
  for (std::size_t i = 0; i < count; ++i)
    if ((stations >> m[i].station) & 1u) chosen_[n++] = static_cast<int>(i);
  if (static_cast<int>(n) < settings_.min_measurements) return false;

  // The seed fits the pose alone; the common angle bias (Lighthouse 1) is
  // fitted only where two stations can tell it from the pose.
  bias_ = 0.0;
  fit_bias_ = false;
  Pose pose;
  if (prior) {
    pose = *prior;
    pose.rotation.normalize();
  } else if (!seed(n, pose)) {
    return false;
  }
  if (kind_ == LighthouseModelKind::lh1 && settings_.fit_lh1_angle_bias) {
    std::uint32_t seen = 0;
    for (std::size_t c = 0; c < n; ++c) seen |= 1u << m[chosen_[c]].station;
    fit_bias_ = (seen & (seen - 1)) != 0;  // two or more stations
  }

  int iterations = 0;
  for (int round = 0; round < 4; ++round) {
    // Active set: visible sensors, the better plane reading for ambiguous ones, no outliers.
    active_count_ = 0;
    for (std::size_t c = 0; c < n; ++c) {
      const auto i = static_cast<std::size_t>(chosen_[c]);
      const LightMeasurement& x = m[i];
      if (!visible(x, pose)) continue;
      Active a{static_cast<int>(i), x.plane, x.angle};
      if (x.ambiguous) {
        const Active b{static_cast<int>(i), 1 - x.plane, x.other_angle};
        if (std::fabs(residual(b, x, pose)) < std::fabs(residual(a, x, pose))) a = b;
      }
      scratch_[static_cast<std::size_t>(active_count_)] = std::fabs(residual(a, x, pose));
      active_[static_cast<std::size_t>(active_count_++)] = a;
    }
    if (round > 0 && active_count_ > 0) {
      std::array<double, kMaxMeasurements> sorted = scratch_;
      auto* begin = sorted.data();
      std::nth_element(begin, begin + active_count_ / 2, begin + active_count_);
      const double limit = std::max(settings_.outlier_floor_rad,
                                    settings_.outlier_mads * 1.4826 * sorted[static_cast<std::size_t>(active_count_ / 2)]);
      int kept = 0;
      for (int i = 0; i < active_count_; ++i)
        if (scratch_[static_cast<std::size_t>(i)] <= limit)
          active_[static_cast<std::size_t>(kept++)] = active_[static_cast<std::size_t>(i)];
      const bool changed = kept != active_count_;
      active_count_ = kept;
      if (!changed) break;  // nothing rejected: the last fit stands
    }
    if (active_count_ < settings_.min_measurements) return false;
    // The first fit is robust (reflections must not pull it before they can be told apart); later ones are plain
    // least squares on what survived.
    refine(pose, iterations, round == 0 ? settings_.robust_scale_rad : 0.0);
  }

  out.model_world = pose;
  out.iterations = iterations;
  out.used = active_count_;
  out.rejected = static_cast<int>(count) - active_count_;
  double sum = 0.0;
  for (int i = 0; i < active_count_; ++i) {
    const Active& a = active_[static_cast<std::size_t>(i)];
    const double r = residual(a, m[a.index], pose);
    sum += r * r;
    const auto st = static_cast<std::size_t>(m[a.index].station);
    out.station_mean_abs_rad[st] += std::fabs(r);
    ++out.station_used[st];
    out.station_mask |= 1u << st;
  }
  double total_abs = 0.0;
  for (int s = 0; s < kMaxStations; ++s) {
    const auto k = static_cast<std::size_t>(s);
    total_abs += out.station_mean_abs_rad[k];
    if (out.station_used[k] > 0) out.station_mean_abs_rad[k] /= out.station_used[k];
  }
  // A station is inconsistent when most of its angles were rejected, or its
  // mean residual is far above the rest's.
  std::array<int, kMaxStations> offered{};
  for (std::size_t c = 0; c < n; ++c) ++offered[static_cast<std::size_t>(m[chosen_[c]].station)];
  for (int s = 0; s < kMaxStations; ++s) {
    const auto k = static_cast<std::size_t>(s);
    if (offered[k] >= 6 && 2 * out.station_used[k] < offered[k]) out.inconsistent_station = true;
  }
  for (int s = 0; s < kMaxStations; ++s) {
    const auto k = static_cast<std::size_t>(s);
    const int others = active_count_ - out.station_used[k];
    if (out.station_used[k] == 0 || others < settings_.min_measurements) continue;
    const double rest = (total_abs - out.station_mean_abs_rad[k] * out.station_used[k]) / others;
    if (out.station_mean_abs_rad[k] > settings_.station_outlier_floor_rad &&
        out.station_mean_abs_rad[k] > settings_.station_outlier_ratio * rest)
      out.inconsistent_station = true;
  }
  out.angle_bias_fitted = fit_bias_;
  out.angle_bias_rad = bias_;
  out.rms_rad = std::sqrt(sum / std::max(1, active_count_));
  out.ok = out.rms_rad <= settings_.max_rms_rad && pose.position.allFinite() && pose.rotation.coeffs().allFinite();
  return out.ok;
}

}  // namespace deixis::devices
