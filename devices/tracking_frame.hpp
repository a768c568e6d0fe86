// The devices' contribution to the pipeline: at the model's 30 fps, the head
// pose, the right wrist pose and the index fingertip, all at one instant.
//
// Convention: every pose and point here is in the Lighthouse / OpenVR
// tracking space as the devices deliver it: right-handed, y up, -z forward,
// metres. The retargeting model wants left-handed, y up, z forward, x right
// (docs/model-and-features.md); the consumer converts once at that boundary
// with deixis::from_openxr / point_from_openxr (features/convention.hpp:
// negate z of positions and the x and y components of quaternions).
// Nothing here converts.
#pragma once

#include <array>
#include <cstdint>

#include "glove.hpp"
#include "pose.hpp"

namespace deixis::devices {

struct TrackingFrame {
  std::uint64_t index = 0;  ///< frame number since the first sample
  double time_s = 0.0;      ///< on the sources' clock
  Pose head_world;          ///< head (midpoint between the eyes) in tracking space
  Pose right_wrist_world;   ///< wrist (hand frame of glove.hpp) in tracking space
  Eigen::Vector3d index_tip_world = Eigen::Vector3d::Zero();
  bool head_valid = false, wrist_valid = false;
  bool fingertip_from_glove = false;  ///< false: from the hand model
};

/// Documented settings; all offsets are measured once per mounting.
struct TrackingFrameSettings {
  double rate_hz = 30.0;  ///< the model's frame rate
  /// Wrist (hand frame) expressed in the wrist tracker's frame: the tracker's
  /// mounting offset. Identity means the tracker sits on the wrist centre
  /// with its axes along r, u, f.
  Pose tracker_to_wrist;
  /// Hand frame expressed in the glove's own frame: maps a glove fingertip
  /// into the hand frame of the wrist tracker.
  Pose glove_to_hand;
  HandModelSettings hand;
  double max_hold_s = 0.1;  ///< a source older than this at frame time is invalid
  /// A frame is emitted this long after its time, so that each source has a
  /// sample after it to interpolate toward (sources at 90 Hz and faster).
  double latency_s = 0.025;
};

/// Assembles frames from timestamped samples. Fixed-size buffers: pushing and
/// polling never allocate. Samples must arrive in time order per source.
class TrackingFrameAssembler {
 public:
  explicit TrackingFrameAssembler(const TrackingFrameSettings& settings = {});

  void push_head(double time_s, const Pose& head_world);
  void push_wrist_tracker(double time_s, const Pose& tracker_world);
  void push_glove(const GloveFrame& frame);

  /// Emits the next frame whose time is <= `now_s` - latency_s (one per call);
  /// false when none is due yet. Frames are at t0 + k / rate_hz, t0 the first
  /// sample time.
  bool next_frame(double now_s, TrackingFrame& out);
  const TrackingFrameSettings& settings() const { return settings_; }

 private:
  static constexpr std::size_t kHistory = 64;
  struct Timed {
    double t = 0.0;
    Pose pose;
  };
  struct Ring {
    std::array<Timed, kHistory> items{};
    std::size_t count = 0, head = 0;  // head: index of the oldest
    void push(const Timed& x);
    bool sample(double t, double max_hold, Pose& out) const;
  };

  TrackingFrameSettings settings_;
  Ring head_, wrist_, glove_tip_;
  bool started_ = false;
  double t0_ = 0.0;
  std::uint64_t next_index_ = 0;
};

}  // namespace deixis::devices
