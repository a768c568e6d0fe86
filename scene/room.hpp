#pragma once
// A room: where the person (the user, or the avatar) stands and the objects
// around them, with the changes a live session makes (an object added,
// moved, removed). Value limits are in validate.hpp; files in room_json.hpp.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "../features/root_frame.hpp"
#include "../io/status.hpp"
#include "object.hpp"
#include "validate.hpp"

namespace deixis::scene {

/// Plain value type (copyable). `placement_world` is the person's root frame
/// in this room (paper section 4.1: the head of the upright person, heading
/// on the ground plane); room coordinates in the model's convention, metres.
struct Room {
  std::string name;
  RootFrame placement_world;
  std::vector<SceneObject> objects;  ///< ids unique; order is the file's, then additions
  /// Counts changes (add, move, remove); a holder of a copy compares it to
  /// know whether to take the room again.
  std::uint64_t revision = 0;

  /// Index of the object with this id, or -1.
  int find(const std::string& id) const noexcept {
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (objects[i].id == id) return static_cast<int>(i);
    return -1;
  }
  const SceneObject* object(const std::string& id) const noexcept {
    const int i = find(id);
    return i < 0 ? nullptr : &objects[static_cast<std::size_t>(i)];
  }
};

/// Adds an object; refused (room unchanged) when its id is taken, a value
/// is invalid, or the room is full.
inline Status add_object(Room& room, SceneObject o) {
  if (room.objects.size() >= static_cast<std::size_t>(kMaxObjects))
    return Status::error("room '" + room.name + "': already holds the limit of " + std::to_string(kMaxObjects) +
                         " objects; '" + o.id + "' not added");
  if (room.find(o.id) >= 0) return Status::error("room '" + room.name + "': an object '" + o.id + "' exists already");
  const Status s = validate_object(o, "object '" + o.id + "'");
  if (!s) return s.prefixed("room '" + room.name + "': ");
  room.objects.push_back(std::move(o));
  ++room.revision;
  return Status::ok();
}

/// Moves an object rigidly: the target point goes to `new_position_world`
/// and the box turns to `new_box_rotation_world`, keeping the target point
/// where it was in the box. Refused (room unchanged) for an unknown id or a
/// result outside the limits.
inline Status move_object(Room& room, const std::string& id, const Eigen::Vector3f& new_position_world,
                          const Eigen::Quaternionf& new_box_rotation_world) {
  const int i = room.find(id);
  if (i < 0) return Status::error("room '" + room.name + "': no object '" + id + "' to move");
  SceneObject moved = room.objects[static_cast<std::size_t>(i)];
  // The box keeps the target point where it was relative to the box.
  const Eigen::Quaternionf q = new_box_rotation_world.normalized();
  OrientedBox& box = moved.box_world;
  const Eigen::Vector3f offset_box = box.rotation.conjugate() * (box.center - moved.position_world);
  const Eigen::Quaternionf turn = q * box.rotation.conjugate();
  moved.position_world = new_position_world;
  box.center = new_position_world + q * offset_box;
  if (moved.has_surface_normal()) moved.surface_normal_world = (turn * moved.surface_normal_world).normalized();
  box.rotation = q;
  const Status s = validate_object(moved, "object '" + id + "'");
  if (!s) return s.prefixed("room '" + room.name + "': move refused: ");
  room.objects[static_cast<std::size_t>(i)] = std::move(moved);
  ++room.revision;
  return Status::ok();
}

/// Removes an object; an unknown id is an error (nothing changes).
inline Status remove_object(Room& room, const std::string& id) {
  const int i = room.find(id);
  if (i < 0) return Status::error("room '" + room.name + "': no object '" + id + "' to remove");
  room.objects.erase(room.objects.begin() + i);
  ++room.revision;
  return Status::ok();
}

}  // namespace deixis::scene
