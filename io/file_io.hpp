#pragma once
// File IO for the whole library, in one place: a capped whole-file reader
// that refuses what is not a regular file (a directory, a FIFO with no
// writer), and a writer that never leaves a half-written or lost file: data
// goes to a temporary file created exclusively beside the target (O_EXCL,
// no symlink followed), which is renamed over the target only once complete;
// a failure removes the temporary and leaves any earlier file untouched.
// POSIX (Linux, macOS, Android).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "status.hpp"

namespace deixis {

/// What the file system calls one file: equal ids are the same file,
/// whatever the names (hard links, "./a" and "a", symlinks).
struct FileId {
  dev_t device = 0;
  ino_t inode = 0;
  bool exists = false;
  bool operator==(const FileId& o) const noexcept { return exists && o.exists && device == o.device && inode == o.inode; }
};

inline FileId file_id(const std::string& path) noexcept {
  struct stat st {};
  FileId id;
  if (::stat(path.c_str(), &st) == 0) {
    id.device = st.st_dev;
    id.inode = st.st_ino;
    id.exists = true;
  }
  return id;
}

inline std::string errno_text(int e) { return std::strerror(e); }

/// Reads a regular file of at most `max_bytes` into `out`.
inline Status read_file(const std::string& path, std::vector<unsigned char>& out,
                        std::size_t max_bytes = std::size_t(64) << 20) {
  // O_NONBLOCK: opening a FIFO with no writer must not hang; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Status::error(path + ": cannot open for reading: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::error(path + (S_ISDIR(st.st_mode) ? ": is a directory, not a file" : ": is not a regular file"));
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    ::close(fd);
    return Status::error(path + ": larger than the limit of " + std::to_string(max_bytes) + " bytes");
  }
  out.clear();
  out.reserve(static_cast<std::size_t>(st.st_size));
  unsigned char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return Status::error(path + ": read error: " + errno_text(e));
    }
    if (out.size() + static_cast<std::size_t>(n) > max_bytes) {
      ::close(fd);
      return Status::error(path + ": larger than the limit of " + std::to_string(max_bytes) + " bytes");
    }
    out.insert(out.end(), buf, buf + n);
  }
  ::close(fd);
  return Status::ok();
}

inline Status read_file(const std::string& path, std::string& out, std::size_t max_bytes = std::size_t(64) << 20) {
  std::vector<unsigned char> bytes;
  Status s = read_file(path, bytes, max_bytes);
  if (s) out.assign(bytes.begin(), bytes.end());
  return s;
}

/// A file being written: open() creates `path.XXXXXX.partial` exclusively in
/// the target's folder; write() appends (buffered); commit() flushes, closes
/// and renames it over `path`. Destroyed uncommitted, it removes the
/// temporary and leaves `path` as it was. Not copyable; one owner.
class AtomicFileWriter {
 public:
  AtomicFileWriter() = default;
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter() { abandon(); }

  Status open(const std::string& path) {
    abandon();
    path_ = path;
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode))
      return Status::error(path + ": exists and is not a regular file; not replaced");
    // Exclusive create of a fresh name: a planted file or symlink at that name is never followed.
    for (int attempt = 0; attempt < 100; ++attempt) {
      char suffix[40];
      std::snprintf(suffix, sizeof suffix, ".%ld-%d.partial", static_cast<long>(::getpid()), counter()++);
      tmp_ = path + suffix;
      fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      if (fd_ >= 0) break;
      if (errno != EEXIST) {
        const int e = errno;
        tmp_.clear();
        return Status::error(path + ": cannot create a temporary file beside it: " + errno_text(e));
      }
    }
    if (fd_ < 0) return Status::error(path + ": cannot find a free temporary name beside it");
    buffer_.clear();
    failed_ = false;
    return Status::ok();
  }

  bool is_open() const noexcept { return fd_ >= 0; }

  void write(const void* data, std::size_t size) {
    if (fd_ < 0 || failed_) return;
    const char* p = static_cast<const char*>(data);
    buffer_.insert(buffer_.end(), p, p + size);
    if (buffer_.size() >= kFlushBytes) flush();
  }
  void write(const std::string& s) { write(s.data(), s.size()); }

  /// Completes the file. On failure the target is unchanged.
  Status commit() {
    if (fd_ < 0) return Status::error(path_ + ": not open for writing");
    flush();
    if (!failed_ && ::fsync(fd_) != 0 && errno != EINVAL) record_error(errno);
    if (::close(fd_) != 0 && !failed_) record_error(errno);
    fd_ = -1;
    if (failed_) {
      ::unlink(tmp_.c_str());
      tmp_.clear();
      return Status::error(path_ + ": write failed: " + error_);
    }
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
      const int e = errno;
      ::unlink(tmp_.c_str());
      tmp_.clear();
      return Status::error(path_ + ": cannot rename the finished file into place: " + errno_text(e));
    }
    tmp_.clear();
    return Status::ok();
  }

  /// Drops the temporary file, if any; the target is untouched.
  void abandon() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    tmp_.clear();
  }

 private:
  static constexpr std::size_t kFlushBytes = 1 << 16;
  static int& counter() {
    static int n = 0;
    return n;
  }
  void record_error(int e) {
    failed_ = true;
    error_ = errno_text(e);
  }
  void flush() {
    std::size_t done = 0;
    while (!failed_ && done < buffer_.size()) {
      const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        record_error(errno);
      } else {
        done += static_cast<std::size_t>(n);
      }
    }
    buffer_.clear();
  }

  std::string path_, tmp_, error_;
  int fd_ = -1;
  bool failed_ = false;
  std::vector<char> buffer_;
};

/// Writes `size` bytes to `path` through an AtomicFileWriter.
inline Status write_file_atomically(const std::string& path, const void* data, std::size_t size) {
  AtomicFileWriter w;
  Status s = w.open(path);
  if (!s) return s;
  w.write(data, size);
  return w.commit();
}
inline Status write_file_atomically(const std::string& path, const std::string& text) {
  return write_file_atomically(path, text.data(), text.size());
}

}  // namespace deixis
