#pragma once
// The one error convention of the library: an operation that can fail on
// outside data or settings returns a Status (or a Result<T>): ok, or a
// message in printable text naming the file or field, the place and the
// problem. No exceptions cross a deixis header. Per-frame calls, which must
// not allocate, return small enums of their own instead (StepStatus).
#include <string>
#include <utility>

namespace deixis {

class Status {
 public:
  Status() = default;  ///< ok
  static Status ok() { return Status(); }
  /// A failure; an empty message becomes "unknown error" so a failure is never silent.
  static Status error(std::string message) {
    Status s;
    s.failed_ = true;
    s.message_ = message.empty() ? std::string("unknown error") : std::move(message);
    return s;
  }

  bool is_ok() const noexcept { return !failed_; }
  explicit operator bool() const noexcept { return !failed_; }
  /// Empty when ok.
  const std::string& message() const noexcept { return message_; }

  /// The same failure with `context` in front ("file.csv: " + message).
  Status prefixed(const std::string& context) const {
    return failed_ ? error(context + message_) : *this;
  }

 private:
  bool failed_ = false;
  std::string message_;
};

/// A value or the Status saying why there is none. `value` is
/// default-constructed on failure.
template <typename T>
struct Result {
  T value{};
  Status status;

  explicit operator bool() const noexcept { return status.is_ok(); }
};

}  // namespace deixis
