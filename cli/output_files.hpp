#pragma once
// The CLI's outputs, all or nothing. Every output file is written to a
// temporary created exclusively beside its target (O_CREAT|O_EXCL|
// O_NOFOLLOW, as io/file_io.hpp's AtomicFileWriter: a planted file or
// symlink at that name is never followed or reused), streamed through a
// fixed buffer, and only once the whole run has succeeded are all of them
// finished (flushed, fsync'ed, closed) and then renamed into place: a failed
// run leaves every earlier file as it was. Beyond AtomicFileWriter it can
// patch bytes already written (the BVH's frame count) and separates
// finishing from renaming, so that no output is renamed before all are
// known to be complete. Standard output ("-") is written as the rows come.
// An interrupted run removes its temporaries (remove_temporaries_on_signals).
//
// check_outputs() refuses, before anything is read or written, an output
// that is an input or another output (device and inode; for a file not yet
// there, its resolved folder and name), and one that is a directory or a
// special file.
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../io/file_io.hpp"
#include "../io/status.hpp"

namespace deixis::cli {

namespace detail {
// The temporaries now open, for the signal handler: fixed storage, so that
// the handler only reads memory and calls unlink (async-signal-safe).
inline constexpr int kMaxTemporaries = 8;
struct TemporaryNames {
  char path[kMaxTemporaries][4096];
  volatile sig_atomic_t used[kMaxTemporaries];
};
inline TemporaryNames& temporary_names() {
  static TemporaryNames names{};
  return names;
}
inline int remember_temporary(const std::string& path) noexcept {
  TemporaryNames& t = temporary_names();
  if (path.size() >= sizeof t.path[0]) return -1;
  for (int k = 0; k < kMaxTemporaries; ++k)
    if (!t.used[k]) {
      std::memcpy(t.path[k], path.c_str(), path.size() + 1);
      t.used[k] = 1;
      return k;
    }
  return -1;
}
inline void forget_temporary(int slot) noexcept {
  if (slot >= 0) temporary_names().used[slot] = 0;
}
inline void remove_temporaries_and_die(int sig) {
  TemporaryNames& t = temporary_names();
  for (int k = 0; k < kMaxTemporaries; ++k)
    if (t.used[k]) ::unlink(t.path[k]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}
}  // namespace detail

/// Makes an interrupted run (SIGINT, SIGTERM, SIGHUP) remove its
/// temporaries before it dies, and a closed standard output (SIGPIPE) a
/// write error (exit 2, temporaries removed) rather than a silent death.
inline void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, detail::remove_temporaries_and_die);
  ::signal(SIGPIPE, SIG_IGN);
}

class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile() { abandon(); }

  /// Opens the temporary beside `path`, or standard output for "-".
  /// `copy`, if given, also receives every byte written.
  Status open(const std::string& path, std::string* copy = nullptr) {
    abandon();
    path_ = path;
    copy_ = copy;
    buffer_.clear();
    buffer_.reserve(kBufferBytes);
    error_.clear();
    bytes_ = 0;
    if (path == "-") {
      fd_ = 1;
      return Status::ok();
    }
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode))
      return Status::error(path + ": exists and is not a regular file; not replaced");
    static int counter = 0;
    for (int attempt = 0; attempt < 100; ++attempt) {
      char suffix[48];
      std::snprintf(suffix, sizeof suffix, ".%ld-%d.partial", static_cast<long>(::getpid()), counter++);
      tmp_ = path + suffix;
      fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      if (fd_ >= 0) {
        slot_ = detail::remember_temporary(tmp_);
        return Status::ok();
      }
      if (errno != EEXIST) {
        const int e = errno;
        tmp_.clear();
        return Status::error(path + ": cannot create a temporary file beside it: " + errno_text(e));
      }
    }
    tmp_.clear();
    return Status::error(path + ": cannot find a free temporary name beside it");
  }

  bool is_stdout() const noexcept { return path_ == "-"; }
  bool failed() const noexcept { return !error_.empty(); }  ///< a write failed (finish() says why)
  const std::string& path() const noexcept { return path_; }
  std::uint64_t bytes() const noexcept { return bytes_; }  ///< written so far

  /// Appends (buffered). A failure is kept and reported by finish().
  void write(const char* data, std::size_t size) {
    if (fd_ < 0 || !error_.empty()) return;
    if (copy_) copy_->append(data, size);
    bytes_ += size;
    if (buffer_.size() + size > kBufferBytes) flush();
    if (size >= kBufferBytes) {
      write_all(data, size);
      return;
    }
    buffer_.append(data, size);
  }
  void write(const std::string& s) { write(s.data(), s.size()); }

  /// Overwrites `size` bytes at `offset` (already written; files only).
  void patch(std::uint64_t offset, const char* data, std::size_t size) {
    if (fd_ < 0 || !error_.empty() || is_stdout()) return;
    flush();
    std::size_t done = 0;
    while (error_.empty() && done < size) {
      const ssize_t n = ::pwrite(fd_, data + done, size - done, static_cast<off_t>(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = errno_text(n < 0 ? errno : EIO);
        break;
      }
      done += static_cast<std::size_t>(n);
    }
    if (copy_ && offset + size <= copy_->size()) copy_->replace(offset, size, data, size);
  }

  /// Everything written reaches the disk (standard output: is flushed).
  /// The target is not touched yet.
  Status finish() {
    if (fd_ < 0) return Status::error(path_ + ": not open for writing");
    flush();
    if (is_stdout()) {
      if (!error_.empty()) return Status::error("cannot write to standard output: " + error_);
      return Status::ok();
    }
    if (error_.empty() && ::fsync(fd_) != 0 && errno != EINVAL) error_ = errno_text(errno);
    if (::close(fd_) != 0 && error_.empty()) error_ = errno_text(errno);
    fd_ = -1;
    if (!error_.empty()) return Status::error(path_ + ": cannot write: " + error_);
    finished_ = true;
    return Status::ok();
  }

  /// Renames the finished temporary over the target.
  Status publish() {
    if (is_stdout()) return Status::ok();
    if (!finished_) return Status::error(path_ + ": not finished");
    if (::rename(tmp_.c_str(), path_.c_str()) != 0)
      return Status::error(path_ + ": cannot rename the finished file into place: " + errno_text(errno));
    detail::forget_temporary(slot_);
    slot_ = -1;
    tmp_.clear();
    finished_ = false;
    return Status::ok();
  }

  /// Drops the temporary, if any; the target is untouched.
  void abandon() noexcept {
    if (fd_ > 1) ::close(fd_);
    fd_ = -1;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    detail::forget_temporary(slot_);
    slot_ = -1;
    tmp_.clear();
    finished_ = false;
  }

 private:
  static constexpr std::size_t kBufferBytes = std::size_t(256) << 10;
  void flush() {
    if (!buffer_.empty()) write_all(buffer_.data(), buffer_.size());
    buffer_.clear();
  }
  void write_all(const char* p, std::size_t size) {
    std::size_t done = 0;
    while (error_.empty() && done < size) {
      const ssize_t n = ::write(fd_, p + done, size - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = errno_text(n < 0 ? errno : EIO);
        break;
      }
      done += static_cast<std::size_t>(n);
    }
  }

  std::string path_, tmp_, error_;
  std::string* copy_ = nullptr;
  std::string buffer_;
  std::uint64_t bytes_ = 0;
  int fd_ = -1;
  int slot_ = -1;  ///< in detail::temporary_names()
  bool finished_ = false;
};

