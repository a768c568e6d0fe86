#include "tracking_frame.hpp"

#include <cmath>

namespace deixis::devices {

TrackingFrameAssembler::TrackingFrameAssembler(const TrackingFrameSettings& s) : settings_(s) {
  if (!(settings_.rate_hz > 0.0) || !std::isfinite(settings_.rate_hz)) settings_.rate_hz = 30.0;
}

void TrackingFrameAssembler::Ring::push(const Timed& x) {
  if (count == kHistory) {
    items[head] = x;
    head = (head + 1) % kHistory;
  } else {
    items[(head + count) % kHistory] = x;
    ++count;
  }
}

bool TrackingFrameAssembler::Ring::sample(double t, double max_hold, Pose& out) const {
  if (count == 0) return false;
  const Timed& oldest = items[head];
  const Timed& newest = items[(head + count - 1) % kHistory];
  if (t < oldest.t) return false;
  if (t >= newest.t) {
    if (t - newest.t > max_hold) return false;
    out = newest.pose;
    return true;
  }
  for (std::size_t i = 1; i < count; ++i) {
    const Timed& a = items[(head + i - 1) % kHistory];
    const Timed& b = items[(head + i) % kHistory];
    if (t <= b.t) {
      const double span = b.t - a.t;
      if (span > 2.0 * max_hold) return false;  // a gap: do not invent motion across it
      out = span > 0.0 ? Pose::interpolate(a.pose, b.pose, (t - a.t) / span) : b.pose;
      return true;
    }
  }
  return false;
}

void TrackingFrameAssembler::push_head(double t, const Pose& p) {
  if (!std::isfinite(t)) return;
  if (!started_) {
    started_ = true;
    t0_ = t;
  }
  head_.push({t, p});
}

void TrackingFrameAssembler::push_wrist_tracker(double t, const Pose& p) {
  if (!std::isfinite(t)) return;
  if (!started_) {
    started_ = true;
    t0_ = t;
  }
  wrist_.push({t, p * settings_.tracker_to_wrist});
}

void TrackingFrameAssembler::push_glove(const GloveFrame& g) {
  if (!std::isfinite(g.time_s)) return;
  Pose tip;
  tip.position = settings_.glove_to_hand.apply(g.index_tip_hand);
  glove_tip_.push({g.time_s, tip});
}

bool TrackingFrameAssembler::next_frame(double now_s, TrackingFrame& out) {
  if (!started_) return false;
  const double t = t0_ + static_cast<double>(next_index_) / settings_.rate_hz;
  if (t > now_s - settings_.latency_s) return false;
  out = TrackingFrame{};
  out.index = next_index_++;
  out.time_s = t;
  out.head_valid = head_.sample(t, settings_.max_hold_s, out.head_world);
  out.wrist_valid = wrist_.sample(t, settings_.max_hold_s, out.right_wrist_world);
  Pose tip;
  if (out.wrist_valid && glove_tip_.sample(t, settings_.max_hold_s, tip)) {
    out.index_tip_world = out.right_wrist_world.apply(tip.position);
    out.fingertip_from_glove = true;
  } else if (out.wrist_valid) {
    out.index_tip_world = model_index_tip(out.right_wrist_world, settings_.hand);
  }
  return true;
}

}  // namespace deixis::devices
