// A small BVH reader (any channel order) and forward kinematics over its frames:
// for round-trip tests of bvh_writer.hpp, inspecting exported files and rigs
// from BVH (rig_bvh.hpp). Limits (ik/README.md, "BVH"): the file's size, the
// joints and their nesting, offsets within +-1e6 units, and no more motion
// values than the text can hold, so a hostile header cannot reserve memory.
// Errors (io/status.hpp) name the file, line and column. Allocates; not for
// per-frame paths.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <charconv>
#include <string>
#include <vector>

#include "../io/file_io.hpp"
#include "../io/printable_text.hpp"

namespace deixis::ik {

constexpr std::size_t kMaxBvhFileBytes = std::size_t(64) << 20;
constexpr int kMaxBvhJoints = 1024;  // joints and End Sites; a full-body mocap rig has under 100
constexpr int kMaxBvhDepth = 64;     // nested joints; a human chain is under 30
constexpr double kMaxBvhOffset = 1e6;

enum class BvhChannel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

// One joint or End Site, in file order (parents first). Offsets in the file's units.
struct BvhJoint {
  std::string name;  // "End Site" joints get "<parent>/End Site"
  int parent = -1;
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // index of its first value in a frame
  bool end_site = false;
};

struct BvhFile {
  std::vector<BvhJoint> joints;
  int channel_count = 0;
  int frame_count = 0;
  double frame_time_s = 0.0;
  std::vector<double> motion;  // frame_count x channel_count, frame-major

  double value(int frame, int channel) const {
    return motion[static_cast<size_t>(frame) * static_cast<size_t>(channel_count) + static_cast<size_t>(channel)];
  }
};

namespace detail {

struct BvhTokens {
  const std::string& text;
  size_t pos = 0;
  int line = 1;
  size_t line_start = 0;
  std::string token;
  int token_line = 1;
  size_t token_column = 1;

  explicit BvhTokens(const std::string& t) : text(t) {}
  bool next() {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) {
      if (text[pos] == '\n') {
        ++line;
        line_start = pos + 1;
      }
      ++pos;
    }
    token_line = line;
    token_column = pos - line_start + 1;
    if (pos >= text.size()) return false;
    const size_t start = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    token.assign(text, start, pos - start);
    return true;
  }
};

inline bool parse_double(const std::string& s, double& out) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

}  // namespace detail

