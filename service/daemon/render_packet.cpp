#include "render_packet.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "../link/wire.hpp"

namespace deixis::service {

std::size_t encode_render_packet(const RenderFrame& f, std::uint8_t* out, std::size_t capacity) noexcept {
  ByteWriter w(out, capacity);
  w.bytes(kRenderMagic, 4);
  w.u8(kRenderVersion);
  w.u8(std::uint8_t(f.state));
  w.u16(0);
  w.u64(f.sequence);
  w.f64(f.display_time_s);
  write_avatar_payload(w, f.avatar);
  return w.ok ? w.size : 0;
}

bool decode_render_packet(const std::uint8_t* data, std::size_t size, RenderFrame& out) noexcept {
  ByteReader r(data, size);
  std::uint8_t magic[4];
  r.take(magic, 4);
  if (!r.ok || std::memcmp(magic, kRenderMagic, 4) != 0 || r.u8() != kRenderVersion) return false;
  const std::uint8_t state = r.u8();
  if (state > 3 || r.u16() != 0) return false;
  RenderFrame f;
  f.state = AvatarState(state);
  f.sequence = r.u64();
  f.display_time_s = r.f64();
  if (!read_avatar_payload(r, f.avatar) || r.remaining() != 0) return false;
  out = f;
  return true;
}

namespace {
struct Out {
  char* p;
  std::size_t cap, n = 0;
  bool ok = true;
  void add(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    if (!ok) return;
    va_list a;
    va_start(a, fmt);
    const int k = std::vsnprintf(p + n, cap - n, fmt, a);
    va_end(a);
    if (k < 0 || std::size_t(k) >= cap - n) ok = false;
    else n += std::size_t(k);
  }
  void vec(const Eigen::Vector3f& v) { add("[%.7g,%.7g,%.7g]", double(v.x()), double(v.y()), double(v.z())); }
  void quat(const Eigen::Quaternionf& q) {
    add("[%.7g,%.7g,%.7g,%.7g]", double(q.x()), double(q.y()), double(q.z()), double(q.w()));
  }
};
}  // namespace

std::size_t format_render_json(const RenderFrame& f, char* out, std::size_t capacity) noexcept {
  Out o{out, capacity};
  const AvatarFrame& a = f.avatar;
  o.add("{\"v\":%d,\"type\":\"avatar\",\"site\":%u,\"seq\":%llu,\"frame\":%llu,\"state\":\"%s\",\"t\":%.6f,"
        "\"source_t\":%.6f,\"action\":\"%s\",\"head\":{\"p\":",
        kJsonVersion, unsigned(a.user_site), static_cast<unsigned long long>(f.sequence),
        static_cast<unsigned long long>(a.frame), avatar_state_name(f.state), f.display_time_s, a.source_time_s,
        a.action ? "touching" : "pointing");
  o.vec(a.head_world.position);
  o.add(",\"q\":");
  o.quat(a.head_world.rotation);
  o.add("},\"hand\":{\"p\":");
  o.vec(a.hand_world.position);
  o.add(",\"q\":");
  o.quat(a.hand_world.rotation);
  o.add("},\"tip\":");
  o.vec(a.tip_world);
  o.add(",\"root\":{\"p\":");
  o.vec(a.root_world.position);
  o.add(",\"q\":");
  o.quat(a.root_world.rotation);
  o.add("},\"ik_tip\":");
  o.vec(a.ik_tip_world);
  o.add(",\"ik_head\":");
  o.vec(a.ik_head_world);
  o.add(",\"joints\":[");
  for (int j = 0; j < a.joint_count && j < kMaxAvatarJoints; ++j) {
    if (j) o.add(",");
    o.quat(a.joint_local[std::size_t(j)]);
  }
  o.add("]}");
  return o.ok ? o.n : 0;
}

}  // namespace deixis::service
