#include "config.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "../../io/file_io.hpp"
#include "../../scene/room_json.hpp"

namespace deixis::service {

namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

// Field access that names the field on every error ("link.peers[1].address: ...").
class Node {
 public:
  Node(const json& j, std::string where) : j_(j), where_(std::move(where)) {}
  const std::string& where() const { return where_; }
  std::string field(const char* k) const { return where_.empty() ? k : where_ + "." + k; }
  bool has(const char* k) const { return j_.is_object() && j_.contains(k); }
  const json& at(const char* k) const { return j_.at(k); }

  Status only(std::initializer_list<const char*> allowed) const {
    if (!j_.is_object()) return Status::error((where_.empty() ? "the document" : where_) + ": must be a JSON object");
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) return Status::error(field(it.key().c_str()) + ": unknown field");
    }
    return Status::ok();
  }
  Status string(const char* k, std::string& out, bool required) const {
    if (!has(k)) return required ? Status::error(field(k) + ": missing") : Status::ok();
    if (!at(k).is_string()) return Status::error(field(k) + ": must be a string");
    out = at(k).get<std::string>();
    return Status::ok();
  }
  Status number(const char* k, double& out, bool required, double lo, double hi) const {
    if (!has(k)) return required ? Status::error(field(k) + ": missing") : Status::ok();
    if (!at(k).is_number()) return Status::error(field(k) + ": must be a number");
    const double v = at(k).get<double>();
    if (!std::isfinite(v) || v < lo || v > hi)
      return Status::error(field(k) + ": " + at(k).dump() + " is outside " + json(lo).dump() + ".." + json(hi).dump());
    out = v;
    return Status::ok();
  }
  Status boolean(const char* k, bool& out) const {
    if (!has(k)) return Status::ok();
    if (!at(k).is_boolean()) return Status::error(field(k) + ": must be true or false");
    out = at(k).get<bool>();
    return Status::ok();
  }
  Status vec3(const char* k, Eigen::Vector3f& out, bool required) const {
    if (!has(k)) return required ? Status::error(field(k) + ": missing") : Status::ok();
    const json& a = at(k);
    if (!a.is_array() || a.size() != 3) return Status::error(field(k) + ": must be an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      if (!a[std::size_t(i)].is_number()) return Status::error(field(k) + ": must be an array of 3 numbers");
      const double v = a[std::size_t(i)].get<double>();
      if (!std::isfinite(v) || std::abs(v) > 1e4) return Status::error(field(k) + ": values must be within 10 km");
      out(i) = float(v);
    }
    return Status::ok();
  }
  Status address(const char* k, sockaddr_in& out, bool required, bool* present = nullptr) const {
    std::string text;
    Status s = string(k, text, required);
    if (!s || text.empty()) return s;
    if (present) *present = true;
    s = parse_address(text, out);
    return s ? s : s.prefixed(field(k) + ": ");
  }

 private:
  const json& j_;
  std::string where_;
};

std::string folder_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}
std::string resolve(const std::string& base, const std::string& p) {
  return p.empty() || p[0] == '/' ? p : folder_of(base) + p;
}

// A rigid offset between a device and the body part it is worn on: within
// 0.5 m, a unit quaternion [x, y, z, w].
Status device_offset(const Node& n, Eigen::Vector3d& position, Eigen::Quaterniond& rotation) {
  Status s = n.only({"position", "rotation"});
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  if (s) s = n.vec3("position", p, false);
  if (s && p.norm() > 0.5f) s = Status::error(n.field("position") + ": an offset of more than 0.5 m is not a mounting");
  position = p.cast<double>();
  if (!s || !n.has("rotation")) return s;
  const json& a = n.at("rotation");
  if (!a.is_array() || a.size() != 4) return Status::error(n.field("rotation") + ": must be [x, y, z, w]");
  double q[4];
  for (int i = 0; i < 4; ++i) {
    if (!a[std::size_t(i)].is_number()) return Status::error(n.field("rotation") + ": must be [x, y, z, w]");
    q[i] = a[std::size_t(i)].get<double>();
    if (!std::isfinite(q[i])) return Status::error(n.field("rotation") + ": must be finite");
  }
  rotation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
  if (std::abs(rotation.norm() - 1.0) > 1e-3)
    return Status::error(n.field("rotation") + ": not a unit quaternion (norm " + json(rotation.norm()).dump() + ")");
  rotation.normalize();
  return Status::ok();
}

Status root_frame(const Node& n, RootFrame& out) {
  Status s = n.only({"position", "yaw_deg"});
  if (s) s = n.vec3("position", out.origin_world, true);
  double yaw = 0.0;
  if (s) s = n.number("yaw_deg", yaw, false, -360.0, 360.0);
  out.yaw = float(yaw * kPi / 180.0);
  return s;
}

