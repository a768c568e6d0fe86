// The Lighthouse measurement model: which sweep angle a base station measures
// for a point, under the station's factory calibration (base_station.hpp).
// Templated on the scalar so the solver differentiates it exactly with
// Eigen's forward-mode AutoDiffScalar (fixed-size: no allocation).
//
// Frame of the point: the station frame of base_station.hpp (the station
// looks along -z, y up). Angles in radians.
//
// Lighthouse 2 (one rotor, two laser planes tilted by +-30 deg plus `tilt`):
// with depth Z = -z, the rotor azimuth of the point is B = atan2(Z, x); an
// ideal plane of tilt t reaches it when the rotor stands at
// B - asin(tan t * y / hypot(x, Z)). The curve term bends the plane, scaled
// by a fixed polynomial of the elevation (the coefficients of the model
// libsurvive fitted to Valve's calibration; these are model constants, not
// data) and modulated by the ogee term; the gibbous term adds a once-per-turn
// error; phase shifts the whole. The measured angle is the rotor phase at the
// hit minus 120 deg (plane 0) or 240 deg (plane 1) (lh2_angles.hpp), which is
// what this returns minus nothing more: both are zero for the point straight
// in front on an ideal station.
//
// Lighthouse 1 (two rotors, 60 Hz): the horizontal rotor measures
// atan2(x, Z) and the vertical one atan2(y, Z), each corrected by its phase,
// tilt (stored as a tangent), curve and gibbous terms.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "base_station.hpp"

namespace deixis::devices {

namespace model_detail {
inline double value_of(double x) { return x; }
template <typename T>
double value_of(const T& x) {
  return x.value();
}
// atan2 with its derivative carried along for a forward-mode scalar (Eigen's
// own AutoDiff atan2 returns a dynamic-size derivative, which allocates).
inline double atan2_of(double y, double x) { return std::atan2(y, x); }
template <typename T>
T atan2_of(const T& y, const T& x) {
  T out;
  out.value() = std::atan2(y.value(), x.value());
  const double r2 = x.value() * x.value() + y.value() * y.value();
  out.derivatives() = (x.value() * y.derivatives() - y.value() * x.derivatives()) / r2;
  return out;
}
template <typename T>
T clamp_unit(const T& x) {
  if (value_of(x) > 1.0) return T(1.0);
  if (value_of(x) < -1.0) return T(-1.0);
  return x;
}
// Elevation polynomial of the curve term and its derivative (Horner).
template <typename T>
void curve_polynomial(const T& e, T& value, T& slope) {
  constexpr double c[4] = {-8.0108022e-06, 0.0028679863, 5.3685255e-06, 0.0076069798};  // e^5 .. e^2
  value = T(c[0]);
  slope = T(0.0);
  for (int i = 1; i < 6; ++i) {
    slope = slope * e + value;
    value = value * e + T(i < 4 ? c[i] : 0.0);
  }
}
}  // namespace model_detail

inline constexpr double kPi = 3.14159265358979323846;

/// Lighthouse 2 angle of plane `plane` (0 or 1) for `p_station`.
template <typename T>
T lh2_angle(const SweepCalibration& cal, int plane, const Eigen::Matrix<T, 3, 1>& p_station) {
  using std::asin;
  using std::cos;
  using std::sin;
  using std::sqrt;
  using std::tan;
  using model_detail::atan2_of;
  using model_detail::clamp_unit;
  const T x = p_station.x(), y = p_station.y(), depth = -p_station.z();
  const T azimuth = atan2_of(depth, x);
  const double plane_tilt = cal.tilt + (plane == 0 ? kPi / 6.0 : -kPi / 6.0);
  const double tan_t = std::tan(plane_tilt), sin_t = std::sin(plane_tilt), cos_t = std::cos(plane_tilt);
  const T r_xz = sqrt(x * x + depth * depth);
  const T ideal = tan_t * y / r_xz;  // sin of the rotor lag behind the azimuth, ideal plane
  const T ogee = cal.ogee_magnitude * sin(azimuth - asin(clamp_unit(ideal)) + cal.ogee_phase);
  const T r = sqrt(x * x + y * y + depth * depth);
  const T elevation = asin(clamp_unit(T(y / r / cos_t)));
  T poly, slope;
  model_detail::curve_polynomial(elevation, poly, slope);
  const T bend = T(cal.curve) + ogee;
  const T lag = asin(clamp_unit(T(ideal + poly * bend / (cos_t - slope * bend * sin_t))));
  return azimuth - lag + cal.gibbous_magnitude * sin(azimuth - lag + cal.gibbous_phase) - cal.phase - kPi / 2.0;
}

/// Lighthouse 1 angle of rotor `axis` (0: the x sweep, 1: the y sweep) for `p_station`.
template <typename T>
T lh1_angle(const SweepCalibration& cal, int axis, const Eigen::Matrix<T, 3, 1>& p_station) {
  using std::asin;
  using std::cos;
  using std::sqrt;
  using model_detail::atan2_of;
  using model_detail::clamp_unit;
  const T x = p_station.x(), y = p_station.y(), depth = -p_station.z();
  const T along = axis == 0 ? x : y, across = axis == 0 ? y : x;
  // The x rotor turns the other way round from the y rotor.
  const T ideal = axis == 0 ? T(-atan2_of(along, depth)) : atan2_of(along, depth);
  // tilt (a tangent) leans the plane: the hit moves with the other coordinate;
  // curve bends it with the square of the other angle; gibbous: once per turn.
  const T leaned = ideal - cal.phase - asin(clamp_unit(T(cal.tilt * across / sqrt(along * along + depth * depth))));
  const T other = atan2_of(across, depth);
  return leaned - cal.gibbous_magnitude * cos(cal.gibbous_phase + kPi / 2.0 + leaned) + cal.curve * other * other;
}

}  // namespace deixis::devices
