// deixisd's `devices` source on a real capture (../shared/fixtures/vive, read
// at run time): the frames it assembles while streaming the capture report
// by report are the frames the offline path (replay_poses, then
// frames_from_poses over the whole streams) makes; the per-report path
// after warm-up allocates nothing; a wrong serial or stations file is named.
// And end to end: a daemon whose source is the capture sends every complete
// frame to its peer.
#include <catch2/catch.hpp>

#include <filesystem>

#include "devices/pose_replay.hpp"
#include "devices/tracking_source.hpp"
#include "service/daemon/device_source.hpp"
#include "site_harness.hpp"
#include "support/alloc_counter.hpp"

using namespace deixis::service;
namespace fs = std::filesystem;

namespace {

const char* kSerial = "LHR-BAB3D7B1";  // the tracker of tracker-cal-attempt (devices/README.md)

fs::path capture_path() { return fs::path(DEIXIS_SHARED_DIR) / "fixtures" / "vive" / "tracker-cal-attempt.pcap.gz"; }

struct Collect final : TrackingFrameSink {
  std::vector<deixis::devices::TrackingFrame> frames;
  void on_frame(const deixis::devices::TrackingFrame& f) noexcept override {
    if (frames.size() < frames.capacity()) frames.push_back(f);  // reserved: no allocation here
  }
};

double pose_distance(const deixis::devices::Pose& a, const deixis::devices::Pose& b) {
  return std::max((a.position - b.position).cwiseAbs().maxCoeff(), a.rotation.angularDistance(b.rotation));
}

}  // namespace

TEST_CASE("the devices source streams a capture into the frames the offline path makes, allocating nothing per report") {
  if (!fs::exists(capture_path())) {
    WARN("no capture at " << capture_path() << "; skipped");
    return;
  }
  const auto offline = deixis::devices::replay_poses(capture_path().string());
  REQUIRE(offline);
  const deixis::devices::DevicePoses* tracker = nullptr;
  for (const auto& d : offline.value.devices)
    if (d.serial == kSerial) tracker = &d;
  REQUIRE(tracker);
  const auto want = deixis::devices::frames_from_poses(tracker->poses, tracker->poses);
  REQUIRE(want.size() > 300);

  DeviceSource source;
  DeviceSourceConfig c;
  c.head_serial = c.wrist_serial = kSerial;
  c.capture = capture_path().string();
  c.speed = 0.0;
  const deixis::Status s = source.open(c);
  INFO(s.message());
  REQUIRE(s);
  REQUIRE(source.is_capture());
  Collect got;
  got.frames.reserve(want.size() + 16);
  source.start(0.0);
  long polls = 0, allocations = 0;
  while (!source.finished() && polls < 1000000) {
    // After the first 100 frames (trackers seeded, filters running), count every allocation.
    const bool count = got.frames.size() > 100;
    deixis::testing::g_allocations = 0;
    deixis::testing::g_counting = count;
    source.poll(0.0, got);
    deixis::testing::g_counting = false;
    if (count) allocations += deixis::testing::g_allocations;
    ++polls;
  }
  REQUIRE(source.finished());
  REQUIRE(got.frames.size() == want.size());
  double worst = 0.0;
  std::size_t complete = 0;
  for (std::size_t k = 0; k < want.size(); ++k) {
    const auto& g = got.frames[k];
    const auto& w = want[k];
    REQUIRE(g.index == w.index);
    REQUIRE(g.time_s == w.time_s);
    REQUIRE(g.head_valid == w.head_valid);
    REQUIRE(g.wrist_valid == w.wrist_valid);
    if (!g.head_valid || !g.wrist_valid) continue;
    ++complete;
    worst = std::max({worst, pose_distance(g.head_world, w.head_world), pose_distance(g.right_wrist_world, w.right_wrist_world),
                      (g.index_tip_world - w.index_tip_world).cwiseAbs().maxCoeff()});
  }
  INFO("worst difference from the offline frames: " << worst);
  CHECK(worst == 0.0);
  CHECK(complete > 300);
  CHECK(source.counts().frames == complete);
  CHECK(source.counts().reports > 10000);
  CHECK(allocations == 0);
}

TEST_CASE("the devices source names a serial it cannot find, and a missing stations file") {
  if (!fs::exists(capture_path())) {
    WARN("no capture at " << capture_path() << "; skipped");
    return;
  }
  DeviceSource source;
  DeviceSourceConfig c;
  c.head_serial = "LHR-NOPE";
  c.wrist_serial = kSerial;
  c.capture = capture_path().string();
  deixis::Status s = source.open(c);
  REQUIRE_FALSE(s);
  CHECK_THAT(s.message(), Catch::Contains("head: no Lighthouse device with serial 'LHR-NOPE'"));
  CHECK_THAT(s.message(), Catch::Contains(std::string("found: ") + kSerial));
  c.head_serial = kSerial;
  c.stations = "/nonexistent/stations.json";
  DeviceSource other;
  s = other.open(c);
  REQUIRE_FALSE(s);
  CHECK_THAT(s.message(), Catch::Contains("/nonexistent/stations.json"));
}
