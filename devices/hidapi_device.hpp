// Live HID devices through hidapi, and a wrapper that survives unplugging.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hid_device.hpp"

struct hid_device_;

namespace deixis::devices {

/// Every HID interface hidapi sees, optionally only one vendor / product (0 = any).
/// On failure returns an empty list and sets `error`.
std::vector<HidDeviceInfo> enumerate_hid(std::uint16_t vendor_id, std::uint16_t product_id, std::string* error);

/// One opened hidapi device. Owns the handle; not copyable.
class HidapiDevice final : public HidDevice {
 public:
  /// Opens `info.path`; returns nullptr and sets `error` on failure.
  static std::unique_ptr<HidapiDevice> open(const HidDeviceInfo& info, std::string& error);
  ~HidapiDevice() override;
  HidapiDevice(const HidapiDevice&) = delete;
  HidapiDevice& operator=(const HidapiDevice&) = delete;

  HidStatus read_input(HidReport& out, int timeout_ms) override;
  HidStatus get_feature(std::uint8_t report_id, HidReport& out) override;
  HidStatus send_feature(ByteView report) override;
  const HidDeviceInfo& info() const override { return info_; }

 private:
  HidapiDevice(hid_device_* handle, HidDeviceInfo info) : handle_(handle), info_(std::move(info)) {}
  hid_device_* handle_;
  HidDeviceInfo info_;
};

/// A device found by vendor, product and (optionally) serial that is re-opened
/// when it comes back after being unplugged. Events ("opened", "unplugged")
/// go to `on_event`. While the device is away, reads return `disconnected`
/// after waiting up to the timeout, so the caller's loop keeps running.
class ReconnectingHidDevice final : public HidDevice {
 public:
  ReconnectingHidDevice(std::uint16_t vendor_id, std::uint16_t product_id, std::string serial,
                        std::function<void(const std::string&)> on_event);

  HidStatus read_input(HidReport& out, int timeout_ms) override;
  HidStatus get_feature(std::uint8_t report_id, HidReport& out) override;
  HidStatus send_feature(ByteView report) override;
  const HidDeviceInfo& info() const override { return info_; }
  bool connected() const { return device_ != nullptr; }
  /// Tries to open now; returns true when connected.
  bool try_open();

 private:
  void drop(const char* why);

  std::uint16_t vendor_id_, product_id_;
  std::string serial_;
  std::function<void(const std::string&)> on_event_;
  std::unique_ptr<HidapiDevice> device_;
  HidDeviceInfo info_;
  std::chrono::steady_clock::time_point next_attempt_{};
};

}  // namespace deixis::devices
