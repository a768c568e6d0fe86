// Any bytes into parse_room: it must return a room or an error, never crash,
// and a room it accepts must survive room_to_json -> parse_room unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "scene/room_json.hpp"

namespace {
bool same(const deixis::scene::Room& a, const deixis::scene::Room& b) {
  if (a.name != b.name || a.objects.size() != b.objects.size()) return false;
  if (a.placement_world.origin_world != b.placement_world.origin_world) return false;
  if (std::abs(a.placement_world.yaw - b.placement_world.yaw) > 1e-5f) return false;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const auto& x = a.objects[i];
    const auto& y = b.objects[i];
    if (x.id != y.id || x.label != y.label || x.position_world != y.position_world ||
        x.box_world.center != y.box_world.center || x.box_world.half_extents != y.box_world.half_extents ||
        x.box_world.rotation.coeffs() != y.box_world.rotation.coeffs() ||
        x.surface_normal_world != y.surface_normal_world || x.pointable != y.pointable || x.touchable != y.touchable)
      return false;
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto parsed = deixis::scene::parse_room(text, "fuzz.json");
  if (!parsed) {
    if (parsed.status.message().empty()) std::abort();  // an error always says why
    return 0;
  }
  const auto again = deixis::scene::parse_room(deixis::scene::room_to_json(parsed.value), "written.json");
  if (!again || !same(parsed.value, again.value)) std::abort();
  return 0;
}
