#pragma once
// The application packets carried inside ENet between two deixisd (the inner
// layer; service/README.md "Link packets" has the byte layouts). Every
// packet starts with magic, version, type, payload length, the sender's
// per-type sequence number and time stamp. Decoders take untrusted bytes
// and refuse (false) anything short, long, out of range or not finite.
// Encoding and decoding of motion never allocate.
#include <array>
#include <cstddef>
#include <cstdint>

#include "../../features/handedness.hpp"
#include "../../features/pose.hpp"

namespace deixis::service {

inline constexpr std::uint8_t kPacketMagic[4] = {'D', 'X', 'P', 'K'};
inline constexpr std::uint8_t kPacketVersion = 1;
inline constexpr std::size_t kPacketHeaderBytes = 24;
inline constexpr int kMaxAvatarJoints = 32;  ///< = ik::kMaxJoints
inline constexpr std::size_t kMaxPacketBytes = 16384;  ///< rooms: 128 objects fit

/// ENet channels: motion goes sequenced-unreliable, the rest reliable in order.
inline constexpr std::uint8_t kChannelMotion = 0;
inline constexpr std::uint8_t kChannelReliable = 1;

enum class PacketType : std::uint8_t { hello = 1, room = 2, motion = 3 };

struct PacketHeader {
  PacketType type = PacketType::hello;
  std::uint16_t payload_bytes = 0;
  std::uint64_t sequence = 0;  ///< per sender and type, from 1
  std::uint64_t time_us = 0;   ///< sender's CLOCK_REALTIME when encoded
};

/// Sent reliably on connect: who the sender is and what its avatar looks like.
struct Hello {
  std::uint32_t site = 0;
  char name[32] = {};
  float avatar_height_m = 1.70f;  ///< the sender's user's avatar (for the receiver's skeleton names)
  Hand hand = Hand::right;
  std::uint8_t joint_count = 0;
};

/// One frame of a user's avatar, already placed in the receiver's room
/// (model convention, metres; rotations unit, x y z w). `joint_local` are
/// the skeleton's local rotations (ik::SkeletonPose::local_rotation), the
/// root joint relative to `root_world`. Plain value, fixed size.
struct AvatarFrame {
  std::uint32_t user_site = 0;  ///< whose avatar
  std::uint64_t frame = 0;      ///< the source's frame number
  double sample_time_s = 0.0;   ///< the sample's time on the sender's monotonic clock
  double source_time_s = 0.0;   ///< the sample's time on its source's clock (session CSV, XR app)
  std::uint64_t input_us = 0;   ///< sender's CLOCK_REALTIME when the sample reached it (latency)
  std::uint8_t action = 0;      ///< 0 pointing, 1 touching
  Pose head_world, hand_world;
  Eigen::Vector3f tip_world = Eigen::Vector3f::Zero();
  Pose root_world;
  Eigen::Vector3f ik_tip_world = Eigen::Vector3f::Zero(), ik_head_world = Eigen::Vector3f::Zero();
  std::uint8_t joint_count = 0;
  std::array<Eigen::Quaternionf, kMaxAvatarJoints> joint_local;

  AvatarFrame() { joint_local.fill(Eigen::Quaternionf::Identity()); }
  bool all_finite() const noexcept;
};

/// Writes header + payload; returns the packet size, 0 if it does not fit.
std::size_t encode_hello(const Hello& h, std::uint64_t sequence, std::uint64_t time_us, std::uint8_t* out,
                         std::size_t capacity) noexcept;
std::size_t encode_motion(const AvatarFrame& f, std::uint64_t sequence, std::uint64_t time_us, std::uint8_t* out,
                          std::size_t capacity) noexcept;

/// The header alone; false when malformed (magic, version, type, length).
bool decode_header(const std::uint8_t* data, std::size_t size, PacketHeader& h) noexcept;
bool decode_hello(const std::uint8_t* data, std::size_t size, Hello& out) noexcept;
bool decode_motion(const std::uint8_t* data, std::size_t size, AvatarFrame& out) noexcept;

struct ByteWriter;
struct ByteReader;
/// The avatar frame's bytes, shared by the motion packet and the renderer output.
void write_avatar_payload(ByteWriter& w, const AvatarFrame& f) noexcept;
bool read_avatar_payload(ByteReader& r, AvatarFrame& out) noexcept;

/// Helpers shared with the room packet.
void write_packet_header(PacketType type, std::size_t payload, std::uint64_t sequence, std::uint64_t time_us,
                         std::uint8_t* out) noexcept;
bool unit_quaternion(const Eigen::Quaternionf& q) noexcept;

}  // namespace deixis::service
