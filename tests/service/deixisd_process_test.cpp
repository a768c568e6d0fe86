// deixisd as a program: two processes on loopback, the control socket's
// status, the viewer's WebSocket stream (RFC 6455 handshake and JSON
// messages), a room change reaching the other site, SIGHUP reload, SIGTERM
// stopping cleanly within a bound, and a bad configuration refused with the
// file and field named.
#include "site_harness.hpp"

#include <csignal>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

using namespace deixis::service;
using namespace deixis::service::testing;
using nlohmann::json;

namespace {

const std::string kDeixisd = std::string(DEIXIS_BINARY_DIR) + "/service/deixisd";

struct Process {
  pid_t pid = -1;
  std::string log;
  void start(const std::vector<std::string>& args, const std::string& log_path) {
    log = log_path;
    pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      std::freopen(log_path.c_str(), "w", stderr);
      std::vector<char*> argv;
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  /// Waits up to `seconds`; the exit status, or -1 (then it is killed).
  int wait_exit(double seconds) {
    const double end = monotonic_s() + seconds;
    while (monotonic_s() < end) {
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      usleep(10000);
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    pid = -1;
    return -1;
  }
  ~Process() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// One request on the control socket; the reply line, or "" after `seconds`.
std::string control(const std::string& path, const std::string& request, double seconds = 5.0) {
  const double end = monotonic_s() + seconds;
  while (monotonic_s() < end) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      timeval tv{2, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      const std::string line = request + "\n";
      ::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
      std::string reply;
      char c;
      while (::recv(fd, &c, 1, 0) == 1 && c != '\n') reply += c;
      ::close(fd);
      return reply;
    }
    ::close(fd);
    usleep(20000);
  }
  return "";
}

}  // namespace

TEST_CASE("deixisd refuses a bad configuration, naming the file and the field") {
  const std::string dir = temp_dir("badcfg");
  write_text(dir + "/psk.hex", std::string(64, 'a'));
  write_text(dir + "/room.json", room_json("r", R"({"position":[0,0,0]})"));
  write_text(dir + "/bad.json",
             R"({"format":"deixisd-config","version":1,"site":{"id":1},"key_file":"psk.hex","link":{"listen":"127.0.0.1:0","peers":[{"id":2,"address":"127.0.0.1:99999"}]},"room":"room.json","source":{"type":"udp","listen":"127.0.0.1:0"}})");
  Process p;
  p.start({kDeixisd, "--check", dir + "/bad.json"}, dir + "/log");
  CHECK(p.wait_exit(10) == 2);
  const std::string log = slurp(dir + "/log");
  INFO(log);
  CHECK(log.find(dir + "/bad.json: link.peers[0].address") != std::string::npos);
  CHECK(log.find("99999") != std::string::npos);
}

TEST_CASE("two deixisd processes: status, the WebSocket stream, a room change, SIGHUP and SIGTERM") {
  const std::string dir = temp_dir("procs");
  const sockaddr_in la = free_loopback_port(), lb = free_loopback_port(), ws = free_loopback_port();
  SiteSpec sa, sb;
  sa.id = 1;
  sa.name = "A";
  sa.link = la;
  sa.source = R"({"type":"replay","path":")" + demo_session() + R"(","speed":1,"loop":true})";
  sa.output = "{}";
  sa.targets = "session";
  sa.peers = {{2, lb}};
  sb.id = 2;
  sb.name = "B";
  sb.link = lb;
  sb.source = R"({"type":"udp","listen":"127.0.0.1:0"})";
  sb.targets = "control";
  sb.output = R"({"rate_hz":30,"websocket":")" + address_text(ws) + "\"}";
  sb.peers = {{1, la}};
  make_config(dir, sa);
  make_config(dir, sb);
  // The control socket is one more field; added to B's file as written by make_config.
  for (const char* name : {"A", "B"}) {
    std::string text = slurp(dir + "/site-" + name + ".json");
    text.insert(text.size() - 1, std::string(R"(,"control":")") + (name[0] == 'A' ? "a" : "b") + ".sock\"");
    write_text(dir + "/site-" + name + ".json", text);
  }

  Process a, b;
  a.start({kDeixisd, dir + "/site-A.json"}, dir + "/a.log");
  b.start({kDeixisd, dir + "/site-B.json"}, dir + "/b.log");
  const std::string sock = dir + "/b.sock";

