#pragma once
// deixisd's `devices` source: the user's head and wrist from Lighthouse
// devices, through the Vive drivers, the light tracker (light solves fused
// with the IMU) and the frame assembler, at the model's 30 fps. Live over
// hidapi, or from a capture replayed at its recorded pace (tests, demos).
//
// Frames: each emitted TrackingFrame is in the OpenVR tracking space
// (devices/tracking_frame.hpp); the daemon converts once to the model
// convention. Times are the devices' host clock (steady clock for live
// devices, the capture's clock for a replay), in seconds.
//
// Start-up allocates (enumeration, drivers, trackers, the capture); poll()
// does not, except what the light tracker's solver does (see service/README).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "../../devices/hid_device.hpp"
#include "../../devices/tracking_frame.hpp"
#include "../../io/status.hpp"

namespace deixis::service {

struct DeviceSourceConfig {
  std::string head_serial;   ///< the device worn on the head (a headset, or a tracker with head_offset)
  std::string wrist_serial;  ///< the wrist tracker (may equal head_serial in tests)
  std::string stations;      ///< libsurvive configuration with the base stations (default: CAPTURE.json)
  std::string capture;       ///< empty: live devices; else a usbmon capture or raw recording to replay
  double speed = 1.0;        ///< capture: 1 real time; 0: one frame per poll, as fast as the caller polls
  devices::Pose head_offset;   ///< head (between the eyes) in the head device's head frame
  devices::Pose wrist_offset;  ///< wrist (hand frame) in the wrist tracker's frame: the strap offset
};

struct DeviceSourceCounts {
  std::uint64_t reports = 0;        ///< HID input reports decoded
  std::uint64_t poses_head = 0, poses_wrist = 0;
  std::uint64_t frames = 0;         ///< frames with both head and wrist
  std::uint64_t frames_partial = 0; ///< frames missing the head or the wrist (not retargeted)
  std::uint64_t disconnects = 0;
};

/// Receives the assembled frames, on the daemon's thread, inside poll().
class TrackingFrameSink {
 public:
  virtual ~TrackingFrameSink() = default;
  virtual void on_frame(const devices::TrackingFrame& frame) noexcept = 0;
};

class DeviceSource {
 public:
  DeviceSource();
  ~DeviceSource();
  DeviceSource(const DeviceSource&) = delete;
  DeviceSource& operator=(const DeviceSource&) = delete;

  /// Opens the devices (or the capture) and finds the head and wrist
  /// devices by serial. Errors say which serial is missing and what was found.
  Status open(const DeviceSourceConfig& config);

  /// Starts the capture's clock at `now_s` (monotonic seconds); live devices ignore it.
  void start(double now_s) noexcept;
  /// Decodes what is due by `now_s` and calls `on_frame` for every frame
  /// assembled (complete or not: see head_valid / wrist_valid).
  void poll(double now_s, TrackingFrameSink& sink) noexcept;
  /// A capture has been played to its end and every frame emitted.
  bool finished() const noexcept;
  bool is_capture() const noexcept;
  /// Seconds until the next report of a capture is due (0 when one is; a
  /// large value when finished or live).
  double wait_s(double now_s) const noexcept;
  const DeviceSourceCounts& counts() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace deixis::service
