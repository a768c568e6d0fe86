// Lighthouse base stations: their factory calibration (the "fcal" terms of
// each rotor or sweep plane, sent in the OOTX data stream) and their pose in
// the tracking world.
//
// Frames:
//  - station frame: right-handed, origin at the rotor centre, y up when the
//    station stands upright, the station looks along -z (a point in front has
//    z < 0), x to the left as seen facing the station. This is the frame the
//    calibration terms are defined in (the same as libsurvive's).
//  - world: the frame the base-station poses are given in. From libsurvive's
//    configuration (.json) that is libsurvive's world: right-handed, z up
//    (gravity along -z), metres.
// Angles in radians, positions in metres.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/status.hpp"
#include "pose.hpp"

namespace deixis::devices {

/// One sweep plane's calibration terms (Lighthouse 2: the two laser planes of
/// the one rotor; Lighthouse 1: the horizontal and the vertical rotor).
struct SweepCalibration {
  double phase = 0.0;              ///< rad, angle offset
  double tilt = 0.0;               ///< rad, plane tilt (Lighthouse 2: added to +-30 deg)
  double curve = 0.0;              ///< plane curvature
  double gibbous_phase = 0.0;      ///< rad
  double gibbous_magnitude = 0.0;  ///< rad, amplitude of the once-per-turn error
  double ogee_phase = 0.0;         ///< rad (Lighthouse 2 only)
  double ogee_magnitude = 0.0;     ///< Lighthouse 2 only
};

/// Which generation a station is: 1 (two rotors, sync flashes, 60 Hz) or 2
/// (one rotor with two slanted planes, ~50 Hz, channel per station).
enum class LighthouseGeneration : std::uint8_t { unknown = 0, lh1 = 1, lh2 = 2 };

/// One base station. Owns its values.
struct BaseStation {
  int index = -1;         ///< position in the configuration file ("lighthouseN")
  int channel = -1;       ///< Lighthouse 2: the channel (libsurvive "mode", 0..15); Lighthouse 1: mode (0 A, 1 B, 2 C)
  std::uint32_t id = 0;   ///< the station's unique id (from OOTX or the file)
  std::array<SweepCalibration, 2> calibration{};  ///< [0]: plane / rotor 0 (x), [1]: plane / rotor 1 (y)
  bool has_calibration = false;
  Pose station_world;     ///< maps station-frame points into the world
  bool has_pose = false;
  Eigen::Vector3d up_station = Eigen::Vector3d::Zero();  ///< OOTX accelerometer direction, station frame (zero if unknown)
};

/// libsurvive's configuration file (the captures' companion ".json"): a list of
/// `"key":value` entries without enclosing braces or separating commas, with a
/// `"lighthouseN":{ ... }` object per base station (index, id, mode, pose as
/// x y z qw qx qy qz, fcalphase / fcaltilt / fcalcurve / fcalgibpha / fcalgibmag /
/// fcalogeephase / fcalogeemag as two numbers each, OOTXSet, PositionSet).
/// Stations are returned in index order. Errors name the line.
Result<std::vector<BaseStation>> parse_libsurvive_config(const std::string& text);

/// Reads and parses `path` (through io/file_io.hpp); errors name the file.
Result<std::vector<BaseStation>> load_libsurvive_config(const std::string& path);

/// The station with this channel (Lighthouse 2) or mode (Lighthouse 1); nullptr if none.
const BaseStation* find_station(const std::vector<BaseStation>& stations, int channel);

}  // namespace deixis::devices
