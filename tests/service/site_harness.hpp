// In-process sites for the end-to-end tests: deixisd's Daemon objects on
// loopback, driven turn by turn from one thread, with a fault-injecting UDP
// proxy between them and a test client in place of the renderer. Every
// socket is on 127.0.0.1; everything stops when the test's scope ends.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "cli/session_csv.hpp"
#include "service/daemon/daemon.hpp"

namespace deixis::service::testing {

inline std::string temp_dir(const std::string& tag) {
  char tmpl[256];
  std::snprintf(tmpl, sizeof tmpl, "/tmp/deixisd-%s-XXXXXX", tag.c_str());
  const char* d = mkdtemp(tmpl);
  REQUIRE(d != nullptr);
  return d;
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  REQUIRE(f.good());
}

inline sockaddr_in free_loopback_port() {
  UdpSocket s;
  sockaddr_in a{};
  REQUIRE(parse_address("127.0.0.1:0", a));
  REQUIRE(s.bind(a));
  return s.local_address();
}

inline std::string room_json(const std::string& name, const std::string& placement) {
  return R"({"format":"deixis-room","version":1,"name":")" + name + R"(","placement":)" + placement +
         R"(,"objects":[{"id":"tv","label":"tv","position":[1.0,1.2,2.5],"box":{"size":[1.0,0.6,0.1]}},)"
         R"({"id":"lamp","label":"lamp","position":[-1.0,1.4,1.5],"box":{"size":[0.3,0.5,0.3]}}]})";
}

/// A datagram the proxy holds until its release time.
struct Held {
  double release = 0;
  std::vector<std::uint8_t> bytes;
  bool toward_b = true;
};

/// Forwards between site A and site B through two sockets of its own
/// (A talks to `b_face`, B talks to `a_face`), with loss, duplication,
/// reordering and jitter while `faults` is on.
struct FaultProxy {
  UdpSocket a_face, b_face;  // a_face: what B sees as A; b_face: what A sees as B
  sockaddr_in a{}, b{};
  bool faults = false;
  double loss = 0.10, duplication = 0.05, max_jitter_s = 0.050, reorder = 0.10;
  std::mt19937 rng{12345};
  std::vector<Held> held;
  std::vector<std::vector<std::uint8_t>> captured_toward_b;
  std::uint64_t dropped = 0, duplicated = 0, forwarded = 0;

  void open() {
    sockaddr_in lo{};
    REQUIRE(parse_address("127.0.0.1:0", lo));
    REQUIRE(a_face.bind(lo));
    REQUIRE(b_face.bind(lo));
  }
  void route(const std::uint8_t* d, std::size_t n, bool toward_b, double now) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (toward_b && captured_toward_b.size() < 4000) captured_toward_b.emplace_back(d, d + n);
    int copies = 1;
    if (faults) {
      if (u(rng) < loss) {
        ++dropped;
        return;
      }
      if (u(rng) < duplication) {
        copies = 2;
        ++duplicated;
      }
    }
    for (int c = 0; c < copies; ++c) {
      Held h;
      h.bytes.assign(d, d + n);
      h.toward_b = toward_b;
      h.release = now;
      if (faults) {
        h.release += u(rng) * max_jitter_s;
        if (u(rng) < reorder) h.release += 0.034;  // behind the next frame
      }
      held.push_back(std::move(h));
    }
  }
  void pump(double now) {
    std::uint8_t buf[2048];
    sockaddr_in from{};
    long n;
    while ((n = b_face.receive(buf, sizeof buf, from)) >= 0) route(buf, std::size_t(n), true, now);
    while ((n = a_face.receive(buf, sizeof buf, from)) >= 0) route(buf, std::size_t(n), false, now);
    for (std::size_t i = 0; i < held.size();) {
      if (held[i].release <= now) {
        if (held[i].toward_b) a_face.send_to(held[i].bytes.data(), held[i].bytes.size(), b);
        else b_face.send_to(held[i].bytes.data(), held[i].bytes.size(), a);
        ++forwarded;
        held.erase(held.begin() + long(i));
      } else {
        ++i;
      }
    }
  }
};

