#pragma once
// A remote user's avatar as this site shows it: the frames received for it
// (already in this room), played back at the display's times, a fixed delay
// behind the newest so that jitter and a lost frame are bridged by
// interpolation. Past the newest frame the pose is held for `hold_s`, then
// blended to the idle pose over `fade_s`; a frame that arrives again is
// shown from the next display tick on. Fixed storage: no allocation.
#include <array>
#include <cmath>
#include <cstdint>

#include "../link/packets.hpp"

namespace deixis::service {

enum class AvatarState : std::uint8_t { live = 0, held = 1, fading = 2, idle = 3 };
inline const char* avatar_state_name(AvatarState s) noexcept {
  switch (s) {
    case AvatarState::live: return "live";
    case AvatarState::held: return "held";
    case AvatarState::fading: return "fading";
    case AvatarState::idle: return "idle";
  }
  return "?";
}

struct PlaybackSettings {
  double delay_s = 0.1;
  double hold_s = 0.25;
  double fade_s = 0.5;
};

/// Linear in positions, slerp in rotations (shortest arc); u in [0, 1].
inline void interpolate_frames(const AvatarFrame& a, const AvatarFrame& b, float u, AvatarFrame& out) noexcept {
  out = u < 0.5f ? a : b;
  out.head_world = interpolate(a.head_world, b.head_world, u);
  out.hand_world = interpolate(a.hand_world, b.hand_world, u);
  out.root_world = interpolate(a.root_world, b.root_world, u);
  out.tip_world = a.tip_world + u * (b.tip_world - a.tip_world);
  out.ik_tip_world = a.ik_tip_world + u * (b.ik_tip_world - a.ik_tip_world);
  out.ik_head_world = a.ik_head_world + u * (b.ik_head_world - a.ik_head_world);
  out.sample_time_s = a.sample_time_s + double(u) * (b.sample_time_s - a.sample_time_s);
  out.source_time_s = a.source_time_s + double(u) * (b.source_time_s - a.source_time_s);
  const int n = a.joint_count == b.joint_count ? a.joint_count : 0;
  out.joint_count = std::uint8_t(n ? n : out.joint_count);
  for (int j = 0; j < n; ++j)
    out.joint_local[std::size_t(j)] = a.joint_local[std::size_t(j)].slerp(u, b.joint_local[std::size_t(j)]).normalized();
}

class RemoteAvatar {
 public:
  static constexpr int kFrames = 32;

  void set_settings(const PlaybackSettings& s) noexcept { settings_ = s; }
  /// The pose shown when nothing is known (the skeleton at rest where the avatar stands).
  void set_idle(const AvatarFrame& idle) noexcept { idle_ = idle; }
  const AvatarFrame& idle() const noexcept { return idle_; }

  /// A received frame; `arrival_s` on this site's monotonic clock.
  bool push(const AvatarFrame& f, double arrival_s) noexcept {
    // Late frames (overtaken on the way) go to their place while they are
    // newer than the oldest kept; duplicates and older ones are refused.
    int pos = count_;
    while (pos > 0 && at(pos - 1).sample_time_s >= f.sample_time_s) {
      if (at(pos - 1).sample_time_s == f.sample_time_s) {
        ++late_;
        return false;
      }
      --pos;
    }
    if (pos == 0 && count_ == kFrames) {
      ++late_;
      return false;
    }
    if (pos == count_) {
      // The clock offset: the smallest transit seen, relaxed slowly so that
      // clock drift or a changed route is followed.
      const double offset = arrival_s - f.sample_time_s;
      if (!have_offset_ || offset < offset_) offset_ = offset;
      else offset_ += 0.002 * (offset - offset_);
      have_offset_ = true;
    } else {
      ++reordered_;
    }
    if (count_ == kFrames) {  // full: the oldest goes
      first_ = (first_ + 1) % kFrames;
      --count_;
      --pos;
    }
    for (int k = count_; k > pos; --k) slot(k) = at(k - 1);
    slot(pos) = f;
    ++count_;
    ++received_;
    return true;
  }

  bool empty() const noexcept { return count_ == 0; }
  const AvatarFrame& newest() const noexcept { return at(count_ - 1); }
  std::uint64_t late() const noexcept { return late_; }
  std::uint64_t reordered() const noexcept { return reordered_; }
  std::uint64_t received() const noexcept { return received_; }
  void clear() noexcept {
    count_ = first_ = 0;
    have_offset_ = false;
  }

  /// The pose at display time `now_s` (this site's monotonic clock).
  AvatarState sample(double now_s, AvatarFrame& out) const noexcept {
    if (count_ == 0) {
      out = idle_;
      return AvatarState::idle;
    }
    const double t = now_s - offset_ - settings_.delay_s;  // on the sender's clock
    if (t <= at(0).sample_time_s) {
      out = at(0);
      return AvatarState::live;
    }
    for (int k = 1; k < count_; ++k) {
      const AvatarFrame& b = at(k);
      if (t <= b.sample_time_s) {
        const AvatarFrame& a = at(k - 1);
        const double span = b.sample_time_s - a.sample_time_s;
        const float u = span > 0.0 ? float((t - a.sample_time_s) / span) : 1.0f;
        interpolate_frames(a, b, u, out);
        return AvatarState::live;
      }
    }
    const AvatarFrame& last = newest();
    const double past = t - last.sample_time_s;
    if (past <= settings_.hold_s) {
      out = last;
      return AvatarState::held;
    }
    const double f = settings_.fade_s > 0.0 ? (past - settings_.hold_s) / settings_.fade_s : 1.0;
    if (f >= 1.0) {
      out = idle_;
      out.user_site = last.user_site;
      out.frame = last.frame;
      return AvatarState::idle;
    }
    // Smoothstep, so the avatar neither jerks into the fade nor out of it.
    const float u = float(f * f * (3.0 - 2.0 * f));
    interpolate_frames(last, idle_, u, out);
    out.frame = last.frame;
    out.sample_time_s = last.sample_time_s;
    out.source_time_s = last.source_time_s;
    return AvatarState::fading;
  }

 private:
  const AvatarFrame& at(int k) const noexcept { return frames_[std::size_t((first_ + k) % kFrames)]; }
  AvatarFrame& slot(int k) noexcept { return frames_[std::size_t((first_ + k) % kFrames)]; }

  PlaybackSettings settings_;
  std::array<AvatarFrame, kFrames> frames_{};
  int first_ = 0, count_ = 0;
  bool have_offset_ = false;
  double offset_ = 0.0;
  std::uint64_t late_ = 0, received_ = 0, reordered_ = 0;
  AvatarFrame idle_;
};

}  // namespace deixis::service
