#include "room_packet.hpp"

#include <cmath>
#include <string>

#include "../../scene/room_json.hpp"
#include "wire.hpp"

namespace deixis::service {

std::vector<std::uint8_t> encode_room(const RoomMessage& m, std::uint64_t sequence, std::uint64_t time_us) {
  const std::string json = scene::room_to_json(m.room);
  std::vector<std::uint8_t> out(kMaxPacketBytes);
  ByteWriter w(out.data() + kPacketHeaderBytes, out.size() - kPacketHeaderBytes);
  w.u32(m.site);
  w.u64(m.revision);
  w.u16(std::uint16_t(m.placements.size() > 64 ? 0 : m.placements.size()));
  if (m.placements.size() > 64) return {};
  for (const AvatarPlacement& p : m.placements) {
    w.u32(p.site);
    w.vec3(p.root_world.origin_world);
    w.f32(p.root_world.yaw);
  }
  w.u32(std::uint32_t(json.size()));
  w.bytes(json.data(), json.size());
  if (!w.ok) return {};
  write_packet_header(PacketType::room, w.size, sequence, time_us, out.data());
  out.resize(kPacketHeaderBytes + w.size);
  return out;
}

Status decode_room(const std::uint8_t* data, std::size_t size, RoomMessage& out) {
  PacketHeader ph;
  if (!decode_header(data, size, ph) || ph.type != PacketType::room)
    return Status::error("room packet: bad header (magic, version, type or length)");
  ByteReader r(data + kPacketHeaderBytes, ph.payload_bytes);
  RoomMessage m;
  m.site = r.u32();
  m.revision = r.u64();
  const std::uint16_t n = r.u16();
  if (n > 64) return Status::error("room packet: more than 64 avatar placements");
  for (std::uint16_t i = 0; i < n; ++i) {
    AvatarPlacement p;
    p.site = r.u32();
    p.root_world.origin_world = r.vec3();
    p.root_world.yaw = r.f32();
    if (!r.ok) return Status::error("room packet: truncated in placement " + std::to_string(i));
    const Status s = scene::validate_placement(p.root_world, "room packet: placement " + std::to_string(i));
    if (!s) return s;
    m.placements.push_back(p);
  }
  const std::uint32_t len = r.u32();
  if (!r.ok || len != r.remaining()) return Status::error("room packet: the room text's length does not match the packet");
  const std::string text(reinterpret_cast<const char*>(data + kPacketHeaderBytes + r.pos), len);
  Result<scene::Room> room = scene::parse_room(text, "room packet");
  if (!room) return room.status;
  m.room = std::move(room.value);
  out = std::move(m);
  return Status::ok();
}

}  // namespace deixis::service
