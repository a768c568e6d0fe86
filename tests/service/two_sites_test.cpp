// deixisd end to end on loopback: site A replays the demo session, site B
// renders it to a test client, a fault-injecting proxy sits between them.
// Lossless, B's output equals offline `deixis retarget`; under loss,
// duplication, reordering and jitter it stays finite and near, and recovers
// once the faults stop; a flood of forged and replayed datagrams is counted
// and never acted on; three sites show each avatar at the other two. The
// per-frame turns of both daemons allocate nothing.
#include "site_harness.hpp"

#include "io/file_io.hpp"

#include <atomic>
#include <fstream>

#include "service/link/enet_pool.hpp"
#include "support/alloc_counter.hpp"

using namespace deixis::service;
using namespace deixis::service::testing;

namespace {

void check_equals_offline(const std::vector<RenderFrame>& got, const std::vector<OfflineFrame>& want, float tol) {
  REQUIRE(got.size() == want.size());
  float worst = 0.0f;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const AvatarFrame& g = got[k].avatar;
    const OfflineFrame& w = want[k];
    REQUIRE(g.frame == k);
    const float d = std::max({(g.head_world.position - w.head).cwiseAbs().maxCoeff(),
                              (g.hand_world.position - w.hand).cwiseAbs().maxCoeff(),
                              (g.tip_world - w.tip).cwiseAbs().maxCoeff(), (g.ik_tip_world - w.ik_tip).cwiseAbs().maxCoeff(),
                              (g.ik_head_world - w.ik_head).cwiseAbs().maxCoeff(),
                              quat_distance(g.head_world.rotation, w.head_q), quat_distance(g.hand_world.rotation, w.hand_q)});
    worst = std::max(worst, d);
  }
  INFO("worst difference from deixis retarget: " << worst);
  CHECK(worst <= tol);
}

}  // namespace

TEST_CASE("lossless: B's output equals offline deixis retarget, and the per-frame turns allocate nothing") {
  TwoSites t;
  t.open("lossless", R"({"type":"replay","path":")" + demo_session() + R"(","speed":0})", R"({"rate_hz":0})");
  const std::vector<OfflineFrame> offline = offline_retarget(demo_session(), t.dir + "/offline.csv");
  const double end = monotonic_s() + 40.0;
  long allocations = 0, counted_turns = 0;
  const deixis::service::EnetPoolStats pool_before = deixis::service::enet_pool_stats();
  std::uint64_t fallback_at_start = 0;
  bool counting = false;
  while (monotonic_s() < end && t.client.frames.size() < offline.size()) {
    // Once both sites run steadily (rooms in, windows full), count every allocation of their turns.
    if (!counting && t.client.frames.size() > 60) {
      counting = true;
      fallback_at_start = deixis::service::enet_pool_stats().fallback_allocations;
    }
    if (counting) {
      deixis::testing::g_allocations = 0;
      deixis::testing::g_counting = true;
      t.a->run_once(0.0);
      t.b->run_once(0.0);
      deixis::testing::g_counting = false;
      allocations += deixis::testing::g_allocations;
      ++counted_turns;
      t.proxy.pump(monotonic_s());
      t.client.pump();
    } else {
      t.turn();
    }
  }
  (void)pool_before;
  check_equals_offline(t.client.frames, offline, 1e-5f);
  CHECK(counted_turns > 400);
  CHECK(allocations == 0);
  CHECK(deixis::service::enet_pool_stats().fallback_allocations == fallback_at_start);
  CHECK(t.b->link().counters().dropped_total() == 0);
  CHECK(t.a->metrics().motion_sent == offline.size());
  const LatencyHistogram& lat = t.b->metrics().latency;
  WARN("loopback, in-process, A's sample to B's receipt: p50 " << lat.quantile_us(0.5) << " us, p99 "
                                                                << lat.quantile_us(0.99) << " us");
}

