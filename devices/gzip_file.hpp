// Reading capture files, gunzipping them when they are gzip-compressed. The
// inflater streams: it works in 64 KiB pieces with constant memory and stops
// the moment the output passes its limit, so a gzip bomb costs a bounded
// amount of time and nothing more (devices/README.md, "Limits").
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bytes.hpp"

namespace deixis::devices {

/// A capture file on disk, compressed or not, read whole (1 GiB).
inline constexpr std::size_t kMaxCaptureFileBytes = std::size_t{1} << 30;
/// Decompressed bytes streamed through a parser that keeps only what it decodes (pcap), 4 GiB.
inline constexpr std::size_t kMaxStreamedBytes = std::size_t{4} << 30;
/// Decompressed bytes held in memory whole (raw recordings, libsurvive logs), 256 MiB.
inline constexpr std::size_t kMaxHeldBytes = std::size_t{256} << 20;

/// Result of gunzipping: the decoded bytes plus what was found after them.
struct GunzipResult {
  std::vector<std::uint8_t> data;  ///< owned decompressed bytes (empty when streamed)
  std::size_t members = 0;         ///< gzip members decoded (concatenated members are joined)
  std::size_t trailing_bytes = 0;  ///< non-gzip bytes after the last member (ignored)
  std::size_t out_bytes = 0;       ///< decompressed bytes produced
  bool stopped = false;            ///< the sink asked to stop before the end (not an error)
  std::string error;               ///< empty on success
};

/// Gunzips `in`, handing the output to `sink` in pieces of at most 64 KiB;
/// `sink` returns false to stop early. Concatenated members are joined; bytes
/// after the last member that do not start another member are counted in
/// `trailing_bytes` and ignored (some capture tools append padding). A
/// truncated or corrupt member is an error naming the compressed byte offset;
/// so is output beyond `max_out`, found as soon as it is passed.
GunzipResult gunzip_stream(ByteView in, std::size_t max_out, const std::function<bool(ByteView)>& sink);

/// Gunzips `in` into memory, capped at `max_out` (the buffer never grows past it).
GunzipResult gunzip(ByteView in, std::size_t max_out = kMaxHeldBytes);

/// True when `in` starts with the gzip magic 1f 8b.
inline bool is_gzip(ByteView in) { return in.size >= 2 && in[0] == 0x1f && in[1] == 0x8b; }

/// Reads a regular file of at most kMaxCaptureFileBytes (io/file_io.hpp); on
/// failure returns false and sets `error` (naming the path: a directory is
/// "is a directory").
bool read_file(const std::string& path, std::vector<std::uint8_t>& out, std::string& error);

/// Reads a file and gunzips it if it is gzip-compressed, holding at most `max_out` bytes.
GunzipResult read_maybe_gzip(const std::string& path, std::size_t max_out = kMaxHeldBytes);

/// Streams a file's content (gunzipped if it is gzip-compressed) to `sink`,
/// at most `max_out` bytes; errors name the path.
GunzipResult stream_maybe_gzip(const std::string& path, std::size_t max_out, const std::function<bool(ByteView)>& sink);

/// The first `n` bytes of a file's content (fewer if it is shorter), for telling formats apart.
GunzipResult read_head_maybe_gzip(const std::string& path, std::size_t n);

}  // namespace deixis::devices
