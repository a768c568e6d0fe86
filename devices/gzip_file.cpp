#include "gzip_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <zlib.h>

namespace deixis::devices {

GunzipResult gunzip(ByteView in, std::size_t max_out) {
  GunzipResult r;
  std::size_t offset = 0;
  std::vector<std::uint8_t> buf(1 << 16);
  while (offset < in.size) {
    if (!is_gzip(in.sub(offset, in.size - offset))) {
      if (r.members == 0) {
        r.error = "not a gzip stream (byte 0 is not 1f 8b)";
        return r;
      }
      r.trailing_bytes = in.size - offset;
      break;
    }
    z_stream zs{};
    if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) {
      r.error = "zlib initialisation failed";
      return r;
    }
    zs.next_in = const_cast<Bytef*>(in.data + offset);
    zs.avail_in = static_cast<uInt>(std::min<std::size_t>(in.size - offset, 1u << 30));
    int rc = Z_OK;
    while (rc == Z_OK) {
      zs.next_out = buf.data();
      zs.avail_out = static_cast<uInt>(buf.size());
      rc = inflate(&zs, Z_NO_FLUSH);
      if (rc != Z_OK && rc != Z_STREAM_END) break;
      const std::size_t produced = buf.size() - zs.avail_out;
      if (r.data.size() + produced > max_out) {
        inflateEnd(&zs);
        r.error = "gzip stream inflates to more than " + std::to_string(max_out) + " bytes";
        return r;
      }
      r.data.insert(r.data.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(produced));
      if (rc == Z_OK && zs.avail_in == 0 && produced == 0) {
        rc = Z_BUF_ERROR;
        break;
      }
    }
    const std::size_t consumed = zs.total_in;
    inflateEnd(&zs);
    if (rc != Z_STREAM_END) {
      r.error = std::string("gzip member ") + std::to_string(r.members + 1) +
                (rc == Z_BUF_ERROR ? " is truncated" : " is corrupt") + " (at compressed byte " +
                std::to_string(offset + consumed) + " of " + std::to_string(in.size) + ")";
      return r;
    }
    ++r.members;
    offset += consumed;
  }
  return r;
}

bool read_file(const std::string& path, std::vector<std::uint8_t>& out, std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    error = "cannot open '" + path + "': " + std::strerror(errno);
    return false;
  }
  out.clear();
  std::uint8_t chunk[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof(chunk), f)) > 0) out.insert(out.end(), chunk, chunk + n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) {
    error = "read error on '" + path + "'";
    return false;
  }
  return true;
}

GunzipResult read_maybe_gzip(const std::string& path) {
  GunzipResult r;
  std::vector<std::uint8_t> raw;
  if (!read_file(path, raw, r.error)) return r;
  const ByteView view{raw.data(), raw.size()};
  if (!is_gzip(view)) {
    r.data = std::move(raw);
    return r;
  }
  r = gunzip(view);
  if (!r.error.empty()) r.error = "'" + path + "': " + r.error;
  return r;
}

}  // namespace deixis::devices
