#include "lh1_angles.hpp"

#include <algorithm>
#include <cmath>

#include "lighthouse_model.hpp"

namespace deixis::devices {

namespace {
// Pulses at least this long start a flash (a sweep hit lasts under 1000 ticks;
// a flash seen late by a sensor can be as short as ~2000).
constexpr std::uint32_t kMinFlashTicks = 1500;
constexpr double kNominalTicks = 2750.0, kUnitTicks = 500.0;
constexpr double kMaxHoldTicks = 2.0 * kLh1CycleTicks;
bool before(std::uint32_t a, std::uint32_t b) { return static_cast<std::int32_t>(a - b) < 0; }
}  // namespace

std::size_t Lh1AngleDecoder::on_pulse(const LightPulse& p, Events& out) {
  std::size_t n = 0;
  // Insert in time order (times compared across the 32-bit wrap).
  if (pending_count_ == pending_.size()) {
    decode(pending_[0], out, n);  // full: the oldest goes now
    for (std::size_t i = 1; i < pending_count_; ++i) pending_[i - 1] = pending_[i];
    --pending_count_;
  }
  std::size_t at = pending_count_;
  while (at > 0 && before(p.start_ticks, pending_[at - 1].start_ticks)) {
    pending_[at] = pending_[at - 1];
    --at;
  }
  pending_[at] = p;
  ++pending_count_;
  const std::uint32_t newest = pending_[pending_count_ - 1].start_ticks;
  // How late a pulse can come after a newer one: a wired headset's within
  // microseconds, a Watchman report spans up to a cycle, newest first. Hold
  // pulses that long (and a margin) before decoding them in time order.
  const auto late = static_cast<std::int32_t>(newest - p.start_ticks);
  if (late > 0 && static_cast<double>(late) > hold_ticks_ / 1.25 - 30000.0)
    hold_ticks_ = std::min(kMaxHoldTicks, 1.25 * late + 30000.0);
  std::size_t done = 0;
  while (done < pending_count_ && static_cast<double>(static_cast<std::int32_t>(newest - pending_[done].start_ticks)) > hold_ticks_)
    decode(pending_[done++], out, n);
  for (std::size_t i = done; i < pending_count_; ++i) pending_[i - done] = pending_[i];
  pending_count_ -= done;
  return n;
}

void Lh1AngleDecoder::close_flash(Events& out, std::size_t& n) {
  flash_open_ = false;
  const double units = (static_cast<double>(flash_longest_) - kNominalTicks - offset_) / kUnitTicks;
  const long code = std::lround(units);
  if (!(units > -0.5 && units < 7.5)) {
    ++counts_.unclassified;
    return;
  }
  // Follow the receiver's offset with clean flashes only (a late sensor's short view is not one).
  const double miss = (units - static_cast<double>(code)) * kUnitTicks;
  if (std::fabs(miss) < 150.0) offset_ = std::min(480.0, std::max(0.0, offset_ + 0.05 * miss));
  ++counts_.flashes;
  Lh1Event e;
  e.ticks = flash_start_;
  const std::uint32_t since = flash_start_ - last_flash_;
  // The second flash of a pair follows the first by 20,000 ticks; when the
  // first was not seen, the second still stands 20,000 ticks into a cycle
  // (counted from the last cycle start, within a few cycles).
  const std::uint32_t since_cycle = flash_start_ - cycle_start_;
  const std::uint32_t into_cycle = since_cycle % kLh1CycleTicks;
  const bool pair = have_flash_ && since > 15000 && since < 25000 && last_slot_ == 0;
  const bool alone = have_cycle_ && !pair && since_cycle < 8 * kLh1CycleTicks && into_cycle > 15000 && into_cycle < 25000;
  const bool second = pair || alone;
  if (alone) {
    // Its cycle started where the unseen first flash would have been; nothing sweeps until a flash says so.
    cycle_start_ = flash_start_ - into_cycle;
    sweeping_slot_ = -1;
  }
  e.kind = Lh1Event::Kind::flash;
  e.slot = second ? 1 : 0;
  e.axis = static_cast<int>(code & 1);
  e.data = (code & 2) != 0;
  e.skip = (code & 4) != 0;
  e.cycle_start = !second || alone;
  have_flash_ = true;
  last_flash_ = flash_start_;
  last_slot_ = e.slot;
  if (!second) {
    cycle_start_ = flash_start_;
    have_cycle_ = true;
    sweeping_slot_ = -1;
  }
  if (!e.skip) {
    sweeping_slot_ = e.slot;
    sweep_axis_ = e.axis;
    sweep_start_ = flash_start_;
  }
  Slot& s = slots_[static_cast<std::size_t>(e.slot)];
  if (s.decoder.push_bit(e.data) == OotxDecoder::Event::packet) {
    BaseStation b = s.ootx;
    if (parse_ootx_lh1(s.decoder.payload(), b)) {
      s.ootx = b;
      ++counts_.ootx_packets;
    }
  }
  out[n++] = e;
}

void Lh1AngleDecoder::decode(const LightPulse& p, Events& out, std::size_t& n) {
  if (flash_open_) {
    // A pulse starting inside the flash is another sensor's view of it.
    if (!before(p.start_ticks, flash_start_) && before(p.start_ticks, flash_end_)) {
      flash_longest_ = std::max(flash_longest_, p.length_ticks);
      if (before(flash_end_, p.start_ticks + p.length_ticks)) flash_end_ = p.start_ticks + p.length_ticks;
      return;
    }
    close_flash(out, n);
  }
  if (p.length_ticks >= kMinFlashTicks) {
    if (p.length_ticks > 8000) {
      ++counts_.unclassified;
      return;
    }
    flash_open_ = true;
    flash_start_ = p.start_ticks;
    flash_end_ = p.start_ticks + p.length_ticks;
    flash_longest_ = p.length_ticks;
    return;
  }
  ++counts_.sweeps;
  const std::uint32_t t = p.start_ticks + p.length_ticks / 2 - sweep_start_;
  if (!have_cycle_ || sweeping_slot_ < 0 || static_cast<std::uint32_t>(p.start_ticks - cycle_start_) >= kLh1CycleTicks ||
      t >= kLh1CycleTicks) {
    ++counts_.sweeps_without_cycle;
    return;
  }
  Lh1Event e;
  e.ticks = p.start_ticks;
  e.kind = Lh1Event::Kind::sweep;
  e.slot = sweeping_slot_;
  e.axis = sweep_axis_;
  e.sensor = p.sensor;
  e.angle = t * (kPi / kLh1CycleTicks) - kPi / 2.0;
  out[n++] = e;
}

}  // namespace deixis::devices
