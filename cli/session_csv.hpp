#pragma once
// The session CSV of `deixis retarget`: one row per tracked frame (30 fps)
// in the user's room, model convention (left-handed, y up, z forward,
// metres, quaternions x y z w). Columns are found by name in any order;
// unknown columns are ignored; a name given twice is refused.
//
// SessionReader reads it row by row in fixed memory (CsvReader), checking
// each row as it comes: numbers (csv_number.hpp), coordinates, times, frame
// numbers and the distances of a human body (the limits below, README.md
// "deixis retarget"). Every error names file, line, column number and name.
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../engine/retargeter.hpp"
#include "csv_number.hpp"
#include "csv_table.hpp"

namespace deixis::cli {

struct SessionFrame {
  long frame = 0;
  double time = 0.0;  ///< seconds on the session's clock (any origin, e.g. Unix time)
  TrackingSample_world user;
  Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();
  Eigen::Vector3f avatar_target_world = Eigen::Vector3f::Zero();
  bool has_targets = true;  ///< false: the session has no target columns (they are inferred from rooms)
};

/// A quaternion whose length is off by more than this is refused rather than
/// silently normalised: it is a wrong column or a broken exporter.
inline constexpr double kQuaternionNormTolerance = 0.01;
/// Coordinates beyond this (metres) are a unit slip (millimetres?) or garbage.
inline constexpr double kMaxCoordinate = 1e5;
/// Times beyond this (seconds; Unix time reaches it in 2286) are
/// milliseconds or nanoseconds since the epoch, or garbage.
inline constexpr double kMaxTimeMagnitude = 1e10;
/// A step between rows longer than this (seconds) is a different session,
/// or times in milliseconds.
inline constexpr double kMaxTimeGap = 10.0;
/// A fingertip farther than this from the wrist (metres) is no human hand
/// (about 0.2 m for an adult; the rest allows for tracker offsets).
inline constexpr double kMaxFingertipFromWrist = 0.5;
/// A wrist farther than this from the head (metres) is no human arm (about
/// 0.9 m for a 1.70 m adult at full reach, 1.3 m at the CLI's 2.5 m limit).
inline constexpr double kMaxWristFromHead = 2.0;
/// Frame numbers are whole and at most this large in magnitude.
inline constexpr double kMaxFrameNumber = 1e15;

class SessionReader {
 public:
  /// Opens the session and reads its header. With `require_targets` false,
  /// the six target columns may be absent together (has_targets() false).
  /// `copy`/`copy_limit`: as CsvReader::open (the HTML report keeps the text).
  Status open(const std::string& path, bool require_targets = true, std::string* copy = nullptr,
              std::size_t copy_limit = 0) {
    rows_ = 0;
    status_ = csv_.open(path, copy, copy_limit);
    if (!status_) return status_;
    if (!csv_.next_row()) {
      status_ = csv_.status() ? Status::error(path + ": empty file (no header row)") : csv_.status();
      return status_;
    }
    status_ = read_header(require_targets);
    return status_;
  }

