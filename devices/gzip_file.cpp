#include "gzip_file.hpp"

#include <algorithm>

#include <zlib.h>

#include "../io/file_io.hpp"

namespace deixis::devices {

GunzipResult gunzip_stream(ByteView in, std::size_t max_out, const std::function<bool(ByteView)>& sink) {
  GunzipResult r;
  std::size_t offset = 0;
  std::uint8_t buf[1 << 16];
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
    std::size_t consumed = 0;  // of this member, across the 1 GiB pieces zlib's uInt takes
    int rc = Z_OK;
    while (rc == Z_OK) {
      if (zs.avail_in == 0) {
        const std::size_t left = in.size - offset - consumed;
        zs.next_in = const_cast<Bytef*>(in.data + offset + consumed);
        zs.avail_in = static_cast<uInt>(std::min<std::size_t>(left, 1u << 30));
      }
      const uInt avail_before = zs.avail_in;
      zs.next_out = buf;
      zs.avail_out = static_cast<uInt>(sizeof buf);
      rc = inflate(&zs, Z_NO_FLUSH);
      consumed += avail_before - zs.avail_in;
      if (rc != Z_OK && rc != Z_STREAM_END) break;
      const std::size_t produced = sizeof buf - zs.avail_out;
      if (produced > max_out - r.out_bytes) {
        inflateEnd(&zs);
        r.error = "gzip stream inflates to more than " + std::to_string(max_out) + " bytes (the limit; stopped at compressed byte " +
                  std::to_string(offset + consumed) + " of " + std::to_string(in.size) + ")";
        return r;
      }
      r.out_bytes += produced;
      if (produced > 0 && !sink(ByteView{buf, produced})) {
        inflateEnd(&zs);
        r.stopped = true;
        return r;
      }
      if (rc == Z_OK && zs.avail_in == 0 && offset + consumed >= in.size && produced == 0) {
        rc = Z_BUF_ERROR;
        break;
      }
    }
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

GunzipResult gunzip(ByteView in, std::size_t max_out) {
  std::vector<std::uint8_t> data;
  GunzipResult r = gunzip_stream(in, max_out, [&](ByteView piece) {
    // Grow by doubling, but never past the limit: the cap is also the memory bound.
    if (data.size() + piece.size > data.capacity())
      data.reserve(std::min(max_out, std::max(data.size() + piece.size, 2 * data.capacity())));
    data.insert(data.end(), piece.data, piece.data + piece.size);
    return true;
  });
  if (r.error.empty()) r.data = std::move(data);
  return r;
}

bool read_file(const std::string& path, std::vector<std::uint8_t>& out, std::string& error) {
  std::vector<unsigned char> bytes;
  const Status s = deixis::read_file(path, bytes, kMaxCaptureFileBytes);
  if (!s) {
    error = s.message();
    return false;
  }
  out.assign(bytes.begin(), bytes.end());
  return true;
}

GunzipResult read_maybe_gzip(const std::string& path, std::size_t max_out) {
  GunzipResult r;
  std::vector<std::uint8_t> raw;
  if (!read_file(path, raw, r.error)) return r;
  const ByteView view{raw.data(), raw.size()};
  if (!is_gzip(view)) {
    if (raw.size() > max_out) {
      r.error = path + ": larger than the limit of " + std::to_string(max_out) + " bytes";
      return r;
    }
    r.out_bytes = raw.size();
    r.data = std::move(raw);
    return r;
  }
  r = gunzip(view, max_out);
  if (!r.error.empty()) r.error = path + ": " + r.error;
  return r;
}

GunzipResult stream_maybe_gzip(const std::string& path, std::size_t max_out, const std::function<bool(ByteView)>& sink) {
  GunzipResult r;
  std::vector<std::uint8_t> raw;
  if (!read_file(path, raw, r.error)) return r;
  const ByteView view{raw.data(), raw.size()};
  if (!is_gzip(view)) {
    r.out_bytes = raw.size();
    // Uncompressed: the same 64 KiB pieces, so that parsers see one behaviour.
    for (std::size_t o = 0; o < raw.size(); o += 1 << 16) {
      if (!sink(view.sub(o, std::min<std::size_t>(1 << 16, raw.size() - o)))) {
        r.stopped = true;
        break;
      }
    }
    return r;
  }
  r = gunzip_stream(view, max_out, sink);
  if (!r.error.empty()) r.error = path + ": " + r.error;
  return r;
}

GunzipResult read_head_maybe_gzip(const std::string& path, std::size_t n) {
  std::vector<std::uint8_t> head;
  GunzipResult r = stream_maybe_gzip(path, kMaxStreamedBytes, [&](ByteView piece) {
    head.insert(head.end(), piece.data, piece.data + std::min(piece.size, n - head.size()));
    return head.size() < n;
  });
  r.data = std::move(head);
  return r;
}

}  // namespace deixis::devices
