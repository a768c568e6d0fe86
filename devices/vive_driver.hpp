// A Lighthouse device (headset, tracker, controller, Watchman receiver) on any
// HidDevice: reads its configuration and IMU ranges once, then decodes input
// reports into events. Decoding never allocates, locks or throws.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hid_device.hpp"
#include "vive_buttons.hpp"
#include "vive_config.hpp"
#include "vive_imu.hpp"
#include "vive_light.hpp"
#include "vive_watchman.hpp"

namespace deixis::devices {

/// Known Lighthouse USB ids (vendor 28de Valve unless noted).
struct KnownDevice {
  std::uint16_t vendor_id, product_id;
  const char* name;
};
inline constexpr KnownDevice kKnownLighthouseDevices[] = {
    {0x28de, 0x2000, "Vive HMD (IMU + light)"},
    {0x0bb4, 0x2c87, "Vive HMD mainboard"},
    {0x28de, 0x2300, "Vive Pro / Index HMD, Tracker 2018 / 3.0"},
    {0x28de, 0x2022, "Vive Tracker (first generation)"},
    {0x28de, 0x2101, "Watchman wireless dongle"},
    {0x28de, 0x2102, "Index controller radio"},
};
const KnownDevice* find_known_device(std::uint16_t vendor_id, std::uint16_t product_id);

/// Receives decoded events; called on the thread that reads the device, must not block.
class ViveEventSink {
 public:
  virtual ~ViveEventSink() = default;
  virtual void on_imu(const ImuSample&) {}
  virtual void on_buttons(const ButtonState&, std::uint64_t /*time_ns*/) {}
  virtual void on_light(const LightPulse&) {}
  virtual void on_sync(const LightSync&) {}
};

/// Counts of what the driver saw; everything rejected is counted, nothing throws.
struct ViveDriverCounts {
  std::uint64_t input_reports = 0;
  std::uint64_t rejected_reports = 0;  ///< truncated, oversized or malformed
  std::uint64_t ignored_reports = 0;   ///< well-formed ids this driver does not decode (0x27, 0x00)
  std::uint64_t unknown_reports = 0;   ///< report ids never seen from Lighthouse devices
  std::uint64_t imu_out_of_order = 0;  ///< IMU samples whose ticks did not advance
  std::uint64_t clock_resets = 0;      ///< device clock jumps (device reset / re-opened): re-based
};

/// One driver per device, used from one thread (the one reading the device).
class ViveDriver {
 public:
  /// Borrows `device`, which must outlive the driver.
  explicit ViveDriver(HidDevice& device);

  /// Reads the configuration (0x10, then 0x11 until an empty chunk) and the
  /// IMU range modes (0x01), retrying stalled requests up to `max_retries`
  /// times each. Returns an empty string, or why the configuration is missing
  /// (the driver still decodes input then, with uncalibrated IMU units).
  std::string initialise(int max_retries = 100);

  /// Decodes one input report. Allocation-free.
  void handle_input(const HidReport& report, ViveEventSink& sink);
  /// A host feature write reached the device (replay: from the capture).
  void on_host_feature(ByteView sent) { watchman_.on_host_feature(sent); }
  /// Switches a Watchman receiver's light mode by sending ff 87 06 01 m 00 02 00 00.
  HidStatus select_watchman_light_mode(WatchmanLightMode m);

  const std::optional<ViveConfig>& config() const { return config_; }
  const ImuScaler& scaler() const { return scaler_; }
  const ViveDriverCounts& counts() const { return counts_; }
  const ImuReportDecoder& imu_decoder() const { return imu_; }
  const WatchmanDecoder& watchman_decoder() const { return watchman_; }
  const LightReportDecoder& light_decoder() const { return light_; }
  const WiredButtonDecoder& button_decoder() const { return buttons_; }

 private:
  void emit_imu(const RawImuSample& raw, std::uint64_t host_ns, ViveEventSink& sink);

  HidDevice& device_;
  std::optional<ViveConfig> config_;
  ImuScaler scaler_;
  ImuReportDecoder imu_;
  WatchmanDecoder watchman_;
  LightReportDecoder light_;
  WiredButtonDecoder buttons_;
  bool have_imu_ = false;
  std::uint64_t last_imu_ticks_ = 0;   // unwrapped, re-based across clock resets
  std::uint64_t last_imu_host_ns_ = 0;
  std::uint32_t last_imu_ticks32_ = 0;
  ViveDriverCounts counts_;
  // Scratch outputs, kept here so decoding does not touch the stack heavily or the heap.
  ImuReportDecoder::Batch imu_batch_{};
  WatchmanEvents watchman_events_{};
  LightBatch light_batch_{};
};

}  // namespace deixis::devices
