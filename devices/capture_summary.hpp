// Decoding a whole usbmon capture into per-device facts: what
// `deixis devices replay` prints and what the capture tests check.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vive_imu.hpp"

namespace deixis::devices {

struct DeviceSummary {
  std::uint16_t vendor_id = 0, product_id = 0;
  std::uint16_t bus = 0;
  std::uint8_t devnum = 0;
  std::string name;          ///< .usbdevs short name
  std::string serial;        ///< configuration serial, else the USB serial string
  std::string model_number;  ///< from the configuration; empty without one
  std::string config_error;  ///< why there is no configuration, if there is none
  std::size_t sensors = 0;   ///< light sensors listed in the configuration
  std::uint64_t imu_samples = 0;   ///< distinct IMU samples
  double imu_rate_hz = 0.0;        ///< 48e6 / median tick step between consecutive samples
  double accel_g_median = 0.0;     ///< median |accel| / 9.80665
  std::uint64_t button_events = 0; ///< button presses + releases
  std::uint64_t light_pulses = 0;  ///< per-sensor light events
  std::uint64_t light_syncs = 0;   ///< Lighthouse 2 sync words
  std::uint64_t input_reports = 0;
  std::uint64_t rejected_reports = 0;
  std::uint64_t imu_out_of_order = 0;
  std::uint64_t clock_resets = 0;
  int max_light_sensor = -1;       ///< highest raw sensor channel seen in light events
  bool ranges_from_device = false; ///< IMU ranges came from report 0x01
  std::vector<ImuSample> imu;      ///< kept only when asked (tests)
};

struct CaptureSummary {
  std::string error;  ///< empty when the capture decoded
  std::size_t records = 0;
  std::size_t trailing_bytes = 0;
  bool from_libsurvive_log = false;  ///< a libsurvive .rec log: configuration and light only
  std::vector<DeviceSummary> devices;
};

/// Loads `path` (a usbmon pcap, with `path`.usbdevs when present; a raw HID
/// recording; or a libsurvive .rec log) and decodes every device.
CaptureSummary summarise_capture(const std::string& path, bool keep_imu_samples = false);

}  // namespace deixis::devices
