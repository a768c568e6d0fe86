#include "pose_packet.hpp"

#include <cmath>
#include <cstring>

#include "../../features/convention.hpp"
#include "../link/wire.hpp"

namespace deixis::service {

std::size_t encode_pose_packet(const PoseSample& s, std::uint8_t* out, std::size_t capacity) noexcept {
  ByteWriter w(out, capacity);
  w.bytes(kPoseMagic, 4);
  w.u8(kPoseVersion);
  w.u8(std::uint8_t(PoseConvention::model));
  w.u16(s.has_target ? 1 : 0);
  w.u64(s.sequence);
  w.f64(s.time_s);
  w.vec3(s.user.head_position);
  w.quat(s.user.head_rotation);
  w.vec3(s.user.hand_position);
  w.quat(s.user.hand_rotation);
  w.vec3(s.user.fingertip_position);
  w.vec3(s.user_target_world);
  return w.ok ? w.size : 0;
}

namespace {
Pose to_model(PoseConvention c, const Pose& p) {
  switch (c) {
    case PoseConvention::openxr: return from_openxr(p);
    case PoseConvention::unreal: return from_unreal(p);
    case PoseConvention::model: break;
  }
  return p;
}
Eigen::Vector3f point_to_model(PoseConvention c, const Eigen::Vector3f& v) {
  switch (c) {
    case PoseConvention::openxr: return point_from_openxr(v);
    case PoseConvention::unreal: return point_from_unreal(v);
    case PoseConvention::model: break;
  }
  return v;
}
}  // namespace

bool decode_pose_packet(const std::uint8_t* data, std::size_t size, PoseSample& out) noexcept {
  if (size != kPosePacketBytes) return false;
  ByteReader r(data, size);
  std::uint8_t magic[4];
  r.take(magic, 4);
  if (std::memcmp(magic, kPoseMagic, 4) != 0 || r.u8() != kPoseVersion) return false;
  const std::uint8_t conv = r.u8();
  if (conv > 2) return false;
  const PoseConvention c = PoseConvention(conv);
  const std::uint16_t flags = r.u16();
  if (flags > 1) return false;
  PoseSample s;
  s.sequence = r.u64();
  s.time_s = r.f64();
  Pose head, hand;
  head.position = r.vec3();
  head.rotation = r.quat();
  hand.position = r.vec3();
  hand.rotation = r.quat();
  const Eigen::Vector3f tip = r.vec3();
  const Eigen::Vector3f target = r.vec3();
  if (!r.ok || !std::isfinite(s.time_s)) return false;
  const float limit = c == PoseConvention::unreal ? 1e5f : 1e3f;
  const Eigen::Vector3f* points[] = {&head.position, &hand.position, &tip, &target};
  for (const Eigen::Vector3f* v : points)
    if (!v->allFinite() || v->cwiseAbs().maxCoeff() > limit) return false;
  const Eigen::Quaternionf* rotations[] = {&head.rotation, &hand.rotation};
  for (const Eigen::Quaternionf* q : rotations)
    if (!q->coeffs().allFinite() || std::abs(q->norm() - 1.0f) > 0.01f) return false;
  head.rotation.normalize();
  hand.rotation.normalize();
  const Pose h = to_model(c, head), w = to_model(c, hand);
  s.user.head_position = h.position;
  s.user.head_rotation = h.rotation;
  s.user.hand_position = w.position;
  s.user.hand_rotation = w.rotation;
  s.user.fingertip_position = point_to_model(c, tip);
  s.has_target = (flags & 1) != 0;
  s.user_target_world = point_to_model(c, target);
  out = s;
  return true;
}

}  // namespace deixis::service
