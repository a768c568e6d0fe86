// One interface for a HID device, whatever carries it: live hidapi, a usbmon
// capture replay, a raw recording, or a script in a test.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "bytes.hpp"

namespace deixis::devices {

/// A report as read or answered. Owns a fixed 64-byte buffer (full-speed HID
/// reports are at most 64 bytes); bytes[0] is the report id.
struct HidReport {
  std::array<std::uint8_t, 64> bytes{};
  std::size_t size = 0;
  std::uint64_t time_ns = 0;  ///< host receive time (monotonic for live, capture time for replay)
  std::uint8_t endpoint = 0;  ///< USB endpoint when known (0x81, 0x83, ...), else 0

  ByteView view() const { return {bytes.data(), size}; }
  /// Copies `data` in; returns false (and leaves the report empty) when it does not fit.
  bool assign(ByteView data) {
    if (data.size > bytes.size()) {
      size = 0;
      return false;
    }
    for (std::size_t i = 0; i < data.size; ++i) bytes[i] = data[i];
    size = data.size;
    return true;
  }
};

enum class HidStatus : std::uint8_t {
  ok,
  timeout,        ///< nothing arrived within the timeout
  end_of_stream,  ///< replay or script exhausted
  no_answer,      ///< the device stalled or never answered a feature request
  disconnected,   ///< the device went away; a reconnecting wrapper may re-open it
  error,
};

const char* to_string(HidStatus s);

/// Identity of a device as enumerated. Owns its strings.
struct HidDeviceInfo {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string serial;
  std::string manufacturer;
  std::string product;
  std::string path;  ///< platform path (hidapi) or "bus:dev" for a capture
  int interface_number = -1;
};

/// Implementations are used from one thread at a time.
class HidDevice {
 public:
  virtual ~HidDevice() = default;
  /// Next input report; `timeout_ms` < 0 blocks. Never allocates.
  virtual HidStatus read_input(HidReport& out, int timeout_ms) = 0;
  /// GET_REPORT(feature, id): on ok, `out` holds the answer with out.bytes[0] == id.
  virtual HidStatus get_feature(std::uint8_t report_id, HidReport& out) = 0;
  /// SET_REPORT(feature): report[0] is the report id.
  virtual HidStatus send_feature(ByteView report) = 0;
  virtual const HidDeviceInfo& info() const = 0;
};

}  // namespace deixis::devices
