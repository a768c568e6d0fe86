#include "tracking_source.hpp"

#include <algorithm>

namespace deixis::devices {

Pose world_to_tracking_space(const Pose& p) {
  static const Eigen::Quaterniond r(Eigen::AngleAxisd(-1.5707963267948966, Eigen::Vector3d::UnitX()));
  Pose out;
  out.rotation = (r * p.rotation).normalized();
  out.position = r * p.position;
  return out;
}

namespace {

bool any_fused(const std::vector<TrackedPose>& v) {
  return std::any_of(v.begin(), v.end(), [](const TrackedPose& p) { return p.kind == TrackedPose::Kind::fused; });
}

}  // namespace

std::vector<TrackingFrame> frames_from_poses(const std::vector<TrackedPose>& head,
                                             const std::vector<TrackedPose>& wrist,
                                             const TrackingSourceSettings& settings) {
  const TrackedPose::Kind head_kind =
      settings.fused_only && any_fused(head) ? TrackedPose::Kind::fused : TrackedPose::Kind::light;
  const TrackedPose::Kind wrist_kind =
      settings.fused_only && any_fused(wrist) ? TrackedPose::Kind::fused : TrackedPose::Kind::light;
  TrackingFrameAssembler assembler(settings.frames);
  std::vector<TrackingFrame> out;
  TrackingFrame f;
  // Merge both streams by host time; each sample is pushed in its own order.
  std::size_t h = 0, w = 0;
  for (;;) {
    while (h < head.size() && head[h].kind != head_kind) ++h;
    while (w < wrist.size() && wrist[w].kind != wrist_kind) ++w;
    if (h >= head.size() && w >= wrist.size()) break;
    const bool take_head = w >= wrist.size() || (h < head.size() && head[h].host_ns <= wrist[w].host_ns);
    const TrackedPose& p = take_head ? head[h++] : wrist[w++];
    const double t = p.host_ns * 1e-9;
    const Pose tracking = world_to_tracking_space(p.head_world);
    if (take_head) assembler.push_head(t, tracking * settings.device_to_head);
    else assembler.push_wrist_tracker(t, tracking);
    while (assembler.next_frame(t, f)) out.push_back(f);
  }
  // Drain what is due after the last sample.
  const double end = std::max(head.empty() ? 0.0 : head.back().host_ns * 1e-9, wrist.empty() ? 0.0 : wrist.back().host_ns * 1e-9) +
                     settings.frames.latency_s;
  while (assembler.next_frame(end, f)) out.push_back(f);
  return out;
}

}  // namespace deixis::devices
