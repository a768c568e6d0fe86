#pragma once
// From the devices' TrackingFrame (devices/tracking_frame.hpp: OpenVR
// tracking space, right-handed, -z forward, metres, double precision) to
// the Avatar's TrackingInput in the Avatar's convention. The one bridge
// between the device drivers and the pipeline; header-only, no allocation.
#include "../devices/tracking_frame.hpp"
#include "convention_map.hpp"

namespace deixis {

inline TrackingInput tracking_input_from(const devices::TrackingFrame& f, Convention avatar_convention) noexcept {
  const auto to_caller = [&](const devices::Pose& p) {
    Pose openvr;
    openvr.position = p.position.cast<float>();
    openvr.rotation = p.rotation.cast<float>().normalized();
    return pose_from_model(from_openxr(openvr), avatar_convention);
  };
  TrackingInput in;
  in.has_head = f.head_valid;
  in.head_time_s = f.time_s;
  in.head_world = to_caller(f.head_world);
  in.has_wrist = f.wrist_valid;
  in.wrist_time_s = f.time_s;
  in.wrist_world = to_caller(f.right_wrist_world);
  // The fingertip comes from the glove or the hand model on the wrist: valid with the wrist.
  in.has_fingertip = f.wrist_valid && f.index_tip_world.allFinite();
  in.fingertip_time_s = f.time_s;
  in.fingertip_world = point_from_model(point_from_openxr(f.index_tip_world.cast<float>()), avatar_convention);
  return in;
}

}  // namespace deixis
