#include "packets.hpp"

#include <cmath>
#include <cstring>

#include "wire.hpp"

namespace deixis::service {

namespace {
constexpr float kMaxCoordinate = 1000.0f;  // metres; beyond is garbage

bool position_ok(const Eigen::Vector3f& p) noexcept { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxCoordinate; }
bool pose_ok(const Pose& p) noexcept { return position_ok(p.position) && unit_quaternion(p.rotation); }
}  // namespace

bool unit_quaternion(const Eigen::Quaternionf& q) noexcept {
  return q.coeffs().allFinite() && std::abs(q.squaredNorm() - 1.0f) < 1e-3f;
}

bool AvatarFrame::all_finite() const noexcept {
  if (!std::isfinite(sample_time_s) || !std::isfinite(source_time_s)) return false;
  if (!head_world.all_finite() || !hand_world.all_finite() || !root_world.all_finite()) return false;
  if (!tip_world.allFinite() || !ik_tip_world.allFinite() || !ik_head_world.allFinite()) return false;
  for (int j = 0; j < joint_count && j < kMaxAvatarJoints; ++j)
    if (!joint_local[std::size_t(j)].coeffs().allFinite()) return false;
  return true;
}

void write_packet_header(PacketType type, std::size_t payload, std::uint64_t sequence, std::uint64_t time_us,
                         std::uint8_t* out) noexcept {
  ByteWriter w(out, kPacketHeaderBytes);
  w.bytes(kPacketMagic, 4);
  w.u8(kPacketVersion);
  w.u8(std::uint8_t(type));
  w.u16(std::uint16_t(payload));
  w.u64(sequence);
  w.u64(time_us);
}

bool decode_header(const std::uint8_t* data, std::size_t size, PacketHeader& h) noexcept {
  if (size < kPacketHeaderBytes || size > kMaxPacketBytes) return false;
  ByteReader r(data, size);
  std::uint8_t magic[4];
  r.take(magic, 4);
  if (std::memcmp(magic, kPacketMagic, 4) != 0 || r.u8() != kPacketVersion) return false;
  const std::uint8_t type = r.u8();
  if (type < 1 || type > 3) return false;
  h.type = PacketType(type);
  h.payload_bytes = r.u16();
  h.sequence = r.u64();
  h.time_us = r.u64();
  return r.ok && h.sequence != 0 && std::size_t(h.payload_bytes) + kPacketHeaderBytes == size;
}

std::size_t encode_hello(const Hello& h, std::uint64_t sequence, std::uint64_t time_us, std::uint8_t* out,
                         std::size_t capacity) noexcept {
  if (capacity < kPacketHeaderBytes) return 0;
  ByteWriter w(out + kPacketHeaderBytes, capacity - kPacketHeaderBytes);
  w.u32(h.site);
  w.str8(h.name, strnlen(h.name, sizeof h.name - 1));
  w.f32(h.avatar_height_m);
  w.u8(h.hand == Hand::left ? 1 : 0);
  w.u8(h.joint_count);
  if (!w.ok) return 0;
  write_packet_header(PacketType::hello, w.size, sequence, time_us, out);
  return kPacketHeaderBytes + w.size;
}

bool decode_hello(const std::uint8_t* data, std::size_t size, Hello& out) noexcept {
  PacketHeader ph;
  if (!decode_header(data, size, ph) || ph.type != PacketType::hello) return false;
  ByteReader r(data + kPacketHeaderBytes, ph.payload_bytes);
  Hello h;
  h.site = r.u32();
  r.str8(h.name, sizeof h.name);
  h.avatar_height_m = r.f32();
  const std::uint8_t hand = r.u8();
  h.joint_count = r.u8();
  if (!r.ok || r.remaining() != 0 || hand > 1 || h.joint_count > kMaxAvatarJoints) return false;
  if (!(h.avatar_height_m >= 0.5f && h.avatar_height_m <= 2.5f)) return false;
  h.hand = hand ? Hand::left : Hand::right;
  out = h;
  return true;
}

void write_avatar_payload(ByteWriter& w, const AvatarFrame& f) noexcept {
  w.u32(f.user_site);
  w.u64(f.frame);
  w.f64(f.sample_time_s);
  w.f64(f.source_time_s);
  w.u64(f.input_us);
  w.u8(f.action);
  w.u8(f.joint_count);
  w.vec3(f.head_world.position);
  w.quat(f.head_world.rotation);
  w.vec3(f.hand_world.position);
  w.quat(f.hand_world.rotation);
  w.vec3(f.tip_world);
  w.vec3(f.root_world.position);
  w.quat(f.root_world.rotation);
  w.vec3(f.ik_tip_world);
  w.vec3(f.ik_head_world);
  for (int j = 0; j < f.joint_count && j < kMaxAvatarJoints; ++j) w.quat(f.joint_local[std::size_t(j)]);
}

std::size_t encode_motion(const AvatarFrame& f, std::uint64_t sequence, std::uint64_t time_us, std::uint8_t* out,
                          std::size_t capacity) noexcept {
  if (capacity < kPacketHeaderBytes || f.joint_count > kMaxAvatarJoints) return 0;
  ByteWriter w(out + kPacketHeaderBytes, capacity - kPacketHeaderBytes);
  write_avatar_payload(w, f);
  if (!w.ok) return 0;
  write_packet_header(PacketType::motion, w.size, sequence, time_us, out);
  return kPacketHeaderBytes + w.size;
}

bool read_avatar_payload(ByteReader& r, AvatarFrame& out) noexcept {
  AvatarFrame f;
  f.user_site = r.u32();
  f.frame = r.u64();
  f.sample_time_s = r.f64();
  f.source_time_s = r.f64();
  f.input_us = r.u64();
  f.action = r.u8();
  f.joint_count = r.u8();
  if (!r.ok || f.action > 1 || f.joint_count > kMaxAvatarJoints) return false;
  f.head_world.position = r.vec3();
  f.head_world.rotation = r.quat();
  f.hand_world.position = r.vec3();
  f.hand_world.rotation = r.quat();
  f.tip_world = r.vec3();
  f.root_world.position = r.vec3();
  f.root_world.rotation = r.quat();
  f.ik_tip_world = r.vec3();
  f.ik_head_world = r.vec3();
  for (int j = 0; j < f.joint_count; ++j) {
    f.joint_local[std::size_t(j)] = r.quat();
    if (!unit_quaternion(f.joint_local[std::size_t(j)])) return false;
  }
  if (!r.ok) return false;
  if (!std::isfinite(f.sample_time_s) || !std::isfinite(f.source_time_s)) return false;
  if (!pose_ok(f.head_world) || !pose_ok(f.hand_world) || !pose_ok(f.root_world)) return false;
  if (!position_ok(f.tip_world) || !position_ok(f.ik_tip_world) || !position_ok(f.ik_head_world)) return false;
  out = f;
  return true;
}

bool decode_motion(const std::uint8_t* data, std::size_t size, AvatarFrame& out) noexcept {
  PacketHeader ph;
  if (!decode_header(data, size, ph) || ph.type != PacketType::motion) return false;
  ByteReader r(data + kPacketHeaderBytes, ph.payload_bytes);
  AvatarFrame f;
  if (!read_avatar_payload(r, f) || r.remaining() != 0) return false;
  out = f;
  return true;
}

}  // namespace deixis::service
