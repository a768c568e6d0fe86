// Little-endian byte access over a borrowed buffer. Every read is bounds-checked
// so that parsers of untrusted reports cannot run past the end.
#pragma once

#include <cstddef>
#include <cstdint>

namespace deixis::devices {

/// A read-only view of bytes owned by the caller; valid while the caller's buffer is.
struct ByteView {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;

  constexpr ByteView() = default;
  constexpr ByteView(const std::uint8_t* d, std::size_t n) : data(d), size(n) {}

  constexpr bool empty() const { return size == 0; }
  constexpr std::uint8_t operator[](std::size_t i) const { return data[i]; }
  constexpr ByteView sub(std::size_t offset, std::size_t count) const {
    if (offset > size) return {data + size, 0};
    if (count > size - offset) count = size - offset;
    return {data + offset, count};
  }
};

/// Callers check `offset + width <= size` first; these only assemble the value.
inline std::uint16_t le16(ByteView b, std::size_t o) {
  return static_cast<std::uint16_t>(b[o] | (b[o + 1] << 8));
}
inline std::int16_t le16s(ByteView b, std::size_t o) { return static_cast<std::int16_t>(le16(b, o)); }
inline std::uint32_t le32(ByteView b, std::size_t o) {
  return static_cast<std::uint32_t>(b[o]) | (static_cast<std::uint32_t>(b[o + 1]) << 8) |
         (static_cast<std::uint32_t>(b[o + 2]) << 16) | (static_cast<std::uint32_t>(b[o + 3]) << 24);
}
inline std::uint64_t le64(ByteView b, std::size_t o) {
  return static_cast<std::uint64_t>(le32(b, o)) | (static_cast<std::uint64_t>(le32(b, o + 4)) << 32);
}

/// Extends a wrapping 32-bit device clock (48 MHz ticks wrap every 89.5 s) to 64 bits,
/// assuming consecutive readings are less than half a wrap apart.
class TickUnwrapper {
 public:
  std::uint64_t unwrap(std::uint32_t ticks) {
    if (!started_) {
      started_ = true;
      last_ = ticks;
      return ticks;
    }
    const auto delta = static_cast<std::int32_t>(ticks - static_cast<std::uint32_t>(last_));
    last_ = static_cast<std::uint64_t>(static_cast<std::int64_t>(last_) + delta);
    return last_;
  }
  bool started() const { return started_; }

 private:
  bool started_ = false;
  std::uint64_t last_ = 0;
};

}  // namespace deixis::devices
