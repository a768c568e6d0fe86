// The link: sealing, the replay window, packet codecs, and two Links talking
// over loopback through an in-test relay that can replay, corrupt and inject.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstring>
#include <limits>
#include <vector>

#include "service/link/link.hpp"
#include "service/link/packets.hpp"
#include "service/link/seal.hpp"

using namespace deixis::service;

namespace {

std::array<std::uint8_t, 32> key_bytes(std::uint8_t seed) {
  std::array<std::uint8_t, 32> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = std::uint8_t(seed + 7 * i);
  return k;
}

AvatarFrame sample_frame() {
  AvatarFrame f;
  f.user_site = 3;
  f.frame = 42;
  f.sample_time_s = 12.5;
  f.source_time_s = 1.4;
  f.input_us = 1234567;
  f.action = 1;
  f.head_world.position = {0.1f, 1.6f, -0.2f};
  f.head_world.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitY()));
  f.hand_world.position = {0.3f, 1.1f, 0.2f};
  f.hand_world.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(-0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
  f.tip_world = {0.35f, 1.15f, 0.3f};
  f.root_world.position = {2.0f, 1.6f, -1.0f};
  f.ik_tip_world = {0.36f, 1.14f, 0.31f};
  f.ik_head_world = {0.1f, 1.61f, -0.2f};
  f.joint_count = 17;
  for (int j = 0; j < 17; ++j)
    f.joint_local[std::size_t(j)] = Eigen::Quaternionf(Eigen::AngleAxisf(0.05f * float(j), Eigen::Vector3f::UnitX()));
  return f;
}

}  // namespace

TEST_CASE("a sealed datagram opens with the key and with nothing else") {
  REQUIRE(crypto_ready());
  const LinkKey key = derive_link_key(key_bytes(1).data());
  const LinkKey other = derive_link_key(key_bytes(2).data());
  DatagramHeader h;
  h.sender_site = 1;
  h.receiver_site = 2;
  h.epoch = 1000;
  h.sequence = 5;
  h.sent_us = 77;
  std::uint8_t plain[100];
  for (int i = 0; i < 100; ++i) plain[i] = std::uint8_t(i * 3);
  std::uint8_t sealed[200];
  const std::size_t n = seal_datagram(key, h, plain, sizeof plain, sealed, sizeof sealed);
  REQUIRE(n == sizeof plain + kDatagramOverhead);
  // The plaintext does not appear in the sealed bytes.
  CHECK(std::search(sealed, sealed + n, plain + 10, plain + 30) == sealed + n);

  DatagramHeader got;
  std::uint8_t out[200];
  std::size_t out_size = 0;
  REQUIRE(open_datagram(key, sealed, n, got, out, sizeof out, out_size) == OpenResult::ok);
  CHECK(out_size == sizeof plain);
  CHECK(std::memcmp(out, plain, sizeof plain) == 0);
  CHECK(got.sequence == 5);
  CHECK(got.epoch == 1000);
  CHECK(open_datagram(other, sealed, n, got, out, sizeof out, out_size) == OpenResult::auth_failed);

  // Every single-bit change anywhere is refused (header: malformed or unauthentic).
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t bad[200];
    std::memcpy(bad, sealed, n);
    bad[i] ^= 0x10;
    CHECK(open_datagram(key, bad, n, got, out, sizeof out, out_size) != OpenResult::ok);
  }
  // Every truncation is refused.
  for (std::size_t len = 0; len < n; ++len)
    CHECK(open_datagram(key, sealed, len, got, out, sizeof out, out_size) != OpenResult::ok);
}

TEST_CASE("the pre-shared key is 64 hex digits") {
  std::array<std::uint8_t, 32> k{};
  CHECK(parse_psk_hex(std::string(64, 'a') + "\n", k));
  CHECK(k[0] == 0xaa);
  CHECK_FALSE(parse_psk_hex(std::string(63, 'a'), k));
  CHECK_FALSE(parse_psk_hex(std::string(62, 'a') + "zz", k));
  CHECK(parse_psk_hex(std::string(62, 'a') + "zz", k).message().find("character 63") != std::string::npos);
}

