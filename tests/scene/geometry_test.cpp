// Box geometry and object correspondence on cases worked out by hand.
#include <catch2/catch.hpp>

#include "scene/correspondence.hpp"

using namespace deixis::scene;
using Eigen::Vector3f;

namespace {
const float kPi = 3.14159265f;

OrientedBox box(Vector3f center, Vector3f half, float yaw_deg) {
  OrientedBox b;
  b.center = center;
  b.half_extents = half;
  b.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(yaw_deg * kPi / 180.0f, Vector3f::UnitY()));
  return b;
}

SceneObject object(const std::string& id, const std::string& label, Vector3f p) {
  SceneObject o;
  o.id = id;
  o.label = label;
  o.position_world = p;
  o.box_world.center = p;
  return o;
}
}  // namespace

TEST_CASE("normalised box coordinates: corners, centre, and a turned box", "[scene][geometry]") {
  // Yaw 90: the box's x axis is the room's +x turned about +y, i.e. -z... (R_y(90) x = -z).
  const OrientedBox b = box(Vector3f(1, 2, 3), Vector3f(0.5f, 0.25f, 0.1f), 90);
  CHECK(to_box_normalized(b, b.center).isZero(1e-6f));
  // Box-frame corner (+h.x, +h.y, +h.z) sits at centre + R (0.5, 0.25, 0.1) = centre + (0.1, 0.25, -0.5).
  CHECK(from_box_normalized(b, Vector3f(1, 1, 1)).isApprox(Vector3f(1.1f, 2.25f, 2.5f), 1e-5f));
  CHECK(to_box_normalized(b, Vector3f(1.1f, 2.25f, 2.5f)).isApprox(Vector3f(1, 1, 1), 1e-5f));
  // Twice as far as the corner: 2 in each coordinate.
  CHECK(to_box_normalized(b, Vector3f(1.2f, 2.5f, 2.0f)).isApprox(Vector3f(2, 2, 2), 1e-5f));
}

TEST_CASE("a touch point maps to the same place on the corresponding object", "[scene][geometry]") {
  SceneObject user_table = object("table", "table", Vector3f(0, 0.75f, 1));
  user_table.box_world = box(Vector3f(0, 0.7f, 1), Vector3f(0.6f, 0.05f, 0.4f), 0);
  SceneObject avatar_table = object("table", "table", Vector3f(3, 0.8f, -2));
  avatar_table.box_world = box(Vector3f(3, 0.75f, -2), Vector3f(1.0f, 0.05f, 0.5f), 90);
  // The top-front-left corner of the user's table (x -0.6, y +0.05, z -0.4 in its frame).
  const Vector3f corner_user(-0.6f, 0.75f, 0.6f);
  // Onto the avatar's: (-1, +1, -1) of a box turned 90 deg: R (-1.0, 0.05, -0.5) = (-0.5, 0.05, 1.0).
  CHECK(map_box_point(user_table, avatar_table, corner_user).isApprox(Vector3f(2.5f, 0.8f, -1.0f), 1e-5f));
  // The centre of the top face stays the centre of the top face.
  CHECK(map_box_point(user_table, avatar_table, Vector3f(0, 0.75f, 1)).isApprox(Vector3f(3, 0.8f, -2), 1e-5f));
  // A round trip returns the point.
  const Vector3f p(0.2f, 0.72f, 1.1f);
  CHECK(map_box_point(avatar_table, user_table, map_box_point(user_table, avatar_table, p)).isApprox(p, 1e-5f));
}

