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
#include "features/convention.hpp"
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

TEST_CASE("two sites: A's devices source on a capture reaches B as `deixis retarget` of the same frames") {
  if (!fs::exists(capture_path())) {
    WARN("no capture at " << capture_path() << "; skipped");
    return;
  }
  using namespace deixis::service::testing;
  TwoSites t;
  t.open("devices",
         std::string(R"({"type":"devices","head":")") + kSerial + R"(","wrist":")" + kSerial + R"(","capture":")" +
             capture_path().string() + R"(","speed":0,"head_offset":{"position":[0,0.45,0.1]}})",
         R"({"rate_hz":0})", "control");
  // The user points at the TV; both rooms have one at (1, 1.2, 2.5), placed at the origin.
  const std::string reply = t.a->handle_control(R"({"cmd":"set_target","object":"tv"})");
  INFO(reply);
  REQUIRE(reply.find("\"ok\":true") != std::string::npos);

  // The offline reference: the same capture through the offline path
  // (replay_poses, frames_from_poses), written as a session in the model
  // convention with every float exact, retargeted by `deixis retarget`.
  const auto replayed = deixis::devices::replay_poses(capture_path().string());
  REQUIRE(replayed);
  const deixis::devices::DevicePoses* tracker = nullptr;
  for (const auto& d : replayed.value.devices)
    if (d.serial == kSerial) tracker = &d;
  REQUIRE(tracker);
  deixis::devices::TrackingSourceSettings ts;
  ts.device_to_head.position = Eigen::Vector3d(0.0, 0.45, 0.1);
  const std::string session = t.dir + "/capture-session.csv";
  {
    std::ofstream f(session);
    f << "frame,time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,hand_px,hand_py,hand_pz,hand_qx,hand_qy,"
         "hand_qz,hand_qw,tip_px,tip_py,tip_pz,user_target_x,user_target_y,user_target_z,avatar_target_x,"
         "avatar_target_y,avatar_target_z\n";
    char line[1024];
    for (const auto& fr : deixis::devices::frames_from_poses(tracker->poses, tracker->poses, ts)) {
      if (!fr.head_valid || !fr.wrist_valid) continue;
      const auto to_model = [](const deixis::devices::Pose& p) {
        deixis::Pose q;
        q.position = p.position.cast<float>();
        q.rotation = p.rotation.cast<float>().normalized();
        return deixis::from_openxr(q);
      };
      const deixis::Pose h = to_model(fr.head_world), w = to_model(fr.right_wrist_world);
      const Eigen::Vector3f tip = deixis::point_from_openxr(fr.index_tip_world.cast<float>());
      std::snprintf(line, sizeof line,
                    "%llu,%.17g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
                    "1,1.2,2.5,1,1.2,2.5\n",
                    static_cast<unsigned long long>(fr.index), fr.time_s, h.position.x(), h.position.y(), h.position.z(),
                    h.rotation.x(), h.rotation.y(), h.rotation.z(), h.rotation.w(), w.position.x(), w.position.y(),
                    w.position.z(), w.rotation.x(), w.rotation.y(), w.rotation.z(), w.rotation.w(), tip.x(), tip.y(),
                    tip.z());
      f << line;
    }
    REQUIRE(f.good());
  }
  const std::vector<OfflineFrame> offline = offline_retarget(session, t.dir + "/offline.csv");
  REQUIRE(offline.size() > 300);

  const double end = monotonic_s() + 60.0;
  while (monotonic_s() < end && t.client.frames.size() < offline.size()) t.turn();
  for (int k = 0; k < 50; ++k) t.turn();  // nothing more may come
  REQUIRE(t.a->device_source() != nullptr);
  REQUIRE(t.a->replay_finished());
  REQUIRE(t.client.frames.size() == offline.size());
  // The network's outputs agree to float rounding; the IK fingertip to twice
  // the solver's stopping tolerance (ik/solver_settings.hpp: 0.2 mm), since a
  // rounding can end its iterations one step earlier or later.
  float network = 0.0f, ik_tip = 0.0f;
  for (std::size_t k = 0; k < offline.size(); ++k) {
    const AvatarFrame& g = t.client.frames[k].avatar;
    const OfflineFrame& w = offline[k];
    network = std::max({network, (g.head_world.position - w.head).cwiseAbs().maxCoeff(),
                        (g.hand_world.position - w.hand).cwiseAbs().maxCoeff(), (g.tip_world - w.tip).cwiseAbs().maxCoeff(),
                        quat_distance(g.head_world.rotation, w.head_q), quat_distance(g.hand_world.rotation, w.hand_q)});
    ik_tip = std::max(ik_tip, (g.ik_tip_world - w.ik_tip).cwiseAbs().maxCoeff());
  }
  INFO("worst difference from deixis retarget of the same frames: network " << network << ", IK fingertip " << ik_tip);
  CHECK(network <= 1e-5f);
  CHECK(ik_tip <= 4e-4f);
  CHECK(t.a->metrics().motion_sent == offline.size());
}

TEST_CASE("the devices source's configuration is validated field by field") {
  using namespace deixis::service::testing;
  const std::string dir = temp_dir("devcfg");
  SiteSpec s;
  s.link = free_loopback_port();
  s.peers = {{2, free_loopback_port()}};
  s.targets = "control";
  s.output = "{}";
  const std::string good = R"({"type":"devices","head":"A","wrist":"B","stations":"st.json"})";
  s.source = good;
  const DaemonConfig c = make_config(dir, s);
  CHECK(c.source.type == SourceType::devices);
  CHECK(c.source.head_serial == "A");
  CHECK(c.source.wrist_serial == "B");
  CHECK(c.source.stations == dir + "/st.json");
  std::string text;
  REQUIRE(deixis::read_file(dir + "/site-A.json", text));
  const struct {
    const char* source;
    const char* message;
  } bad[] = {
      {R"({"type":"devices","wrist":"B","stations":"st.json"})", "source.head: missing"},
      {R"({"type":"devices","head":"A","wrist":"B"})", "source.stations: missing"},
      {R"({"type":"devices","head":"A","wrist":"B","stations":"st.json","speed":2})", "source.speed: only with source.capture"},
      {R"({"type":"devices","head":"A","wrist":"B","stations":"st.json","wrist_ofset":{}})", "source.wrist_ofset: unknown field"},
      {R"({"type":"devices","head":"A","wrist":"B","stations":"st.json","wrist_offset":{"position":[0,0.6,0]}})",
       "source.wrist_offset.position: an offset of more than 0.5 m"},
      {R"({"type":"devices","head":"A","wrist":"B","stations":"st.json","head_offset":{"rotation":[0,0,0,2]}})",
       "source.head_offset.rotation: not a unit quaternion"},
      {R"({"type":"devices","head":"A","wrist":"B","stations":"st.json","head_offset":{"rotation":[0,0,1]}})",
       "source.head_offset.rotation: must be [x, y, z, w]"},
  };
  for (const auto& b : bad) {
    std::string t = text;
    t.replace(t.find(good), std::string(good).size(), b.source);
    write_text(dir + "/bad.json", t);
    const deixis::Result<DaemonConfig> r = load_config(dir + "/bad.json");
    INFO(b.source);
    REQUIRE_FALSE(r);
    CHECK_THAT(r.status.message(), Catch::Contains(b.message));
  }
}
