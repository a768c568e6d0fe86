// Reading whole files, gunzipping them when they are gzip-compressed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bytes.hpp"

namespace deixis::devices {

/// Result of gunzipping: the decoded bytes plus what was found after them.
struct GunzipResult {
  std::vector<std::uint8_t> data;  ///< owned decompressed bytes
  std::size_t members = 0;         ///< gzip members decoded (concatenated members are joined)
  std::size_t trailing_bytes = 0;  ///< non-gzip bytes after the last member (ignored)
  std::string error;               ///< empty on success
};

/// Gunzips `in`. Concatenated members are joined; bytes after the last member
/// that do not start another member are counted in `trailing_bytes` and
/// ignored (some capture tools append padding). A truncated or corrupt
/// member is an error naming the byte offset. Output is capped at `max_out`.
GunzipResult gunzip(ByteView in, std::size_t max_out = std::size_t{1} << 31);

/// True when `in` starts with the gzip magic 1f 8b.
inline bool is_gzip(ByteView in) { return in.size >= 2 && in[0] == 0x1f && in[1] == 0x8b; }

/// Reads a file into memory; on failure returns false and sets `error` (naming the path).
bool read_file(const std::string& path, std::vector<std::uint8_t>& out, std::string& error);

/// Reads a file and gunzips it if it is gzip-compressed.
GunzipResult read_maybe_gzip(const std::string& path);

}  // namespace deixis::devices