  /// The next row in `f`; false at the end (status() ok, or "no data rows")
  /// or on an error (status() names it). No allocation unless it fails.
  bool next(SessionFrame& f) {
    if (!status_) return false;
    if (!csv_.next_row()) {
      status_ = csv_.status();
      if (status_ && rows_ == 0) status_ = Status::error(csv_.path() + ": no data rows");
      return false;
    }
    if (csv_.cell_count() != columns_) {
      return fail(std::to_string(csv_.line_number()) + ": " + std::to_string(csv_.cell_count()) +
                  " cells, the header has " + std::to_string(columns_));
    }
    double v[kRequired] = {};
    for (int k = 0; k < needed_; ++k) {
      const std::string_view cell = csv_.cell(static_cast<std::size_t>(col_[k]));
      const NumberProblem p = parse_decimal(cell, v[k]);
      if (p != NumberProblem::none) return fail_at(k, number_problem_text(p, printable_text(cell)));
      if (k > 0 && std::abs(v[k]) > kMaxCoordinate)
        return fail_at(k, "'" + printable_text(cell) + "' is out of range (more than 100 km: millimetres?)");
    }
    f.time = v[0];
    if (std::abs(f.time) > kMaxTimeMagnitude)
      return fail_at(0, "'" + printable_text(csv_.cell(col_[0])) +
                            "' is out of range: more than 1e10 s (times are seconds; milliseconds or nanoseconds?)");
    if (rows_ > 0) {
      if (!(f.time > previous_time_))
        return fail_at(0, std::string(printable_text(csv_.cell(col_[0]))) + " does not come after the previous row's time");
      if (f.time - previous_time_ > kMaxTimeGap)
        return fail_at(0, printable_text(csv_.cell(col_[0])) + " is " + seconds(f.time - previous_time_) +
                              " after the previous row's time; a gap over 10 s is refused (two sessions in one? "
                              "times in milliseconds?)");
    }
    if (frame_col_ >= 0) {
      const std::string_view cell = csv_.cell(static_cast<std::size_t>(frame_col_));
      double fr = 0;
      const NumberProblem p = parse_decimal(cell, fr);
      if (p != NumberProblem::none) return fail_frame(number_problem_text(p, printable_text(cell)));
      if (fr != std::floor(fr) || std::abs(fr) > kMaxFrameNumber)
        return fail_frame("'" + printable_text(cell) + "' is not a whole number of at most 1e15");
      f.frame = static_cast<long>(fr);
      if (rows_ > 0 && f.frame <= previous_frame_)
        return fail_frame(std::to_string(f.frame) + " does not come after the previous row's frame " +
                          std::to_string(previous_frame_) + " (frame numbers repeat or go back)");
    } else {
      f.frame = static_cast<long>(rows_);
    }
    const auto vec = [&](int k) { return Eigen::Vector3f(float(v[k]), float(v[k + 1]), float(v[k + 2])); };
    const auto quat = [&](int k, Eigen::Quaternionf& q) {
      const double n = std::sqrt(v[k] * v[k] + v[k + 1] * v[k + 1] + v[k + 2] * v[k + 2] + v[k + 3] * v[k + 3]);
      if (std::abs(n - 1.0) > kQuaternionNormTolerance)
        return fail_columns(k, k + 3, "quaternion of length " + std::to_string(n) + ", far from unit length");
      q = Eigen::Quaternionf(float(v[k + 3] / n), float(v[k] / n), float(v[k + 1] / n), float(v[k + 2] / n));
      return true;
    };
    f.user.head_position = vec(1);
    if (!quat(4, f.user.head_rotation)) return false;
    f.user.hand_position = vec(8);
    if (!quat(11, f.user.hand_rotation)) return false;
    f.user.fingertip_position = vec(15);
    const double tip_wrist = distance(v + 15, v + 8), wrist_head = distance(v + 8, v + 1);
    if (tip_wrist > kMaxFingertipFromWrist)
      return fail_columns(15, 17, "the fingertip is " + metres(tip_wrist) +
                                      " from the wrist (hand_px..hand_pz); more than 0.5 m is no human hand");
    if (wrist_head > kMaxWristFromHead)
      return fail_columns(8, 10, "the wrist is " + metres(wrist_head) +
                                     " from the head (head_px..head_pz); more than 2 m is no human arm");
    if (has_targets_) {
      f.user_target_world = vec(18);
      f.avatar_target_world = vec(21);
    } else {
      f.user_target_world.setZero();
      f.avatar_target_world.setZero();
    }
    f.has_targets = has_targets_;
    previous_time_ = f.time;
    previous_frame_ = f.frame;
    ++rows_;
    return true;
  }

  bool has_targets() const noexcept { return has_targets_; }
  const Status& status() const noexcept { return status_; }
  long rows() const noexcept { return rows_; }
  FileId identity() const noexcept { return csv_.identity(); }

 private:
  static constexpr int kRequired = 24;
  static constexpr int kFirstTarget = 18;
  static const char* required(int k) {
    static const char* names[kRequired] = {
        "time",    "head_px", "head_py", "head_pz",       "head_qx",       "head_qy",       "head_qz",
        "head_qw", "hand_px", "hand_py", "hand_pz",       "hand_qx",       "hand_qy",       "hand_qz",
        "hand_qw", "tip_px",  "tip_py",  "tip_pz",        "user_target_x", "user_target_y", "user_target_z",
        "avatar_target_x",    "avatar_target_y",          "avatar_target_z"};
    return names[k];
  }

