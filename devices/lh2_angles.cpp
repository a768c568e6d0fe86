#include "lh2_angles.hpp"

#include <cmath>

#include "lighthouse_model.hpp"
#include "vive_imu.hpp"

namespace deixis::devices {

namespace {
// The period follows each turn with this weight: the rotor's rate drifts slowly, sync times are exact.
constexpr double kPeriodWeight = 0.1;
}  // namespace

double lh2_channel_rate_hz(int channel) {
  // Valve's channel rates (the rotor rates a Lighthouse 2 station runs at per channel).
  static constexpr double rates[kLh2Channels] = {50.0521, 50.1567, 50.3673, 50.5796, 50.6864, 50.9014,
                                                 51.0096, 51.1182, 51.2273, 51.6685, 52.2307, 52.6894,
                                                 52.9217, 53.2741, 53.7514, 54.1150};
  return rates[channel & 15];
}

double Lh2AngleDecoder::period_ticks(int channel) const {
  const Channel& c = channels_[static_cast<std::size_t>(channel & 15)];
  return c.period > 0.0 ? c.period : kTicksPerSecond / lh2_channel_rate_hz(channel);
}

bool Lh2AngleDecoder::on_sync(const LightSync& sync) {
  if (sync.channel >= kLh2Channels) {
    ++counts_.bad_syncs;
    return false;
  }
  Channel& c = channels_[sync.channel];
  ++counts_.syncs;
  const double nominal = kTicksPerSecond / lh2_channel_rate_hz(sync.channel);
  if (c.have_sync) {
    const std::uint32_t delta = sync.ticks - c.last_sync;  // wraps with the clock
    const double turns = std::floor(delta / nominal + 0.5);
    if (turns < 1.0 || turns > 10.0 || std::fabs(delta / turns - nominal) > nominal * 0.01) {
      // Not a whole number of turns: a misassigned or corrupt sync. Keep the old reference.
      ++counts_.bad_syncs;
      if (turns > 10.0) c.have_sync = false;
      c.decoder.reset();
      return false;
    }
    if (turns == 1.0) {
      c.period = c.period > 0.0 ? (1.0 - kPeriodWeight) * c.period + kPeriodWeight * delta : static_cast<double>(delta);
    } else {
      c.decoder.reset();  // missed syncs are missing OOTX bits
    }
    c.rotation += static_cast<std::uint64_t>(turns);
  }
  c.have_sync = true;
  c.last_sync = sync.ticks;
  const OotxDecoder::Event e = c.decoder.push_bit(sync.ootx);
  if (e == OotxDecoder::Event::bad_crc) ++counts_.ootx_bad_crcs;
  if (e != OotxDecoder::Event::packet) return false;
  ++counts_.ootx_packets;
  BaseStation s = c.ootx;
  if (!parse_ootx_lh2(c.decoder.payload(), s)) return false;
  c.ootx = s;
  return true;
}

bool Lh2AngleDecoder::on_sweep(const LightPulse& pulse, Lh2Angle& out) {
  ++counts_.sweeps;
  if (pulse.channel >= kLh2Channels) {
    ++counts_.sweeps_without_sync;
    return false;
  }
  const Channel& c = channels_[pulse.channel];
  if (!c.have_sync) {
    ++counts_.sweeps_without_sync;
    return false;
  }
  const double period = period_ticks(pulse.channel);
  const std::uint32_t since = pulse.start_ticks - c.last_sync;
  const double turns = std::floor(since / period);
  if (turns > 10.0) {
    ++counts_.stale_sweeps;
    return false;
  }
  const double t = since - turns * period;
  out.channel = pulse.channel;
  out.sensor = pulse.sensor;
  out.ticks = pulse.start_ticks;
  out.phase = 2.0 * kPi * t / period;
  out.plane = out.phase > kPi ? 1 : 0;
  out.angle = out.phase - (out.plane == 0 ? 2.0 : 4.0) * kPi / 3.0;
  out.ambiguous = std::fabs(out.phase - kPi) < 0.1 * kPi;
  out.rotation = c.rotation + static_cast<std::uint64_t>(turns);
  return true;
}

}  // namespace deixis::devices
