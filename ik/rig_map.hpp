// Rig files and rig map files (JSON, formats in ik/README.md, "Humanoid rigs"):
// strict loading (unknown keys, duplicate keys, missing or mistyped fields,
// non-unit rotations are errors naming the file and the field). Needs
// nlohmann_json::nlohmann_json; the per-frame code (rig_retarget.hpp) does not.
#pragma once

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "../io/file_io.hpp"
#include "../io/json_text.hpp"
#include "../io/status.hpp"
#include "rig_retarget.hpp"
#include "rig_skeleton.hpp"
#include "skeleton.hpp"

namespace deixis::ik {

constexpr const char* kRigFormat = "deixis-rig";
constexpr const char* kRigMapFormat = "deixis-rig-map";
constexpr int kRigFormatVersion = 1;

// A rotation read from a file may be off unit length by this much (rounding
// in an exporter); beyond it, it is a wrong field, and refused.
constexpr float kRigQuaternionNormTolerance = 1e-3f;

namespace detail {

using json = nlohmann::json;

inline std::string key_list(std::initializer_list<const char*> keys) {
  std::string s;
  for (const char* k : keys) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

// Every key of `object` must be one of `keys`.
inline Status only_keys(const json& object, const std::string& where, std::initializer_list<const char*> keys) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known)
      return Status::error((where.empty() ? std::string() : where + ": ") + "unknown key '" + printable(it.key()) +
                           "' (known: " + key_list(keys) + ")");
  }
  return Status::ok();
}

inline Status header(const json& root, const char* format) {
  if (!root.contains("format") || !root["format"].is_string() || root["format"].get<std::string>() != format)
    return Status::error(std::string("format: must be \"") + format + "\"");
  if (!root.contains("version")) return Status::error("version: missing (" + std::to_string(kRigFormatVersion) + ")");
  if (!root["version"].is_number_integer()) return Status::error("version: must be an integer");
  // Compared as JSON numbers: 2^32 + 1 is not 1, and 2^64 - 1 is not shown as -1.
  if (root["version"] != json(kRigFormatVersion))
    return Status::error("version: " + printable(root["version"].dump()) +
                         " is not supported (this reader knows version " + std::to_string(kRigFormatVersion) + ")");
  return Status::ok();
}

// A JSON number as a float; false when it lies beyond float's range (the
// conversion would be undefined behaviour).
inline bool to_float(const json& j, float& out) {
  const double v = j.get<double>();
  if (!(std::fabs(v) <= 3.4028234663852886e38)) return false;
  out = static_cast<float>(v);
  return true;
}

inline Status read_vec3(const json& j, const std::string& field, Eigen::Vector3f& out) {
  if (!j.is_array() || j.size() != 3) return Status::error(field + ": must be an array of 3 numbers");
  for (std::size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) return Status::error(field + "[" + std::to_string(i) + "]: not a number");
    if (!to_float(j[i], out[static_cast<Eigen::Index>(i)]))
      return Status::error(field + "[" + std::to_string(i) + "]: " + printable(j[i].dump()) + " is out of range for a float");
  }
  if (!out.allFinite()) return Status::error(field + ": not finite (too large for a float)");
  return Status::ok();
}

// [x, y, z, w], unit length within kRigQuaternionNormTolerance, normalised.
inline Status read_quaternion(const json& j, const std::string& field, Eigen::Quaternionf& out) {
  if (!j.is_array() || j.size() != 4) return Status::error(field + ": must be a quaternion [x, y, z, w]");
  float v[4];
  for (std::size_t i = 0; i < 4; ++i) {
    if (!j[i].is_number()) return Status::error(field + "[" + std::to_string(i) + "]: not a number");
    if (!to_float(j[i], v[i]))
      return Status::error(field + "[" + std::to_string(i) + "]: " + printable(j[i].dump()) + " is out of range for a float");
  }
  out = Eigen::Quaternionf(v[3], v[0], v[1], v[2]);
  const float norm = out.norm();
  if (!(std::abs(norm - 1.0f) <= kRigQuaternionNormTolerance))
    return Status::error(field + ": not a unit quaternion [x, y, z, w] (length " + std::to_string(norm) + ")");
  out.normalize();
  return Status::ok();
}

// "+x" .. "-z" -> a signed unit vector.
inline bool parse_axis(const json& j, Eigen::Vector3f& out) {
  if (!j.is_string()) return false;
  const std::string s = j.get<std::string>();
  if (s.size() != 2 || (s[0] != '+' && s[0] != '-') || s[1] < 'x' || s[1] > 'z') return false;
  out = Eigen::Vector3f::Unit(s[1] - 'x') * (s[0] == '-' ? -1.0f : 1.0f);
  return true;
}

}  // namespace detail

