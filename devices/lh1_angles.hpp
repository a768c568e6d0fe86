// Lighthouse 1 sweep angles. Each base station sends a sync flash before
// every sweep of each of its two rotors (120 flashes a second); with two
// stations their flashes come as a pair 20,000 ticks (417 us) apart at the
// start of each 400,000-tick (8.33 ms) cycle, and one of them, the one whose
// flash does not carry the skip bit, sweeps during that cycle.
//
// A flash's length codes three bits: length = 2750 + offset + 500 x (axis +
// 2 data + 4 skip) ticks (62.5 us plus 10.4 us per unit). The offset depends
// on the receiver (about 230 ticks on the 2016 headset, 385 on a wireless
// tracker): it is tracked from the flashes themselves. A flash reaches
// several sensors, some of them late (a short pulse ending with the others):
// the pulses that start inside a flash are one flash, its start the earliest
// and its length the longest.
//
// A sweep hit at t ticks (its centre) after the start of the flash of the
// station that sweeps has angle t pi / 400000 - pi / 2 (60 Hz rotors, half a
// turn per cycle; zero when the rotor faces the station's front, as
// lighthouse_model.hpp's lh1_angle). The data bits of each slot's flashes are
// that station's OOTX stream (its id names the station of the configuration).
//
// Per-pulse calls never allocate.
#pragma once

#include <array>
#include <cstdint>

#include "ootx.hpp"
#include "vive_light.hpp"

namespace deixis::devices {

inline constexpr std::uint32_t kLh1CycleTicks = 400000;

/// One Lighthouse 1 event.
struct Lh1Event {
  enum class Kind : std::uint8_t { none, flash, sweep } kind = Kind::none;
  int slot = 0;          ///< flash position in the cycle: 0 first, 1 second (the station's identity until OOTX names it)
  int axis = 0;          ///< flash: the axis it announces; sweep: the rotor that swept
  bool skip = false, data = false;  ///< flash bits
  bool cycle_start = false;         ///< flash: it began a cycle (or is the first seen of one whose first flash was not)
  int sensor = 0;        ///< sweep: raw sensor channel
  double angle = 0.0;    ///< sweep: rad
  std::uint32_t ticks = 0;
};

struct Lh1Counts {
  std::uint64_t flashes = 0, sweeps = 0, unclassified = 0, sweeps_without_cycle = 0, ootx_packets = 0;
};

class Lh1AngleDecoder {
 public:
  static constexpr std::size_t kPending = 384;
  /// Pulses come per report newest first (Watchman: a report can span a
  /// cycle) or in any order within a few hundred microseconds (wired): they
  /// are held and sorted until older than the newest by the most any pulse
  /// came late so far (x 1.25, plus 30,000 ticks; at most two cycles), then
  /// decoded in time order. A pulse decoded can close a flash and be a sweep:
  /// two events.
  using Events = std::array<Lh1Event, 2 * (kPending + 1)>;
  /// One pulse (LightPulse::channel == 255). Writes the events now due into
  /// `out` and returns how many (flashes seen by several sensors count once).
  std::size_t on_pulse(const LightPulse& p, Events& out);
  /// The OOTX id decoded for a slot (0 until one arrived), and its calibration.
  const BaseStation& ootx_station(int slot) const { return slots_[static_cast<std::size_t>(slot & 1)].ootx; }
  const Lh1Counts& counts() const { return counts_; }
  /// The receiver's flash length offset (ticks) as tracked so far.
  double length_offset_ticks() const { return offset_; }

 private:
  struct Slot {
    OotxDecoder decoder;
    BaseStation ootx;
  };
  void decode(const LightPulse& p, Events& out, std::size_t& n);
  void close_flash(Events& out, std::size_t& n);
  std::array<Slot, 2> slots_{};
  std::array<LightPulse, kPending> pending_{};  // sorted by start time, oldest first
  std::size_t pending_count_ = 0;
  // The flash being gathered: earliest start, latest end, longest pulse.
  bool flash_open_ = false;
  std::uint32_t flash_start_ = 0, flash_end_ = 0, flash_longest_ = 0;
  double offset_ = 250.0;
  double hold_ticks_ = 30000.0;
  bool have_flash_ = false, have_cycle_ = false;
  std::uint32_t last_flash_ = 0, cycle_start_ = 0, sweep_start_ = 0;
  int sweeping_slot_ = -1, sweep_axis_ = 0;
  int last_slot_ = 0;
  Lh1Counts counts_;
};

}  // namespace deixis::devices