TEST_CASE("the replay window takes each sequence once, out of order within its width") {
  ReplayWindow w;
  CHECK(w.accept(10, 1) == ReplayWindow::Verdict::fresh_new_epoch);
  CHECK(w.accept(10, 3) == ReplayWindow::Verdict::fresh);
  CHECK(w.accept(10, 2) == ReplayWindow::Verdict::fresh);  // reordered
  CHECK(w.accept(10, 2) == ReplayWindow::Verdict::replayed);
  CHECK(w.accept(10, 3) == ReplayWindow::Verdict::replayed);
  CHECK(w.accept(10, 5000) == ReplayWindow::Verdict::fresh);
  CHECK(w.accept(10, 4) == ReplayWindow::Verdict::too_old);
  CHECK(w.accept(10, 5000 - 1023) == ReplayWindow::Verdict::fresh);
  CHECK(w.accept(10, 5000 - 1024) == ReplayWindow::Verdict::too_old);
  // Slots the window slid over are clear again: a jump and back.
  CHECK(w.accept(10, 5001 + 2048) == ReplayWindow::Verdict::fresh);
  CHECK(w.accept(10, 5001 + 2047) == ReplayWindow::Verdict::fresh);
  CHECK(w.accept(9, 100000) == ReplayWindow::Verdict::stale_epoch);
  CHECK(w.accept(11, 1) == ReplayWindow::Verdict::fresh_new_epoch);
  CHECK(w.accept(11, 1) == ReplayWindow::Verdict::replayed);
  CHECK(w.accept(10, 99999) == ReplayWindow::Verdict::stale_epoch);
}

TEST_CASE("motion packets round-trip exactly and refuse every truncation and non-finite value") {
  const AvatarFrame f = sample_frame();
  std::uint8_t buf[1024];
  const std::size_t n = encode_motion(f, 9, 100, buf, sizeof buf);
  REQUIRE(n > kPacketHeaderBytes);
  AvatarFrame g;
  REQUIRE(decode_motion(buf, n, g));
  CHECK(g.frame == 42);
  CHECK(g.user_site == 3);
  CHECK(g.sample_time_s == 12.5);
  CHECK(g.joint_count == 17);
  CHECK(g.head_world.position == f.head_world.position);
  CHECK(g.hand_world.rotation.coeffs() == f.hand_world.rotation.coeffs());
  CHECK(g.joint_local[16].coeffs() == f.joint_local[16].coeffs());
  CHECK(g.ik_tip_world == f.ik_tip_world);
  for (std::size_t len = 0; len < n; ++len) CHECK_FALSE(decode_motion(buf, len, g));
  std::uint8_t longer[1100];
  std::memcpy(longer, buf, n);
  longer[n] = 0;
  CHECK_FALSE(decode_motion(longer, n + 1, g));

  AvatarFrame bad = f;
  bad.tip_world.x() = std::numeric_limits<float>::quiet_NaN();
  const std::size_t m = encode_motion(bad, 10, 100, buf, sizeof buf);
  REQUIRE(m == n);
  CHECK_FALSE(decode_motion(buf, m, g));
  bad = f;
  bad.joint_local[3] = Eigen::Quaternionf(2, 0, 0, 0);
  encode_motion(bad, 11, 100, buf, sizeof buf);
  CHECK_FALSE(decode_motion(buf, n, g));

  Hello h;
  h.site = 7;
  std::strcpy(h.name, "kitchen");
  h.avatar_height_m = 1.61f;
  h.hand = deixis::Hand::left;
  h.joint_count = 17;
  const std::size_t k = encode_hello(h, 1, 5, buf, sizeof buf);
  Hello hh;
  REQUIRE(decode_hello(buf, k, hh));
  CHECK(std::string(hh.name) == "kitchen");
  CHECK(hh.hand == deixis::Hand::left);
  CHECK(hh.avatar_height_m == 1.61f);
  CHECK_FALSE(decode_motion(buf, k, g));  // a hello is not motion
}

