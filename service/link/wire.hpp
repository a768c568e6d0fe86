#pragma once
// Little-endian encoding over caller-owned fixed buffers, for the link's and
// the outputs' packets. Every read and write is bounds-checked: a short or
// overlong packet sets `ok = false` and reads give zeros, never a read past
// the end. No allocation.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace deixis::service {

/// Writes into `data[0..capacity)`; `ok` turns false (and stays) when a write
/// would not fit. Does not own the buffer.
struct ByteWriter {
  std::uint8_t* data = nullptr;
  std::size_t capacity = 0;
  std::size_t size = 0;
  bool ok = true;

  ByteWriter(std::uint8_t* d, std::size_t cap) noexcept : data(d), capacity(cap) {}

  bool room(std::size_t n) noexcept {
    if (!ok || n > capacity - size) ok = false;
    return ok;
  }
  void bytes(const void* p, std::size_t n) noexcept {
    if (!room(n)) return;
    std::memcpy(data + size, p, n);
    size += n;
  }
  void u8(std::uint8_t v) noexcept { bytes(&v, 1); }
  void u16(std::uint16_t v) noexcept {
    const std::uint8_t b[2] = {std::uint8_t(v), std::uint8_t(v >> 8)};
    bytes(b, 2);
  }
  void u32(std::uint32_t v) noexcept {
    const std::uint8_t b[4] = {std::uint8_t(v), std::uint8_t(v >> 8), std::uint8_t(v >> 16), std::uint8_t(v >> 24)};
    bytes(b, 4);
  }
  void u64(std::uint64_t v) noexcept {
    u32(std::uint32_t(v));
    u32(std::uint32_t(v >> 32));
  }
  void f32(float v) noexcept {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void f64(double v) noexcept {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    u64(u);
  }
  void vec3(const Eigen::Vector3f& v) noexcept {
    f32(v.x());
    f32(v.y());
    f32(v.z());
  }
  /// x y z w, the model's order.
  void quat(const Eigen::Quaternionf& q) noexcept {
    f32(q.x());
    f32(q.y());
    f32(q.z());
    f32(q.w());
  }
  /// A length-prefixed string of at most 255 bytes.
  void str8(const char* s, std::size_t n) noexcept {
    if (n > 255) {
      ok = false;
      return;
    }
    u8(std::uint8_t(n));
    bytes(s, n);
  }
};

/// Reads from `data[0..size)`; past the end, `ok` turns false and values are 0.
struct ByteReader {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::size_t pos = 0;
  bool ok = true;

  ByteReader(const std::uint8_t* d, std::size_t n) noexcept : data(d), size(n) {}

  std::size_t remaining() const noexcept { return size - pos; }
  bool take(void* out, std::size_t n) noexcept {
    if (!ok || n > size - pos) {
      ok = false;
      std::memset(out, 0, n);
      return false;
    }
    std::memcpy(out, data + pos, n);
    pos += n;
    return true;
  }
  std::uint8_t u8() noexcept {
    std::uint8_t b = 0;
    take(&b, 1);
    return b;
  }
  std::uint16_t u16() noexcept {
    std::uint8_t b[2];
    take(b, 2);
    return std::uint16_t(b[0] | (b[1] << 8));
  }
  std::uint32_t u32() noexcept {
    std::uint8_t b[4];
    take(b, 4);
    return std::uint32_t(b[0]) | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) | (std::uint32_t(b[3]) << 24);
  }
  std::uint64_t u64() noexcept {
    const std::uint64_t lo = u32();
    return lo | (std::uint64_t(u32()) << 32);
  }
  float f32() noexcept {
    const std::uint32_t u = u32();
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  double f64() noexcept {
    const std::uint64_t u = u64();
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  Eigen::Vector3f vec3() noexcept {
    const float x = f32(), y = f32(), z = f32();
    return {x, y, z};
  }
  Eigen::Quaternionf quat() noexcept {
    const float x = f32(), y = f32(), z = f32(), w = f32();
    return Eigen::Quaternionf(w, x, y, z);
  }
  /// Copies a str8 into `out` (capacity `cap` including the terminator).
  bool str8(char* out, std::size_t cap) noexcept {
    const std::size_t n = u8();
    if (!ok || n + 1 > cap || n > size - pos) {
      ok = false;
      if (cap) out[0] = '\0';
      return false;
    }
    std::memcpy(out, data + pos, n);
    out[n] = '\0';
    pos += n;
    return true;
  }
};

}  // namespace deixis::service
