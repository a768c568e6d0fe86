#pragma once
// Whole-file reads with a size cap, and writes that never leave a
// half-written file: data goes to a temporary name in the same folder and is
// renamed over the target only once complete.
#include <cstdio>
#include <string>
#include <vector>

namespace deixis {

/// Reads a file of at most `max_bytes`. On failure returns false and says why.
inline bool read_file_bytes(const std::string& path, std::vector<unsigned char>& out, std::string& error,
                            std::size_t max_bytes = 64u << 20) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    error = path + ": cannot open for reading";
    return false;
  }
  out.clear();
  unsigned char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    if (out.size() + n > max_bytes) {
      std::fclose(f);
      error = path + ": larger than " + std::to_string(max_bytes) + " bytes";
      return false;
    }
    out.insert(out.end(), buf, buf + n);
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) {
    error = path + ": read error";
    return false;
  }
  return true;
}

/// Writes `size` bytes to `path` through `path + ".partial"` and a rename.
inline bool write_file_atomically(const std::string& path, const void* data, std::size_t size, std::string& error) {
  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    error = tmp + ": cannot open for writing";
    return false;
  }
  const bool wrote = std::fwrite(data, 1, size, f) == size;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    std::remove(tmp.c_str());
    error = tmp + ": write failed";
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    error = path + ": cannot rename the finished file into place";
    return false;
  }
  return true;
}

}  // namespace deixis
