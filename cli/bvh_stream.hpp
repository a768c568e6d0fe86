#pragma once
// The BVH of `deixis retarget --bvh`, one frame at a time: the same file as
// ik/bvh_writer.hpp's bvh_text (hierarchy, channels, angles unwrapped from
// frame to frame), except that the frame count, unknown until the session
// ends, is written as a fixed-width field (right-aligned in 20 columns, as
// "Frames:" followed by spaces and the number, which BVH readers take as
// whitespace) and patched in at the end, and that the frame time has ten
// decimals. Memory is fixed: one motion line is built at a time.
#include <cmath>
#include <cstdio>
#include <string>

#include "../ik/bvh_writer.hpp"

namespace deixis::cli {

class BvhStream {
 public:
  static constexpr int kCountWidth = 20;

  /// The hierarchy and MOTION header for `s`, with a frame count of 0;
  /// `count_offset` is where the count field starts in it.
  bool begin(const ik::Skeleton& s, const ik::BvhOptions& options, double frame_time_s, std::string& header,
             std::size_t& count_offset, std::string& error) {
    if (!s.valid) {
      error = "BVH: skeleton is not built";
      return false;
    }
    if (!(frame_time_s > 0.0 && std::isfinite(frame_time_s))) {
      error = "BVH: frame time must be > 0";
      return false;
    }
    skeleton_ = &s;
    axes_ = options.axes;
    frames_ = 0;
    header.clear();
    header += "HIERARCHY\n";
    ik::detail::append_hierarchy(header, s, 0, 0, options.axes);
    header += "MOTION\nFrames: ";
    count_offset = header.size();
    header += count_field(0);
    char buf[48];
    std::snprintf(buf, sizeof buf, "\nFrame Time: %.10f\n", frame_time_s);
    header += buf;
    return true;
  }

  /// The frame count field for `frames` (kCountWidth characters).
  static std::string count_field(std::uint64_t frames) {
    char buf[kCountWidth + 1];
    std::snprintf(buf, sizeof buf, "%20llu", static_cast<unsigned long long>(frames));
    return buf;
  }

  /// One motion line for `pose` into `line` (replaced). False, naming the
  /// joint, if the pose is not finite.
  bool frame(const ik::SkeletonPose& pose, std::string& line, std::string& error) {
    const ik::Skeleton& s = *skeleton_;
    line.clear();
    bool first_value = true;
    const auto put = [&](double v) {
      if (!first_value) line += ' ';
      first_value = false;
      ik::detail::append_number(line, v);
    };
    for (int j = 0; j < s.joint_count; ++j) {
      if (s.is_leaf(j)) continue;
      const std::size_t k = static_cast<std::size_t>(j);
      const bool root = s.parent[k] < 0;
      const Eigen::Quaternionf q = ik::detail::bvh_rotation(root ? pose.rotation_world[k] : pose.local_rotation[k], axes_);
      if (!q.coeffs().allFinite() || (root && !pose.position_world[k].allFinite())) {
        error = "BVH: frame " + std::to_string(frames_) + ", joint '" + s.names[k] + "' is not finite";
        return false;
      }
      if (root) {
        const Eigen::Vector3f p = ik::detail::bvh_point(pose.position_world[k], axes_);
        put(p.x());
        put(p.y());
        put(p.z());
      }
      const Eigen::Vector3f zxy = ik::euler_zxy_from_matrix(q.normalized().toRotationMatrix());
      for (int a = 0; a < 3; ++a) {
        double deg = static_cast<double>(zxy[a]) * (180.0 / 3.14159265358979323846);
        if (frames_ > 0) deg = ik::detail::unwrap_deg(deg, previous_[j][a]);
        previous_[j][a] = deg;
        put(deg);
      }
    }
    line += '\n';
    ++frames_;
    return true;
  }

  std::uint64_t frames() const noexcept { return frames_; }

 private:
  const ik::Skeleton* skeleton_ = nullptr;
  ik::BvhAxes axes_ = ik::BvhAxes::model;
  std::uint64_t frames_ = 0;
  double previous_[ik::kMaxJoints][3] = {};
};

}  // namespace deixis::cli
