#pragma once
// The session CSV of `deixis retarget`: one row per tracked frame (30 fps)
// in the user's room, model convention (left-handed, y up, z forward,
// metres, quaternions x y z w). Columns are found by name in any order;
// unknown columns are ignored.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../engine/retargeter.hpp"
#include "csv_table.hpp"

namespace deixis::cli {

struct SessionFrame {
  long frame = 0;
  double time = 0.0;
  TrackingSample_world user;
  Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();
  Eigen::Vector3f avatar_target_world = Eigen::Vector3f::Zero();
  bool has_targets = true;  ///< false: the session has no target columns (they are inferred from rooms)
};

/// A quaternion whose length is off by more than this is refused rather than
/// silently normalised: it is a wrong column or a broken exporter.
inline constexpr double kQuaternionNormTolerance = 0.01;

/// Coordinates beyond this are a unit slip (millimetres?) or garbage.
inline constexpr double kMaxCoordinate = 1e5;

inline bool parse_number(const std::string& cell, double& out) {
  if (cell.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && errno != ERANGE;
}

/// With `require_targets` false, the six target columns may be absent
/// together (every frame then has has_targets false).
inline bool read_session_csv(const std::string& path, std::vector<SessionFrame>& frames, std::string& error,
                             bool require_targets = true) {
  CsvTable table;
  if (!read_csv_table(path, table, error)) return false;
  const auto find = [&](const std::string& name) -> int {
    for (std::size_t k = 0; k < table.header.size(); ++k)
      if (table.header[k] == name) return static_cast<int>(k);
    return -1;
  };
  static const char* required[] = {
      "time",    "head_px", "head_py", "head_pz", "head_qx", "head_qy",       "head_qz",       "head_qw",
      "hand_px", "hand_py", "hand_pz", "hand_qx", "hand_qy", "hand_qz",       "hand_qw",       "tip_px",
      "tip_py",  "tip_pz",  "user_target_x", "user_target_y", "user_target_z", "avatar_target_x",
      "avatar_target_y", "avatar_target_z"};
  constexpr int kRequired = sizeof(required) / sizeof(required[0]);
  constexpr int kFirstTarget = 18;
  int col[kRequired];
  bool any_target = false;
  for (int k = kFirstTarget; k < kRequired; ++k) any_target = any_target || find(required[k]) >= 0;
  const bool has_targets = require_targets || any_target;
  const int needed = has_targets ? kRequired : kFirstTarget;
  for (int k = 0; k < kRequired; ++k) {
    col[k] = find(required[k]);
    if (col[k] < 0 && k < needed) {
      error = path + ":1: missing column '" + std::string(required[k]) + "'" +
              (k >= kFirstTarget && require_targets
                   ? " (or give --user-room and --avatar-room to infer the targets from the motion)"
                   : "");
      return false;
    }
  }
  const int frame_col = find("frame");
  if (table.rows.empty()) {
    error = path + ": no data rows";
    return false;
  }
  frames.clear();
  frames.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const std::string where_line = path + ":" + std::to_string(table.line_numbers[r]);
    double v[kRequired] = {};
    for (int k = 0; k < needed; ++k) {
      const std::string& cell = row[static_cast<std::size_t>(col[k])];
      const std::string where = where_line + ":" + std::to_string(col[k] + 1) + ": column '" + required[k] + "'";
      if (!parse_number(cell, v[k])) {
        error = where + ": '" + cell + "' is not a number";
        return false;
      }
      if (!std::isfinite(v[k])) {
        error = where + ": '" + cell + "' is not finite";
        return false;
      }
      if (k > 0 && std::abs(v[k]) > kMaxCoordinate) {
        error = where + ": '" + cell + "' is out of range (more than 100 km)";
        return false;
      }
    }
    SessionFrame f;
    f.time = v[0];
    if (frame_col >= 0) {
      double fr;
      const std::string& cell = row[static_cast<std::size_t>(frame_col)];
      if (!parse_number(cell, fr) || fr != std::floor(fr) || std::abs(fr) > 1e15) {
        error = where_line + ":" + std::to_string(frame_col + 1) + ": column 'frame': '" + cell +
                "' is not a whole number";
        return false;
      }
      f.frame = static_cast<long>(fr);
    } else {
      f.frame = static_cast<long>(r);
    }
    if (r > 0 && !(f.time > frames.back().time)) {
      error = where_line + ":" + std::to_string(col[0] + 1) + ": column 'time': " + row[static_cast<std::size_t>(col[0])] +
              " does not come after the previous row's time";
      return false;
    }
    const auto vec = [&](int k) { return Eigen::Vector3f(float(v[k]), float(v[k + 1]), float(v[k + 2])); };
    const auto quat = [&](int k, Eigen::Quaternionf& q) {
      const double n = std::sqrt(v[k] * v[k] + v[k + 1] * v[k + 1] + v[k + 2] * v[k + 2] + v[k + 3] * v[k + 3]);
      if (std::abs(n - 1.0) > kQuaternionNormTolerance) {
        error = where_line + ":" + std::to_string(col[k] + 1) + ": columns '" + required[k] + "'..'" + required[k + 3] +
                "': quaternion of length " + std::to_string(n) + ", far from unit length";
        return false;
      }
      q = Eigen::Quaternionf(float(v[k + 3] / n), float(v[k] / n), float(v[k + 1] / n), float(v[k + 2] / n));
      return true;
    };
    f.user.head_position = vec(1);
    if (!quat(4, f.user.head_rotation)) return false;
    f.user.hand_position = vec(8);
    if (!quat(11, f.user.hand_rotation)) return false;
    f.user.fingertip_position = vec(15);
    f.user_target_world = vec(18);
    f.avatar_target_world = vec(21);
    f.has_targets = has_targets;
    frames.push_back(f);
  }
  return true;
}

}  // namespace deixis::cli
