#include "device_source.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>

#include "../../devices/base_station.hpp"
#include "../../devices/capture_devices.hpp"
#include "../../devices/hidapi_device.hpp"
#include "../../devices/light_tracker.hpp"
#include "../../devices/tracking_source.hpp"
#include "../../devices/vive_driver.hpp"

namespace deixis::service {

using namespace deixis::devices;

namespace {

constexpr double kReopenIntervalS = 1.0;

}  // namespace

struct DeviceSource::State {
  // One opened Lighthouse device and its decoding chain.
  struct Slot final : PoseSink {
    State* owner = nullptr;
    std::string serial;
    HidDevice* device = nullptr;
    std::unique_ptr<HidDevice> owned;  // live devices
    std::unique_ptr<ViveDriver> driver;
    std::unique_ptr<LightTracker> tracker;
    bool is_head = false, is_wrist = false;
    bool has_pending = false, ended = false, lost = false;
    double next_reopen_s = 0.0;
    HidReport pending;

    // Only the IMU-rate fused poses go to the assembler, as frames_from_poses
    // takes them (light poses are the filter's corrections).
    void on_pose(const TrackedPose& p) override { owner->take_pose(*this, p); }
  };

  DeviceSourceConfig config;
  std::vector<BaseStation> stations;
  std::unique_ptr<CaptureDevices> capture;
  std::vector<std::unique_ptr<Slot>> slots;
  TrackingFrameAssembler assembler;
  DeviceSourceCounts counts;
  TrackingFrameSink* sink = nullptr;
  double capture_t0_s = 0.0, start_s = 0.0;
  bool started = false, drained = false;
  double last_sample_s = -std::numeric_limits<double>::infinity();
  TrackingFrame frame;

  explicit State(const TrackingFrameSettings& s) : assembler(s) {}

  void take_pose(Slot& slot, const TrackedPose& p) noexcept {
    if (p.kind != TrackedPose::Kind::fused) return;
    const double t = double(p.host_ns) * 1e-9;
    const Pose tracking = world_to_tracking_space(p.head_world);
    last_sample_s = std::max(last_sample_s, t);
    if (slot.is_head) {
      assembler.push_head(t, tracking * config.head_offset);
      ++counts.poses_head;
      emit(t);
    }
    if (slot.is_wrist) {
      assembler.push_wrist_tracker(t, tracking);
      ++counts.poses_wrist;
      emit(t);
    }
  }

  void emit(double t) noexcept {
    while (assembler.next_frame(t, frame)) {
      if (frame.head_valid && frame.wrist_valid) ++counts.frames;
      else ++counts.frames_partial;
      if (sink) sink->on_frame(frame);
    }
  }

  void feed(Slot& slot) noexcept {
    ++counts.reports;
    slot.tracker->begin_report(slot.pending.time_ns);
    slot.driver->handle_input(slot.pending, *slot.tracker);
    slot.has_pending = false;
  }

  // Builds the decoding chain of an opened device; false when it is not a
  // Lighthouse device with light sensors.
  bool attach(Slot& slot, HidDevice& device) {
    slot.device = &device;
    slot.driver = std::make_unique<ViveDriver>(device);
    slot.driver->initialise();
    if (!slot.driver->config() || slot.driver->config()->sensor_count() == 0) return false;
    const std::uint16_t pid = device.info().product_id;
    if (!capture && (pid == 0x2101 || pid == 0x2102)) slot.driver->select_watchman_light_mode(WatchmanLightMode::raw_mode1);
    slot.serial = slot.driver->config()->serial;
    slot.tracker = std::make_unique<LightTracker>(*slot.driver->config(), stations, slot);
    return true;
  }