namespace {

struct Collector : LinkHandler {
  int connected = 0, disconnected = 0;
  std::vector<std::vector<std::uint8_t>> packets;
  std::vector<int> channels;
  void on_connected(int) override { ++connected; }
  void on_disconnected(int) override { ++disconnected; }
  void on_packet(int, std::uint8_t channel, const std::uint8_t* data, std::size_t size) override {
    packets.emplace_back(data, data + size);
    channels.push_back(channel);
  }
};

// Forwards A <-> B through its own two sockets, remembering what it passed,
// so that the test can replay it later.
struct Relay {
  UdpSocket to_a, to_b;  // to_a: the address B thinks A has; to_b: the address A thinks B has
  sockaddr_in a{}, b{};
  std::vector<std::vector<std::uint8_t>> seen_toward_b;
  bool forward = true;
  void pump() {
    std::uint8_t buf[2048];
    sockaddr_in from{};
    long n;
    while ((n = to_b.receive(buf, sizeof buf, from)) >= 0) {
      seen_toward_b.emplace_back(buf, buf + n);
      if (forward) to_a.send_to(buf, std::size_t(n), b);
    }
    while ((n = to_a.receive(buf, sizeof buf, from)) >= 0)
      if (forward) to_b.send_to(buf, std::size_t(n), a);
  }
};

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in s{};
  REQUIRE(parse_address("127.0.0.1:" + std::to_string(port), s));
  return s;
}

void run_until(Link& la, Collector& ca, Link& lb, Collector& cb, Relay& relay, double seconds,
               const std::function<bool()>& done) {
  const double end = monotonic_s() + seconds;
  while (monotonic_s() < end && !done()) {
    la.poll(ca, monotonic_ms());
    relay.pump();
    lb.poll(cb, monotonic_ms());
    relay.pump();
    struct timespec ts {0, 1000000};
    nanosleep(&ts, nullptr);
  }
}

}  // namespace