// Parses rig JSON text into `out`; `source` (the file name) begins every error.
inline Status parse_rig_json(const std::string& text, const std::string& source, Rig& out) {
  using detail::json;
  out = Rig{};
  auto fail = [&](const Status& s) { out = Rig{}; return s.prefixed(source + ": "); };
  json root;
  Status st = parse_json_text(text, source, root);
  if (!st) return st;
  if (!root.is_object()) return fail(Status::error("the top level must be an object"));
  if (!(st = detail::only_keys(root, "", {"format", "version", "name", "bones"}))) return fail(st);
  if (!(st = detail::header(root, kRigFormat))) return fail(st);
  if (root.contains("name")) {
    if (!root["name"].is_string()) return fail(Status::error("name: must be a string"));
    out.name = root["name"].get<std::string>();
  }
  if (out.name.empty()) out.name = source;
  if (!root.contains("bones") || !root["bones"].is_array() || root["bones"].empty())
    return fail(Status::error("bones: missing, or not a non-empty array"));
  const json& bones = root["bones"];
  if (bones.size() > static_cast<std::size_t>(kMaxRigBones))
    return fail(Status::error("bones: " + std::to_string(bones.size()) + " bones, at most " + std::to_string(kMaxRigBones)));
  for (std::size_t i = 0; i < bones.size(); ++i) {
    const json& b = bones[i];
    const std::string at = "bones[" + std::to_string(i) + "]";
    if (!b.is_object()) return fail(Status::error(at + ": not an object"));
    if (!(st = detail::only_keys(b, at, {"name", "parent", "offset", "rotation"}))) return fail(st);
    if (!b.contains("name") || !b["name"].is_string() || b["name"].get<std::string>().empty())
      return fail(Status::error(at + ".name: must be a non-empty string"));
    const std::string name = b["name"].get<std::string>();
    const std::string field = at + " ('" + printable(name) + "')";
    if (out.find(name) >= 0) return fail(Status::error(field + ".name: a second bone of that name"));
    const std::size_t k = i;
    out.names[k] = name;
    if (!b.contains("parent")) return fail(Status::error(field + ".parent: missing (null for a root)"));
    if (b["parent"].is_null()) {
      out.parent[k] = -1;
    } else if (b["parent"].is_string()) {
      out.parent[k] = out.find(b["parent"].get<std::string>());
      if (out.parent[k] < 0)
        return fail(Status::error(field + ".parent: '" + printable(b["parent"].get<std::string>()) +
                                  "' is not a bone listed before it (parents come first)"));
    } else {
      return fail(Status::error(field + ".parent: must be a bone name or null"));
    }
    if (!b.contains("offset")) return fail(Status::error(field + ".offset: missing"));
    if (!(st = detail::read_vec3(b["offset"], field + ".offset", out.rest_offset[k]))) return fail(st);
    if (!b.contains("rotation")) return fail(Status::error(field + ".rotation: missing"));
    if (!(st = detail::read_quaternion(b["rotation"], field + ".rotation", out.rest_rotation[k]))) return fail(st);
    out.bone_count = static_cast<int>(i) + 1;  // find() sees the bones read so far
  }
  return Status::ok();
}

inline Status load_rig_json(const std::string& path, Rig& out) {
  std::string text;
  const Status st = read_file(path, text, std::size_t(16) << 20);
  if (!st) {
    out = Rig{};
    return st;
  }
  return parse_rig_json(text, path, out);
}

