// Controller inputs: the wired 0x01 input report of trackers / headsets and
// the button state carried in Watchman messages share this state type.
#pragma once

#include <cstdint>

#include "bytes.hpp"
#include "parse_stats.hpp"

namespace deixis::devices {

/// Buttons and analog inputs as last reported. Bit meanings are per device
/// model (see devices/README.md); the decoder does not rename them.
struct ButtonState {
  std::uint32_t pressed = 0;  ///< bit field of held buttons
  std::uint16_t trigger = 0;  ///< analog trigger, device units
  std::int16_t touch_x = 0;   ///< trackpad / thumbstick, -32768..32767
  std::int16_t touch_y = 0;
  bool has_trigger = false;
  bool has_touch = false;
};

/// Number of buttons that changed between two states (press or release each count once).
inline int button_transitions(std::uint32_t before, std::uint32_t after) {
  std::uint32_t x = before ^ after;
  int n = 0;
  for (; x; x &= x - 1) ++n;
  return n;
}

/// Wired input report 0x01 (64 bytes): u16 type at 2 (0x0b04 ping, 0x3cNN
/// input), u32 counter at 4, u32 buttons at 8, u16 trigger at 26, i16
/// trackpad x/y at 20/22. Only input-type reports carry a button state.
class WiredButtonDecoder {
 public:
  static constexpr std::size_t kMinSize = 28;
  /// Returns none and sets `is_input` when the report parsed; `out` is filled for input reports.
  ParseError decode(ByteView report, bool& is_input, ButtonState& out);
  const ParseStats& stats() const { return stats_; }

 private:
  ParseStats stats_{};
};

}  // namespace deixis::devices
