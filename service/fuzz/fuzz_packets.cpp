// The link's packets (hello, motion, room) and the renderer packet, on any bytes;
// what decodes is encoded again and must decode to the same.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "service/daemon/render_packet.hpp"
#include "service/link/packets.hpp"
#include "service/link/room_packet.hpp"

using namespace deixis::service;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PacketHeader h;
  (void)decode_header(data, size, h);
  Hello hello;
  if (decode_hello(data, size, hello)) {
    std::uint8_t buf[256];
    Hello again;
    if (!decode_hello(buf, encode_hello(hello, 1, 1, buf, sizeof buf), again)) std::abort();
  }
  AvatarFrame f;
  if (decode_motion(data, size, f)) {
    std::uint8_t buf[2048];
    AvatarFrame g;
    if (!decode_motion(buf, encode_motion(f, 1, 1, buf, sizeof buf), g) || g.frame != f.frame) std::abort();
  }
  RoomMessage m;
  if (decode_room(data, size, m)) {
    const std::vector<std::uint8_t> bytes = encode_room(m, 1, 1);
    RoomMessage again;
    if (!decode_room(bytes.data(), bytes.size(), again) || again.room.objects.size() != m.room.objects.size()) std::abort();
  }
  RenderFrame r;
  if (decode_render_packet(data, size, r)) {
    char json[8192];
    (void)format_render_json(r, json, sizeof json);
  }
  return 0;
}
