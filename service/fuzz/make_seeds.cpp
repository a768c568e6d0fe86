// Writes seed inputs for the service fuzzers: one valid example of each format.
#include <cstdio>
#include <string>

#include <sys/stat.h>

#include "service/daemon/pose_packet.hpp"
#include "service/daemon/render_packet.hpp"
#include "service/link/packets.hpp"
#include "service/link/room_packet.hpp"
#include "service/link/seal.hpp"

using namespace deixis::service;

namespace {
void put(const std::string& dir, const std::string& name, const void* data, std::size_t n) {
  ::mkdir(dir.c_str(), 0755);
  std::FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
  if (!f) return;
  std::fwrite(data, 1, n, f);
  std::fclose(f);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string root = argv[1];
  ::mkdir(root.c_str(), 0755);
  AvatarFrame f;
  f.joint_count = 17;
  std::uint8_t buf[20000];
  std::size_t n = encode_motion(f, 1, 1, buf, sizeof buf);
  put(root + "/packets", "motion", buf, n);
  Hello h;
  h.site = 2;
  n = encode_hello(h, 1, 1, buf, sizeof buf);
  put(root + "/packets", "hello", buf, n);
  RoomMessage m;
  m.site = 1;
  m.room.name = "r";
  const std::vector<std::uint8_t> room = encode_room(m, 1, 1);
  put(root + "/packets", "room", room.data(), room.size());
  RenderFrame r;
  r.avatar = f;
  n = encode_render_packet(r, buf, sizeof buf);
  put(root + "/packets", "render", buf, n);
  PoseSample p;
  p.sequence = 1;
  n = encode_pose_packet(p, buf, sizeof buf);
  put(root + "/pose_packet", "pose", buf, n);
  crypto_ready();
  std::uint8_t psk[32] = {1, 2, 3};
  const LinkKey key = derive_link_key(psk);
  DatagramHeader dh;
  dh.sender_site = 1;
  dh.receiver_site = 2;
  dh.epoch = 5;
  dh.sequence = 1;
  std::uint8_t plain[64] = {};
  n = seal_datagram(key, dh, plain, sizeof plain, buf, sizeof buf);
  put(root + "/datagram", "sealed", buf, n);
  const std::string cfg = R"({"format":"deixisd-config","version":1,"site":{"id":1},"key_file":"k.hex","link":{"listen":"127.0.0.1:0","peers":[{"id":2,"address":"127.0.0.1:9"}]},"room":"room.json","source":{"type":"udp","listen":"127.0.0.1:0"}})";
  put(root + "/text", "config", cfg.data(), cfg.size());
  const std::string ws = "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  put(root + "/text", "websocket", ws.data(), ws.size());
  const char* lines[] = {R"({"cmd":"status"})", R"({"cmd":"set_target","object":"tv"})",
                         R"({"cmd":"set_target","point":[1,2,3]})", R"({"cmd":"set_heights","user_m":1.6})",
                         R"({"cmd":"move_object","id":"tv","position":[1,1,2]})", R"({"cmd":"set_handedness","hand":"left"})"};
  int k = 0;
  for (const char* l : lines) put(root + "/control", "line" + std::to_string(k++), l, std::string(l).size());
  return 0;
}
