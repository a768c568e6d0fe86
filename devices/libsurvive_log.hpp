// libsurvive ".rec" event logs (text, usually gzipped): what libsurvive itself
// decoded from a device, one event per line, "<time> <device> <TYPE> ...".
// Read here so that such a log replays next to the USB capture it came from,
// and so that tests can compare our decoding with libsurvive's.
//
// Lines used: "<t> <dev> CONFIG <json>", "<t> <dev> W <channel> <sensor>
// <ticks> <flag>" (a Lighthouse 2 sweep; sensor is the model index, i.e.
// already mapped through the channel map), "<t> <dev> Y <channel> <ticks>
// <ootx> <g>" (a Lighthouse 2 sync). Other lines are counted and ignored.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vive_config.hpp"

namespace deixis::devices {

struct LibsurviveSweep {
  int channel = 0;
  int sensor = 0;  ///< model index (libsurvive maps raw channels before logging)
  std::uint32_t ticks = 0;
};

/// One device's events in a log. Owns everything.
struct LibsurviveDeviceLog {
  std::string codename;
  std::optional<ViveConfig> config;
  std::vector<LibsurviveSweep> sweeps;
  std::uint64_t syncs = 0;
};

struct LibsurviveLog {
  std::vector<LibsurviveDeviceLog> devices;  ///< in order of first appearance
  std::uint64_t lines = 0, ignored_lines = 0;
};

/// True when `text` looks like a libsurvive log (first line "<number> <word> <word>").
bool looks_like_libsurvive_log(const std::string& text);

/// Parses a log held in memory; returns an empty string or what is wrong and on which line.
std::string parse_libsurvive_log(const std::string& text, LibsurviveLog& out);

}  // namespace deixis::devices
