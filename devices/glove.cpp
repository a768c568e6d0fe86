#include "../io/file_io.hpp"
#include "glove.hpp"

#include "../io/printable_text.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace deixis::devices {

namespace {

// strtod on one token, accepting only a fully numeric, finite value.
bool parse_number(const char*& p, double& out) {
  while (*p == ' ' || *p == '\t') ++p;
  if (*p == '\0') return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(p, &end);
  if (end == p || errno == ERANGE || !std::isfinite(out)) return false;
  if (*end != '\0' && *end != ' ' && *end != '\t' && *end != '\r') return false;
  p = end;
  return true;
}

}  // namespace

bool parse_glove_frames(const std::string& text, GloveFile& out, std::string& error) {
  out = GloveFile{};
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!have_header) {
      std::istringstream h(line);
      std::string magic, hand;
      int version = 0;
      if (!(h >> magic >> version >> hand) || magic != "deixis-glove-frames") {
        error = "line " + std::to_string(line_no) + ": expected header 'deixis-glove-frames 1 right|left'";
        return false;
      }
      if (version != 1) {
        error = "line " + std::to_string(line_no) + ": unsupported glove-frame version " + std::to_string(version);
        return false;
      }
      if (hand != "right" && hand != "left") {
        error = "line " + std::to_string(line_no) + ": hand must be 'right' or 'left', not '" + printable(hand) + "'";
        return false;
      }
      if (std::string extra; h >> extra) {
        error = "line " + std::to_string(line_no) + ": unexpected '" + printable(extra) + "' after the header";
        return false;
      }
      out.right_hand = hand == "right";
      have_header = true;
      continue;
    }
    constexpr std::size_t kNumbers = 1 + 4 * kFingers * kJointsPerFinger + 3;
    double v[kNumbers];
    const char* p = line.c_str();
    for (std::size_t i = 0; i < kNumbers; ++i) {
      if (!parse_number(p, v[i])) {
        error = "line " + std::to_string(line_no) + ": value " + std::to_string(i + 1) + " of " +
                std::to_string(kNumbers) + " is missing or not a finite number";
        return false;
      }
    }
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p != '\0') {
      error = "line " + std::to_string(line_no) + ": more than " + std::to_string(kNumbers) + " values";
      return false;
    }
    GloveFrame f;
    f.time_s = v[0];
    if (!out.frames.empty() && f.time_s < out.frames.back().time_s) {
      error = "line " + std::to_string(line_no) + ": time goes backwards";
      return false;
    }
    for (std::size_t j = 0; j < kFingers * kJointsPerFinger; ++j) {
      Eigen::Quaterniond q(v[1 + 4 * j], v[2 + 4 * j], v[3 + 4 * j], v[4 + 4 * j]);
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        error = "line " + std::to_string(line_no) + ": joint " + std::to_string(j) + " quaternion norm " +
                std::to_string(q.norm()) + " is not 1";
        return false;
      }
      f.joint_rotations[j] = q.normalized();
    }
    const std::size_t t = 1 + 4 * kFingers * kJointsPerFinger;
    f.index_tip_hand = Eigen::Vector3d(v[t], v[t + 1], v[t + 2]);
    if (f.index_tip_hand.norm() > 0.5) {
      error = "line " + std::to_string(line_no) + ": index fingertip is " + std::to_string(f.index_tip_hand.norm()) +
              " m from the wrist";
      return false;
    }
    out.frames.push_back(f);
  }
  if (!have_header) {
    error = "no 'deixis-glove-frames' header";
    return false;
  }
  return true;
}

std::string write_glove_frames(const std::string& path, const GloveFile& file) {
  std::string text = std::string("deixis-glove-frames 1 ") + (file.right_hand ? "right" : "left") + "\n";
  char buf[128];
  for (const auto& fr : file.frames) {
    std::snprintf(buf, sizeof buf, "%.9g", fr.time_s);
    text += buf;
    for (const auto& q : fr.joint_rotations) {
      std::snprintf(buf, sizeof buf, " %.17g %.17g %.17g %.17g", q.w(), q.x(), q.y(), q.z());
      text += buf;
    }
    std::snprintf(buf, sizeof buf, " %.17g %.17g %.17g\n", fr.index_tip_hand.x(), fr.index_tip_hand.y(),
                  fr.index_tip_hand.z());
    text += buf;
  }
  const Status s = write_file_atomically(path, text);
  return s ? std::string{} : s.message();
}

Eigen::Vector3d model_index_tip_hand(const HandModelSettings& s) {
  const double reach = s.height_m * s.hand_length_per_height * s.index_reach_per_hand_length;
  return Eigen::Vector3d(s.index_lateral_m, 0.0, reach);
}

}  // namespace deixis::devices
