#pragma once
// The values a room may hold, checked in one place for the parser and for
// changes made at run time. Limits are generous for any real room and small
// enough that a fixed-capacity inference holds every valid room.
#include <cmath>
#include <cstddef>
#include <string>

#include "../features/root_frame.hpp"
#include "../io/status.hpp"
#include "object.hpp"

namespace deixis::scene {

inline constexpr int kMaxObjects = 128;             ///< objects per room
inline constexpr std::size_t kMaxIdLength = 64;     ///< bytes; [A-Za-z0-9_.:-]
inline constexpr std::size_t kMaxLabelLength = 64;  ///< bytes, no control characters
inline constexpr std::size_t kMaxNameLength = 200;  ///< bytes, no control characters
inline constexpr float kMaxCoordinateMetres = 100.0f;   ///< |x|, |y|, |z| of any point
inline constexpr float kMinHalfExtentMetres = 0.0025f;  ///< a 5 mm box edge
inline constexpr float kMaxHalfExtentMetres = 25.0f;    ///< a 50 m box edge
inline constexpr float kPositionOutsideBoxMetres = 0.01f;  ///< the target point may sit this far outside its box

inline bool valid_id(const std::string& id) noexcept {
  if (id.empty() || id.size() > kMaxIdLength) return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.' || c == ':';
    if (!ok) return false;
  }
  return true;
}

/// Non-empty (unless `may_be_empty`), at most `max` bytes, no control characters (UTF-8 passes).
inline bool valid_text(const std::string& s, std::size_t max, bool may_be_empty = false) noexcept {
  if ((!may_be_empty && s.empty()) || s.size() > max) return false;
  for (const char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  return true;
}

inline bool within_room(const Eigen::Vector3f& p) noexcept {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxCoordinateMetres;
}

/// `where` names the object in messages ("objects[2] (id 'tv')").
inline Status validate_object(const SceneObject& o, const std::string& where) {
  const auto bad = [&](const std::string& what) { return Status::error(where + ": " + what); };
  if (!valid_id(o.id))
    return bad("id must be 1 to " + std::to_string(kMaxIdLength) + " characters of A-Z a-z 0-9 _ - . :");
  if (!valid_text(o.label, kMaxLabelLength))
    return bad("label must be 1 to " + std::to_string(kMaxLabelLength) + " bytes without control characters");
  if (!within_room(o.position_world))
    return bad("position must be finite and within " + std::to_string(int(kMaxCoordinateMetres)) + " m of the origin");
  if (!within_room(o.box_world.center))
    return bad("box.center must be finite and within " + std::to_string(int(kMaxCoordinateMetres)) + " m of the origin");
  if (!o.box_world.rotation.coeffs().allFinite() || std::abs(o.box_world.rotation.norm() - 1.0f) > 1e-3f)
    return bad("box.rotation must be a unit quaternion");
  if (!o.box_world.half_extents.allFinite() || o.box_world.half_extents.minCoeff() < kMinHalfExtentMetres ||
      o.box_world.half_extents.maxCoeff() > kMaxHalfExtentMetres)
    return bad("box.size must be 0.005 to 50 m along each axis");
  if (!o.surface_normal_world.allFinite() ||
      (o.has_surface_normal() && std::abs(o.surface_normal_world.norm() - 1.0f) > 1e-3f))
    return bad("normal must be a unit vector");
  if (distance_to_box(o.box_world, o.position_world) > kPositionOutsideBoxMetres)
    return bad("position lies more than 1 cm outside the object's box");
  return Status::ok();
}

inline Status validate_placement(const RootFrame& r, const std::string& where) {
  if (!within_room(r.origin_world))
    return Status::error(where + ": position must be finite and within " + std::to_string(int(kMaxCoordinateMetres)) +
                         " m of the origin");
  if (!std::isfinite(r.yaw) || std::abs(r.yaw) > 2.0f * 3.14159265f + 1e-4f)
    return Status::error(where + ": yaw_deg must be within -360..360");
  return Status::ok();
}

}  // namespace deixis::scene
