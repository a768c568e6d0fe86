#pragma once
// A device's 32-bit tick counter (its light and IMU timestamps) unwrapped
// into a 64-bit clock, in the device's own ticks. No allocation.
#include <cstdint>

namespace deixis::devices {

/// The clock follows the newest event: a step is the signed 32-bit
/// difference from it, so a wrap-around moves forwards and an event a little
/// older than the newest (reports interleave light and IMU out of order)
/// maps behind it instead of a whole wrap ahead. The first event starts the
/// clock at its own value.
class TickClock {
 public:
  std::uint64_t unwrap(std::uint32_t ticks32) noexcept {
    if (!started_) {
      started_ = true;
      newest_ = ticks32;
      return newest_;
    }
    const auto step = static_cast<std::int32_t>(ticks32 - static_cast<std::uint32_t>(newest_));
    const std::uint64_t t = static_cast<std::uint64_t>(static_cast<std::int64_t>(newest_) + step);
    if (step > 0) newest_ = t;
    return t;
  }

 private:
  bool started_ = false;
  std::uint64_t newest_ = 0;
};

}  // namespace deixis::devices
