// A device that survives unplugging: reported, then re-opened when it returns.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "hid_device.hpp"

namespace deixis::devices {

/// Opens a device, or returns nullptr while it is absent.
using DeviceOpener = std::function<std::unique_ptr<HidDevice>(std::string& description)>;

/// A device that is re-opened when it comes back after being unplugged.
/// Events ("opened ...", "device unplugged ...") go to `on_event`. While the
/// device is away, reads return `disconnected` after waiting up to the
/// timeout (100 ms at most), so the caller's loop keeps running; re-opening
/// is tried every `retry_interval`. Re-opening allocates (enumeration); the
/// steady-state read path does not.
class ReconnectingHidDevice final : public HidDevice {
 public:
  ReconnectingHidDevice(DeviceOpener opener, std::function<void(const std::string&)> on_event,
                        std::chrono::milliseconds retry_interval = std::chrono::milliseconds(500));

  HidStatus read_input(HidReport& out, int timeout_ms) override;
  HidStatus get_feature(std::uint8_t report_id, HidReport& out) override;
  HidStatus send_feature(ByteView report) override;
  const HidDeviceInfo& info() const override { return info_; }
  bool connected() const { return device_ != nullptr; }
  std::uint64_t reconnects() const { return reconnects_; }
  /// Tries to open now; returns true when connected.
  bool try_open();

 private:
  void drop(const char* why);

  DeviceOpener opener_;
  std::function<void(const std::string&)> on_event_;
  std::chrono::milliseconds retry_interval_;
  std::unique_ptr<HidDevice> device_;
  HidDeviceInfo info_;
  std::chrono::steady_clock::time_point next_attempt_{};
  std::uint64_t opens_ = 0, reconnects_ = 0;
};

}  // namespace deixis::devices
