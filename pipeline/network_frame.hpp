#pragma once
// One network frame of an Avatar as computed, in the model's convention:
// the Retargeter's output and the IK pose solved from it. Heavy (includes
// the engine and the IK); for tools and tests that need the raw numbers
// (the CLI's y0..y20 columns), not for rendering (use Avatar::pose_at).
#include <cstdint>

#include "../engine/retargeter.hpp"
#include "../ik/pose.hpp"

namespace deixis {

struct NetworkFrame {
  std::uint64_t serial = 0;  ///< 1, 2, ... over the Avatar's life (never reset): tells a new frame
  std::uint64_t index = 0;   ///< 0 for the first frame of the session (or since reset / a gap)
  double time_s = 0.0;      ///< t0 + index / 30 on the samples' clock
  TrackingSample_world user;  ///< the resampled tracking the network saw (user's room, model convention)
  AvatarEffectors effectors;  ///< avatar's room and root frame
  ik::SkeletonPose pose;      ///< avatar's room
  bool source_held = false;   ///< a source was held at its last sample
  bool ik_ok = false;         ///< false: the IK refused this frame and `pose` is the previous one
};

}  // namespace deixis