  // Connected, with A's room and frames arriving.
  json st;
  const double end = monotonic_s() + 20.0;
  while (monotonic_s() < end) {
    const std::string r = control(sock, R"({"cmd":"status"})");
    st = json::parse(r, nullptr, false);
    if (!st.is_discarded() && st["peers"][0]["connected"] == true && st["peers"][0]["frames_received"] > 30) break;
    usleep(50000);
  }
  INFO(slurp(dir + "/b.log"));
  REQUIRE(!st.is_discarded());
  CHECK(st["ok"] == true);
  CHECK(st["peers"][0]["connected"] == true);
  CHECK(st["peers"][0]["room_received"] == true);
  CHECK(st["metrics"]["drops"]["auth_failed"] == 0);

  // The viewer's stream: handshake, then a skeleton message and avatar messages with a version.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&ws), sizeof ws) == 0);
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  const std::string req = "GET /avatars HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                          "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  std::string head;
  char c;
  while (head.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) head += c;
  CHECK(head.find("101 Switching Protocols") != std::string::npos);
  // RFC 6455 section 1.3's own example key and accept value.
  CHECK(head.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=") != std::string::npos);
  const auto read_message = [&](std::string& out) {
    std::uint8_t h[2];
    if (::recv(fd, h, 2, MSG_WAITALL) != 2) return false;
    std::size_t len = h[1] & 0x7f;
    if (len == 126) {
      std::uint8_t e[2];
      if (::recv(fd, e, 2, MSG_WAITALL) != 2) return false;
      len = (std::size_t(e[0]) << 8) | e[1];
    }
    out.resize(len);
    return ::recv(fd, out.data(), len, MSG_WAITALL) == ssize_t(len) && (h[0] & 0x0f) == 1;
  };
  bool skeleton = false, avatar = false;
  for (int k = 0; k < 200 && !(skeleton && avatar); ++k) {
    std::string msg;
    REQUIRE(read_message(msg));
    const json m = json::parse(msg, nullptr, false);
    REQUIRE(!m.is_discarded());
    CHECK(m["v"] == 1);
    if (m["type"] == "skeleton") skeleton = m["site"] == 1 && m["joints"].size() > 5;
    if (m["type"] == "avatar") {
      avatar = m["site"] == 1 && m["joints"].size() > 5 && m["tip"].size() == 3;
    }
  }
  CHECK(skeleton);
  CHECK(avatar);
  ::close(fd);

  // A room change at B reaches A (A's status counts a second room from B).
  const std::string moved = control(sock, R"({"cmd":"move_object","id":"tv","position":[1.5,1.2,2.5]})");
  CHECK(json::parse(moved, nullptr, false)["ok"] == true);
  const std::string a_sock = dir + "/a.sock";
  json sa_status;
  for (int k = 0; k < 100; ++k) {
    sa_status = json::parse(control(a_sock, R"({"cmd":"status"})"), nullptr, false);
    if (!sa_status.is_discarded() && sa_status["metrics"]["rooms_received"] >= 2) break;
    usleep(20000);
  }
  REQUIRE(!sa_status.is_discarded());
  CHECK(sa_status["metrics"]["rooms_received"] >= 2);
  const std::string bad = control(sock, R"({"cmd":"set_target","object":"no-such"})");
  CHECK(json::parse(bad, nullptr, false)["ok"] == false);
  CHECK(bad.find("no-such") != std::string::npos);

  // SIGHUP: reloaded while running.
  kill(b.pid, SIGHUP);
  usleep(300000);
  CHECK(slurp(dir + "/b.log").find("reload: applied") != std::string::npos);
  CHECK(json::parse(control(sock, R"({"cmd":"status"})"), nullptr, false)["ok"] == true);

  // SIGTERM: both stop cleanly, promptly.
  kill(a.pid, SIGTERM);
  kill(b.pid, SIGTERM);
  CHECK(a.wait_exit(3.0) == 0);
  CHECK(b.wait_exit(3.0) == 0);
  const std::string a_log = slurp(dir + "/a.log");
  INFO(a_log);
  CHECK(a_log.find("stopping") != std::string::npos);
}
