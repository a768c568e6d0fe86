// Lighthouse 2 sweep angles. A base station's rotor turns at its channel's
// rate (about 50 to 54 Hz); each turn it sends a sync word (time stamp, one
// OOTX bit) and its two slanted laser planes each sweep the sensors once. The
// rotor phase of a hit is 2 pi (time since the turn's sync) / period; the
// first plane (phase below pi) measures phase - 2 pi / 3, the second phase -
// 4 pi / 3 (lighthouse_model.hpp gives the model of both).
//
// Times are the device's 48 MHz ticks (low 32 bits). Per-sample calls never
// allocate.
#pragma once

#include <array>
#include <cstdint>

#include "base_station.hpp"
#include "ootx.hpp"
#include "vive_light.hpp"

namespace deixis::devices {

inline constexpr int kLh2Channels = 16;

/// The nominal rotor rate of each Lighthouse 2 channel, Hz.
double lh2_channel_rate_hz(int channel);

/// One Lighthouse 2 hit turned into an angle.
struct Lh2Angle {
  int channel = 0;
  int sensor = 0;               ///< raw sensor channel, as in LightPulse
  std::uint32_t ticks = 0;      ///< the hit's device time
  double phase = 0.0;           ///< rotor phase at the hit, [0, 2 pi)
  int plane = 0;                ///< 0 or 1, from the phase
  double angle = 0.0;           ///< phase - 2 pi / 3 (plane 0) or - 4 pi / 3 (plane 1)
  bool ambiguous = false;       ///< phase within 0.1 pi of pi: the plane is a guess (the solver re-checks it)
  std::uint64_t rotation = 0;   ///< turn counter of the channel (per device)
};

struct Lh2AngleCounts {
  std::uint64_t syncs = 0, bad_syncs = 0, sweeps = 0, sweeps_without_sync = 0, stale_sweeps = 0;
  std::uint64_t ootx_packets = 0, ootx_bad_crcs = 0;
};

/// Per-device decoder: tracks each channel's syncs, turns sweeps into angles
/// and feeds each channel's OOTX stream.
class Lh2AngleDecoder {
 public:
  /// A sync word. Returns true when it completed an OOTX packet that parsed
  /// into a station calibration (then ootx_station(channel) has it).
  bool on_sync(const LightSync& sync);
  /// A sweep pulse (channel < 16). False when no angle can be given (no sync
  /// yet on its channel, or the sync is more than 10 turns old).
  bool on_sweep(const LightPulse& pulse, Lh2Angle& out);

  /// Calibration decoded from OOTX, if any (has_calibration tells).
  const BaseStation& ootx_station(int channel) const { return channels_[static_cast<std::size_t>(channel & 15)].ootx; }
  /// The measured period of a channel's rotor, ticks (nominal until measured).
  double period_ticks(int channel) const;
  const Lh2AngleCounts& counts() const { return counts_; }

 private:
  struct Channel {
    bool have_sync = false;
    std::uint32_t last_sync = 0;
    double period = 0.0;  // measured, ticks; 0 until two good syncs
    std::uint64_t rotation = 0;
    OotxDecoder decoder;
    BaseStation ootx;
  };
  std::array<Channel, kLh2Channels> channels_{};
  Lh2AngleCounts counts_;
};

}  // namespace deixis::devices
