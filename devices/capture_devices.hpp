// A capture file opened as HID devices: a usbmon pcap (gzipped or not, with
// its `.usbdevs` companion when present) gives one replayed device per
// captured device; a raw HID recording (`DXHIDREC`) gives one. What a
// consumer that wants the devices themselves (deixisd's `devices` source)
// opens instead of the hidapi ones. Allocates (it owns the whole capture).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hid_device.hpp"
#include "io/status.hpp"
#include "raw_recording.hpp"
#include "usbmon_capture.hpp"

namespace deixis::devices {

/// Owns the capture and the devices that replay it. Each device forwards the
/// host's recorded feature writes to `on_host_feature(device index, bytes)`
/// when set (ViveDriver::on_host_feature follows protocol switches with them).
class CaptureDevices {
 public:
  /// Errors name the file.
  static Result<std::unique_ptr<CaptureDevices>> open(const std::string& path);

  std::size_t size() const { return devices_.size(); }
  HidDevice& device(std::size_t i) { return *devices_[i]; }
  /// Sets the feature-write callback of device `i`.
  void on_host_feature(std::size_t i, std::function<void(ByteView)> f);

 private:
  std::unique_ptr<UsbmonCapture> capture_;
  std::vector<std::unique_ptr<ReplayHidDevice>> replays_;
  std::unique_ptr<RecordingHidDevice> recording_;
  std::vector<HidDevice*> devices_;
};

}  // namespace deixis::devices
