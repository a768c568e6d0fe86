// Skeleton files (JSON, format in ik/README.md): strict loading (unknown and
// duplicate keys, wrapped versions, out-of-range numbers refused) with errors
// (io/status.hpp) that name the file, the joint or field and the problem, and
// writing (to a temporary name, then renamed).
// Needs nlohmann_json::nlohmann_json; the solver headers do not.
#pragma once

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "../io/file_io.hpp"
#include "../io/json_text.hpp"
#include "default_skeleton.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

constexpr const char* kSkeletonFormat = "deixis-skeleton";
constexpr int kSkeletonFormatVersion = 1;

// The size and depth limits of a skeleton file (ik/README.md): 32 joints
// need about 8 KB, so 1 MiB is generous; the format nests four levels.
constexpr std::size_t kMaxSkeletonFileBytes = std::size_t(1) << 20;
constexpr int kMaxSkeletonJsonDepth = 8;
// No joint of a person, nor the root's place below the eyes, is 10 m away.
constexpr float kMaxSkeletonOffsetM = 10.0f;

namespace detail {

using json = nlohmann::json;

// An object's keys must all be known: a misspelt "limits" must not leave a joint unlimited.
inline Status known_keys(const json& object, const std::string& where, std::initializer_list<const char*> keys) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) {
      std::string list;
      for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
      return Status::error(where + "unknown key '" + printable(it.key()) + "' (expected " + list + ")");
    }
  }
  return Status::ok();
}

// Three numbers; each is checked against float's range before it is converted
// (a larger double would be undefined behaviour), and against `limit`.
inline Status json_vec3(const json& j, const std::string& what, Eigen::Vector3f& out, double limit) {
  if (!j.is_array() || j.size() != 3) return Status::error(what + " must be an array of 3 numbers");
  for (size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) return Status::error(what + "[" + std::to_string(i) + "] is not a number");
    const double v = j[i].get<double>();
    if (!(std::fabs(v) <= limit))
      return Status::error(what + "[" + std::to_string(i) + "] = " + printable(j[i].dump()) + " is out of range (at most " +
                           printable(json(limit).dump()) + " in magnitude)");
    out[static_cast<Eigen::Index>(i)] = static_cast<float>(v);
  }
  return Status::ok();
}

inline Status json_frame(const json& root, const char* key, Eigen::Vector3f& forward, Eigen::Vector3f& up) {
  if (!root.contains(key)) return Status::ok();  // optional: keeps the default
  const json& f = root[key];
  if (!f.is_object() || !f.contains("forward") || !f.contains("up"))
    return Status::error(std::string(key) + " must be an object with 'forward' and 'up'");
  if (Status st = known_keys(f, std::string(key) + ": ", {"forward", "up"}); !st) return st;
  if (Status st = json_vec3(f["forward"], std::string(key) + ".forward", forward, 1e6); !st) return st;
  return json_vec3(f["up"], std::string(key) + ".up", up, 1e6);
}

}  // namespace detail

