#pragma once
// Object correspondence between the user's room and the avatar's (the
// paper's section 7 names it as assumed; here it is computed): each user
// object is matched to an avatar object with the same id; failing that, to
// an avatar object with the same label (case-insensitive ASCII), the one
// nearest to where the user's object is relative to the user's body (root
// frames), so that "the lamp on my left" stays on the left when it can;
// failing that, to none. A user target on an unmatched object is placed at
// the same place relative to the avatar's body as it is to the user's
// (map_target): the avatar then points or reaches in the user's direction,
// at nothing in its room, rather than freezing, and the match kind `none`
// lets the application show that. Several user objects may share one avatar
// counterpart by label (two chairs here, one there).
#include <array>
#include <cctype>
#include <string>

#include "room.hpp"

namespace deixis::scene {

enum class MatchKind { by_id, by_label, none };

inline constexpr const char* match_kind_name(MatchKind k) noexcept {
  return k == MatchKind::by_id ? "id" : (k == MatchKind::by_label ? "label" : "none");
}

struct ObjectMatch {
  int avatar_object = -1;  ///< index into the avatar room's objects; -1 for none
  MatchKind kind = MatchKind::none;
};

inline bool same_label(const std::string& a, const std::string& b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

/// The match of every user object (by index) to the avatar room. Fixed
/// capacity (kMaxObjects): building it allocates nothing, so a session can
/// rebuild it on a room change. Valid for the rooms' revisions it was built from.
class Correspondence {
 public:
  Correspondence() = default;
  Correspondence(const Room& user_room, const Room& avatar_room) noexcept { build(user_room, avatar_room); }

  void build(const Room& user_room, const Room& avatar_room) noexcept {
    count_ = static_cast<int>(std::min<std::size_t>(user_room.objects.size(), kMaxObjects));
    for (int i = 0; i < count_; ++i) {
      const SceneObject& u = user_room.objects[static_cast<std::size_t>(i)];
      ObjectMatch m;
      const int by_id = avatar_room.find(u.id);
      if (by_id >= 0) {
        m.avatar_object = by_id;
        m.kind = MatchKind::by_id;
      } else {
        const Eigen::Vector3f u_root = user_room.placement_world.point_to_root(u.position_world);
        float best = 0.0f;
        for (std::size_t j = 0; j < avatar_room.objects.size(); ++j) {
          const SceneObject& a = avatar_room.objects[j];
          if (!same_label(a.label, u.label)) continue;
          const float d = (avatar_room.placement_world.point_to_root(a.position_world) - u_root).squaredNorm();
          if (m.avatar_object < 0 || d < best) {
            best = d;
            m.avatar_object = static_cast<int>(j);
            m.kind = MatchKind::by_label;
          }
        }
      }
      matches_[static_cast<std::size_t>(i)] = m;
    }
    user_placement_ = user_room.placement_world;
    avatar_placement_ = avatar_room.placement_world;
  }

  int size() const noexcept { return count_; }
  /// The match of user object `i`; `none` for an index out of range.
  ObjectMatch match(int user_object) const noexcept {
    return user_object >= 0 && user_object < count_ ? matches_[static_cast<std::size_t>(user_object)] : ObjectMatch{};
  }
  const RootFrame& user_placement() const noexcept { return user_placement_; }
  const RootFrame& avatar_placement() const noexcept { return avatar_placement_; }

 private:
  int count_ = 0;
  std::array<ObjectMatch, kMaxObjects> matches_{};
  RootFrame user_placement_, avatar_placement_;
};

/// A point on (or in) one object carried to the same normalised box
/// coordinates of another: a touch on the top-left corner of the user's
/// table lands on the top-left corner of the avatar's table, whatever their
/// sizes and orientations.
inline Eigen::Vector3f map_box_point(const SceneObject& from, const SceneObject& to,
                                     const Eigen::Vector3f& point_from_world) noexcept {
  return from_box_normalized(to.box_world, to_box_normalized(from.box_world, point_from_world));
}

/// The point at the same place relative to the avatar's root as
/// `user_point_world` is to the user's root (the fallback for `none`).
inline Eigen::Vector3f same_place_for_avatar(const RootFrame& user_root_world, const RootFrame& avatar_root_world,
                                             const Eigen::Vector3f& user_point_world) noexcept {
  return avatar_root_world.point_to_world(user_root_world.point_to_root(user_point_world));
}

}  // namespace deixis::scene
