#include "pose_replay.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>

#include "capture_devices.hpp"
#include "io/file_io.hpp"
#include "vive_driver.hpp"

namespace deixis::devices {

namespace {

struct Collector final : PoseSink {
  std::vector<TrackedPose>* out = nullptr;
  void on_pose(const TrackedPose& p) override { out->push_back(p); }
};

// Forwards events to the tracker and keeps IMU samples and the light generation.
struct Tee final : ViveEventSink {
  LightTracker* tracker = nullptr;
  DevicePoses* d = nullptr;
  void on_imu(const ImuSample& s) override {
    d->imu.push_back(s);
    tracker->on_imu(s);
  }
  void on_light(const LightPulse& p) override {
    if (p.channel != 255) d->lighthouse2 = true;
    tracker->on_light(p);
  }
  void on_sync(const LightSync& s) override {
    d->lighthouse2 = true;
    tracker->on_sync(s);
  }
};

void track_device(CaptureDevices& capture, std::size_t index, const std::vector<BaseStation>& stations,
                  const LightTrackerSettings& settings, PoseReplay& out) {
  HidDevice& replay = capture.device(index);
  ViveDriver driver(replay);
  driver.initialise();
  capture.on_host_feature(index, [&driver](ByteView sent) { driver.on_host_feature(sent); });
  if (!driver.config() || driver.config()->sensor_count() == 0) return;
  DevicePoses d;
  d.serial = driver.config()->serial;
  d.model_number = driver.config()->model_number;
  d.vendor_id = replay.info().vendor_id;
  d.product_id = replay.info().product_id;
  Collector collector;
  collector.out = &d.poses;
  LightTracker tracker(*driver.config(), stations, collector, settings);
  Tee tee;
  tee.tracker = &tracker;
  tee.d = &d;
  HidReport r;
  while (replay.read_input(r, 0) == HidStatus::ok) {
    tracker.begin_report(r.time_ns);
    driver.handle_input(r, tee);
  }
  d.counts = tracker.counts();
  d.angle_counts = tracker.angles().counts();
  d.lh1_counts = tracker.lh1_angles().counts();
  for (int c = 0; c < kLh2Channels; ++c)
    if (tracker.angles().ootx_station(c).has_calibration) d.ootx_stations.push_back(tracker.angles().ootx_station(c));
  for (int slot = 0; slot < 2; ++slot)
    if (tracker.lh1_angles().ootx_station(slot).has_calibration) d.ootx_stations.push_back(tracker.lh1_angles().ootx_station(slot));
  d.head_model = tracker.head_model();
  d.imu_model = tracker.imu_model();
  d.lh1_angle_bias_rad = tracker.lh1_angle_bias_rad();
  out.devices.push_back(std::move(d));
}

}  // namespace

Result<PoseReplay> replay_poses(const std::string& capture_path, const std::string& stations_path,
                                const LightTrackerSettings& settings) {
  Result<PoseReplay> out;
  const std::string json_path = stations_path.empty() ? capture_path + ".json" : stations_path;
  Result<std::vector<BaseStation>> stations = load_libsurvive_config(json_path);
  if (!stations) {
    out.status = stations.status;
    return out;
  }
  out.value.stations = stations.value;
  Result<std::unique_ptr<CaptureDevices>> capture = CaptureDevices::open(capture_path);
  if (!capture) {
    out.status = capture.status;
    return out;
  }
  for (std::size_t i = 0; i < capture.value->size(); ++i)
    track_device(*capture.value, i, out.value.stations, settings, out.value);
  return out;
}

std::string poses_csv(const PoseReplay& replay) {
  std::string s =
      "serial,kind,device_ticks,device_time_s,host_time_s,px,py,pz,qx,qy,qz,qw,stations,residual_rad,used,rejected,"
      "light_age_s\n";
  char line[512];
  for (const DevicePoses& d : replay.devices) {
    for (const TrackedPose& p : d.poses) {
      std::string st;
      for (int i = 0; i < kMaxStations; ++i)
        if (p.station_mask & (1u << i)) {
          if (!st.empty()) st += '+';
          st += i < static_cast<int>(replay.stations.size()) ? std::to_string(replay.stations[static_cast<std::size_t>(i)].channel)
                                                             : std::to_string(i);
        }
      const Pose& h = p.head_world;
      std::snprintf(line, sizeof line, "%s,%s,%llu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%s,%.3e,%d,%d,%.4f\n",
                    d.serial.c_str(), p.kind == TrackedPose::Kind::light ? "light" : "fused",
                    static_cast<unsigned long long>(p.device_ticks), p.device_ticks / kTicksPerSecond,
                    p.host_ns * 1e-9, h.position.x(), h.position.y(), h.position.z(), h.rotation.x(), h.rotation.y(),
                    h.rotation.z(), h.rotation.w(), st.c_str(), p.rms_rad, p.used, p.rejected, p.light_age_s);
      s += line;
    }
  }
  return s;
}

Status write_poses_csv(const PoseReplay& replay, const std::string& path) {
  return write_file_atomically(path, poses_csv(replay));
}

}  // namespace deixis::devices
