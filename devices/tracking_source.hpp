// Real poses into TrackingFrames: the tracked devices' pose streams
// (light_tracker.hpp, in the base stations' world) are moved into the
// Lighthouse / OpenVR tracking space of tracking_frame.hpp and assembled at
// the model's 30 fps: head from the headset (or a tracker worn on the head,
// with its offset), wrist from a wrist tracker with its strap offset
// (TrackingFrameSettings::tracker_to_wrist), fingertip from the hand model
// (no glove decoder exists, see README).
//
// World conversion: libsurvive's world is right-handed with z up; OpenVR's
// tracking space is right-handed with y up. tracking = Rx(-90 deg) * world:
// (x, y, z)_tracking = (x, z, -y)_world. Time: host nanoseconds (the one
// clock all devices share), as seconds.
#pragma once

#include <vector>

#include "light_tracker.hpp"
#include "tracking_frame.hpp"

namespace deixis::devices {

/// A pose in the base stations' (z-up) world, in OpenVR tracking space (y up).
Pose world_to_tracking_space(const Pose& p_world);

struct TrackingSourceSettings {
  TrackingFrameSettings frames;
  /// The head (between the eyes) in the head device's reported frame
  /// (TrackedPose::head_world): identity for a headset whose configuration
  /// head frame is the eyes; a tracker strapped to the head needs its offset.
  Pose device_to_head;
  bool fused_only = true;  ///< use the IMU-rate fused poses when a device has them (else light poses)
};

/// Frames from two pose streams (either may be empty: that part is invalid).
/// Poses must be in production order, as DevicePoses holds them.
std::vector<TrackingFrame> frames_from_poses(const std::vector<TrackedPose>& head,
                                             const std::vector<TrackedPose>& wrist,
                                             const TrackingSourceSettings& settings = {});

}  // namespace deixis::devices
