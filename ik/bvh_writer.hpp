// BVH export of solved poses: hierarchy from the skeleton, one frame per pose.
//
// Channels: the root has Xposition Yposition Zposition Zrotation Xrotation
// Yrotation, every other joint Zrotation Xrotation Yrotation; a joint's local
// rotation is Rz * Rx * Ry (the order the channels are listed), degrees. Leaf
// joints are End Sites. The root's OFFSET is zero and its position channels carry
// its place in the room. Coordinates: see BvhAxes.
#pragma once

#include <charconv>
#include <cmath>
#include <string>

#include "../io/file_io.hpp"
#include "pose.hpp"
#include "rotation_math.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

enum class BvhAxes {
  // The model's numbers as they are (left-handed, x right, y up, z forward;
  // metres), the same coordinates as the retarget CSV. BVH itself states no
  // handedness; a right-handed viewer (Blender) shows this as a mirror image.
  model,
  // Right-handed y-up, z towards the viewer (BVH's usual convention): z negated,
  // rotations conjugated by the reflection, so (x, y, z) -> (x, y, -z) and a
  // quaternion (w, x, y, z) -> (w, -x, -y, z). The right arm stays the right arm.
  right_handed,
};

struct BvhOptions {
  float frame_time_s = 1.0f / 30.0f;
  BvhAxes axes = BvhAxes::model;
};

namespace detail {

inline Eigen::Vector3f bvh_point(const Eigen::Vector3f& p, BvhAxes axes) {
  return axes == BvhAxes::model ? p : Eigen::Vector3f(p.x(), p.y(), -p.z());
}
inline Eigen::Quaternionf bvh_rotation(const Eigen::Quaternionf& q, BvhAxes axes) {
  return axes == BvhAxes::model ? q : Eigen::Quaternionf(q.w(), -q.x(), -q.y(), q.z());
}

inline void append_number(std::string& out, double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  out.append(buf, r.ptr);
}

inline void append_hierarchy(std::string& out, const Skeleton& s, int j, int depth, BvhAxes axes) {
  const std::string pad(static_cast<size_t>(depth), '\t');
  const Eigen::Vector3f offset =
      s.parent[static_cast<size_t>(j)] < 0 ? Eigen::Vector3f::Zero() : bvh_point(s.offset_parent[static_cast<size_t>(j)], axes);
  auto offset_line = [&](const std::string& p) {
    out += p + "OFFSET ";
    append_number(out, offset.x());
    out += ' ';
    append_number(out, offset.y());
    out += ' ';
    append_number(out, offset.z());
    out += '\n';
  };
  if (s.is_leaf(j)) {
    out += pad + "End Site\n" + pad + "{\n";
    offset_line(pad + "\t");
    out += pad + "}\n";
    return;
  }
  out += pad + (depth == 0 ? "ROOT " : "JOINT ") + s.names[static_cast<size_t>(j)] + "\n" + pad + "{\n";
  offset_line(pad + "\t");
  out += pad + (depth == 0 ? "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                           : "\tCHANNELS 3 Zrotation Xrotation Yrotation\n");
  for (int c = j + 1; c < s.joint_count; ++c)
    if (s.parent[static_cast<size_t>(c)] == j) append_hierarchy(out, s, c, depth + 1, axes);
  out += pad + "}\n";
}

// Nearest equivalent of `angle` (degrees) to `previous`, so that channels do not
// wrap by 360 between frames.
inline double unwrap_deg(double angle, double previous) { return angle - 360.0 * std::round((angle - previous) / 360.0); }

}  // namespace detail

// The BVH text for `frame_count` poses (caller-owned array). False, with `error`
// naming the frame and joint, if a pose is not finite.
inline bool bvh_text(const Skeleton& s, const SkeletonPose* frames, size_t frame_count, const BvhOptions& options,
                     std::string& out, std::string& error) {
  if (!s.valid) {
    error = "BVH: skeleton is not built";
    return false;
  }
  if (!(options.frame_time_s > 0.0f && std::isfinite(options.frame_time_s))) {
    error = "BVH: frame time must be > 0";
    return false;
  }
  out.clear();
  out += "HIERARCHY\n";
  detail::append_hierarchy(out, s, 0, 0, options.axes);
  out += "MOTION\nFrames: " + std::to_string(frame_count) + "\nFrame Time: ";
  detail::append_number(out, options.frame_time_s);
  out += '\n';
  double previous[kMaxJoints][3] = {};
  for (size_t f = 0; f < frame_count; ++f) {
    const SkeletonPose& pose = frames[f];
    bool first_value = true;
    auto put = [&](double v) {
      if (!first_value) out += ' ';
      first_value = false;
      detail::append_number(out, v);
    };
    for (int j = 0; j < s.joint_count; ++j) {
      if (s.is_leaf(j)) continue;
      const size_t k = static_cast<size_t>(j);
      const bool root = s.parent[k] < 0;
      const Eigen::Quaternionf q =
          detail::bvh_rotation(root ? pose.rotation_world[k] : pose.local_rotation[k], options.axes);
      if (!q.coeffs().allFinite() || (root && !pose.position_world[k].allFinite())) {
        error = "BVH: frame " + std::to_string(f) + ", joint '" + s.names[k] + "' is not finite";
        return false;
      }
      if (root) {
        const Eigen::Vector3f p = detail::bvh_point(pose.position_world[k], options.axes);
        put(p.x());
        put(p.y());
        put(p.z());
      }
      const Eigen::Vector3f zxy = euler_zxy_from_matrix(q.normalized().toRotationMatrix());
      for (int a = 0; a < 3; ++a) {
        double deg = static_cast<double>(zxy[a]) * (180.0 / 3.14159265358979323846);
        if (f > 0) deg = detail::unwrap_deg(deg, previous[j][a]);
        previous[j][a] = deg;
        put(deg);
      }
    }
    out += '\n';
  }
  return true;
}

// Writes the BVH to a temporary name next to `path`, then renames it into place.
inline bool write_bvh(const std::string& path, const Skeleton& s, const SkeletonPose* frames, size_t frame_count,
                      const BvhOptions& options, std::string& error) {
  std::string text;
  if (!bvh_text(s, frames, frame_count, options, text, error)) {
    error = path + ": " + error;
    return false;
  }
  const Status written = write_file_atomically(path, text);
  if (!written) error = written.message();
  return written.is_ok();
}

}  // namespace deixis::ik