// Parses BVH text; every error begins "source:line:column: ".
inline Status parse_bvh(const std::string& text, const std::string& source, BvhFile& out) {
  out = BvhFile{};
  detail::BvhTokens tk(text);
  Status failure;
  auto fail = [&](const std::string& what) {
    failure = Status::error(source + ":" + std::to_string(tk.token_line) + ":" + std::to_string(tk.token_column) + ": " + what);
    out = BvhFile{};
    return false;
  };
  auto found = [&]() { return "'" + printable(tk.token) + "'"; };
  auto expect = [&](const char* word) {
    if (!tk.next()) return fail(std::string("unexpected end of file, expected '") + word + "'");
    if (tk.token != word) return fail(std::string("expected '") + word + "', found " + found());
    return true;
  };
  auto number = [&](const char* what, double& v) {
    if (!tk.next()) return fail(std::string("unexpected end of file, expected ") + what);
    if (!detail::parse_double(tk.token, v)) {
      double any = 0.0;
      const char* end = tk.token.data() + tk.token.size();
      const auto r = std::from_chars(tk.token.data(), end, any);
      if (r.ptr == end && r.ec == std::errc::result_out_of_range)
        return fail(std::string(what) + " " + found() + " is out of range");
      return fail(std::string("expected ") + what + ", found " + found());
    }
    return true;
  };
  if (text.size() > kMaxBvhFileBytes) {
    fail("larger than the limit of " + std::to_string(kMaxBvhFileBytes) + " bytes");
    return failure;
  }
  const bool parsed = [&]() -> bool {
    if (!expect("HIERARCHY")) return false;
    if (!expect("ROOT")) return false;

    // Iterative parse of the joint tree: a stack of open joints.
    std::vector<int> open;
    std::string pending_kind = "ROOT";
    while (true) {
      // At this point the keyword (ROOT / JOINT / End) has been read.
      BvhJoint j;
      j.parent = open.empty() ? -1 : open.back();
      if (pending_kind == "End") {
        if (!expect("Site")) return false;
        j.end_site = true;
        j.name = (j.parent >= 0 ? out.joints[static_cast<size_t>(j.parent)].name : std::string()) + "/End Site";
      } else {
        if (!tk.next()) return fail("unexpected end of file, expected a joint name");
        j.name = tk.token;
      }
      if (!expect("{")) return false;
      if (!expect("OFFSET")) return false;
      for (int a = 0; a < 3; ++a) {
        double v = 0.0;
        if (!number("an OFFSET value", v)) return false;
        if (!(std::fabs(v) <= kMaxBvhOffset)) return fail("OFFSET value " + found() + " is out of range (at most 1e6 units)");
        j.offset[a] = static_cast<float>(v);
      }
      if (!j.end_site) {
        if (!expect("CHANNELS")) return false;
        double n = 0.0;
        if (!number("a channel count", n)) return false;
        if (n < 0 || n > 6 || n != static_cast<int>(n)) return fail("channel count must be 0..6");
        j.first_channel = out.channel_count;
        for (int c = 0; c < static_cast<int>(n); ++c) {
          if (!tk.next()) return fail("unexpected end of file in CHANNELS");
          const std::string& t = tk.token;
          if (t == "Xposition") j.channels.push_back(BvhChannel::x_position);
          else if (t == "Yposition") j.channels.push_back(BvhChannel::y_position);
          else if (t == "Zposition") j.channels.push_back(BvhChannel::z_position);
          else if (t == "Xrotation") j.channels.push_back(BvhChannel::x_rotation);
          else if (t == "Yrotation") j.channels.push_back(BvhChannel::y_rotation);
          else if (t == "Zrotation") j.channels.push_back(BvhChannel::z_rotation);
          else return fail("unknown channel " + found());
        }
        out.channel_count += static_cast<int>(n);
      }
      if (static_cast<int>(out.joints.size()) >= kMaxBvhJoints)
        return fail("more than " + std::to_string(kMaxBvhJoints) + " joints and End Sites");
      if (static_cast<int>(open.size()) >= kMaxBvhDepth)
        return fail("joints nested deeper than " + std::to_string(kMaxBvhDepth) + " levels");
      out.joints.push_back(j);
      open.push_back(static_cast<int>(out.joints.size()) - 1);
      // Children, then '}' closing joints until a new child or the end of HIERARCHY.
      while (true) {
        if (!tk.next()) return fail("unexpected end of file in HIERARCHY");
        if (tk.token == "JOINT" || tk.token == "End") {
          if (out.joints[static_cast<size_t>(open.back())].end_site) return fail("an End Site cannot have children");
          pending_kind = tk.token;
          break;
        }
        if (tk.token == "}") {
          open.pop_back();
          if (open.empty()) break;
          continue;
        }
        return fail("expected 'JOINT', 'End Site' or '}', found " + found());
      }
      if (open.empty()) break;
    }
    if (!expect("MOTION")) return false;
    if (!expect("Frames:")) return false;
    double frames = 0.0;
    if (!number("the frame count", frames)) return false;
    // Checked before the cast (a double beyond int is undefined behaviour there).
    if (!(frames >= 0 && frames <= 1e9) || frames != std::floor(frames))
      return fail("frame count " + found() + " is not a whole number from 0 to 1e9");
    const int frames_line = tk.token_line;
    const std::size_t frames_column = tk.token_column;
    if (!expect("Frame")) return false;
    if (!expect("Time:")) return false;
    if (!number("the frame time", out.frame_time_s)) return false;
    if (!(out.frame_time_s > 0.0)) return fail("frame time must be > 0");
    out.frame_count = static_cast<int>(frames);
    // Every value takes a character and a separator: a count the rest of the
    // text cannot hold is refused before memory is reserved for it.
    const std::size_t values = static_cast<size_t>(out.frame_count) * static_cast<size_t>(out.channel_count);
    if (values > (text.size() - tk.pos + 1) / 2) {
      tk.token_line = frames_line;  // the error is the count's
      tk.token_column = frames_column;
      return fail("Frames: " + std::to_string(out.frame_count) + " x " + std::to_string(out.channel_count) +
                  " channels is " + std::to_string(values) + " values, more than the " +
                  std::to_string(text.size() - tk.pos) + " bytes left can hold");
    }
    out.motion.resize(values);
    for (size_t i = 0; i < out.motion.size(); ++i) {
      if (!tk.next())
        return fail("motion data ends after " + std::to_string(i) + " of " + std::to_string(out.motion.size()) +
                    " values (frame " + std::to_string(i / static_cast<size_t>(std::max(1, out.channel_count))) + ")");
      if (!detail::parse_double(tk.token, out.motion[i])) return fail("bad motion value " + found());
    }
    if (tk.next()) return fail("more motion values than Frames x channels");
    return true;
  }();
  return parsed ? Status::ok() : failure;
}

// Reads a BVH file of at most kMaxBvhFileBytes (a directory or a FIFO is refused by name).
inline Status read_bvh(const std::string& path, BvhFile& out) {
  out = BvhFile{};
  std::string text;
  if (Status read = read_file(path, text, kMaxBvhFileBytes); !read) return read;
  return parse_bvh(text, path, out);
}

// The same as bool and message, as the callers before io/status.hpp had them.
inline bool parse_bvh(const std::string& text, const std::string& source, BvhFile& out, std::string& error) {
  const Status st = parse_bvh(text, source, out);
  if (!st) error = st.message();
  return st.is_ok();
}
inline bool read_bvh(const std::string& path, BvhFile& out, std::string& error) {
  const Status st = read_bvh(path, out);
  if (!st) error = st.message();
  return st.is_ok();
}

// Positions of every joint and End Site at `frame`, in the file's coordinates:
// each joint's transform is translate(OFFSET + position channels) followed by
// its rotation channels in the order listed (the first listed is outermost).
inline std::vector<Eigen::Vector3d> bvh_positions(const BvhFile& f, int frame) {
  std::vector<Eigen::Vector3d> position(f.joints.size());
  std::vector<Eigen::Matrix3d> rotation(f.joints.size());
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (size_t i = 0; i < f.joints.size(); ++i) {
    const BvhJoint& j = f.joints[i];
    Eigen::Vector3d t = j.offset.cast<double>();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < j.channels.size(); ++c) {
      const double v = f.value(frame, j.first_channel + static_cast<int>(c));
      switch (j.channels[c]) {
        case BvhChannel::x_position: t.x() += v; break;
        case BvhChannel::y_position: t.y() += v; break;
        case BvhChannel::z_position: t.z() += v; break;
        case BvhChannel::x_rotation: r = r * Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(); break;
        case BvhChannel::y_rotation: r = r * Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(); break;
        case BvhChannel::z_rotation: r = r * Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(); break;
      }
    }
    if (j.parent < 0) {
      position[i] = t;
      rotation[i] = r;
    } else {
      const size_t p = static_cast<size_t>(j.parent);
      position[i] = position[p] + rotation[p] * t;
      rotation[i] = rotation[p] * r;
    }
  }
  return position;
}

}  // namespace deixis::ik
