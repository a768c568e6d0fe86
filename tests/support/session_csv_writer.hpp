#pragma once
// Writes synthetic frames as a `deixis retarget` session CSV, and reads the
// program's output back, for the CLI tests.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "synthetic_session.hpp"

namespace deixis::testing {

inline std::vector<std::string> session_columns() {
  return {"frame",   "time",    "head_px", "head_py", "head_pz", "head_qx", "head_qy", "head_qz",
          "head_qw", "hand_px", "hand_py", "hand_pz", "hand_qx", "hand_qy", "hand_qz", "hand_qw",
          "tip_px",  "tip_py",  "tip_pz",  "user_target_x", "user_target_y", "user_target_z",
          "avatar_target_x", "avatar_target_y", "avatar_target_z"};
}

inline std::map<std::string, double> session_values(const SyntheticFrame& f, long index) {
  const auto& u = f.user;
  return {{"frame", double(index)},
          {"time", f.time},
          {"head_px", u.head_position.x()}, {"head_py", u.head_position.y()}, {"head_pz", u.head_position.z()},
          {"head_qx", u.head_rotation.x()}, {"head_qy", u.head_rotation.y()}, {"head_qz", u.head_rotation.z()},
          {"head_qw", u.head_rotation.w()},
          {"hand_px", u.hand_position.x()}, {"hand_py", u.hand_position.y()}, {"hand_pz", u.hand_position.z()},
          {"hand_qx", u.hand_rotation.x()}, {"hand_qy", u.hand_rotation.y()}, {"hand_qz", u.hand_rotation.z()},
          {"hand_qw", u.hand_rotation.w()},
          {"tip_px", u.fingertip_position.x()}, {"tip_py", u.fingertip_position.y()}, {"tip_pz", u.fingertip_position.z()},
          {"user_target_x", f.user_target_world.x()}, {"user_target_y", f.user_target_world.y()},
          {"user_target_z", f.user_target_world.z()},
          {"avatar_target_x", f.avatar_target_world.x()}, {"avatar_target_y", f.avatar_target_world.y()},
          {"avatar_target_z", f.avatar_target_world.z()}};
}

inline void write_session_csv(const std::string& path, const std::vector<SyntheticFrame>& frames,
                              const std::vector<std::string>& columns = session_columns()) {
  std::ofstream out(path);
  for (std::size_t k = 0; k < columns.size(); ++k) out << (k ? "," : "") << columns[k];
  out << "\n";
  char buf[40];
  for (std::size_t i = 0; i < frames.size(); ++i) {
    auto v = session_values(frames[i], long(i));
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const auto it = v.find(columns[k]);
      std::snprintf(buf, sizeof buf, "%.9g", it == v.end() ? 0.25 : it->second);
      out << (k ? "," : "") << buf;
    }
    out << "\n";
  }
}

/// A CSV of numbers with a header, as a column name -> values map.
inline std::map<std::string, std::vector<double>> read_numeric_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::map<std::string, std::vector<double>> table;
  std::vector<std::string> header;
  if (!std::getline(in, line)) return table;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t k = 0;
    for (std::string cell; std::getline(ls, cell, ',') && k < header.size(); ++k)
      table[header[k]].push_back(std::stod(cell));
  }
  return table;
}

}  // namespace deixis::testing