// Parses rig map JSON text (not yet bound to a skeleton and rig).
inline Result<RigMapDesc> parse_rig_map_json(const std::string& text, const std::string& source) {
  using detail::json;
  Result<RigMapDesc> r;
  auto fail = [&](const Status& s) {
    r.value = RigMapDesc{};
    r.status = s.prefixed(source + ": ");
    return r;
  };
  json root;
  Status st = parse_json_text(text, source, root);
  if (!st) {
    r.status = st;
    return r;
  }
  if (!root.is_object()) return fail(Status::error("the top level must be an object"));
  if (!(st = detail::only_keys(root, "", {"format", "version", "rig", "axes", "units_per_metre", "joints"}))) return fail(st);
  if (!(st = detail::header(root, kRigMapFormat))) return fail(st);
  RigMapDesc& d = r.value;
  if (!root.contains("rig") || !root["rig"].is_string()) return fail(Status::error("rig: must be the rig's name (a string)"));
  d.rig = root["rig"].get<std::string>();

  if (!root.contains("axes") || !root["axes"].is_object()) return fail(Status::error("axes: missing object"));
  const json& axes = root["axes"];
  if (!(st = detail::only_keys(axes, "axes", {"right", "up", "forward", "handedness"}))) return fail(st);
  const char* names[3] = {"right", "up", "forward"};
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3f v;
    if (!axes.contains(names[k]) || !detail::parse_axis(axes[names[k]], v))
      return fail(Status::error(std::string("axes.") + names[k] + ": must be one of \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\""));
    for (int e = 0; e < k; ++e)
      if (std::abs(d.axes.model_to_rig.col(e).dot(v)) > 0.5f)
        return fail(Status::error(std::string("axes.") + names[k] + ": the same rig axis as axes." + names[e]));
    d.axes.model_to_rig.col(k) = v;
  }
  if (!axes.contains("handedness") || !axes["handedness"].is_string() ||
      (axes["handedness"] != "left" && axes["handedness"] != "right"))
    return fail(Status::error("axes.handedness: must be \"left\" or \"right\""));
  const bool right = axes["handedness"] == "right";
  if (right != d.axes.right_handed())
    return fail(Status::error(std::string("axes.handedness: \"") + (right ? "right" : "left") +
                              "\" contradicts axes.right/up/forward, which make a " +
                              (d.axes.right_handed() ? "right" : "left") + "-handed frame"));

  if (!root.contains("units_per_metre"))
    return fail(Status::error("units_per_metre: missing (1 for metres, 100 for centimetres)"));
  if (!root["units_per_metre"].is_number()) return fail(Status::error("units_per_metre: must be a number"));
  const double units = root["units_per_metre"].get<double>();
  if (!(units >= 1e-3 && units <= 1e6))
    return fail(Status::error("units_per_metre: must be between 0.001 and 1e6"));
  d.axes.units_per_metre = static_cast<float>(units);

  if (!root.contains("joints") || !root["joints"].is_object())
    return fail(Status::error("joints: missing, or not an object {\"JointName\": {\"bone\": ...}, ...}"));
  if (root["joints"].empty()) return fail(Status::error("joints: empty"));
  const json& joints = root["joints"];
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    RigMapEntry e;
    e.joint = it.key();
    e.field = "joints." + printable(e.joint);
    const json& v = it.value();
    if (!v.is_object()) return fail(Status::error(e.field + ": must be an object {\"bone\": ...}"));
    if (!(st = detail::only_keys(v, e.field, {"bone", "rest_correction"}))) return fail(st);
    if (!v.contains("bone")) return fail(Status::error(e.field + ".bone: missing (null if the rig has no such bone)"));
    if (v["bone"].is_string() && !v["bone"].get<std::string>().empty()) {
      e.bone = v["bone"].get<std::string>();
    } else if (!v["bone"].is_null()) {
      return fail(Status::error(e.field + ".bone: must be a bone name or null"));
    }
    if (v.contains("rest_correction")) {
      const json& c = v["rest_correction"];
      if (e.bone.empty()) return fail(Status::error(e.field + ".rest_correction: given for a joint without a bone"));
      if (c.is_string()) {
        if (c != "align") return fail(Status::error(e.field + ".rest_correction: must be \"align\" or [x, y, z, w]"));
      } else {
        if (!(st = detail::read_quaternion(c, e.field + ".rest_correction", e.rest_correction))) return fail(st);
        e.has_rest_correction = true;
      }
    }
    d.joints.push_back(e);
  }
  return r;
}

inline Result<RigMapDesc> load_rig_map_json(const std::string& path) {
  std::string text;
  const Status st = read_file(path, text, std::size_t(4) << 20);
  if (!st) {
    Result<RigMapDesc> r;
    r.status = st;
    return r;
  }
  return parse_rig_map_json(text, path);
}

// Reads a rig map file and binds it to `skeleton` and `rig` (bind_rig_map).
inline Result<RigMap> load_rig_map(const std::string& path, const Skeleton& skeleton, const Rig& rig) {
  const Result<RigMapDesc> desc = load_rig_map_json(path);
  if (!desc) {
    Result<RigMap> r;
    r.status = desc.status;
    return r;
  }
  return bind_rig_map(desc.value, path, skeleton, rig);
}

}  // namespace deixis::ik
