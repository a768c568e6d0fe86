#pragma once
// The newest sweep angle of one sensor from one base station's plane, as the
// pose solver and the calibration recorder keep it between solves.
#include <cstdint>

#include "lh2_angles.hpp"
#include "lighthouse_model.hpp"

namespace deixis::devices {

/// Angles in radians in the station's frame (lighthouse_model.hpp), ticks on
/// the device's unwrapped clock (tick_clock.hpp).
struct SweepReading {
  bool have = false;
  std::uint64_t ticks = 0;
  double angle = 0.0;
  /// Lighthouse 2: the angle had the hit been on the other plane (used when
  /// `ambiguous`); Lighthouse 1: the angle itself.
  double other_angle = 0.0;
  bool ambiguous = false;
  int plane = 0;
};

/// A Lighthouse 2 hit as a reading at `ticks`.
inline SweepReading sweep_reading(const Lh2Angle& a, std::uint64_t ticks) noexcept {
  SweepReading r;
  r.have = true;
  r.ticks = ticks;
  r.plane = a.plane;
  r.angle = a.angle;
  r.ambiguous = a.ambiguous;
  r.other_angle = a.phase - (a.plane == 0 ? 4.0 : 2.0) * kPi / 3.0;
  return r;
}

}  // namespace deixis::devices
