// Skeleton files (JSON, format in ik/README.md): loading with checks that name the
// file and the offending joint, and writing (to a temporary name, then renamed).
// Needs nlohmann_json::nlohmann_json; the solver headers do not.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "../io/file_io.hpp"
#include "../io/json_text.hpp"
#include "default_skeleton.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

constexpr const char* kSkeletonFormat = "deixis-skeleton";
constexpr int kSkeletonFormatVersion = 1;

namespace detail {

inline bool json_vec3(const nlohmann::json& j, const std::string& what, Eigen::Vector3f& out, std::string& error) {
  if (!j.is_array() || j.size() != 3) {
    error = what + " must be an array of 3 numbers";
    return false;
  }
  for (size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) {
      error = what + "[" + std::to_string(i) + "] is not a number";
      return false;
    }
    out[static_cast<Eigen::Index>(i)] = j[i].get<float>();
  }
  if (!out.allFinite()) {
    error = what + " is not finite";
    return false;
  }
  return true;
}

inline bool json_frame(const nlohmann::json& root, const char* key, Eigen::Vector3f& forward, Eigen::Vector3f& up,
                       std::string& error) {
  if (!root.contains(key)) return true;  // optional: keeps the default
  const nlohmann::json& f = root[key];
  if (!f.is_object() || !f.contains("forward") || !f.contains("up")) {
    error = std::string(key) + " must be an object with 'forward' and 'up'";
    return false;
  }
  return json_vec3(f["forward"], std::string(key) + ".forward", forward, error) &&
         json_vec3(f["up"], std::string(key) + ".up", up, error);
}

}  // namespace detail

// Parses skeleton JSON text; `source` (the file name) prefixes every error.
inline bool parse_skeleton_json(const std::string& text, const std::string& source, Skeleton& out, std::string& error) {
  nlohmann::json root;
  JsonLimits limits;
  limits.max_depth = 8;  // the format nests four levels
  limits.max_bytes = std::size_t(1) << 20;
  if (const Status parsed = parse_json_text(text, source, root, limits); !parsed) {
    error = parsed.message();
    return false;
  }
  auto fail = [&](const std::string& what) {
    error = source + ": " + what;
    return false;
  };
  if (!root.is_object()) return fail("the top level must be an object");
  if (!root.contains("format") || root["format"] != kSkeletonFormat)
    return fail(std::string("'format' must be \"") + kSkeletonFormat + "\"");
  if (!root.contains("version") || !root["version"].is_number_integer() || root["version"].get<int>() != kSkeletonFormatVersion)
    return fail("'version' must be " + std::to_string(kSkeletonFormatVersion));
  if (root.contains("units") && root["units"] != "m") return fail("'units' must be \"m\" (metres)");

  SkeletonDesc d;
  if (root.contains("side")) {
    if (root["side"] == "right")
      d.side = Hand::right;
    else if (root["side"] == "left")
      d.side = Hand::left;
    else
      return fail("'side' must be \"right\" or \"left\"");
  }
  if (!root.contains("effectors") || !root["effectors"].is_object()) return fail("missing object 'effectors'");
  const nlohmann::json& eff = root["effectors"];
  for (const char* key : {"head", "wrist", "tip"})
    if (!eff.contains(key) || !eff[key].is_string()) return fail(std::string("effectors.") + key + " must be a joint name");
  d.head = eff["head"].get<std::string>();
  d.wrist = eff["wrist"].get<std::string>();
  d.tip = eff["tip"].get<std::string>();
  std::string why;
  if (!detail::json_frame(root, "head_frame", d.head_frame_forward, d.head_frame_up, why) ||
      !detail::json_frame(root, "hand_frame", d.hand_frame_forward, d.hand_frame_up, why))
    return fail(why);

  if (!root.contains("joints") || !root["joints"].is_array()) return fail("missing array 'joints'");
  const nlohmann::json& joints = root["joints"];
  if (joints.size() > static_cast<size_t>(kMaxJoints))
    return fail("too many joints (" + std::to_string(joints.size()) + ", at most " + std::to_string(kMaxJoints) + ")");
  for (size_t i = 0; i < joints.size(); ++i) {
    const nlohmann::json& j = joints[i];
    const std::string where = "joints[" + std::to_string(i) + "]";
    if (!j.is_object()) return fail(where + " is not an object");
    if (!j.contains("name") || !j["name"].is_string()) return fail(where + ".name must be a string");
    JointDesc jd;
    jd.name = j["name"].get<std::string>();
    const std::string at = "joint '" + jd.name + "'";
    if (!j.contains("parent")) return fail(at + ": missing 'parent' (null for the root)");
    if (j["parent"].is_string())
      jd.parent = j["parent"].get<std::string>();
    else if (!j["parent"].is_null())
      return fail(at + ": 'parent' must be a joint name or null");
    if (!j.contains("offset")) return fail(at + ": missing 'offset'");
    if (!detail::json_vec3(j["offset"], at + ": offset", jd.offset, why)) return fail(why);
    if (j.contains("limits")) {
      const nlohmann::json& l = j["limits"];
      if (!l.is_object() || !l.contains("min_deg") || !l.contains("max_deg"))
        return fail(at + ": 'limits' must have 'min_deg' and 'max_deg'");
      if (!detail::json_vec3(l["min_deg"], at + ": limits.min_deg", jd.limit_min_deg, why) ||
          !detail::json_vec3(l["max_deg"], at + ": limits.max_deg", jd.limit_max_deg, why))
        return fail(why);
    }
    d.joints.push_back(jd);
  }
  return build_skeleton(d, source, out, error);
}

