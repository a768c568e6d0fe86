#include "vive_driver.hpp"

#include <cmath>

namespace deixis::devices {

const KnownDevice* find_known_device(std::uint16_t vid, std::uint16_t pid) {
  for (const auto& k : kKnownLighthouseDevices) {
    if (k.vendor_id == vid && k.product_id == pid) return &k;
  }
  return nullptr;
}

ViveDriver::ViveDriver(HidDevice& device) : device_(device) {}

std::string ViveDriver::initialise(int max_retries) {
  HidReport r;
  // A device that is still waking up (or a dongle without a paired device) stalls.
  auto request = [&](std::uint8_t id) {
    for (int attempt = 0; attempt <= max_retries; ++attempt) {
      const HidStatus s = device_.get_feature(id, r);
      if (s == HidStatus::ok) return true;
      if (s != HidStatus::no_answer && s != HidStatus::timeout) return false;
    }
    return false;
  };

  std::string why;
  ConfigAssembler assembler;
  if (!request(0x10)) {
    why = "device did not answer configuration request 0x10";
  } else {
    for (;;) {
      if (!request(0x11)) {
        why = "configuration read stopped after " + std::to_string(assembler.compressed().size()) + " bytes";
        break;
      }
      ParseError e = ParseError::none;
      const auto step = assembler.add_chunk(r.view(), &e);
      if (step == ConfigAssembler::Step::failed) {
        why = std::string("bad configuration chunk: ") + to_string(e);
        break;
      }
      if (step == ConfigAssembler::Step::done) break;
    }
    if (assembler.done()) {
      const auto& bytes = assembler.compressed();
      config_ = parse_config_stream(ByteView{bytes.data(), bytes.size()}, &why);
    }
  }

  ImuRanges ranges = fallback_ranges(config_ && config_->is_hmd());
  if (request(0x01)) {
    if (auto parsed = parse_range_modes(r.view())) ranges = *parsed;
  }
  scaler_ = ImuScaler(ranges, config_ ? config_->imu : ImuCalibration{});
  return config_ ? std::string{} : why;
}

HidStatus ViveDriver::select_watchman_light_mode(WatchmanLightMode m) {
  const std::uint8_t mode = m == WatchmanLightMode::raw_mode1 ? 1 : 0;
  const std::uint8_t cmd[] = {0xff, 0x87, 0x06, 0x01, mode, 0x00, 0x02, 0x00, 0x00};
  const HidStatus s = device_.send_feature(ByteView{cmd, sizeof(cmd)});
  if (s == HidStatus::ok) watchman_.set_light_mode(m);
  return s;
}

void ViveDriver::emit_imu(const RawImuSample& raw, std::uint64_t host_ns, ViveEventSink& sink) {
  std::uint64_t ticks = raw.ticks;
  if (have_imu_) {
    if (raw.ticks == last_imu_ticks32_) return;  // the same sample sent twice
    // Steps are short and forward (1-4 ms). A step that disagrees with the
    // host clock by more than 0.25 s is a device clock reset: continue the
    // unwrapped clock from the host's elapsed time instead.
    const auto step = static_cast<std::int32_t>(raw.ticks - last_imu_ticks32_);
    const double host_s = host_ns >= last_imu_host_ns_ ? (host_ns - last_imu_host_ns_) * 1e-9 : 0.0;
    if (std::abs(step / kTicksPerSecond - host_s) > 0.25) {
      ++counts_.clock_resets;
      ticks = last_imu_ticks_ + static_cast<std::uint64_t>(host_s * kTicksPerSecond) + 1;
    } else if (step <= 0) {
      ++counts_.imu_out_of_order;
      ticks = static_cast<std::uint64_t>(static_cast<std::int64_t>(last_imu_ticks_) + step);
    } else {
      ticks = last_imu_ticks_ + static_cast<std::uint64_t>(step);
    }
  }
  have_imu_ = true;
  last_imu_ticks_ = ticks;
  last_imu_ticks32_ = raw.ticks;
  last_imu_host_ns_ = host_ns;
  sink.on_imu(scaler_.scale(raw, ticks));
}

void ViveDriver::handle_input(const HidReport& report, ViveEventSink& sink) {
  ++counts_.input_reports;
  const ByteView v = report.view();
  if (v.size == 0) {
    ++counts_.rejected_reports;
    return;
  }
  switch (v[0]) {
    case 0x20:
      if (imu_.decode(v, imu_batch_) != ParseError::none) {
        ++counts_.rejected_reports;
        return;
      }
      for (std::size_t i = 0; i < imu_batch_.count; ++i) emit_imu(imu_batch_.samples[i], report.time_ns, sink);
      return;
    case 0x23:
    case 0x24:
    case 0x26: {
      // A report with one bad message still yields the other message's events.
      if (watchman_.decode(v, watchman_events_) != ParseError::none) ++counts_.rejected_reports;
      const auto& w = watchman_events_;
      for (std::size_t i = 0; i < w.imu_count; ++i) emit_imu(w.imu[i], report.time_ns, sink);
      for (std::size_t i = 0; i < w.button_count; ++i) sink.on_buttons(w.buttons[i], report.time_ns);
      for (std::size_t i = 0; i < w.light.pulse_count; ++i) sink.on_light(w.light.pulses[i]);
      for (std::size_t i = 0; i < w.light.sync_count; ++i) sink.on_sync(w.light.syncs[i]);
      return;
    }
    case 0x21:
    case 0x25:
    case 0x28: {
      const ParseError e = light_.decode(v, last_imu_ticks32_, light_batch_);
      if (e != ParseError::none) ++counts_.rejected_reports;
      for (std::size_t i = 0; i < light_batch_.pulse_count; ++i) sink.on_light(light_batch_.pulses[i]);
      for (std::size_t i = 0; i < light_batch_.sync_count; ++i) sink.on_sync(light_batch_.syncs[i]);
      return;
    }
    case 0x01: {
      bool is_input = false;
      ButtonState b;
      if (buttons_.decode(v, is_input, b) != ParseError::none) {
        ++counts_.rejected_reports;
        return;
      }
      if (is_input) sink.on_buttons(b, report.time_ns);
      return;
    }
    case 0x00:
    case 0x27:
      ++counts_.ignored_reports;
      return;
    default:
      ++counts_.unknown_reports;
      return;
  }
}

}  // namespace deixis::devices