Status parse(const json& doc, const std::string& path, DaemonConfig& c) {
  Node top(doc, "");
  Status s = top.only({"format", "version", "site", "key_file", "link", "room", "avatar_placements", "user",
                       "targets", "source", "weights", "ik", "output", "control", "metrics_log_s"});
  std::string text;
  if (s) s = top.string("format", text, true);
  if (s && text != "deixisd-config") s = Status::error("format: is '" + text + "', expected 'deixisd-config'");
  double v = 0;
  if (s) s = top.number("version", v, true, 1, 1);
  if (!s) return s;

  if (!top.has("site")) return Status::error("site: missing");
  Node site(top.at("site"), "site");
  s = site.only({"id", "name"});
  if (s) s = site.number("id", v, true, 1, 4294967295.0);
  if (s && v != std::floor(v)) s = Status::error("site.id: must be a whole number");
  c.site = std::uint32_t(v);
  if (s) s = site.string("name", c.name, false);
  if (s && c.name.size() > 31) s = Status::error("site.name: at most 31 bytes");
  if (!s) return s;

  std::string key_file;
  s = top.string("key_file", key_file, true);
  if (!s) return s;
  std::string key_text;
  s = read_file(resolve(path, key_file), key_text, 4096);
  if (s) s = parse_psk_hex(key_text, c.link.psk);
  if (!s) return s.prefixed("key_file: ");

  if (!top.has("link")) return Status::error("link: missing");
  Node link(top.at("link"), "link");
  s = link.only({"listen", "peers", "peer_timeout_ms", "reconnect_ms"});
  if (s) s = link.address("listen", c.link.listen, true);
  if (s) s = link.number("peer_timeout_ms", v = 5000, false, 200, 60000);
  c.link.peer_timeout_ms = std::uint32_t(v);
  if (s) s = link.number("reconnect_ms", v = 250, false, 10, 60000);
  c.link.reconnect_ms = std::uint32_t(v);
  if (s && (!link.has("peers") || !link.at("peers").is_array() || link.at("peers").empty() || link.at("peers").size() > kMaxLinkPeers))
    s = Status::error("link.peers: must be an array of 1 to " + std::to_string(kMaxLinkPeers) + " peers");
  if (!s) return s;
  c.link.site = c.site;
  for (std::size_t i = 0; i < link.at("peers").size(); ++i) {
    Node p(link.at("peers")[i], "link.peers[" + std::to_string(i) + "]");
    LinkPeerConfig pc;
    s = p.only({"id", "name", "address"});
    if (s) s = p.number("id", v, true, 1, 4294967295.0);
    pc.site = std::uint32_t(v);
    if (s && pc.site == c.site) s = Status::error(p.field("id") + ": is this site's own id");
    for (const LinkPeerConfig& other : c.link.peers)
      if (s && other.site == pc.site) s = Status::error(p.field("id") + ": used by another peer already");
    if (s) s = p.string("name", pc.name, false);
    if (s) s = p.address("address", pc.address, true);
    if (!s) return s;
    c.link.peers.push_back(pc);
  }

  std::string room_path;
  s = top.string("room", room_path, true);
  if (!s) return s;
  c.room_path = resolve(path, room_path);
  Result<scene::Room> room = scene::load_room(c.room_path);
  if (!room) return room.status.prefixed("room: ");
  c.room = std::move(room.value);

  if (top.has("avatar_placements")) {
    const json& a = top.at("avatar_placements");
    if (!a.is_array()) return Status::error("avatar_placements: must be an array");
    for (std::size_t i = 0; i < a.size(); ++i) {
      Node p(a[i], "avatar_placements[" + std::to_string(i) + "]");
      s = p.only({"site", "position", "yaw_deg"});
      AvatarPlacement ap;
      if (s) s = p.number("site", v, true, 1, 4294967295.0);
      ap.site = std::uint32_t(v);
      if (s) s = p.vec3("position", ap.root_world.origin_world, true);
      double yaw = 0;
      if (s) s = p.number("yaw_deg", yaw, false, -360, 360);
      ap.root_world.yaw = float(yaw * kPi / 180.0);
      if (!s) return s;
      c.placements.push_back(ap);
    }
  }

  if (top.has("user")) {
    Node u(top.at("user"), "user");
    s = u.only({"height_m", "avatar_height_m", "handedness", "root", "mode"});
    v = 1.70;
    if (s) s = u.number("height_m", v, false, 0.5, 2.5);
    c.user.height_m = float(v);
    if (s) s = u.number("avatar_height_m", v, false, 0.5, 2.5);
    c.user.avatar_height_m = float(v);
    if (s) s = u.string("handedness", text = "right", false);
    if (s && text != "right" && text != "left") s = Status::error("user.handedness: '" + text + "' is neither right nor left");
    c.user.hand = text == "left" ? Hand::left : Hand::right;
    if (s) s = u.string("mode", text = "auto", false);
    if (s && text != "auto" && text != "pointing" && text != "touching")
      s = Status::error("user.mode: '" + text + "': use auto, pointing or touching");
    c.user.mode = text == "pointing" ? ActionMode::pointing : text == "touching" ? ActionMode::touching : ActionMode::automatic;
    if (s && u.has("root")) {
      if (u.at("root").is_string()) {
        if (u.at("root").get<std::string>() != "first_frame") s = Status::error("user.root: a string must be 'first_frame'");
      } else {
        c.user.root_from_first_frame = false;
        s = root_frame(Node(u.at("root"), "user.root"), c.user.root_world);
      }
    }
    if (!s) return s;
  }

  s = top.string("targets", text = "control", false);
  if (s && text != "session" && text != "control" && text != "inferred")
    s = Status::error("targets: '" + text + "': use session, control or inferred");
  c.targets = text == "session" ? TargetSource::session : text == "inferred" ? TargetSource::inferred : TargetSource::control;
  if (!s) return s;

  if (!top.has("source")) return Status::error("source: missing");
  Node src(top.at("source"), "source");
  s = src.string("type", text, true);
  if (!s) return s;
  if (text == "replay") {
    c.source.type = SourceType::replay;
    s = src.only({"type", "path", "speed", "loop"});
    if (s) s = src.string("path", c.source.path, true);
    c.source.path = resolve(path, c.source.path);
    if (s) s = src.number("speed", c.source.speed, false, 0, 100);
    if (s) s = src.boolean("loop", c.source.loop);
  } else if (text == "udp") {
    c.source.type = SourceType::udp;
    s = src.only({"type", "listen"});
    if (s) s = src.address("listen", c.source.listen, true);
  } else if (text == "devices") {
    c.source.type = SourceType::devices;
    s = src.only({"type", "head", "wrist", "stations", "capture", "speed", "head_offset", "wrist_offset"});
    if (s) s = src.string("head", c.source.head_serial, true);
    if (s) s = src.string("wrist", c.source.wrist_serial, true);
    if (s) s = src.string("stations", c.source.stations, false);
    if (s) s = src.string("capture", c.source.capture, false);
    if (s && c.source.stations.empty() && c.source.capture.empty())
      s = Status::error("source.stations: missing (live devices need the base stations' libsurvive configuration)");
    c.source.stations = resolve(path, c.source.stations);
    c.source.capture = resolve(path, c.source.capture);
    if (s && src.has("speed") && c.source.capture.empty()) s = Status::error("source.speed: only with source.capture");
    if (s) s = src.number("speed", c.source.speed, false, 0, 100);
    if (s && src.has("head_offset"))
      s = device_offset(Node(src.at("head_offset"), "source.head_offset"), c.source.head_offset_position,
                        c.source.head_offset_rotation);
    if (s && src.has("wrist_offset"))
      s = device_offset(Node(src.at("wrist_offset"), "source.wrist_offset"), c.source.wrist_offset_position,
                        c.source.wrist_offset_rotation);
  } else {
    s = Status::error("source.type: '" + text + "': use replay, udp or devices");
  }
  if (s && c.targets == TargetSource::session && c.source.type != SourceType::replay)
    s = Status::error("targets: 'session' needs source.type 'replay' (the targets come from the session's columns)");
  if (!s) return s;

  s = top.string("weights", c.weights_path, false);
  c.weights_path = resolve(path, c.weights_path);
  if (s) s = top.string("ik", text = "ccd", false);
  if (s && text != "ccd" && text != "fabrik") s = Status::error("ik: '" + text + "': use ccd or fabrik");
  c.ik_fabrik = text == "fabrik";
  if (!s) return s;

  if (top.has("output")) {
    Node o(top.at("output"), "output");
    s = o.only({"udp", "websocket", "rate_hz", "delay_ms", "hold_ms", "fade_ms"});
    if (s) s = o.address("udp", c.output.udp, false, &c.output.udp_enabled);
    if (s) s = o.address("websocket", c.output.websocket, false, &c.output.websocket_enabled);
    if (s) s = o.number("rate_hz", c.output.rate_hz, false, 0, 1000);
    if (s && c.output.rate_hz > 0 && c.output.rate_hz < 1) s = Status::error("output.rate_hz: must be 0 or 1..1000");
    if (s) s = o.number("delay_ms", c.output.delay_ms, false, 0, 2000);
    if (s) s = o.number("hold_ms", c.output.hold_ms, false, 0, 10000);
    if (s) s = o.number("fade_ms", c.output.fade_ms, false, 0, 10000);
    if (!s) return s;
  }
  s = top.string("control", c.control_path, false);
  if (s && !c.control_path.empty()) c.control_path = resolve(path, c.control_path);
  if (s && c.control_path.size() > 100) s = Status::error("control: the socket path is longer than 100 bytes");
  if (s) s = top.number("metrics_log_s", c.metrics_log_s, false, 0, 86400);
  return s;
}

}  // namespace

Result<DaemonConfig> parse_config(const std::string& text, const std::string& path) {
  Result<DaemonConfig> r;
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) {
    r.status = Status::error(path + ": not valid JSON");
    return r;
  }
  r.value.path = path;
  const Status s = parse(doc, path, r.value);
  if (!s) r.status = s.prefixed(path + ": ");
  return r;
}

Result<DaemonConfig> load_config(const std::string& path) {
  std::string text;
  const Status s = read_file(path, text, std::size_t(1) << 20);
  if (!s) {
    Result<DaemonConfig> r;
    r.status = s;
    return r;
  }
  return parse_config(text, path);
}

}  // namespace deixis::service