TEST_CASE("two links connect over loopback, carry both channels, and count every refused datagram") {
  Relay relay;
  REQUIRE(relay.to_a.bind(loopback(0)));
  REQUIRE(relay.to_b.bind(loopback(0)));
  Link la, lb;
  LinkConfig ca_cfg, cb_cfg;
  ca_cfg.site = 1;
  ca_cfg.listen = loopback(0);
  ca_cfg.psk = key_bytes(5);
  cb_cfg = ca_cfg;
  cb_cfg.site = 2;
  // Bind first to learn the ports, then point each at the relay.
  UdpSocket probe;
  LinkPeerConfig pa, pb;
  pb.site = 2;
  pb.name = "B";
  pb.address = relay.to_b.local_address();
  pa.site = 1;
  pa.name = "A";
  pa.address = relay.to_a.local_address();
  ca_cfg.peers = {pb};
  cb_cfg.peers = {pa};
  REQUIRE(la.open(ca_cfg));
  REQUIRE(lb.open(cb_cfg));
  relay.a = la.local_address();
  relay.b = lb.local_address();

  Collector ca, cb;
  run_until(la, ca, lb, cb, relay, 10.0, [&] { return la.connected(0) && lb.connected(0); });
  REQUIRE(la.connected(0));
  REQUIRE(lb.connected(0));

  std::uint8_t buf[1024];
  const AvatarFrame f = sample_frame();
  const std::size_t n = encode_motion(f, 1, 1, buf, sizeof buf);
  REQUIRE(la.send(0, kChannelMotion, buf, n));
  REQUIRE(la.send(0, kChannelReliable, buf, n));
  la.flush();
  run_until(la, ca, lb, cb, relay, 5.0, [&] { return cb.packets.size() >= 2; });
  REQUIRE(cb.packets.size() == 2);
  AvatarFrame g;
  CHECK(decode_motion(cb.packets[0].data(), cb.packets[0].size(), g));
  CHECK(g.frame == 42);

  // Replays of everything the relay has passed toward B: every one refused as replayed.
  const LinkCounters before = lb.counters();
  const auto replays = relay.seen_toward_b;
  for (const auto& d : replays) relay.to_a.send_to(d.data(), d.size(), relay.b);
  // Garbage, wrongly keyed, and from an unknown address.
  std::uint8_t junk[300];
  for (int i = 0; i < 300; ++i) junk[i] = std::uint8_t(i * 13 + 1);
  for (int i = 0; i < 50; ++i) relay.to_a.send_to(junk, std::size_t(20 + i), relay.b);
  const LinkKey wrong = derive_link_key(key_bytes(6).data());
  for (int i = 0; i < 50; ++i) {
    DatagramHeader h;
    h.sender_site = 1;
    h.receiver_site = 2;
    h.epoch = la.epoch();
    h.sequence = 1000000 + std::uint64_t(i);
    std::uint8_t sealed[400];
    const std::size_t m = seal_datagram(wrong, h, junk, 100, sealed, sizeof sealed);
    relay.to_a.send_to(sealed, m, relay.b);
  }
  UdpSocket stranger;
  REQUIRE(stranger.bind(loopback(0)));
  for (int i = 0; i < 25; ++i) stranger.send_to(junk, 64, relay.b);
  const std::size_t packets_before = cb.packets.size();
  run_until(la, ca, lb, cb, relay, 2.0, [&] {
    const LinkCounters& c = lb.counters();
    return c.replayed - before.replayed >= replays.size() && c.unknown_peer - before.unknown_peer >= 25 &&
           c.auth_failed - before.auth_failed >= 50 && c.malformed - before.malformed >= 50;
  });
  const LinkCounters& c = lb.counters();
  CHECK(c.replayed - before.replayed == replays.size());
  CHECK(c.malformed - before.malformed == 50);
  CHECK(c.auth_failed - before.auth_failed == 50);
  CHECK(c.unknown_peer - before.unknown_peer == 25);
  CHECK(cb.packets.size() == packets_before);  // none acted on
  CHECK(lb.connected(0));

  // A restarted peer (new Link, new epoch) is taken back without restarting B.
  la.close();
  Link la2;
  REQUIRE(la2.open(ca_cfg));
  relay.a = la2.local_address();
  Collector ca2;
  run_until(la2, ca2, lb, cb, relay, 10.0, [&] { return la2.connected(0) && lb.connected(0) && cb.connected >= 2; });
  CHECK(la2.connected(0));
  CHECK(cb.connected >= 2);
  const std::size_t n2 = encode_motion(f, 1, 1, buf, sizeof buf);
  REQUIRE(la2.send(0, kChannelMotion, buf, n2));
  la2.flush();
  const std::size_t have = cb.packets.size();
  run_until(la2, ca2, lb, cb, relay, 5.0, [&] { return cb.packets.size() > have; });
  CHECK(cb.packets.size() == have + 1);
}

TEST_CASE("a link serves 1 to kMaxLinkPeers peers and refuses more or none, saying how many") {
  LinkConfig cfg;
  cfg.site = 1;
  cfg.listen = loopback(0);
  cfg.psk = key_bytes(6);
  for (std::size_t count : {std::size_t(0), kMaxLinkPeers + 1}) {
    cfg.peers.clear();
    for (std::size_t i = 0; i < count; ++i) {
      LinkPeerConfig p;
      p.site = std::uint32_t(10 + i);
      p.name = "P" + std::to_string(i);
      p.address = loopback(std::uint16_t(40000 + i));
      cfg.peers.push_back(p);
    }
    Link link;
    const deixis::Status s = link.open(cfg);
    INFO(s.message());
    CHECK(!s);
    CHECK(s.message().find(std::to_string(count) + " peers") != std::string::npos);
  }
  cfg.peers.resize(kMaxLinkPeers);
  for (std::size_t i = 0; i < kMaxLinkPeers; ++i) {
    cfg.peers[i].site = std::uint32_t(10 + i);
    cfg.peers[i].address = loopback(std::uint16_t(40000 + i));
  }
  Link link;
  CHECK(link.open(cfg));
}
