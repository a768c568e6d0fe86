// Live HID devices through hidapi.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hid_device.hpp"
#include "reconnecting_device.hpp"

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

/// A ReconnectingHidDevice opener for the first hidapi device with this vendor, product and
/// (when not empty) serial.
DeviceOpener hidapi_opener(std::uint16_t vendor_id, std::uint16_t product_id, std::string serial);

}  // namespace deixis::devices
