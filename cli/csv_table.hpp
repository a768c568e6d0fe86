#pragma once
// A streaming reader for the CLI's numeric CSV files: a header row, then one
// row at a time, plain commas, no quoting (session files are numbers only).
// Memory is fixed at open() (one chunk, one line, the cells' offsets), so it
// does not grow with the file. Errors are Status messages naming file and
// line; outside bytes in messages are escaped (io/printable_text.hpp).
//
// Limits: a line of at most kMaxLineBytes, at most kMaxColumns cells, no
// limit on the number of rows. Input is a regular file, or standard input
// for "-" (a pipe or a redirected file). A directory, a FIFO, a device or a
// socket given by name is refused at once (never read, never waited on);
// a UTF-8 byte-order mark is refused, as in every deixis text format.
#include <cerrno>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../io/file_io.hpp"
#include "../io/printable_text.hpp"
#include "../io/status.hpp"

namespace deixis::cli {

/// Outside text made printable for a message (io/printable_text.hpp):
/// bytes outside printable ASCII become \xNN, cut at `max_chars` with "...".
inline std::string printable_text(std::string_view s, std::size_t max_chars = 40) {
  return printable(std::string(s.substr(0, max_chars + 1)), max_chars);
}

class CsvReader {
 public:
  static constexpr std::size_t kMaxLineBytes = std::size_t(64) << 10;
  static constexpr std::size_t kMaxColumns = 1024;

  CsvReader() = default;
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;
  ~CsvReader() { close(); }

  /// Opens `path` ("-": standard input). `copy`, if given, receives every
  /// byte read, up to `copy_limit` bytes (beyond it, reading fails).
  Status open(const std::string& path, std::string* copy = nullptr, std::size_t copy_limit = 0) {
    close();
    path_ = path;
    copy_ = copy;
    copy_limit_ = copy_limit;
    if (path == "-") {
      fd_ = 0;
      owns_fd_ = false;
    } else {
      // O_NONBLOCK: opening a FIFO with no writer returns at once; it is refused just below.
      fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd_ < 0) return Status::error(path + ": cannot open for reading: " + errno_text(errno));
      owns_fd_ = true;
      struct stat st {};
      if (::fstat(fd_, &st) != 0) return fail_open(path + ": cannot read its status: " + errno_text(errno));
      if (S_ISDIR(st.st_mode)) return fail_open(path + ": is a directory, not a file");
      if (!S_ISREG(st.st_mode))
        return fail_open(path + ": is not a regular file (a FIFO, device or socket); to read a stream, give - and "
                                "redirect it to standard input");
      const int flags = ::fcntl(fd_, F_GETFL);
      if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
    }
    chunk_.assign(kChunkBytes, '\0');
    begin_ = end_ = 0;
    line_.clear();
    line_.reserve(kMaxLineBytes);
    cells_.clear();
    cells_.reserve(kMaxColumns);
    line_number_ = 0;
    eof_ = false;
    status_ = Status::ok();
    return Status::ok();
  }

  /// Reads the next line that is not blank and splits it into cells.
  /// False at the end of the file, or on an error (then status() says it).
  bool next_row() {
    if (!status_) return false;
    for (;;) {
      if (!read_line()) return false;
      ++line_number_;
      if (line_number_ == 1 && line_.size() >= 3 && static_cast<unsigned char>(line_[0]) == 0xEF &&
          static_cast<unsigned char>(line_[1]) == 0xBB && static_cast<unsigned char>(line_[2]) == 0xBF) {
        status_ = Status::error(path_ + ":1: starts with a UTF-8 byte-order mark (bytes EF BB BF); save the file "
                                        "without one (plain UTF-8)");
        return false;
      }
      if (split()) return true;
      if (!status_) return false;
    }
  }

