#pragma once
// deixisd's configuration file (JSON, format "deixisd-config" version 1;
// every field is documented in service/README.md "Configuration"). Parsed
// strictly: an unknown field, a wrong type or a value out of range is an
// error naming the file and the field. Relative paths are taken from the
// configuration file's folder.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <netinet/in.h>

#include "../../engine/retargeter.hpp"
#include "../../io/status.hpp"
#include "../../scene/room.hpp"
#include "../link/link.hpp"
#include "../link/room_packet.hpp"

namespace deixis::service {

enum class SourceType { replay, udp, devices };
/// Where the user's targets come from: the session file's columns (replay
/// only; both targets as recorded, for comparisons with `deixis retarget`),
/// the control socket (an object id or a point), or the scene module's
/// inference from the user's motion.
enum class TargetSource { session, control, inferred };

struct SourceConfig {
  SourceType type = SourceType::replay;
  std::string path;        ///< replay: session CSV
  double speed = 1.0;      ///< replay: 1 real time, 2 twice as fast, 0 as fast as possible
  bool loop = false;       ///< replay: start again at the end
  sockaddr_in listen{};    ///< udp: where the XR app sends pose packets (pose_packet.hpp)
  /// devices: the Lighthouse devices (device_source.hpp); `capture` empty
  /// means live over hidapi, else a capture replayed at `speed`.
  std::string capture;
  std::string stations;      ///< devices: libsurvive configuration (default: CAPTURE.json)
  std::string head_serial, wrist_serial;
  Eigen::Vector3d head_offset_position = Eigen::Vector3d::Zero();  ///< head in the head device's frame, m
  Eigen::Quaterniond head_offset_rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d wrist_offset_position = Eigen::Vector3d::Zero();  ///< wrist in the wrist tracker's frame (strap), m
  Eigen::Quaterniond wrist_offset_rotation = Eigen::Quaterniond::Identity();
};

struct OutputConfig {
  bool udp_enabled = false;
  sockaddr_in udp{};            ///< the local renderer's address
  bool websocket_enabled = false;
  sockaddr_in websocket{};      ///< the viewer's WebSocket listen address
  double rate_hz = 60.0;        ///< display rate; 0: one output per received frame, as it arrives
  double delay_ms = 100.0;      ///< interpolation delay behind the newest frame
  double hold_ms = 250.0;       ///< after the newest frame: hold it this long
  double fade_ms = 500.0;       ///< then blend to the idle pose over this long
};

struct UserConfig {
  float height_m = 1.70f;
  float avatar_height_m = 1.70f;
  Hand hand = Hand::right;
  bool root_from_first_frame = true;
  RootFrame root_world;         ///< when not from the first frame
  ActionMode mode = ActionMode::automatic;
};

struct DaemonConfig {
  std::string path;             ///< the file it came from
  std::uint32_t site = 0;
  std::string name;
  LinkConfig link;
  std::string room_path;        ///< scene room file ("deixis-room")
  scene::Room room;
  std::vector<AvatarPlacement> placements;  ///< remote users' avatars in this room
  UserConfig user;
  TargetSource targets = TargetSource::control;
  SourceConfig source;
  std::string weights_path;     ///< empty: the built-in model
  bool ik_fabrik = false;       ///< default CCD, as `deixis retarget`
  OutputConfig output;
  std::string control_path;     ///< Unix socket; empty: none
  double metrics_log_s = 10.0;  ///< 0: never
};

/// Reads, parses and validates; the room and key files are read too.
Result<DaemonConfig> load_config(const std::string& path);
/// Parses text as if read from `path` (for tests and fuzzing; referenced files are read).
Result<DaemonConfig> parse_config(const std::string& text, const std::string& path);

}  // namespace deixis::service