  // Live: opens the connected device with `serial` (nullptr if absent).
  std::unique_ptr<Slot> open_live(const std::string& serial, std::string* found) {
    std::string error;
    for (const HidDeviceInfo& info : enumerate_hid(0, 0, &error)) {
      if (!find_known_device(info.vendor_id, info.product_id)) continue;
      std::string why;
      std::unique_ptr<HidapiDevice> dev = HidapiDevice::open(info, why);
      if (!dev) continue;
      auto slot = std::make_unique<Slot>();
      slot->owner = this;
      HidDevice& d = *dev;
      slot->owned = std::move(dev);
      if (!attach(*slot, d)) continue;
      if (found) *found += (found->empty() ? "" : ", ") + slot->serial;
      if (slot->serial == serial) return slot;
    }
    return nullptr;
  }
};

DeviceSource::DeviceSource() = default;
DeviceSource::~DeviceSource() = default;

Status DeviceSource::open(const DeviceSourceConfig& config) {
  TrackingFrameSettings fs;
  fs.tracker_to_wrist = config.wrist_offset;
  s_ = std::make_unique<State>(fs);
  State& s = *s_;
  s.config = config;
  const std::string stations_path = config.stations.empty() ? config.capture + ".json" : config.stations;
  if (stations_path.empty()) return Status::error("stations: a libsurvive configuration with the base stations is needed");
  Result<std::vector<BaseStation>> stations = load_libsurvive_config(stations_path);
  if (!stations) return stations.status.prefixed("stations: ");
  s.stations = stations.value;

  std::string found;
  if (!config.capture.empty()) {
    Result<std::unique_ptr<CaptureDevices>> c = CaptureDevices::open(config.capture);
    if (!c) return c.status.prefixed("capture: ");
    s.capture = std::move(c.value);
    for (std::size_t i = 0; i < s.capture->size(); ++i) {
      auto slot = std::make_unique<State::Slot>();
      slot->owner = &s;
      if (!s.attach(*slot, s.capture->device(i))) continue;
      ViveDriver* driver = slot->driver.get();
      s.capture->on_host_feature(i, [driver](ByteView sent) { driver->on_host_feature(sent); });
      found += (found.empty() ? "" : ", ") + slot->serial;
      slot->is_head = slot->serial == config.head_serial;
      slot->is_wrist = slot->serial == config.wrist_serial;
      if (slot->is_head || slot->is_wrist) s.slots.push_back(std::move(slot));
    }
  } else {
    for (const std::string* serial : {&config.head_serial, &config.wrist_serial}) {
      if (serial == &config.wrist_serial && config.wrist_serial == config.head_serial) break;
      std::unique_ptr<State::Slot> slot = s.open_live(*serial, &found);
      if (!slot) continue;
      s.slots.push_back(std::move(slot));
    }
    for (auto& slot : s.slots) {
      slot->is_head = slot->serial == config.head_serial;
      slot->is_wrist = slot->serial == config.wrist_serial;
    }
  }
  for (const std::string* serial : {&config.head_serial, &config.wrist_serial}) {
    bool have = false;
    for (const auto& slot : s.slots) have = have || slot->serial == *serial;
    if (!have)
      return Status::error(std::string(serial == &config.head_serial ? "head" : "wrist") + ": no Lighthouse device with serial '" +
                           *serial + "' " + (config.capture.empty() ? "is connected" : "is in " + config.capture) +
                           " (found: " + (found.empty() ? "none" : found) + ")");
  }
  // A capture starts at its first report.
  if (s.capture) {
    double t0 = std::numeric_limits<double>::infinity();
    for (auto& slot : s.slots) {
      if (slot->device->read_input(slot->pending, 0) == HidStatus::ok) {
        slot->has_pending = true;
        t0 = std::min(t0, double(slot->pending.time_ns) * 1e-9);
      } else {
        slot->ended = true;
      }
    }
    s.capture_t0_s = std::isfinite(t0) ? t0 : 0.0;
  }
  return Status::ok();
}

void DeviceSource::start(double now_s) noexcept {
  s_->start_s = now_s;
  s_->started = true;
}

bool DeviceSource::is_capture() const noexcept { return s_ && s_->capture != nullptr; }

bool DeviceSource::finished() const noexcept { return is_capture() && s_->drained; }

const DeviceSourceCounts& DeviceSource::counts() const noexcept { return s_->counts; }

double DeviceSource::wait_s(double now_s) const noexcept {
  const State& s = *s_;
  if (!s.capture || s.drained || !s.started) return 1e9;
  if (s.config.speed <= 0.0) return 0.0;
  double next = std::numeric_limits<double>::infinity();
  for (const auto& slot : s.slots)
    if (slot->has_pending) next = std::min(next, double(slot->pending.time_ns) * 1e-9);
  if (!std::isfinite(next)) return 0.0;
  return std::max(0.0, s.start_s + (next - s.capture_t0_s) / s.config.speed - now_s);
}

void DeviceSource::poll(double now_s, TrackingFrameSink& sink) noexcept {
  State& s = *s_;
  s.sink = &sink;
  if (s.capture) {
    if (!s.started || s.drained) return;
    // Reports in host-time order across the devices, each when it is due.
    const double source_now = s.config.speed > 0.0 ? s.capture_t0_s + (now_s - s.start_s) * s.config.speed
                                                   : std::numeric_limits<double>::infinity();
    const std::uint64_t frames_before = s.counts.frames + s.counts.frames_partial;
    for (int budget = 0; budget < 100000; ++budget) {
      State::Slot* next = nullptr;
      for (auto& slot : s.slots)
        if (slot->has_pending && (!next || slot->pending.time_ns < next->pending.time_ns)) next = slot.get();
      if (!next) {
        // The end: what is due after the last sample, as frames_from_poses drains.
        s.emit(s.last_sample_s + s.assembler.settings().latency_s);
        s.drained = true;
        break;
      }
      if (double(next->pending.time_ns) * 1e-9 > source_now) break;
      s.feed(*next);
      const HidStatus st = next->device->read_input(next->pending, 0);
      next->has_pending = st == HidStatus::ok;
      next->ended = !next->has_pending;
      // As fast as possible: one frame per poll.
      if (s.config.speed <= 0.0 && s.counts.frames + s.counts.frames_partial > frames_before) break;
    }
    s.sink = nullptr;
    return;
  }
  for (auto& slot : s.slots) {
    if (slot->lost) {
      if (now_s < slot->next_reopen_s) continue;
      slot->next_reopen_s = now_s + kReopenIntervalS;
      // Re-opening allocates; it happens only while a device is away.
      std::unique_ptr<State::Slot> fresh = s.open_live(slot->serial, nullptr);
      if (!fresh) continue;
      fresh->is_head = slot->is_head;
      fresh->is_wrist = slot->is_wrist;
      slot = std::move(fresh);
      std::fprintf(stderr, "deixisd: device %s is back\n", slot->serial.c_str());
      continue;
    }
    for (int k = 0; k < 256; ++k) {
      const HidStatus st = slot->device->read_input(slot->pending, 0);
      if (st == HidStatus::ok) {
        s.feed(*slot);
        continue;
      }
      if (st == HidStatus::disconnected || st == HidStatus::error || st == HidStatus::end_of_stream) {
        ++s.counts.disconnects;
        slot->lost = true;
        slot->next_reopen_s = now_s + kReopenIntervalS;
        std::fprintf(stderr, "deixisd: device %s went away (%s); retrying every %.0f s\n", slot->serial.c_str(),
                     to_string(st), kReopenIntervalS);
      }
      break;
    }
  }
  s.sink = nullptr;
}

}  // namespace deixis::service