inline bool load_skeleton_json(const std::string& path, Skeleton& out, std::string& error) {
  std::string text;
  if (const Status read = read_file(path, text, std::size_t(1) << 20); !read) {
    error = read.message();
    return false;
  }
  return parse_skeleton_json(text, path, out, error);
}

// The description of a built skeleton (limits back in degrees), e.g. to save it.
inline SkeletonDesc describe(const Skeleton& s) {
  SkeletonDesc d;
  d.side = s.side;
  for (int j = 0; j < s.joint_count; ++j) {
    JointDesc jd;
    jd.name = s.names[static_cast<size_t>(j)];
    jd.parent = s.parent[static_cast<size_t>(j)] < 0 ? "" : s.names[static_cast<size_t>(s.parent[static_cast<size_t>(j)])];
    jd.offset = s.offset_parent[static_cast<size_t>(j)];
    // Back to degrees, rounded to 1e-4 so that the checks (-180 <= min <= 0) hold again.
    auto deg = [](const Eigen::Vector3f& r) {
      return Eigen::Vector3f((r * (180.0f / kPi) * 1e4f).array().round() * 1e-4f);
    };
    jd.limit_min_deg = deg(s.limits[static_cast<size_t>(j)].min_rad);
    jd.limit_max_deg = deg(s.limits[static_cast<size_t>(j)].max_rad);
    d.joints.push_back(jd);
  }
  d.head = s.names[static_cast<size_t>(s.head)];
  d.wrist = s.names[static_cast<size_t>(s.wrist)];
  d.tip = s.names[static_cast<size_t>(s.tip)];
  const Eigen::Matrix3f head = s.head_frame_in_joint.toRotationMatrix();
  const Eigen::Matrix3f hand = s.hand_frame_in_joint.toRotationMatrix();
  d.head_frame_forward = head.col(2);
  d.head_frame_up = head.col(1);
  d.hand_frame_forward = hand.col(2);
  d.hand_frame_up = hand.col(1);
  return d;
}

inline std::string skeleton_json_text(const SkeletonDesc& d) {
  auto vec = [](const Eigen::Vector3f& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json root;
  root["format"] = kSkeletonFormat;
  root["version"] = kSkeletonFormatVersion;
  root["units"] = "m";
  root["side"] = d.side == Hand::right ? "right" : "left";
  root["effectors"] = {{"head", d.head}, {"wrist", d.wrist}, {"tip", d.tip}};
  root["head_frame"] = {{"forward", vec(d.head_frame_forward)}, {"up", vec(d.head_frame_up)}};
  root["hand_frame"] = {{"forward", vec(d.hand_frame_forward)}, {"up", vec(d.hand_frame_up)}};
  nlohmann::json joints = nlohmann::json::array();
  for (const JointDesc& j : d.joints) {
    nlohmann::json e;
    e["name"] = j.name;
    e["parent"] = j.parent.empty() ? nlohmann::json(nullptr) : nlohmann::json(j.parent);
    e["offset"] = vec(j.offset);
    e["limits"] = {{"min_deg", vec(j.limit_min_deg)}, {"max_deg", vec(j.limit_max_deg)}};
    joints.push_back(e);
  }
  root["joints"] = joints;
  return root.dump(2) + "\n";
}

inline bool write_skeleton_json(const std::string& path, const SkeletonDesc& d, std::string& error) {
  const Status written = write_file_atomically(path, skeleton_json_text(d));
  if (!written) error = written.message();
  return written.is_ok();
}

}  // namespace deixis::ik