/// The renderer's side: receives the renderer packets of one site.
struct RenderClient {
  UdpSocket socket;
  std::vector<RenderFrame> frames;
  std::uint64_t refused = 0;
  void open() {
    sockaddr_in lo{};
    REQUIRE(parse_address("127.0.0.1:0", lo));
    REQUIRE(socket.bind(lo));
    frames.reserve(20000);
  }
  void pump() {
    std::uint8_t buf[4096];
    sockaddr_in from{};
    long n;
    while ((n = socket.receive(buf, sizeof buf, from)) >= 0) {
      RenderFrame f;
      if (decode_render_packet(buf, std::size_t(n), f)) frames.push_back(f);
      else ++refused;
    }
  }
};

struct SiteSpec {
  std::uint32_t id = 1;
  std::string name = "A";
  sockaddr_in link{};
  std::string placement = R"({"position":[0,0,0],"yaw_deg":0})";
  std::string avatar_placements = "[]";
  std::string source;            ///< a "source" JSON object
  std::string targets = "session";
  std::string output;            ///< an "output" JSON object
  std::string room_text;         ///< the room file's text; empty: room_json(name, placement)
  std::string user = "";         ///< a "user" JSON object, or empty for the defaults
  std::vector<std::pair<std::uint32_t, sockaddr_in>> peers;  ///< site, the address to reach it at
};

inline DaemonConfig make_config(const std::string& dir, const SiteSpec& s) {
  write_text(dir + "/psk.hex", "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n");
  write_text(dir + "/room-" + s.name + ".json", s.room_text.empty() ? room_json("room " + s.name, s.placement) : s.room_text);
  std::string peers;
  for (const auto& p : s.peers) {
    if (!peers.empty()) peers += ",";
    peers += R"({"id":)" + std::to_string(p.first) + R"(,"name":"site)" + std::to_string(p.first) + R"(","address":")" +
             address_text(p.second) + "\"}";
  }
  const std::string text = R"({"format":"deixisd-config","version":1,"site":{"id":)" + std::to_string(s.id) +
                           R"(,"name":")" + s.name + R"("},"key_file":"psk.hex","link":{"listen":")" +
                           address_text(s.link) + R"(","peer_timeout_ms":5000,"peers":[)" + peers + R"(]},"room":"room-)" +
                           s.name + R"(.json",)" + (s.user.empty() ? "" : R"("user":)" + s.user + ",") + R"("avatar_placements":)" + s.avatar_placements + R"(,"targets":")" +
                           s.targets + R"(","source":)" + s.source + R"(,"output":)" + s.output +
                           R"(,"metrics_log_s":0})";
  const std::string path = dir + "/site-" + s.name + ".json";
  write_text(path, text);
  Result<DaemonConfig> c = load_config(path);
  INFO(c.status.message());
  REQUIRE(c);
  return c.value;
}

/// The offline reference: `deixis retarget` of the same session.
struct OfflineFrame {
  double time = 0;
  Eigen::Vector3f head, hand, tip, ik_tip, ik_head;
  Eigen::Quaternionf head_q, hand_q;
};

inline std::vector<OfflineFrame> offline_retarget(const std::string& session, const std::string& out,
                                                  const std::string& extra = "") {
  // DEIXIS_CLI: another build's `deixis`, for running this test alone.
  const char* cli = std::getenv("DEIXIS_CLI");
  const std::string program = cli ? cli : std::string(DEIXIS_BINARY_DIR) + "/cli/deixis";
  const std::string cmd = program + " retarget " + extra + " --out " + out + " " + session + " 2>/dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  const auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    FAIL("no column " << name);
    return std::size_t(0);
  };
  const std::size_t t = col("time"), hp = col("head_px"), hq = col("head_qx"), wp = col("hand_px"), wq = col("hand_qx"),
                    tp = col("tip_px"), ikt = col("ik_tip_px"), ikh = col("ik_head_px");
  std::vector<OfflineFrame> frames;
  while (std::getline(f, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
    OfflineFrame o;
    const auto vec = [&](std::size_t k) { return Eigen::Vector3f(float(v[k]), float(v[k + 1]), float(v[k + 2])); };
    const auto quat = [&](std::size_t k) { return Eigen::Quaternionf(float(v[k + 3]), float(v[k]), float(v[k + 1]), float(v[k + 2])); };
    o.time = v[t];
    o.head = vec(hp);
    o.head_q = quat(hq);
    o.hand = vec(wp);
    o.hand_q = quat(wq);
    o.tip = vec(tp);
    o.ik_tip = vec(ikt);
    o.ik_head = vec(ikh);
    frames.push_back(o);
  }
  return frames;
}

