#include "capture_summary.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>

#include "../io/file_io.hpp"
#include "gzip_file.hpp"
#include "libsurvive_log.hpp"
#include "raw_recording.hpp"
#include "usbmon_capture.hpp"
#include "vive_driver.hpp"

namespace deixis::devices {

namespace {

class SummarySink final : public ViveEventSink {
 public:
  explicit SummarySink(DeviceSummary& s, bool keep) : s_(s), keep_(keep) {}
  void on_imu(const ImuSample& x) override {
    ticks_.push_back(x.ticks);
    accel_g_.push_back(x.accel_imu.norm() / kStandardGravity);
    if (keep_) s_.imu.push_back(x);
  }
  void on_buttons(const ButtonState& b, std::uint64_t) override {
    s_.button_events += static_cast<std::uint64_t>(button_transitions(pressed_, b.pressed));
    pressed_ = b.pressed;
  }
  void on_light(const LightPulse& p) override {
    ++s_.light_pulses;
    s_.max_light_sensor = std::max<int>(s_.max_light_sensor, p.sensor);
  }
  void on_sync(const LightSync&) override { ++s_.light_syncs; }

  void finish() {
    s_.imu_samples = ticks_.size();
    if (ticks_.size() >= 2) {
      std::vector<std::uint64_t> steps;
      steps.reserve(ticks_.size() - 1);
      for (std::size_t i = 1; i < ticks_.size(); ++i)
        if (ticks_[i] > ticks_[i - 1]) steps.push_back(ticks_[i] - ticks_[i - 1]);
      if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
        s_.imu_rate_hz = kTicksPerSecond / static_cast<double>(steps[steps.size() / 2]);
      }
    }
    if (!accel_g_.empty()) {
      std::nth_element(accel_g_.begin(), accel_g_.begin() + static_cast<std::ptrdiff_t>(accel_g_.size() / 2),
                       accel_g_.end());
      s_.accel_g_median = accel_g_[accel_g_.size() / 2];
    }
  }

 private:
  DeviceSummary& s_;
  bool keep_;
  std::uint32_t pressed_ = 0;
  std::vector<std::uint64_t> ticks_;
  std::vector<double> accel_g_;
};

}  // namespace

namespace {

// Initialises the driver on `device`, then decodes every input report it yields.
template <typename Replay>
DeviceSummary summarise_device(Replay& replay, DeviceSummary s, bool keep_imu_samples) {
  ViveDriver driver(replay);
  s.config_error = driver.initialise();
  replay.on_host_feature = [&driver](ByteView sent) { driver.on_host_feature(sent); };
  if (driver.config()) {
    s.serial = driver.config()->serial;
    s.model_number = driver.config()->model_number;
    s.sensors = driver.config()->sensor_count();
  }
  if (s.serial.empty()) s.serial = replay.info().serial;
  s.ranges_from_device = driver.scaler().ranges().from_device;

  SummarySink sink(s, keep_imu_samples);
  HidReport r;
  while (replay.read_input(r, 0) == HidStatus::ok) driver.handle_input(r, sink);
  sink.finish();
  s.input_reports = driver.counts().input_reports;
  s.rejected_reports = driver.counts().rejected_reports;
  s.imu_out_of_order = driver.counts().imu_out_of_order;
  s.clock_resets = driver.counts().clock_resets;
  return s;
}

std::string describe_unknown(const std::vector<std::uint8_t>& bytes) {
  std::size_t printable = 0;
  const std::size_t n = std::min<std::size_t>(bytes.size(), 256);
  for (std::size_t i = 0; i < n; ++i)
    if ((bytes[i] >= 0x20 && bytes[i] < 0x7f) || bytes[i] == '\n' || bytes[i] == '\t') ++printable;
  if (n > 0 && printable == n)
    return "is text, not a usbmon pcap capture or a deixis raw HID recording (a libsurvive .rec event log?)";
  return "is neither a usbmon pcap capture nor a deixis raw HID recording";
}

}  // namespace

