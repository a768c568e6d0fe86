#pragma once
// Builders for synthetic Vive reports, written from the layouts in
// devices/README.md (not from any capture), for the parser tests.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <zlib.h>

#include "devices/bytes.hpp"

namespace deixis::testing {

using Bytes = std::vector<std::uint8_t>;

inline void put16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void put32(Bytes& b, std::uint32_t v) {
  put16(b, static_cast<std::uint16_t>(v));
  put16(b, static_cast<std::uint16_t>(v >> 16));
}
inline void put64(Bytes& b, std::uint64_t v) {
  put32(b, static_cast<std::uint32_t>(v));
  put32(b, static_cast<std::uint32_t>(v >> 32));
}
inline devices::ByteView view(const Bytes& b) { return {b.data(), b.size()}; }

struct ImuRaw {
  std::int16_t ax, ay, az, gx, gy, gz;
  std::uint32_t ticks;
  std::uint8_t seq;
};

/// Report 0x20 with the three ring slots in the given order.
inline Bytes imu_report(const ImuRaw (&slots)[3]) {
  Bytes r{0x20};
  for (const auto& s : slots) {
    for (std::int16_t v : {s.ax, s.ay, s.az, s.gx, s.gy, s.gz}) put16(r, static_cast<std::uint16_t>(v));
    put32(r, s.ticks);
    r.push_back(s.seq);
  }
  return r;
}

inline ImuRaw imu_slot(std::uint8_t seq) {
  return {static_cast<std::int16_t>(seq), -2, 4096, 1, 2, 3, 1000u + 48000u * seq, seq};
}

/// zlib-compresses `text` (RFC 1950 stream, as the configuration uses).
inline Bytes zlib_compress(const std::string& text) {
  uLongf n = compressBound(text.size());
  Bytes out(n);
  compress(out.data(), &n, reinterpret_cast<const Bytef*>(text.data()), text.size());
  out.resize(n);
  return out;
}

/// gzip-compresses bytes (RFC 1952 member).
inline Bytes gzip_compress(const Bytes& in) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  Bytes out(deflateBound(&zs, in.size()) + 32);
  zs.next_in = const_cast<Bytef*>(in.data());
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

/// Splits a compressed configuration into 0x11 chunk reports plus the empty terminator.
inline std::vector<Bytes> config_chunks(const Bytes& z, std::size_t per_chunk = 62) {
  std::vector<Bytes> chunks;
  for (std::size_t o = 0; o < z.size(); o += per_chunk) {
    const std::size_t n = std::min(per_chunk, z.size() - o);
    Bytes c{0x11, static_cast<std::uint8_t>(n)};
    c.insert(c.end(), z.begin() + static_cast<std::ptrdiff_t>(o), z.begin() + static_cast<std::ptrdiff_t>(o + n));
    c.resize(64, 0);
    chunks.push_back(c);
  }
  chunks.push_back(Bytes{0x11, 0x00});
  return chunks;
}

/// One 29-byte Watchman message: [time_hi, length, time_lo, payload] zero-padded.
inline Bytes watchman_message(std::uint16_t time, const Bytes& payload) {
  Bytes m(3 + payload.size() > 29 ? 3 + payload.size() : 29, 0);
  m[0] = static_cast<std::uint8_t>(time >> 8);
  m[1] = static_cast<std::uint8_t>(payload.size() + 1);
  m[2] = static_cast<std::uint8_t>(time);
  std::copy(payload.begin(), payload.end(), m.begin() + 3);
  return m;
}

inline Bytes report23(const Bytes& message) {
  Bytes r{0x23};
  r.insert(r.end(), message.begin(), message.end());
  return r;
}

inline Bytes imu_block(std::uint8_t fine, std::int16_t ax, std::int16_t ay, std::int16_t az, std::int16_t gx,
                       std::int16_t gy, std::int16_t gz) {
  Bytes b{fine};
  for (std::int16_t v : {ax, ay, az, gx, gy, gz}) put16(b, static_cast<std::uint16_t>(v));
  return b;
}

struct Lh1Pulse {
  std::uint8_t sensor;
  std::uint32_t rise, fall;  // device ticks (low 24 bits are what is sent)
};

/// Encodes a Lighthouse 1 Watchman light block from pulses, following the
/// layout: sensor bytes in order of falling edge (newest first), each with
/// the number of other edges inside its pulse; then the time deltas between
/// consecutive edges, oldest delta first, each little-endian base-128 with
/// bit 7 set on its first (least significant) byte; then the newest edge's
/// time in 24 bits, little-endian.
inline Bytes encode_lh1_light(const std::vector<Lh1Pulse>& pulses) {
  struct Edge {
    std::uint32_t t;
    int pulse;
    bool fall;
  };
  std::vector<Edge> edges;
  for (int i = 0; i < static_cast<int>(pulses.size()); ++i) {
    edges.push_back({pulses[static_cast<std::size_t>(i)].fall, i, true});
    edges.push_back({pulses[static_cast<std::size_t>(i)].rise, i, false});
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) { return a.t > b.t; });
  Bytes ids;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    if (!edges[k].fall) continue;
    std::size_t rise = k + 1;
    while (edges[rise].pulse != edges[k].pulse) ++rise;
    const auto inside = static_cast<std::uint8_t>(rise - k - 1);
    ids.push_back(static_cast<std::uint8_t>((pulses[static_cast<std::size_t>(edges[k].pulse)].sensor << 3) | inside));
  }
  Bytes deltas;  // built oldest first
  for (std::size_t k = edges.size() - 1; k > 0; --k) {
    std::uint32_t d = edges[k - 1].t - edges[k].t;
    Bytes v{static_cast<std::uint8_t>(0x80 | (d & 0x7f))};
    for (d >>= 7; d; d >>= 7) v.push_back(static_cast<std::uint8_t>(d & 0x7f));
    deltas.insert(deltas.end(), v.begin(), v.end());
  }
  Bytes out = ids;
  out.insert(out.end(), deltas.begin(), deltas.end());
  const std::uint32_t newest = edges.front().t;
  out.push_back(static_cast<std::uint8_t>(newest));
  out.push_back(static_cast<std::uint8_t>(newest >> 8));
  out.push_back(static_cast<std::uint8_t>(newest >> 16));
  return out;
}

}  // namespace deixis::testing