/// The lossless fingertip at source time `t`, linear between frames.
inline Eigen::Vector3f offline_tip_at(const std::vector<OfflineFrame>& f, double t) {
  if (t <= f.front().time) return f.front().tip;
  for (std::size_t k = 1; k < f.size(); ++k)
    if (t <= f[k].time) {
      const float u = float((t - f[k - 1].time) / (f[k].time - f[k - 1].time));
      return f[k - 1].tip + u * (f[k].tip - f[k - 1].tip);
    }
  return f.back().tip;
}

inline float quat_distance(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) {
  return std::min((a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff(), (a.coeffs() + b.coeffs()).cwiseAbs().maxCoeff());
}

inline std::string demo_session() { return std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-session.csv"; }

/// Site A (the source under test) and site B (a still user, rendering A's
/// avatar to `client`), with the proxy between them.
struct TwoSites {
  std::string dir;
  FaultProxy proxy;
  RenderClient client;
  std::unique_ptr<Daemon> a, b;

  void open(const std::string& tag, const std::string& source_a, const std::string& output_b,
            const std::string& targets_a = "session", const std::string& room_a = "", const std::string& room_b = "",
            const std::string& user_a = "") {
    dir = temp_dir(tag);
    proxy.open();
    client.open();
    const sockaddr_in la = free_loopback_port(), lb = free_loopback_port();
    SiteSpec sa, sb;
    sa.id = 1;
    sa.name = "A";
    sa.link = la;
    sa.source = source_a;
    sa.targets = targets_a;
    sa.room_text = room_a;
    sa.user = user_a;
    sa.output = "{}";
    sa.peers = {{2, proxy.b_face.local_address()}};
    sb.id = 2;
    sb.name = "B";
    sb.link = lb;
    // B's user stands still (a one-row session of its own): only A's avatar is under test.
    write_text(dir + "/still.csv",
               "time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,hand_px,hand_py,hand_pz,hand_qx,hand_qy,"
               "hand_qz,hand_qw,tip_px,tip_py,tip_pz,user_target_x,user_target_y,user_target_z,avatar_target_x,"
               "avatar_target_y,avatar_target_z\n0,0,1.6,0,0,0,0,1,0.2,0.9,0.1,0,0,0,1,0.22,0.8,0.1,0,1.6,2,0,1.6,2\n");
    sb.source = R"({"type":"replay","path":"still.csv","speed":1})";
    sb.output = output_b.substr(0, output_b.size() - 1) + (output_b.size() > 2 ? "," : "") + R"("udp":")" +
                address_text(client.socket.local_address()) + "\"}";
    sb.peers = {{1, proxy.a_face.local_address()}};
    sb.room_text = room_b;
    const DaemonConfig ca = make_config(dir, sa), cb = make_config(dir, sb);
    a = std::make_unique<Daemon>();
    b = std::make_unique<Daemon>();
    deixis::Status s = a->start(ca);
    INFO(s.message());
    REQUIRE(s);
    s = b->start(cb);
    INFO(s.message());
    REQUIRE(s);
    proxy.a = a->link().local_address();
    proxy.b = b->link().local_address();
  }
  void turn() {
    a->run_once(0.0);
    proxy.pump(monotonic_s());
    b->run_once(0.0);
    proxy.pump(monotonic_s());
    client.pump();
  }
};

}  // namespace deixis::service::testing
