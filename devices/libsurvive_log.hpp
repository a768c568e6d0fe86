// libsurvive ".rec" event logs (text, usually gzipped): what libsurvive itself
// decoded from a device, one event per line, "<time> <device> <TYPE> ...".
// Read here so that such a log replays next to the USB capture it came from,
// and so that tests can compare our decoding with libsurvive's.
//
// Lines used: "<t> <dev> CONFIG <json>", "<t> <dev> W <channel> <sensor>
// <ticks> <flag>" (a Lighthouse 2 sweep; sensor is the model index, i.e.
// already mapped through the channel map), "<t> <dev> Y <channel> <ticks>
// <ootx> <g>" (a Lighthouse 2 sync), "<t> <dev> B <channel> <sensor> <ticks>
// <plane> <angle>" (the angle libsurvive computed for a sweep), "<t> <dev> POSE
// x y z qw qx qy qz" (libsurvive's pose of the device's head frame in its
// world), "<t> <channel> LH_POSE x y z qw qx qy qz <id>" (a base station's
// pose). Other lines are counted and ignored.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vive_config.hpp"

namespace deixis::devices {

struct LibsurviveSweep {
  int channel = 0;
  int sensor = 0;  ///< model index (libsurvive maps raw channels before logging)
  std::uint32_t ticks = 0;
  double time_s = 0.0;  ///< the log's host time
};

/// A sweep angle libsurvive computed ("B" line).
struct LibsurviveAngle {
  int channel = 0, sensor = 0, plane = 0;
  std::uint32_t ticks = 0;
  double angle = 0.0;  ///< rad
};

/// A pose libsurvive logged: the device's head frame (POSE) or a base station (LH_POSE), in libsurvive's world.
struct LibsurvivePose {
  double time_s = 0.0;
  int channel = -1;          ///< LH_POSE only
  std::uint32_t id = 0;      ///< LH_POSE only
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// One device's events in a log. Owns everything.
struct LibsurviveDeviceLog {
  std::string codename;
  std::optional<ViveConfig> config;
  std::vector<LibsurviveSweep> sweeps;
  std::uint64_t syncs = 0;
  std::vector<LibsurviveAngle> angles;
  std::vector<LibsurvivePose> poses;
};

struct LibsurviveLog {
  std::vector<LibsurviveDeviceLog> devices;  ///< in order of first appearance
  std::vector<LibsurvivePose> lighthouse_poses;
  std::uint64_t lines = 0, ignored_lines = 0;
};

/// True when `text` looks like a libsurvive log (first line "<number> <word> <word>").
bool looks_like_libsurvive_log(const std::string& text);

/// Parses a log held in memory; returns an empty string or what is wrong and on which line.
std::string parse_libsurvive_log(const std::string& text, LibsurviveLog& out);

}  // namespace deixis::devices