// Parses skeleton JSON text; `source` (the file name) begins every error,
// which names the field or joint and the problem in printable text.
inline Status parse_skeleton_json(const std::string& text, const std::string& source, Skeleton& out) {
  using detail::json;
  json root;
  JsonLimits limits;
  limits.max_depth = kMaxSkeletonJsonDepth;
  limits.max_bytes = kMaxSkeletonFileBytes;
  if (Status parsed = parse_json_text(text, source, root, limits); !parsed) return parsed;
  auto fail = [&](const std::string& what) { return Status::error(source + ": " + what); };
  auto failed = [&](const Status& st) { return st.prefixed(source + ": "); };
  if (!root.is_object()) return fail("the top level must be an object");
  if (Status st = detail::known_keys(root, "", {"format", "version", "units", "side", "effectors", "head_frame",
                                                "hand_frame", "joints"});
      !st)
    return failed(st);
  if (!root.contains("format") || root["format"] != kSkeletonFormat)
    return fail(std::string("'format' must be \"") + kSkeletonFormat + "\"");
  // Compared as JSON values, never narrowed: 2^32 + 1 must not read as 1.
  if (!root.contains("version") || !root["version"].is_number_integer() || root["version"] != json(kSkeletonFormatVersion))
    return fail("'version' is " + (root.contains("version") ? printable(root["version"].dump()) : std::string("missing")) +
                ", this build reads " + std::to_string(kSkeletonFormatVersion));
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
  const json& eff = root["effectors"];
  if (Status st = detail::known_keys(eff, "effectors: ", {"head", "wrist", "tip"}); !st) return failed(st);
  for (const char* key : {"head", "wrist", "tip"})
    if (!eff.contains(key) || !eff[key].is_string()) return fail(std::string("effectors.") + key + " must be a joint name");
  d.head = eff["head"].get<std::string>();
  d.wrist = eff["wrist"].get<std::string>();
  d.tip = eff["tip"].get<std::string>();
  if (Status st = detail::json_frame(root, "head_frame", d.head_frame_forward, d.head_frame_up); !st) return failed(st);
  if (Status st = detail::json_frame(root, "hand_frame", d.hand_frame_forward, d.hand_frame_up); !st) return failed(st);

  if (!root.contains("joints") || !root["joints"].is_array()) return fail("missing array 'joints'");
  const json& joints = root["joints"];
  if (joints.size() > static_cast<size_t>(kMaxJoints))
    return fail("too many joints (" + std::to_string(joints.size()) + ", at most " + std::to_string(kMaxJoints) + ")");
  for (size_t i = 0; i < joints.size(); ++i) {
    const json& j = joints[i];
    const std::string where = "joints[" + std::to_string(i) + "]";
    if (!j.is_object()) return fail(where + " is not an object");
    if (!j.contains("name") || !j["name"].is_string()) return fail(where + ".name must be a string");
    JointDesc jd;
    jd.name = j["name"].get<std::string>();
    const std::string at = "joint '" + printable(jd.name) + "'";
    // Names are written to BVH, whose tokens end at white space: no space or control byte.
    for (unsigned char c : jd.name)
      if (c <= 0x20 || c == 0x7f) return fail(where + ": name '" + printable(jd.name) + "' has a space or a control byte");
    if (Status st = detail::known_keys(j, at + ": ", {"name", "parent", "offset", "limits"}); !st) return failed(st);
    if (!j.contains("parent")) return fail(at + ": missing 'parent' (null for the root)");
    if (j["parent"].is_string())
      jd.parent = j["parent"].get<std::string>();
    else if (!j["parent"].is_null())
      return fail(at + ": 'parent' must be a joint name or null");
    if (!j.contains("offset")) return fail(at + ": missing 'offset'");
    if (Status st = detail::json_vec3(j["offset"], at + ": offset", jd.offset, kMaxSkeletonOffsetM); !st) return failed(st);
    if (j.contains("limits")) {
      const json& l = j["limits"];
      if (!l.is_object() || !l.contains("min_deg") || !l.contains("max_deg"))
        return fail(at + ": 'limits' must have 'min_deg' and 'max_deg'");
      if (Status st = detail::known_keys(l, at + ": limits: ", {"min_deg", "max_deg"}); !st) return failed(st);
      if (Status st = detail::json_vec3(l["min_deg"], at + ": limits.min_deg", jd.limit_min_deg, 180.0); !st) return failed(st);
      if (Status st = detail::json_vec3(l["max_deg"], at + ": limits.max_deg", jd.limit_max_deg, 180.0); !st) return failed(st);
    }
    d.joints.push_back(jd);
  }
  std::string error;
  if (!build_skeleton(d, source, out, error)) return Status::error(error);
  return Status::ok();
}

// Reads a skeleton file of at most kMaxSkeletonFileBytes (a directory, a FIFO
// or a larger file is refused by name) and parses it.
inline Status load_skeleton_json(const std::string& path, Skeleton& out) {
  std::string text;
  if (Status read = read_file(path, text, kMaxSkeletonFileBytes); !read) return read;
  return parse_skeleton_json(text, path, out);
}

// The same as bool and message, as the callers before io/status.hpp had them.
inline bool parse_skeleton_json(const std::string& text, const std::string& source, Skeleton& out, std::string& error) {
  const Status st = parse_skeleton_json(text, source, out);
  if (!st) error = st.message();
  return st.is_ok();
}
inline bool load_skeleton_json(const std::string& path, Skeleton& out, std::string& error) {
  const Status st = load_skeleton_json(path, out);
  if (!st) error = st.message();
  return st.is_ok();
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

inline Status write_skeleton_json(const std::string& path, const SkeletonDesc& d) {
  return write_file_atomically(path, skeleton_json_text(d));
}
inline bool write_skeleton_json(const std::string& path, const SkeletonDesc& d, std::string& error) {
  const Status written = write_skeleton_json(path, d);
  if (!written) error = written.message();
  return written.is_ok();
}

}  // namespace deixis::ik
