#pragma once
// The pose packet an XR app sends to deixisd's `udp` source: one tracked
// sample of the local user (service/README.md "Pose packet", 104 bytes,
// little-endian). The convention flag says how the app's coordinates are
// meant; decode_pose_packet converts them to the model's once, here.
#include <cstddef>
#include <cstdint>

#include "../../engine/retargeter.hpp"

namespace deixis::service {

inline constexpr std::uint8_t kPoseMagic[4] = {'D', 'X', 'P', 'O'};
inline constexpr std::uint8_t kPoseVersion = 1;
inline constexpr std::size_t kPosePacketBytes = 104;

enum class PoseConvention : std::uint8_t {
  model = 0,   ///< left-handed, y up, z forward, metres (Unity's)
  openxr = 1,  ///< right-handed, y up, -z forward, metres (OpenXR, OpenVR, SteamVR)
  unreal = 2,  ///< left-handed, z up, x forward, centimetres
};

struct PoseSample {
  std::uint64_t sequence = 0;
  double time_s = 0.0;  ///< on the app's clock
  TrackingSample_world user;  ///< converted to the model's convention
  bool has_target = false;
  Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();
};

/// Writes a packet from model-convention values (for tests and examples).
std::size_t encode_pose_packet(const PoseSample& s, std::uint8_t* out, std::size_t capacity) noexcept;
/// False for a wrong size, magic, version or convention, a non-finite value,
/// a coordinate beyond 1 km, or a quaternion more than 1 % off unit length.
bool decode_pose_packet(const std::uint8_t* data, std::size_t size, PoseSample& out) noexcept;

}  // namespace deixis::service
