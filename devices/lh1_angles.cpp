#include "lh1_angles.hpp"

#include <cmath>

#include "lighthouse_model.hpp"

namespace deixis::devices {

std::size_t Lh1AngleDecoder::on_pulse(const LightPulse& p, Events& out) {
  std::size_t n = 0;
  // Insert in time order (times compared across the 32-bit wrap).
  if (pending_count_ == pending_.size()) {
    const Lh1Event e = decode(pending_[0]);  // full: the oldest goes now
    if (e.kind != Lh1Event::Kind::none) out[n++] = e;
    for (std::size_t i = 1; i < pending_count_; ++i) pending_[i - 1] = pending_[i];
    --pending_count_;
  }
  std::size_t at = pending_count_;
  while (at > 0 && static_cast<std::int32_t>(pending_[at - 1].start_ticks - p.start_ticks) > 0) {
    pending_[at] = pending_[at - 1];
    --at;
  }
  pending_[at] = p;
  ++pending_count_;
  const std::uint32_t newest = pending_[pending_count_ - 1].start_ticks;
  std::size_t done = 0;
  while (done < pending_count_ && static_cast<std::int32_t>(newest - pending_[done].start_ticks) > 30000) {
    const Lh1Event e = decode(pending_[done++]);
    if (e.kind != Lh1Event::Kind::none) out[n++] = e;
  }
  for (std::size_t i = done; i < pending_count_; ++i) pending_[i - done] = pending_[i];
  pending_count_ -= done;
  return n;
}

Lh1Event Lh1AngleDecoder::decode(const LightPulse& p) {
  Lh1Event e;
  e.ticks = p.start_ticks;
  if (p.length_ticks >= 2500 && p.length_ticks <= 7000) {
    // Other sensors' view of the same flash start within a few microseconds.
    if (have_flash_ && p.start_ticks - last_flash_ < 1500) return e;
    const auto code = static_cast<int>(std::lround((static_cast<double>(p.length_ticks) - 2750.0) / 500.0));
    if (code < 0 || code > 7) {
      ++counts_.unclassified;
      return e;
    }
    ++counts_.flashes;
    const std::uint32_t since = p.start_ticks - last_flash_;
    // The second flash of a pair follows the first by 20,000 ticks.
    const bool second = have_flash_ && since > 15000 && since < 25000 && last_slot_ == 0;
    e.kind = Lh1Event::Kind::flash;
    e.slot = second ? 1 : 0;
    e.axis = code & 1;
    e.data = (code & 2) != 0;
    e.skip = (code & 4) != 0;
    e.cycle_start = !second;
    have_flash_ = true;
    last_flash_ = p.start_ticks;
    last_slot_ = e.slot;
    if (e.cycle_start) {
      cycle_start_ = p.start_ticks;
      have_cycle_ = true;
      sweeping_slot_ = -1;
    }
    if (!e.skip) {
      sweeping_slot_ = e.slot;
      sweep_axis_ = e.axis;
    }
    Slot& s = slots_[static_cast<std::size_t>(e.slot)];
    if (s.decoder.push_bit(e.data) == OotxDecoder::Event::packet) {
      BaseStation b = s.ootx;
      if (parse_ootx_lh1(s.decoder.payload(), b)) {
        s.ootx = b;
        ++counts_.ootx_packets;
      }
    }
    return e;
  }
  if (p.length_ticks >= 2500) {
    ++counts_.unclassified;
    return e;
  }
  ++counts_.sweeps;
  const std::uint32_t t = p.start_ticks + p.length_ticks / 2 - cycle_start_;
  if (!have_cycle_ || sweeping_slot_ < 0 || t >= kLh1CycleTicks) {
    ++counts_.sweeps_without_cycle;
    return e;
  }
  e.kind = Lh1Event::Kind::sweep;
  e.slot = sweeping_slot_;
  e.axis = sweep_axis_;
  e.sensor = p.sensor;
  e.angle = t * (kPi / kLh1CycleTicks) - kPi / 2.0;
  return e;
}

}  // namespace deixis::devices
