#pragma once
// Room description files (JSON, format "deixis-room" version 1; the format is
// documented in scene/README.md). The text goes through io/json_text.hpp, the
// one strict JSON reader (duplicate keys, nesting deeper than
// kMaxRoomJsonDepth, files over kMaxRoomFileBytes, numbers beyond a double:
// refused with line and column); then an unknown key, a missing field, a wrong
// type or a value outside the limits of validate.hpp is refused with a message
// naming the source, the field ("objects[2] (id 'tv'): box.size[1]") and the
// problem. No exception leaves these functions.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "../io/file_io.hpp"
#include "../io/json_text.hpp"
#include "../io/status.hpp"
#include "room.hpp"

namespace deixis::scene {

inline constexpr std::size_t kMaxRoomFileBytes = std::size_t(1) << 20;  ///< 1 MiB: about 4000 objects' worth of text
inline constexpr int kMaxRoomJsonDepth = 6;  ///< document, objects, object, box, vector: 5 used
inline constexpr const char* kRoomFormat = "deixis-room";
inline constexpr int kRoomFormatVersion = 1;

namespace detail {

// Reads one JSON object's fields, refusing unknown keys; messages carry the path.
class Fields {
 public:
  using json = nlohmann::json;
  Fields(const json& node, std::string path) : node_(node), path_(std::move(path)) {}

  Status only(std::initializer_list<const char*> allowed) const {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      bool known = false;
      for (const char* a : allowed) known = known || it.key() == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        return Status::error(at(it.key()) + ": unknown key (expected one of: " + list + ")");
      }
    }
    return Status::ok();
  }
  bool has(const char* key) const { return node_.contains(key); }
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  Status string(const char* key, std::string& out, bool required) const {
    if (!has(key)) return required ? Status::error(at(key) + ": missing") : Status::ok();
    const json& v = node_.at(key);
    if (!v.is_string()) return Status::error(at(key) + ": must be a string");
    out = v.get<std::string>();
    return Status::ok();
  }
  Status boolean(const char* key, bool& out) const {
    if (!has(key)) return Status::ok();
    const json& v = node_.at(key);
    if (!v.is_boolean()) return Status::error(at(key) + ": must be true or false");
    out = v.get<bool>();
    return Status::ok();
  }
  Status number(const char* key, double& out, bool required) const {
    if (!has(key)) return required ? Status::error(at(key) + ": missing") : Status::ok();
    return number_value(node_.at(key), at(key), out);
  }
  template <int N>
  Status vector(const char* key, Eigen::Matrix<float, N, 1>& out, bool required) const {
    if (!has(key)) return required ? Status::error(at(key) + ": missing") : Status::ok();
    const json& v = node_.at(key);
    if (!v.is_array() || v.size() != static_cast<std::size_t>(N))
      return Status::error(at(key) + ": must be an array of " + std::to_string(N) + " numbers");
    for (int k = 0; k < N; ++k) {
      double d = 0.0;
      const Status s = number_value(v[static_cast<std::size_t>(k)], at(key) + "[" + std::to_string(k) + "]", d);
      if (!s) return s;
      if (std::abs(d) > 1e6) return Status::error(at(key) + "[" + std::to_string(k) + "]: " + std::to_string(d) + " is out of range");
      out[k] = static_cast<float>(d);
    }
    return Status::ok();
  }
  Status object(const char* key, const json*& out, bool required) const {
    out = nullptr;
    if (!has(key)) return required ? Status::error(at(key) + ": missing") : Status::ok();
    const json& v = node_.at(key);
    if (!v.is_object()) return Status::error(at(key) + ": must be an object");
    out = &v;
    return Status::ok();
  }

 private:
  static Status number_value(const json& v, const std::string& where, double& out) {
    if (!v.is_number()) return Status::error(where + ": must be a number");
    out = v.get<double>();
    if (!std::isfinite(out)) return Status::error(where + ": must be finite");
    return Status::ok();
  }
  const json& node_;
  std::string path_;
};

inline constexpr double kDegreesToRadians = 3.14159265358979323846 / 180.0;