  Status read_header(bool require_targets) {
    const std::string& path = csv_.path();
    const std::string at = path + ":" + std::to_string(csv_.line_number()) + ":";
    columns_ = csv_.cell_count();
    header_.clear();
    for (std::size_t k = 0; k < columns_; ++k) {
      const std::string_view name = csv_.cell(k);
      const std::string where = at + std::to_string(k + 1) + ": ";
      if (name.empty()) return Status::error(where + "column " + std::to_string(k + 1) + " has no name");
      for (unsigned char c : name)
        if (c < 0x20 || c >= 0x7f)
          return Status::error(where + "the column name '" + printable_text(name) + "' is not printable ASCII");
      for (std::size_t j = 0; j < k; ++j)
        if (header_[j] == name)
          return Status::error(where + "column '" + printable_text(name) + "' appears twice (columns " +
                               std::to_string(j + 1) + " and " + std::to_string(k + 1) + ")");
      header_.emplace_back(name);
    }
    const auto find = [&](const char* name) -> int {
      for (std::size_t k = 0; k < header_.size(); ++k)
        if (header_[k] == name) return static_cast<int>(k);
      return -1;
    };
    bool any_target = false;
    for (int k = kFirstTarget; k < kRequired; ++k) any_target = any_target || find(required(k)) >= 0;
    has_targets_ = require_targets || any_target;
    needed_ = has_targets_ ? kRequired : kFirstTarget;
    for (int k = 0; k < kRequired; ++k) {
      col_[k] = find(required(k));
      if (col_[k] < 0 && k < needed_)
        return Status::error(at + " missing column '" + std::string(required(k)) + "'" +
                             (k >= kFirstTarget && require_targets
                                  ? " (or give --user-room and --avatar-room to infer the targets from the motion)"
                                  : ""));
    }
    frame_col_ = find("frame");
    return Status::ok();
  }

  static double distance(const double* a, const double* b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  }
  static std::string metres(double d) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g m", d);
    return buf;
  }
  static std::string seconds(double d) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g s", d);
    return buf;
  }
  std::string line_prefix() const { return csv_.path() + ":" + std::to_string(csv_.line_number()) + ":"; }
  bool fail(const std::string& message) {
    status_ = Status::error(csv_.path() + ":" + message);
    return false;
  }
  bool fail_at(int k, const std::string& problem) {
    status_ = Status::error(line_prefix() + std::to_string(col_[k] + 1) + ": column '" + required(k) + "': " + problem);
    return false;
  }
  bool fail_columns(int first, int last, const std::string& problem) {
    status_ = Status::error(line_prefix() + std::to_string(col_[first] + 1) + ": columns '" + required(first) + "'..'" +
                            required(last) + "': " + problem);
    return false;
  }
  bool fail_frame(const std::string& problem) {
    status_ = Status::error(line_prefix() + std::to_string(frame_col_ + 1) + ": column 'frame': " + problem);
    return false;
  }

  CsvReader csv_;
  Status status_;
  std::vector<std::string> header_;
  std::size_t columns_ = 0;
  int col_[kRequired] = {};
  int frame_col_ = -1;
  int needed_ = kRequired;
  bool has_targets_ = true;
  long rows_ = 0;
  double previous_time_ = 0.0;
  long previous_frame_ = 0;
};

/// The whole session in memory (for tests, benchmarks and the service's
/// replay of short sessions); the CLI streams with SessionReader.
inline bool read_session_csv(const std::string& path, std::vector<SessionFrame>& frames, std::string& error,
                             bool require_targets = true) {
  SessionReader reader;
  frames.clear();
  if (Status s = reader.open(path, require_targets); !s) {
    error = s.message();
    return false;
  }
  SessionFrame f;
  while (reader.next(f)) frames.push_back(f);
  if (!reader.status()) {
    error = reader.status().message();
    return false;
  }
  return true;
}

}  // namespace deixis::cli