TEST_CASE("closest point, distance and ray entry of an oriented box", "[scene][geometry]") {
  const OrientedBox b = box(Vector3f(0, 0, 2), Vector3f(0.5f, 0.5f, 0.5f), 0);
  CHECK(closest_point_on_box(b, Vector3f(0, 0, 0)).isApprox(Vector3f(0, 0, 1.5f)));
  CHECK(distance_to_box(b, Vector3f(0, 0, 0)) == Approx(1.5f));
  CHECK(distance_to_box(b, Vector3f(0.1f, 0.2f, 2.1f)) == 0.0f);  // inside
  CHECK(distance_to_box(b, Vector3f(1.5f, 1.5f, 2)) == Approx(std::sqrt(2.0f)));  // off an edge
  CHECK(ray_box_entry(b, Vector3f(0, 0, 0), Vector3f(0, 0, 1)) == Approx(1.5f));
  // 45 deg through the front face's corner region: enters at z = 1.5 when x = 1.5 > 0.5: a miss.
  CHECK(ray_box_entry(b, Vector3f(0, 0, 0), Vector3f(1, 0, 1).normalized()) < 0.0f);
  // A shallower ray, x = z / 4: enters the front face at z = 1.5, x = 0.375, t = 1.5 * sqrt(1 + 1/16).
  CHECK(ray_box_entry(b, Vector3f(0, 0, 0), Vector3f(0.25f, 0, 1).normalized()) == Approx(1.5f * std::sqrt(1.0625f)));
  CHECK(ray_box_entry(b, Vector3f(0, 0, 0), Vector3f(0, 0, -1)) < 0.0f);  // behind
  CHECK(ray_box_entry(b, Vector3f(0, 0, 2), Vector3f(0, 1, 0)) == 0.0f);  // from inside
  // The turned box of a wall picture: 45 deg yaw, hit at its centre.
  const OrientedBox turned = box(Vector3f(2, 0, 2), Vector3f(0.3f, 0.3f, 0.01f), 45);
  CHECK(ray_box_entry(turned, Vector3f(0, 0, 0), Vector3f(1, 0, 1).normalized()) ==
        Approx(std::sqrt(8.0f) - 0.01f).margin(1e-4));
}

TEST_CASE("correspondence: by id, else by label (nearest relative to the body), else none", "[scene][correspondence]") {
  Room user, avatar;
  user.placement_world.origin_world = Vector3f(0, 1.6f, 0);
  user.objects = {object("tv", "tv", Vector3f(0, 1.2f, 3)), object("lamp-1", "Lamp", Vector3f(-1, 1.5f, 1)),
                  object("plant", "plant", Vector3f(1, 1, 1))};
  // The avatar stands elsewhere, turned 90 deg (facing +x): its left is +z.
  avatar.placement_world.origin_world = Vector3f(5, 1.6f, 5);
  avatar.placement_world.yaw = kPi / 2;
  avatar.objects = {object("lamp-a", "lamp", Vector3f(5, 1.5f, 4)),   // on the avatar's right
                    object("lamp-b", "LAMP", Vector3f(6, 1.5f, 6)),   // ahead-left, like the user's lamp
                    object("tv", "screen", Vector3f(8, 1.2f, 5))};
  const Correspondence c(user, avatar);
  REQUIRE(c.size() == 3);
  CHECK(c.match(0).kind == MatchKind::by_id);
  CHECK(c.match(0).avatar_object == 2);
  // The user's lamp is 1 m ahead and 1 m to the left; lamp-b is 1 m ahead and 1 m left of the avatar.
  CHECK(c.match(1).kind == MatchKind::by_label);
  CHECK(c.match(1).avatar_object == 1);
  CHECK(c.match(2).kind == MatchKind::none);
  CHECK(c.match(2).avatar_object == -1);
  CHECK(c.match(7).kind == MatchKind::none);
  CHECK(std::string(match_kind_name(MatchKind::by_label)) == "label");

  // None: the same place relative to the body. The plant is 1 m right, 0.6 m down, 1 m ahead of the user;
  // for the avatar facing +x, right is -z, ahead is +x.
  const Vector3f fallback = same_place_for_avatar(user.placement_world, avatar.placement_world, user.objects[2].position_world);
  CHECK(fallback.isApprox(Vector3f(6, 1.0f, 4), 1e-5f));
}