CaptureSummary summarise_capture(const std::string& path, bool keep_imu_samples) {
  CaptureSummary out;
  // Told apart by the first bytes, so that a pcap streams (never held whole)
  // and a file that is none of the formats costs only its head.
  GunzipResult head = read_head_maybe_gzip(path, 4096);
  if (!head.error.empty()) {
    out.error = head.error;
    return out;
  }
  const ByteView head_bytes{head.data.data(), head.data.size()};
  const std::uint32_t magic = head_bytes.size >= 4 ? le32(head_bytes, 0) : 0;
  const bool pcap = magic == 0xa1b2c3d4u || magic == 0xd4c3b2a1u || magic == 0xa1b23c4du || magic == 0x4d3cb2a1u ||
                    magic == 0x0a0d0d0au;
  const bool recording = head_bytes.size >= 8 && std::equal(head_bytes.data, head_bytes.data + 8, "DXHIDREC");
  const std::string head_text(head.data.begin(), head.data.end());
  if (!pcap && !recording && !looks_like_libsurvive_log(head_text)) {
    out.error = path + " " + describe_unknown(head.data);
    return out;
  }

  if (!pcap) {
    GunzipResult file = read_maybe_gzip(path);
    if (!file.error.empty()) {
      out.error = file.error;
      return out;
    }
    out.trailing_bytes = file.trailing_bytes;
    if (recording) {
      RecordingHidDevice rec;
      if (std::string e = rec.load_bytes(std::move(file.data)); !e.empty()) {
        out.error = path + ": " + e;
        return out;
      }
      DeviceSummary s;
      s.vendor_id = rec.info().vendor_id;
      s.product_id = rec.info().product_id;
      out.records = rec.input_count();
      out.devices.push_back(summarise_device(rec, s, keep_imu_samples));
      return out;
    }
    const std::string text(file.data.begin(), file.data.end());
    file.data = {};
    LibsurviveLog log;
    if (std::string e = parse_libsurvive_log(text, log); !e.empty()) {
      out.error = path + ": " + e;
      return out;
    }
    // What libsurvive logged: configuration and light; these logs carry no IMU samples.
    out.records = log.lines;
    out.from_libsurvive_log = true;
    for (const auto& d : log.devices) {
      DeviceSummary s;
      s.name = d.codename;
      if (d.config) {
        s.vendor_id = static_cast<std::uint16_t>(d.config->device_vid);
        s.product_id = static_cast<std::uint16_t>(d.config->device_pid);
        s.serial = d.config->serial;
        s.model_number = d.config->model_number;
        s.sensors = d.config->sensor_count();
      } else {
        s.config_error = "no CONFIG line for " + d.codename;
      }
      s.light_pulses = d.sweeps.size();
      s.light_syncs = d.syncs;
      for (const auto& w : d.sweeps) s.max_light_sensor = std::max(s.max_light_sensor, w.sensor);
      out.devices.push_back(std::move(s));
    }
    return out;
  }

  std::string error;
  auto capture = UsbmonCapture::load(path, error);
  if (!capture) {
    out.error = error;
    return out;
  }
  out.trailing_bytes = capture->trailing_bytes();
  // The companion file is optional (1 MiB at most): without it devices have no vid/pid names.
  if (std::string text; deixis::read_file(path + ".usbdevs", text, std::size_t(1) << 20)) {
    std::string bad;
    capture->apply_usbdevs(parse_usbdevs(text, &bad));
  }
  out.records = capture->records();

  for (const CapturedDevice& d : capture->devices()) {
    // Only devices named in .usbdevs, or with HID traffic, are worth a line.
    if (d.steps.empty() && d.feature_answers.empty() && d.name.empty()) continue;
    DeviceSummary s;
    s.vendor_id = d.vendor_id;
    s.product_id = d.product_id;
    s.bus = d.bus;
    s.devnum = d.devnum;
    s.name = d.name;
    ReplayHidDevice replay(d);
    out.devices.push_back(summarise_device(replay, s, keep_imu_samples));
  }
  return out;
}

}  // namespace deixis::devices
