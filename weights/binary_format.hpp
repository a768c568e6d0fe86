#pragma once
// The compact binary weights format (weights/README.md has the byte table):
// magic, version, hand, architecture, named tensors as little-endian
// float32, and a CRC-32 of everything before it. Needs nothing but the
// standard library, so the built-in default loads in any game engine.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "../io/printable_text.hpp"
#include "assemble.hpp"
#include "crc32.hpp"
#include "format_header.hpp"
#include "tensor_layout.hpp"

namespace deixis::weights {

inline constexpr unsigned char kBinaryMagic[8] = {'D', 'X', 'W', 'T', 0x0D, 0x0A, 0x1A, 0x0A};

inline bool has_binary_magic(const unsigned char* data, std::size_t size) noexcept {
  return size >= sizeof(kBinaryMagic) && std::memcmp(data, kBinaryMagic, sizeof(kBinaryMagic)) == 0;
}

namespace detail {
class ByteReader {
 public:
  ByteReader(const unsigned char* d, std::size_t n) : data_(d), size_(n) {}
  bool u8(std::uint32_t& v) { return take(1, v); }
  bool u16(std::uint32_t& v) { return take(2, v); }
  bool u32(std::uint32_t& v) { return take(4, v); }
  bool f32(float& v) {
    std::uint32_t bits;
    if (!take(4, bits)) return false;
    std::memcpy(&v, &bits, 4);
    return true;
  }
  bool bytes(std::string& s, std::size_t n) {
    if (size_ - pos_ < n) return false;
    s.assign(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return true;
  }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  bool take(std::size_t n, std::uint32_t& v) {
    if (size_ - pos_ < n) return false;
    v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= static_cast<std::uint32_t>(data_[pos_ + k]) << (8 * k);
    pos_ += n;
    return true;
  }
  const unsigned char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

inline void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<unsigned char>(v >> (8 * k)));
}
}  // namespace detail

/// Parses a binary weights image. `source` names it in errors (a path, or
/// "built-in default").
inline LoadResult parse_binary_weights(const unsigned char* data, std::size_t size, const std::string& source) {
  if (!has_binary_magic(data, size)) return load_error(source, "not a deixis binary weights file (bad magic)");
  if (size < sizeof(kBinaryMagic) + 4 + 4)
    return load_error(source, "truncated: " + std::to_string(size) + " bytes");
  const std::size_t body = size - 4;
  std::uint32_t stored_crc = 0;
  for (int k = 0; k < 4; ++k) stored_crc |= static_cast<std::uint32_t>(data[body + static_cast<std::size_t>(k)]) << (8 * k);
  detail::ByteReader in(data + sizeof(kBinaryMagic), body - sizeof(kBinaryMagic));
  const auto truncated = [&](const std::string& what) {
    return load_error(source, "truncated or corrupt at byte " + std::to_string(sizeof(kBinaryMagic) + in.position()) +
                                  " (" + what + ")");
  };
  std::uint32_t version = 0, hand = 0, count = 0;
  if (!in.u32(version)) return truncated("version");
  if (version != static_cast<std::uint32_t>(kFormatVersion))
    return load_error(source, "format version " + std::to_string(version) + ", this build reads version " +
                                  std::to_string(kFormatVersion));
  const std::uint32_t computed_crc = crc32(data, body);
  if (computed_crc != stored_crc) return load_error(source, "checksum mismatch (file damaged or truncated)");
  if (!in.u32(hand)) return truncated("handedness");
  if (hand > 1) return load_error(source, "handedness code " + std::to_string(hand) + " (0 right, 1 left)");
  for (const ArchitectureField& f : kArchitecture) {
    std::uint32_t v = 0;
    if (!in.u32(v)) return truncated("architecture");
    if (v != static_cast<std::uint32_t>(f.value))
      return load_error(source, "architecture " + std::string(f.name) + " = " + std::to_string(v) + ", this network has " +
                                    std::to_string(f.value));
  }
  if (!in.u32(count)) return truncated("tensor count");
  if (count > 4 * kTensorCount) return load_error(source, "claims " + std::to_string(count) + " tensors");
  std::vector<NamedTensor> tensors(count);
  for (NamedTensor& t : tensors) {
    std::uint32_t name_length = 0, rank = 0;
    if (!in.u16(name_length) || !in.bytes(t.name, name_length)) return truncated("tensor name");
    if (!in.u8(rank)) return truncated("rank of '" + printable(t.name) + "'");
    if (rank < 1 || rank > 3)
      return load_error(source, "tensor '" + printable(t.name) + "' has rank " + std::to_string(rank) + " at byte " +
                                    std::to_string(sizeof(kBinaryMagic) + in.position() - 1) + " (1 to 3)");
    std::size_t n = 1;
    for (std::uint32_t k = 0; k < rank; ++k) {
      std::uint32_t d = 0;
      if (!in.u32(d)) return truncated("shape of '" + printable(t.name) + "'");
      if (d == 0 || d > 4096)
        return load_error(source, "tensor '" + printable(t.name) + "' has dimension " + std::to_string(d) + " at byte " +
                                      std::to_string(sizeof(kBinaryMagic) + in.position() - 4) + " (1 to 4096)");
      t.shape.push_back(static_cast<int>(d));
      n *= d;
    }
    if (in.remaining() / 4 < n) return truncated("data of '" + printable(t.name) + "'");
    t.data.resize(n);
    for (float& v : t.data) in.f32(v);
  }
  if (in.remaining() != 0)
    return load_error(source, std::to_string(in.remaining()) + " unexpected bytes after the last tensor");
  return assemble_model(tensors, hand == 0 ? Hand::right : Hand::left, source);
}

/// The binary image of a model (the exporter writes the same bytes).
inline std::vector<unsigned char> binary_weights_image(const ModelWeights& model) {
  ModelWeights copy = model;  // tensor_views needs a mutable model; reading only
  const auto views = tensor_views(copy);
  std::vector<unsigned char> out(kBinaryMagic, kBinaryMagic + sizeof(kBinaryMagic));
  detail::put_u32(out, static_cast<std::uint32_t>(kFormatVersion));
  detail::put_u32(out, model.trained_hand == Hand::right ? 0u : 1u);
  for (const ArchitectureField& f : kArchitecture) detail::put_u32(out, static_cast<std::uint32_t>(f.value));
  detail::put_u32(out, static_cast<std::uint32_t>(views.size()));
  for (const TensorView& v : views) {
    out.push_back(static_cast<unsigned char>(v.name.size() & 0xFF));
    out.push_back(static_cast<unsigned char>(v.name.size() >> 8));
    out.insert(out.end(), v.name.begin(), v.name.end());
    out.push_back(static_cast<unsigned char>(v.rank));
    for (int k = 0; k < v.rank; ++k) detail::put_u32(out, static_cast<std::uint32_t>(v.shape[static_cast<std::size_t>(k)]));
    for (int k = 0; k < v.size(); ++k) {
      std::uint32_t bits;
      const float f = v.at(k);
      std::memcpy(&bits, &f, 4);
      detail::put_u32(out, bits);
    }
  }
  detail::put_u32(out, crc32(out.data(), out.size()));
  return out;
}

}  // namespace deixis::weights
