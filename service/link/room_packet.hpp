#pragma once
// The room packet (reliable channel): a site's room in the scene module's
// JSON form (scene/room_json.hpp, "deixis-room" version 1) and where each
// remote user's avatar stands in it. Sent on connect and on every change;
// the receiver retargets its user's motion into this room. Layout in
// service/README.md "Link packets". Control path: allocates.
#include <cstdint>
#include <vector>

#include "../../scene/room.hpp"
#include "packets.hpp"

namespace deixis::service {

/// Where the avatar of the user at `site` stands in the room (its root frame).
struct AvatarPlacement {
  std::uint32_t site = 0;
  RootFrame root_world;
};

struct RoomMessage {
  std::uint32_t site = 0;  ///< whose room
  std::uint64_t revision = 0;
  scene::Room room;
  std::vector<AvatarPlacement> placements;  ///< per remote site; the room's own placement for others

  /// The root of `user_site`'s avatar in this room.
  RootFrame placement_for(std::uint32_t user_site) const noexcept {
    for (const AvatarPlacement& p : placements)
      if (p.site == user_site) return p.root_world;
    return room.placement_world;
  }
};

/// Empty on failure (the room does not fit kMaxPacketBytes).
std::vector<std::uint8_t> encode_room(const RoomMessage& m, std::uint64_t sequence, std::uint64_t time_us);
/// Refuses malformed bytes or an invalid room, with the reason.
Status decode_room(const std::uint8_t* data, std::size_t size, RoomMessage& out);

}  // namespace deixis::service
