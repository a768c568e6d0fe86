// Watchman (wireless receiver 28de:2101 / Index radio 28de:2102) input
// reports 0x23 (one message) and 0x24 (two messages), 29 bytes per message:
// [time_hi, length, time_lo, length - 1 payload bytes].
//
// Two payload grammars exist: "event" messages (first-generation trackers and
// controllers: 111xxxxx event bytes, then Lighthouse 1 light data) and "flag"
// messages (Tracker 2018+, Index controllers: one flag byte saying which
// blocks follow). Commands do not reliably tell which one a device speaks
// (old trackers ignore the switch), so the decoder follows the data: after
// three consecutive messages that fail in the current grammar and parse in
// the other, it switches. The light block of flag messages is Lighthouse 2
// "raw mode 1" once the host sent ff 87 06 01 01, Lighthouse 1 otherwise.
// Layouts are tabulated in devices/README.md.
#pragma once

#include <array>
#include <cstdint>

#include "bytes.hpp"
#include "parse_stats.hpp"
#include "vive_buttons.hpp"
#include "vive_imu.hpp"
#include "vive_light.hpp"

namespace deixis::devices {

enum class WatchmanGrammar : std::uint8_t { events, flags };
enum class WatchmanLightMode : std::uint8_t { lighthouse1, raw_mode1 };

/// Everything one report carried. Fixed capacity, no allocation.
struct WatchmanEvents {
  std::array<RawImuSample, 2> imu{};  ///< ticks: message time << 16 | fine byte << 8
  std::size_t imu_count = 0;
  std::array<ButtonState, 2> buttons{};
  std::size_t button_count = 0;
  LightBatch light{};
  std::uint8_t battery = 0;  ///< bit 7 charging, bits 0-6 charge
  bool has_battery = false;
  bool turned_off = false;  ///< report 0x26: the tracked device went away

  void clear() {
    imu_count = button_count = 0;
    light.clear();
    has_battery = turned_off = false;
  }
};

class WatchmanDecoder {
 public:
  static constexpr std::size_t kMessageSize = 29;

  void set_grammar(WatchmanGrammar g) { grammar_ = g; }
  WatchmanGrammar grammar() const { return grammar_; }
  void set_light_mode(WatchmanLightMode m) { light_mode_ = m; }
  WatchmanLightMode light_mode() const { return light_mode_; }
  /// The host sent a feature report to the device: follow light-mode switches.
  void on_host_feature(ByteView sent);
  std::uint64_t grammar_switches() const { return grammar_switches_; }

  /// Decodes one input report; messages that fail are counted and skipped.
  ParseError decode(ByteView report, WatchmanEvents& out);
  const ParseStats& stats() const { return stats_; }
  std::uint64_t rejected_messages() const { return rejected_messages_; }

 private:
  ParseError decode_message(ByteView message, WatchmanEvents& out);
  ParseError decode_payload(WatchmanGrammar g, ByteView payload, std::uint16_t time, WatchmanEvents& out) const;
  ParseError decode_events(ByteView payload, std::uint16_t time, WatchmanEvents& out) const;
  ParseError decode_flags(ByteView payload, std::uint16_t time, WatchmanEvents& out) const;

  WatchmanGrammar grammar_ = WatchmanGrammar::events;
  WatchmanLightMode light_mode_ = WatchmanLightMode::lighthouse1;
  int evidence_for_other_ = 0;
  std::uint64_t grammar_switches_ = 0;
  WatchmanEvents scratch_{};
  ButtonState held_{};  // last reported inputs: events carry only what changed
  ParseStats stats_{};
  std::uint64_t rejected_messages_ = 0;
};

}  // namespace deixis::devices