  std::size_t cell_count() const noexcept { return cells_.size(); }
  std::string_view cell(std::size_t k) const noexcept {
    return std::string_view(line_.data() + cells_[k].begin, cells_[k].end - cells_[k].begin);
  }
  int line_number() const noexcept { return line_number_; }  ///< 1-based, of the row last returned
  const Status& status() const noexcept { return status_; }
  const std::string& path() const noexcept { return path_; }
  /// The file read (for standard input: what it is redirected from, if a file).
  FileId identity() const noexcept {
    FileId id;
    struct stat st {};
    if (fd_ >= 0 && ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode)) {
      id.device = st.st_dev;
      id.inode = st.st_ino;
      id.exists = true;
    }
    return id;
  }

  void close() noexcept {
    if (owns_fd_ && fd_ >= 0) ::close(fd_);
    fd_ = -1;
    owns_fd_ = false;
  }

 private:
  static constexpr std::size_t kChunkBytes = std::size_t(64) << 10;
  struct Span {
    std::size_t begin, end;
  };

  Status fail_open(std::string message) {
    close();
    return Status::error(std::move(message));
  }

  // Fills line_ with the next line (without '\n'); false at end of file or error.
  bool read_line() {
    line_.clear();
    bool any = false;
    for (;;) {
      if (begin_ == end_) {
        if (eof_ || !refill()) {
          if (!status_) return false;
          return any;  // a last line without '\n' still counts
        }
      }
      const char* start = chunk_.data() + begin_;
      const void* nl = std::memchr(start, '\n', end_ - begin_);
      const std::size_t take = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : end_ - begin_;
      if (line_.size() + take > kMaxLineBytes) {
        status_ = Status::error(path_ + ":" + std::to_string(line_number_ + 1) + ": line longer than " +
                                std::to_string(kMaxLineBytes) + " bytes");
        return false;
      }
      line_.append(start, take);
      any = true;
      begin_ += take;
      if (nl) {
        ++begin_;
        return true;
      }
    }
  }

  bool refill() {
    for (;;) {
      const ssize_t n = ::read(fd_, chunk_.data(), chunk_.size());
      if (n > 0) {
        if (copy_) {
          if (copy_->size() + static_cast<std::size_t>(n) > copy_limit_) {
            status_ = Status::error(path_ + ": larger than " + std::to_string(copy_limit_) +
                                    " bytes, the most that can be kept for the report");
            return false;
          }
          copy_->append(chunk_.data(), static_cast<std::size_t>(n));
        }
        begin_ = 0;
        end_ = static_cast<std::size_t>(n);
        return true;
      }
      if (n == 0) {
        eof_ = true;
        return false;
      }
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {  // standard input left non-blocking by the caller
        pollfd p{fd_, POLLIN, 0};
        ::poll(&p, 1, -1);
        continue;
      }
      status_ = Status::error(path_ + ": read error: " + errno_text(errno));
      return false;
    }
  }

  // Splits line_ at commas, trimming blanks and a CR; false for a blank line.
  bool split() {
    cells_.clear();
    const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
    std::size_t b = 0, e = line_.size();
    while (b < e && blank(line_[b])) ++b;
    if (b == e) return false;
    std::size_t start = 0;
    for (;;) {
      std::size_t comma = line_.find(',', start);
      const std::size_t stop = comma == std::string::npos ? line_.size() : comma;
      if (cells_.size() == kMaxColumns) {
        status_ = Status::error(path_ + ":" + std::to_string(line_number_) + ": more than " +
                                std::to_string(kMaxColumns) + " cells");
        return false;
      }
      std::size_t cb = start, ce = stop;
      while (cb < ce && blank(line_[cb])) ++cb;
      while (ce > cb && blank(line_[ce - 1])) --ce;
      cells_.push_back(Span{cb, ce});
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return true;
  }

  std::string path_;
  int fd_ = -1;
  bool owns_fd_ = false;
  bool eof_ = false;
  std::string* copy_ = nullptr;
  std::size_t copy_limit_ = 0;
  std::vector<char> chunk_;
  std::size_t begin_ = 0, end_ = 0;
  std::string line_;
  std::vector<Span> cells_;
  int line_number_ = 0;
  Status status_;
};

}  // namespace deixis::cli