TEST_CASE("inferred targets: B's avatar equals deixis retarget inferring from the same rooms") {
  // A's user in the demo's living room, B the demo's office; the targets are
  // inferred from A's motion (the session's target columns are not used),
  // on the session's clock, as `deixis retarget --infer-targets` does.
  std::string user_room, avatar_room;
  REQUIRE(deixis::read_file(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-user-room.json", user_room));
  REQUIRE(deixis::read_file(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-avatar-room.json", avatar_room));
  TwoSites t;
  t.open("inferred", R"({"type":"replay","path":")" + demo_session() + R"(","speed":0})", R"({"rate_hz":0})", "inferred",
         user_room, avatar_room, R"({"root":{"position":[0,1.6,0],"yaw_deg":0}})");
  const std::vector<OfflineFrame> offline =
      offline_retarget(demo_session(), t.dir + "/offline.csv",
                       "--infer-targets --user-room " + std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-user-room.json" +
                           " --avatar-room " + std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-avatar-room.json");
  const double end = monotonic_s() + 40.0;
  while (monotonic_s() < end && t.client.frames.size() < offline.size()) t.turn();
  check_equals_offline(t.client.frames, offline, 1e-5f);
}

TEST_CASE("a looping replay goes on past its end: source time and frame numbers keep increasing") {
  TwoSites t;
  t.open("loop", R"({"type":"replay","path":")" + demo_session() + R"(","speed":0,"loop":true})", R"({"rate_hz":0})");
  const double end = monotonic_s() + 40.0;
  while (monotonic_s() < end && t.client.frames.size() < 1300) t.turn();
  REQUIRE(t.client.frames.size() >= 1300);  // two passes of the 570-frame session and more
  for (std::size_t k = 1; k < t.client.frames.size(); ++k) {
    const AvatarFrame& a = t.client.frames[k - 1].avatar;
    const AvatarFrame& b = t.client.frames[k].avatar;
    INFO("output " << k);
    REQUIRE(b.frame == a.frame + 1);
    REQUIRE(b.source_time_s > a.source_time_s);
    REQUIRE(b.source_time_s - a.source_time_s < 0.05);
    REQUIRE(b.all_finite());
  }
}

TEST_CASE("a flood of 100000 garbage, replayed and wrongly keyed datagrams is counted and never acted on") {
  TwoSites t;
  t.open("flood", R"({"type":"replay","path":")" + demo_session() + R"(","speed":0})", R"({"rate_hz":0})");
  const std::vector<OfflineFrame> offline = offline_retarget(demo_session(), t.dir + "/offline.csv");
  const deixis::service::LinkKey wrong = derive_link_key(std::array<std::uint8_t, 32>{{9, 9, 9}}.data());
  std::mt19937 rng(7);
  std::uint64_t injected = 0, garbage = 0, replays = 0, forged = 0;
  const double end = monotonic_s() + 50.0;
  while (monotonic_s() < end && (t.client.frames.size() < offline.size() || injected < 100000)) {
    t.turn();
    if (t.client.frames.size() < 30 || t.proxy.captured_toward_b.size() < 50) continue;  // connected, some traffic seen
    for (int k = 0; k < 200 && injected < 100000; ++k, ++injected) {
      std::uint8_t buf[1500];
      const int kind = int(injected % 3);
      std::size_t n = 0;
      if (kind == 0) {  // garbage of any length
        n = 1 + rng() % 1400;
        for (std::size_t i = 0; i < n; ++i) buf[i] = std::uint8_t(rng());
        ++garbage;
      } else if (kind == 1) {  // a replay of a datagram A really sent
        const auto& d = t.proxy.captured_toward_b[rng() % t.proxy.captured_toward_b.size()];
        std::memcpy(buf, d.data(), d.size());
        n = d.size();
        ++replays;
      } else {  // a well-formed datagram sealed with the wrong key
        DatagramHeader h;
        h.sender_site = 1;
        h.receiver_site = 2;
        h.epoch = t.a->link().epoch();
        h.sequence = 1 + rng() % 100000;
        std::uint8_t plain[300];
        for (auto& c : plain) c = std::uint8_t(rng());
        n = seal_datagram(wrong, h, plain, sizeof plain, buf, sizeof buf);
        ++forged;
      }
      t.proxy.a_face.send_to(buf, n, t.proxy.b);
    }
  }
  for (int k = 0; k < 50; ++k) t.turn();
  const LinkCounters& c = t.b->link().counters();
  INFO("malformed " << c.malformed << ", auth " << c.auth_failed << ", replayed " << c.replayed << ", stale " << c.stale
                    << ", unknown " << c.unknown_peer);
  CHECK(injected == 100000);
  CHECK(c.dropped_total() == 100000);
  CHECK(c.malformed == garbage);
  CHECK(c.auth_failed == forged);
  CHECK(c.replayed + c.stale == replays);
  CHECK(t.b->metrics().packets_malformed == 0);
  // The frame rate held: every frame arrived, and each equals the offline result.
  check_equals_offline(t.client.frames, offline, 1e-5f);
}

TEST_CASE("10 % loss, 5 % duplication, reordering and 0-50 ms jitter: finite, near, and recovered after") {
  TwoSites t;
  t.open("faults", R"({"type":"replay","path":")" + demo_session() + R"(","speed":2})",
         R"({"rate_hz":60,"delay_ms":100,"hold_ms":250,"fade_ms":500})");
  const std::vector<OfflineFrame> offline = offline_retarget(demo_session(), t.dir + "/offline.csv");
  const double session_end = offline.back().time;
  const double faults_until = 12.0;  // session seconds: faults on from the start to here
  const double end = monotonic_s() + 40.0;
  t.proxy.faults = true;
  while (monotonic_s() < end && !(t.a->replay_finished() && t.client.frames.size() > 0 &&
                                  t.client.frames.back().avatar.source_time_s >= session_end)) {
    if (t.a->replay_position() < offline.size() && offline[t.a->replay_position()].time > faults_until)
      t.proxy.faults = false;
    t.turn();
    struct timespec ts {0, 500000};
    nanosleep(&ts, nullptr);
  }
  REQUIRE(t.proxy.dropped > 20);
  REQUIRE(t.proxy.duplicated > 5);
  float worst_faulty = 0.0f, worst_after = 0.0f;
  std::size_t live = 0, after = 0;
  for (const RenderFrame& r : t.client.frames) {
    REQUIRE(r.avatar.all_finite());
    if (r.state != AvatarState::live) continue;
    ++live;
    const float d = (r.avatar.tip_world - offline_tip_at(offline, r.avatar.source_time_s)).norm();
    // One frame (1/30 s) after the last faulty frame, the output is the lossless one again.
    if (r.avatar.source_time_s > faults_until + 0.2 + 1.0 / 30.0) {
      worst_after = std::max(worst_after, d);
      ++after;
    } else {
      worst_faulty = std::max(worst_faulty, d);
    }
  }
  WARN("fingertip vs the lossless run: worst " << worst_faulty * 100 << " cm under faults, " << worst_after * 100
                                               << " cm after; " << t.proxy.dropped << " dropped, " << t.proxy.duplicated
                                               << " duplicated by the proxy; " << live << " live frames");
  CHECK(live > 500);
  CHECK(after > 100);
  CHECK(worst_faulty < 0.12f);  // the stated bound: 12 cm (service/README.md)
  CHECK(worst_after < 1e-4f);
  const LinkCounters& c = t.b->link().counters();
  CHECK(c.replayed >= t.proxy.duplicated / 2);  // network duplicates are refused as replays
  CHECK(c.auth_failed == 0);
}

namespace {
long resident_kib() {
  std::ifstream f("/proc/self/statm");
  long size = 0, resident = 0;
  f >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}
}  // namespace

TEST_CASE("soak at 30 fps with faults: resident memory flat, no frame lost that the faults did not lose") {
  // DEIXIS_SOAK_S sets the length (the suite runs 15 s; service/README.md has the hour's figures).
  const char* env = std::getenv("DEIXIS_SOAK_S");
  const double seconds = env ? std::atof(env) : 15.0;
  TwoSites t;
  t.open("soak", R"({"type":"replay","path":")" + demo_session() + R"(","speed":1,"loop":true})",
         R"({"rate_hz":60,"delay_ms":100,"hold_ms":250,"fade_ms":500})");
  // The client's window is touched once up front, so that its pages do not count as growth.
  t.client.frames.resize(4200);
  t.client.frames.clear();
  t.proxy.faults = true;
  t.proxy.held.reserve(4096);
  const double start = monotonic_s();
  long rss_warm = 0;
  double next_report = start + 600.0;
  std::uint64_t nonfinite = 0;
  std::size_t checked = 0;
  while (monotonic_s() - start < seconds) {
    t.turn();
    if (rss_warm == 0 && monotonic_s() - start > std::min(5.0, seconds / 3)) rss_warm = resident_kib();
    // The client keeps only a window, so that the test's own memory stays flat.
    if (t.client.frames.size() > 4000) {
      for (const RenderFrame& r : t.client.frames) nonfinite += r.avatar.all_finite() ? 0 : 1;
      checked += t.client.frames.size();
      t.client.frames.clear();
    }
    if (t.proxy.captured_toward_b.size() > 1000) t.proxy.captured_toward_b.clear();
    if (monotonic_s() > next_report) {
      next_report += 600.0;
      WARN("soak " << (monotonic_s() - start) / 60 << " min: resident " << resident_kib() << " KiB; "
                   << t.b->metrics_line());
    }
    struct timespec ts {0, 2000000};
    nanosleep(&ts, nullptr);
  }
  t.proxy.faults = false;
  for (int k = 0; k < 200; ++k) {
    t.turn();
    struct timespec ts {0, 2000000};
    nanosleep(&ts, nullptr);
  }
  for (const RenderFrame& r : t.client.frames) nonfinite += r.avatar.all_finite() ? 0 : 1;
  checked += t.client.frames.size();
  const long rss_end = resident_kib();
  const std::uint64_t sent = t.a->metrics().motion_sent;
  const std::uint64_t received = t.b->metrics().motion_received - t.b->metrics().motion_late;
  const std::uint64_t dropped_toward_b = t.proxy.dropped;  // both directions: an upper bound on frames lost
  WARN("soak of " << seconds << " s: " << sent << " frames sent, " << received << " received, proxy dropped "
                  << t.proxy.dropped << " datagrams and duplicated " << t.proxy.duplicated << "; resident " << rss_warm
                  << " -> " << rss_end << " KiB; " << checked << " outputs checked; " << t.b->metrics_line());
  CHECK(nonfinite == 0);
  CHECK(sent > std::uint64_t(seconds * 25));
  CHECK(sent - received <= dropped_toward_b);
  CHECK(rss_end - rss_warm < 2048);  // flat: under 2 MiB of growth
}
