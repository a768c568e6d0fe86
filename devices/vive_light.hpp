// Lighthouse light reports decoded to per-sensor events with device-clock
// time stamps (48 MHz ticks, low 32 bits of the device clock).
//
//  - 0x21: wired tracker, Lighthouse 1: 7 x {u16 sensor, u16 length, u32 start}
//  - 0x25: HMD / wired devices, Lighthouse 1: 9 x {u8 sensor, u16 length, u32 start}
//  - 0x28: wired devices, Lighthouse 2 "raw mode 1": [0x28, n, n bytes of
//          channel bytes and 32-bit sync / sweep words]
//  - Watchman light (inside 0x23/0x24 messages): Lighthouse 1 delta-coded
//    pulses, or the same raw-mode-1 words as 0x28 for Lighthouse 2.
// Layouts are tabulated in devices/README.md.
#pragma once

#include <array>
#include <cstdint>

#include "bytes.hpp"
#include "parse_stats.hpp"

namespace deixis::devices {

/// One sensor event. Lighthouse 1 pulses have a length (the sweep or sync
/// flash duration); Lighthouse 2 sweeps are instants (length 0).
struct LightPulse {
  std::uint8_t sensor = 0;     ///< raw sensor channel (map through ViveConfig::channel_map)
  std::uint8_t channel = 255;  ///< Lighthouse 2 base-station channel; 255 for Lighthouse 1
  std::uint32_t start_ticks = 0;
  std::uint32_t length_ticks = 0;
};

/// A Lighthouse 2 sync word: not tied to a sensor.
struct LightSync {
  std::uint8_t channel = 0;
  std::uint32_t ticks = 0;
  bool ootx = false;
  bool g = false;
};

/// Fixed-capacity output of one report (no allocation).
struct LightBatch {
  std::array<LightPulse, 32> pulses{};
  std::size_t pulse_count = 0;
  std::array<LightSync, 16> syncs{};
  std::size_t sync_count = 0;

  void clear() { pulse_count = sync_count = 0; }
  bool add(const LightPulse& p) {
    if (pulse_count == pulses.size()) return false;
    pulses[pulse_count++] = p;
    return true;
  }
  bool add(const LightSync& s) {
    if (sync_count == syncs.size()) return false;
    syncs[sync_count++] = s;
    return true;
  }
};

/// Completes a 24-bit tick count with the upper byte that puts it nearest `reference`.
std::uint32_t nearest_ticks24(std::uint32_t ticks24, std::uint32_t reference);
/// The latest 32-bit time with these low 24 bits that is not after reference + slack.
std::uint32_t latest_ticks24(std::uint32_t ticks24, std::uint32_t reference, std::uint32_t slack);

/// Raw-mode-1 stream (0x28 payload, Watchman v2 light). Decodes what it can;
/// returns the first error, if any.
ParseError decode_raw_mode1(ByteView packet, std::uint32_t reference_ticks, LightBatch& out);

/// Lighthouse 1 Watchman light block: sensor bytes (sensor << 3 | edges
/// skipped) from the front, backwards variable-length time deltas, and a
/// 24-bit end time stamp in the last three bytes. `time_hi` is the message's
/// top clock byte.
ParseError decode_watchman_lh1_light(ByteView data, std::uint32_t reference_ticks, LightBatch& out);

/// Input reports 0x21, 0x25 and 0x28. `reference_ticks` is the device's latest
/// IMU time stamp, used to complete 24-bit times.
class LightReportDecoder {
 public:
  ParseError decode(ByteView report, std::uint32_t reference_ticks, LightBatch& out);
  const ParseStats& stats() const { return stats_; }

 private:
  ParseStats stats_{};
};

}  // namespace deixis::devices