// A quaternion read from a file: within 1 % of unit length, then normalised
// (left as read when already unit to float precision, so files round-trip).
inline Status unit_quaternion(const Eigen::Vector4f& xyzw, const std::string& where, Eigen::Quaternionf& out) {
  const float n = xyzw.norm();
  if (!(std::abs(n - 1.0f) <= 0.01f)) return Status::error(where + ": must be a unit quaternion x y z w (length " + std::to_string(n) + ")");
  out = Eigen::Quaternionf(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  if (std::abs(n - 1.0f) > 1e-6f) out.normalize();
  return Status::ok();
}

inline Status read_object(const nlohmann::json& node, const std::string& where, SceneObject& o) {
  if (!node.is_object()) return Status::error(where + ": must be an object");
  Fields f(node, where);
  Status s = f.only({"id", "label", "position", "box", "normal", "pointable", "touchable"});
  if (s) s = f.string("id", o.id, true);
  if (!s) return s;
  const std::string named = where + " (id '" + o.id + "')";
  Fields g(node, named);
  if (!valid_id(o.id))
    return Status::error(g.at("id") + ": must be 1 to " + std::to_string(kMaxIdLength) + " characters of A-Z a-z 0-9 _ - . :");
  s = g.string("label", o.label, true);
  if (s && !valid_text(o.label, kMaxLabelLength))
    s = Status::error(g.at("label") + ": must be 1 to " + std::to_string(kMaxLabelLength) + " bytes without control characters");
  if (s) s = g.vector<3>("position", o.position_world, true);
  const nlohmann::json* box = nullptr;
  if (s) s = g.object("box", box, true);
  if (!s) return s;
  Fields b(*box, g.at("box"));
  s = b.only({"size", "center", "rotation", "yaw_deg"});
  Eigen::Vector3f size = Eigen::Vector3f::Zero();
  if (s) s = b.vector<3>("size", size, true);
  if (s && !(size.minCoeff() >= 2.0f * kMinHalfExtentMetres && size.maxCoeff() <= 2.0f * kMaxHalfExtentMetres))
    s = Status::error(b.at("size") + ": each edge must be 0.005 to 50 m");
  if (!s) return s;
  o.box_world.half_extents = 0.5f * size;
  o.box_world.center = o.position_world;
  if (s) s = b.vector<3>("center", o.box_world.center, false);
  if (s && b.has("rotation") && b.has("yaw_deg"))
    s = Status::error(b.at("rotation") + ": give rotation or yaw_deg, not both");
  if (s && b.has("rotation")) {
    Eigen::Vector4f q;
    s = b.vector<4>("rotation", q, true);
    if (s) s = unit_quaternion(q, b.at("rotation"), o.box_world.rotation);
  }
  if (s && b.has("yaw_deg")) {
    double yaw = 0.0;
    s = b.number("yaw_deg", yaw, true);
    if (s && !(std::abs(yaw) <= 360.0)) s = Status::error(b.at("yaw_deg") + ": must be within -360..360");
    if (s) o.box_world.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(float(yaw * kDegreesToRadians), Eigen::Vector3f::UnitY()));
  }
  if (s && g.has("normal")) {
    s = g.vector<3>("normal", o.surface_normal_world, true);
    const float n = o.surface_normal_world.norm();
    if (s && !(std::abs(n - 1.0f) <= 0.01f)) s = Status::error(g.at("normal") + ": must be a unit vector (length " + std::to_string(n) + ")");
    if (s && std::abs(n - 1.0f) > 1e-6f) o.surface_normal_world.normalize();
  }
  if (s) s = g.boolean("pointable", o.pointable);
  if (s) s = g.boolean("touchable", o.touchable);
  if (s) s = validate_object(o, named);
  return s;
}

// The shortest decimal that reads back to the same float.
inline nlohmann::json exact_number(float v) {
  char buf[32];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return nlohmann::json(std::strtod(buf, nullptr));
}

template <typename Vec>
nlohmann::json exact_array(const Vec& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k < v.size(); ++k) a.push_back(exact_number(v[k]));
  return a;
}

}  // namespace detail