/// A file the command reads or writes, for check_outputs: `what` names it
/// in messages ("the session", "--bvh").
struct NamedPath {
  std::string what;
  std::string path;  ///< "-": standard input (inputs) / output (outputs)
};

namespace detail {

// Where a not-yet-existing output will appear: its folder's id and its name.
struct EntryId {
  FileId folder;
  std::string name;
  bool operator==(const EntryId& o) const { return folder == o.folder && name == o.name; }
};

inline FileId fd_id(int fd) {
  FileId id;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    id.device = st.st_dev;
    id.inode = st.st_ino;
    id.exists = true;
  }
  return id;
}

inline Status entry_id(const NamedPath& out, EntryId& id) {
  const std::string& p = out.path;
  if (p.empty() || p.back() == '/') return Status::error(out.what + " '" + p + "': names a folder, not a file");
  const std::size_t slash = p.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : slash == 0 ? "/" : p.substr(0, slash);
  id.name = slash == std::string::npos ? p : p.substr(slash + 1);
  if (id.name == "." || id.name == "..") return Status::error(out.what + " '" + p + "': names a folder, not a file");
  struct stat st {};
  if (::stat(folder.c_str(), &st) != 0)
    return Status::error(out.what + " " + p + ": its folder " + folder + " cannot be used: " + errno_text(errno));
  if (!S_ISDIR(st.st_mode)) return Status::error(out.what + " " + p + ": " + folder + " is not a folder");
  id.folder.device = st.st_dev;
  id.folder.inode = st.st_ino;
  id.folder.exists = true;
  return Status::ok();
}

}  // namespace detail

/// Refuses outputs that would destroy an input or another output, or that
/// are directories or special files. Inputs that do not exist are skipped
/// (their readers report them).
inline Status check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  std::vector<FileId> input_ids;
  for (const NamedPath& in : inputs) input_ids.push_back(in.path == "-" ? detail::fd_id(0) : file_id(in.path));
  std::vector<FileId> output_ids;
  std::vector<detail::EntryId> entries;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const NamedPath& out = outputs[k];
    FileId id;
    detail::EntryId entry;
    if (out.path == "-") {
      id = detail::fd_id(1);  // a redirection to a file: that file
    } else {
      if (Status s = detail::entry_id(out, entry); !s) return s;
      struct stat st {};
      if (::lstat(out.path.c_str(), &st) == 0) {
        // A symlink is judged by what it points to (a dangling one is replaced like a missing file).
        struct stat target {};
        const bool dangling = S_ISLNK(st.st_mode) && ::stat(out.path.c_str(), &target) != 0;
        if (S_ISLNK(st.st_mode) && !dangling) st = target;
        if (S_ISDIR(st.st_mode)) return Status::error(out.what + " " + out.path + ": is a directory, not a file");
        if (!dangling && !S_ISREG(st.st_mode))
          return Status::error(out.what + " " + out.path +
                               ": is a special file (a FIFO, device or socket), not replaced; to stream the CSV, "
                               "give --out - and redirect standard output");
      }
      id = file_id(out.path);
    }
    for (std::size_t i = 0; i < inputs.size(); ++i)
      if (id == input_ids[i])
        return Status::error(out.what + " " + (out.path == "-" ? std::string("(standard output)") : out.path) +
                             " is the same file as " + inputs[i].what + " " + inputs[i].path +
                             "; an output never replaces an input");
    for (std::size_t j = 0; j < k; ++j) {
      const bool same_entry = out.path != "-" && outputs[j].path != "-" && entry == entries[j];
      if (same_entry || id == output_ids[j])
        return Status::error(out.what + " " + (out.path == "-" ? std::string("(standard output)") : out.path) +
                             " is the same file as " + outputs[j].what + " " +
                             (outputs[j].path == "-" ? std::string("(standard output)") : outputs[j].path) +
                             "; each output needs a file of its own");
    }
    output_ids.push_back(id);
    entries.push_back(entry);
  }
  return Status::ok();
}

}  // namespace deixis::cli
