// The control socket's requests on a running (unconnected) daemon: any line
// gets a JSON reply and leaves the daemon working.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

#include "service/daemon/daemon.hpp"

using namespace deixis::service;

namespace {
Daemon* make_daemon() {
  char dir[] = "/tmp/deixisd-fuzz-XXXXXX";
  if (!mkdtemp(dir)) std::abort();
  const std::string d = dir;
  const auto write = [](const std::string& path, const std::string& text) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
  };
  write(d + "/k.hex", std::string(64, '7'));
  write(d + "/room.json",
        R"({"format":"deixis-room","version":1,"name":"r","placement":{"position":[0,0,0]},"objects":[{"id":"tv","label":"tv","position":[1,1,2],"box":{"size":[1,0.5,0.1]}}]})");
  write(d + "/s.csv",
        "time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,hand_px,hand_py,hand_pz,hand_qx,hand_qy,hand_qz,"
        "hand_qw,tip_px,tip_py,tip_pz,user_target_x,user_target_y,user_target_z,avatar_target_x,avatar_target_y,"
        "avatar_target_z\n0,0,1.6,0,0,0,0,1,0.2,0.9,0.1,0,0,0,1,0.22,0.8,0.1,0,1.6,2,0,1.6,2\n");
  write(d + "/c.json",
        R"({"format":"deixisd-config","version":1,"site":{"id":1},"key_file":"k.hex","link":{"listen":"127.0.0.1:0","peers":[{"id":2,"address":"127.0.0.1:9"}]},"room":"room.json","source":{"type":"replay","path":"s.csv"},"metrics_log_s":0})");
  deixis::Result<DaemonConfig> c = load_config(d + "/c.json");
  if (!c) std::abort();
  auto* daemon = new Daemon();
  if (!daemon->start(c.value)) std::abort();
  return daemon;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Daemon* daemon = make_daemon();
  const std::string reply = daemon->handle_control(std::string(reinterpret_cast<const char*>(data), size));
  if (reply.empty() || reply[0] != '{') std::abort();
  daemon->run_once(0.0);
  return 0;
}
