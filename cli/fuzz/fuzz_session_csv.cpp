// Any bytes as a session CSV, read through the CLI's SessionReader exactly as
// `deixis retarget` reads a file (the bytes sit in a memfd, opened by its
// /proc path): it must end in rows or an error, never crash; an error is
// printable text; every row it hands out keeps the documented limits; and
// any cell it takes as a number prints (shortest round trip) and reads back
// to the same double.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include <sys/mman.h>
#include <unistd.h>

#include "cli/session_csv.hpp"

namespace {

using namespace deixis::cli;

int session_fd() {
  static const int fd = ::memfd_create("session.csv", MFD_CLOEXEC);
  if (fd < 0) std::abort();
  return fd;
}

void check_message(const deixis::Status& s) {
  if (s.is_ok()) return;
  if (s.message().empty()) std::abort();  // an error always says why
  for (unsigned char c : s.message())
    if (c < 0x20 || c >= 0x7f) std::abort();  // outside bytes are escaped
}

void check_number_round_trip(const std::uint8_t* data, std::size_t size) {
  const std::string_view cell(reinterpret_cast<const char*>(data), size < kMaxNumberChars ? size : kMaxNumberChars);
  double v = 0;
  if (parse_decimal(cell, v) != NumberProblem::none) return;
  if (!std::isfinite(v)) std::abort();
  std::string text;
  append_cell(text, v);
  double again = 0;
  if (parse_decimal(std::string_view(text).substr(1), again) != NumberProblem::none) std::abort();
  if (std::memcmp(&v, &again, sizeof v) != 0) std::abort();
}

bool unit(const Eigen::Quaternionf& q) { return std::abs(q.norm() - 1.0f) < 1e-4f; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_number_round_trip(data, size);
  const int fd = session_fd();
  if (::ftruncate(fd, 0) != 0 || (size > 0 && ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))) std::abort();
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  for (const bool require_targets : {true, false}) {
    SessionReader reader;
    if (const deixis::Status s = reader.open(path, require_targets); !s) {
      check_message(s);
      continue;
    }
    SessionFrame f;
    double previous_time = -INFINITY;
    long previous_frame = 0, rows = 0;
    while (reader.next(f)) {
      if (!std::isfinite(f.time) || std::abs(f.time) > kMaxTimeMagnitude || !(f.time > previous_time)) std::abort();
      if (rows > 0 && (f.time - previous_time > kMaxTimeGap || f.frame <= previous_frame)) std::abort();
      if (!unit(f.user.head_rotation) || !unit(f.user.hand_rotation)) std::abort();
      if ((f.user.fingertip_position - f.user.hand_position).norm() > kMaxFingertipFromWrist + 1e-4) std::abort();
      if ((f.user.hand_position - f.user.head_position).norm() > kMaxWristFromHead + 1e-4) std::abort();
      if (!f.user.head_position.allFinite() || !f.user_target_world.allFinite()) std::abort();
      if (require_targets && !f.has_targets) std::abort();
      previous_time = f.time;
      previous_frame = f.frame;
      ++rows;
    }
    check_message(reader.status());
    if (reader.status() && rows == 0) std::abort();  // a session without rows is an error
  }
  return 0;
}