/// Parses a room description. `source_name` (a file name) leads every message.
inline Result<Room> parse_room(const std::string& text, const std::string& source_name) {
  Result<Room> r;
  const std::string src = source_name + ": ";
  nlohmann::json doc;
  JsonLimits limits;
  limits.max_depth = kMaxRoomJsonDepth;
  limits.max_bytes = kMaxRoomFileBytes;
  if (Status s = parse_json_text(text, source_name, doc, limits); !s) {
    r.status = s;
    return r;
  }
  if (!doc.is_object()) {
    r.status = Status::error(src + "the document must be a JSON object");
    return r;
  }
  Room room;
  detail::Fields top(doc, "");
  Status s = top.only({"format", "version", "name", "placement", "objects"});
  std::string format;
  if (s) s = top.string("format", format, true);
  if (s && format != kRoomFormat) s = Status::error("format: is '" + format + "', expected '" + kRoomFormat + "'");
  if (s) {
    double version = 0.0;
    s = top.number("version", version, true);
    if (s && version != kRoomFormatVersion)
      s = Status::error("version: " + std::to_string(version) + " is not supported (this build reads version " +
                        std::to_string(kRoomFormatVersion) + ")");
  }
  if (s) s = top.string("name", room.name, false);
  if (s && !valid_text(room.name, kMaxNameLength, true))
    s = Status::error("name: at most " + std::to_string(kMaxNameLength) + " bytes without control characters");
  const nlohmann::json* placement = nullptr;
  if (s) s = top.object("placement", placement, true);
  if (s) {
    detail::Fields p(*placement, "placement");
    s = p.only({"position", "yaw_deg"});
    if (s) s = p.vector<3>("position", room.placement_world.origin_world, true);
    double yaw = 0.0;
    if (s) s = p.number("yaw_deg", yaw, false);
    if (s && !(std::abs(yaw) <= 360.0)) s = Status::error("placement.yaw_deg: must be within -360..360");
    room.placement_world.yaw = static_cast<float>(yaw * detail::kDegreesToRadians);
    if (s) s = validate_placement(room.placement_world, "placement");
  }
  if (s && !doc.contains("objects")) s = Status::error("objects: missing");
  if (s && !doc.at("objects").is_array()) s = Status::error("objects: must be an array");
  if (s && doc.at("objects").size() > static_cast<std::size_t>(kMaxObjects))
    s = Status::error("objects: " + std::to_string(doc.at("objects").size()) + " objects, more than the limit of " +
                      std::to_string(kMaxObjects));
  if (s) {
    const nlohmann::json& list = doc.at("objects");
    room.objects.reserve(list.size());
    for (std::size_t i = 0; i < list.size() && s; ++i) {
      SceneObject o;
      s = detail::read_object(list[i], "objects[" + std::to_string(i) + "]", o);
      if (s && room.find(o.id) >= 0)
        s = Status::error("objects[" + std::to_string(i) + "]: id '" + o.id + "' is used by objects[" +
                          std::to_string(room.find(o.id)) + "] already");
      if (s) room.objects.push_back(std::move(o));
    }
  }
  if (!s) {
    r.status = s.prefixed(src);
    return r;
  }
  r.value = std::move(room);
  return r;
}

/// Reads and parses a room file (through io/file_io.hpp).
inline Result<Room> load_room(const std::string& path) {
  std::string text;
  const Status s = read_file(path, text, kMaxRoomFileBytes);
  if (!s) {
    Result<Room> r;
    r.status = s;
    return r;
  }
  return parse_room(text, path);
}

/// The room as a description file that parse_room reads back to an equal
/// room (floats exact; the placement's yaw to within float rounding).
inline std::string room_to_json(const Room& room) {
  using nlohmann::json;
  json doc = json::object();
  doc["format"] = kRoomFormat;
  doc["version"] = kRoomFormatVersion;
  doc["name"] = room.name;
  doc["placement"] = {{"position", detail::exact_array(room.placement_world.origin_world)},
                      {"yaw_deg", static_cast<double>(room.placement_world.yaw) / detail::kDegreesToRadians}};
  json list = json::array();
  for (const SceneObject& o : room.objects) {
    json box = {{"size", detail::exact_array(Eigen::Vector3f(2.0f * o.box_world.half_extents))},
                {"center", detail::exact_array(o.box_world.center)},
                {"rotation", detail::exact_array(o.box_world.rotation.coeffs())}};
    json j = {{"id", o.id}, {"label", o.label}, {"position", detail::exact_array(o.position_world)},
              {"box", box}, {"pointable", o.pointable}, {"touchable", o.touchable}};
    if (o.has_surface_normal()) j["normal"] = detail::exact_array(o.surface_normal_world);
    list.push_back(std::move(j));
  }
  doc["objects"] = std::move(list);
  // Invalid UTF-8 in a programmatically built name or label is replaced, not thrown.
  return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

/// Writes room_to_json(room) atomically (a failure leaves any earlier file).
inline Status save_room(const std::string& path, const Room& room) {
  return write_file_atomically(path, room_to_json(room));
}

}  // namespace deixis::scene
