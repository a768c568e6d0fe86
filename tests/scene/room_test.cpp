// Room files: a valid room reads as written, every field broken in turn is
// refused with a message naming the source and the field, files round-trip
// exactly, and the run-time changes keep the room valid.
#include <catch2/catch.hpp>

#include <cstdio>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "scene/room_json.hpp"

using namespace deixis::scene;
using nlohmann::json;
using deixis::Result;
using deixis::Status;

namespace {

json valid_doc() {
  return json::parse(R"({
    "format": "deixis-room", "version": 1, "name": "living room",
    "placement": {"position": [0.5, 1.6, -1.0], "yaw_deg": 90},
    "objects": [
      {"id": "tv", "label": "TV", "position": [2.0, 1.2, 3.0],
       "box": {"size": [1.2, 0.7, 0.1], "yaw_deg": 180}, "normal": [0, 0, -1]},
      {"id": "button", "label": "switch", "position": [0.3, 1.0, 0.4],
       "box": {"size": [0.04, 0.04, 0.02], "center": [0.3, 1.0, 0.405], "rotation": [0, 0, 0, 1]},
       "pointable": false, "touchable": true}
    ]})");
}

Result<Room> parse(const json& doc) { return parse_room(doc.dump(), "room.json"); }

bool same_room(const Room& a, const Room& b) {
  if (a.name != b.name || a.objects.size() != b.objects.size()) return false;
  if (a.placement_world.origin_world != b.placement_world.origin_world) return false;
  if (std::abs(a.placement_world.yaw - b.placement_world.yaw) > 1e-6f) return false;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const SceneObject& x = a.objects[i];
    const SceneObject& y = b.objects[i];
    if (x.id != y.id || x.label != y.label || x.position_world != y.position_world ||
        x.box_world.center != y.box_world.center || x.box_world.half_extents != y.box_world.half_extents ||
        x.box_world.rotation.coeffs() != y.box_world.rotation.coeffs() ||
        x.surface_normal_world != y.surface_normal_world || x.pointable != y.pointable || x.touchable != y.touchable)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("a valid room reads as written, with documented defaults", "[scene][room]") {
  const Result<Room> r = parse(valid_doc());
  REQUIRE(r.status.message() == "");
  const Room& room = r.value;
  CHECK(room.name == "living room");
  CHECK(room.placement_world.origin_world.isApprox(Eigen::Vector3f(0.5f, 1.6f, -1.0f)));
  CHECK(room.placement_world.yaw == Approx(3.14159265 / 2));
  REQUIRE(room.objects.size() == 2);
  const SceneObject& tv = room.objects[0];
  CHECK(tv.label == "TV");
  CHECK(tv.box_world.center == tv.position_world);  // centre defaults to the position
  CHECK(tv.box_world.half_extents.isApprox(Eigen::Vector3f(0.6f, 0.35f, 0.05f)));
  // yaw 180: the box's x axis points along -x in the room.
  CHECK((tv.box_world.rotation * Eigen::Vector3f::UnitX()).isApprox(-Eigen::Vector3f::UnitX(), 1e-6f));
  CHECK(tv.pointable);
  CHECK_FALSE(tv.touchable);
  CHECK(tv.surface_normal_world.isApprox(Eigen::Vector3f(0, 0, -1)));
  const SceneObject& b = room.objects[1];
  CHECK_FALSE(b.pointable);
  CHECK(b.touchable);
  CHECK_FALSE(b.has_surface_normal());
  CHECK(room.find("button") == 1);
  CHECK(room.find("nothing") == -1);
}

TEST_CASE("every field broken in turn is refused, naming source and field", "[scene][room]") {
  struct Case {
    const char* what;
    std::function<void(json&)> breaks;
    const char* expect;  // in the message
  };
  const std::vector<Case> cases = {
      {"format missing", [](json& d) { d.erase("format"); }, "format: missing"},
      {"format wrong", [](json& d) { d["format"] = "deixis-weights"; }, "format: is 'deixis-weights'"},
      {"format a number", [](json& d) { d["format"] = 1; }, "format: must be a string"},
      {"version 2", [](json& d) { d["version"] = 2; }, "version: 2"},
      {"version missing", [](json& d) { d.erase("version"); }, "version: missing"},
      {"unknown top-level key", [](json& d) { d["colour"] = "red"; }, "colour: unknown key"},
      {"name with a control character", [](json& d) { d["name"] = "a\nb"; }, "name:"},
      {"name too long", [](json& d) { d["name"] = std::string(201, 'x'); }, "name:"},
      {"placement missing", [](json& d) { d.erase("placement"); }, "placement: missing"},
      {"placement not an object", [](json& d) { d["placement"] = 3; }, "placement: must be an object"},
      {"placement.position short", [](json& d) { d["placement"]["position"] = {1, 2}; }, "placement.position: must be an array of 3"},
      {"placement.position far away", [](json& d) { d["placement"]["position"] = {1000, 0, 0}; }, "placement: position"},
      {"placement.yaw_deg 400", [](json& d) { d["placement"]["yaw_deg"] = 400; }, "placement.yaw_deg"},
      {"placement unknown key", [](json& d) { d["placement"]["pitch"] = 1; }, "placement.pitch: unknown key"},
      {"objects missing", [](json& d) { d.erase("objects"); }, "objects: missing"},
      {"objects not an array", [](json& d) { d["objects"] = json::object(); }, "objects: must be an array"},
      {"object not an object", [](json& d) { d["objects"][0] = 5; }, "objects[0]: must be an object"},
      {"id missing", [](json& d) { d["objects"][1].erase("id"); }, "objects[1].id: missing"},
      {"id with a space", [](json& d) { d["objects"][0]["id"] = "my tv"; }, "objects[0] (id 'my tv').id"},
      {"id too long", [](json& d) { d["objects"][0]["id"] = std::string(65, 'a'); }, ".id: must be 1 to 64"},
      {"id duplicated", [](json& d) { d["objects"][1]["id"] = "tv"; }, "objects[1]: id 'tv' is used by objects[0]"},
      {"label missing", [](json& d) { d["objects"][0].erase("label"); }, "objects[0] (id 'tv').label: missing"},
      {"label empty", [](json& d) { d["objects"][0]["label"] = ""; }, "(id 'tv').label: must be 1 to 64"},
      {"unknown object key", [](json& d) { d["objects"][0]["colour"] = 1; }, "objects[0].colour: unknown key"},
      {"position missing", [](json& d) { d["objects"][0].erase("position"); }, "(id 'tv').position: missing"},
      {"position a string", [](json& d) { d["objects"][0]["position"] = "here"; }, "(id 'tv').position: must be an array"},
      {"position element a string", [](json& d) { d["objects"][0]["position"][1] = "1"; }, "(id 'tv').position[1]: must be a number"},
      {"position out of any room", [](json& d) { d["objects"][0]["position"] = {0, 500, 0}; d["objects"][0]["box"]["center"] = {0, 0, 0}; }, "(id 'tv'): position must be finite and within 100 m"},
      {"box missing", [](json& d) { d["objects"][0].erase("box"); }, "(id 'tv').box: missing"},
      {"box.size missing", [](json& d) { d["objects"][0]["box"].erase("size"); }, "(id 'tv').box.size: missing"},
      {"box.size zero", [](json& d) { d["objects"][0]["box"]["size"] = {0, 1, 1}; }, "(id 'tv').box.size: each edge"},
      {"box.size 100 m", [](json& d) { d["objects"][0]["box"]["size"] = {100, 1, 1}; }, "(id 'tv').box.size: each edge"},
      {"box unknown key", [](json& d) { d["objects"][0]["box"]["scale"] = 2; }, "(id 'tv').box.scale: unknown key"},
      {"box.rotation not unit", [](json& d) { d["objects"][1]["box"]["rotation"] = {0, 0, 0, 2}; }, "(id 'button').box.rotation: must be a unit quaternion"},
      {"box.rotation and yaw_deg", [](json& d) { d["objects"][1]["box"]["yaw_deg"] = 10; }, "(id 'button').box.rotation: give rotation or yaw_deg"},
      {"box.yaw_deg 1000", [](json& d) { d["objects"][0]["box"]["yaw_deg"] = 1000; }, "(id 'tv').box.yaw_deg"},
      {"position outside its box", [](json& d) { d["objects"][0]["box"]["center"] = {2.0, 3.0, 3.0}; }, "(id 'tv'): position lies more than 1 cm outside"},
      {"normal not unit", [](json& d) { d["objects"][0]["normal"] = {0, 0, -2}; }, "(id 'tv').normal: must be a unit vector"},
      {"normal zero", [](json& d) { d["objects"][0]["normal"] = {0, 0, 0}; }, "(id 'tv').normal: must be a unit vector"},
      {"pointable a string", [](json& d) { d["objects"][0]["pointable"] = "yes"; }, "(id 'tv').pointable: must be true or false"},
      {"touchable a number", [](json& d) { d["objects"][0]["touchable"] = 1; }, "(id 'tv').touchable: must be true or false"},
  };
  for (const Case& c : cases) {
    json d = valid_doc();
    c.breaks(d);
    const Result<Room> r = parse(d);
    INFO(c.what << ": " << r.status.message());
    CHECK_FALSE(r);
    CHECK(r.status.message().rfind("room.json: ", 0) == 0);
    CHECK(r.status.message().find(c.expect) != std::string::npos);
    CHECK(r.value.objects.empty());  // nothing half-read
  }
}

TEST_CASE("text-level faults: syntax, duplicate keys, depth, size, document type", "[scene][room]") {
  const std::string good = valid_doc().dump();
  const auto message = [](const std::string& text) { return parse_room(text, "f.json").status.message(); };
  // Truncated: the JSON error with its place.
  const std::string truncated = message(good.substr(0, good.size() / 2));
  CHECK(truncated.find("f.json: line 1, column ") == 0);
  CHECK(truncated.find(": not valid JSON: ") != std::string::npos);
  // Duplicate keys, which nlohmann alone would keep silently (the last one), named
  // where the second one's name ends.
  const std::string dup = message(R"({"format": "deixis-room", "format": "deixis-room", "version": 1})");
  CHECK(dup.find("f.json: line 1, column 34: duplicate key 'format'") == 0);
  const std::string dup_inner = message(
      R"({"format":"deixis-room","version":1,"placement":{"position":[0,0,0],"position":[1,1,1]},"objects":[]})");
  CHECK(dup_inner.find("f.json: line 1, column 78: duplicate key 'position'") == 0);
  // Nesting beyond the limit.
  CHECK(message("[[[[[[[[[[1]]]]]]]]]]").find("nested deeper than 6 levels") != std::string::npos);
  // NaN is not JSON; neither is a number too large for a double.
  CHECK(message(R"({"format":"deixis-room","version":NaN})").find("not valid JSON") != std::string::npos);
  CHECK(message(R"({"format":"deixis-room","version":1e999})").find("line 1, column 39: number 1e999 is out of range") != std::string::npos);
  CHECK(message("[1, 2]") == "f.json: the document must be a JSON object");
  CHECK(message("") .find("not valid JSON") != std::string::npos);
  CHECK(message(std::string(kMaxRoomFileBytes + 1, ' ')).find("larger than the limit") != std::string::npos);
  // Too many objects.
  json d = valid_doc();
  d["objects"] = json::array();
  for (int i = 0; i <= kMaxObjects; ++i)
    d["objects"].push_back({{"id", "o" + std::to_string(i)}, {"label", "x"}, {"position", {0, 0, 1}}, {"box", {{"size", {0.1, 0.1, 0.1}}}}});
  CHECK(message(d.dump()).find("more than the limit of 128") != std::string::npos);
  d["objects"].erase(d["objects"].size() - 1);
  CHECK(parse_room(d.dump(), "f.json"));
}

TEST_CASE("room_to_json reads back to the same room, exactly; save and load through files", "[scene][room]") {
  const Result<Room> r = parse(valid_doc());
  REQUIRE(r);
  Room room = r.value;
  // Values that need all nine digits of a float.
  room.objects[0].position_world = Eigen::Vector3f(2.0f / 3.0f, 1.2f, 3.1415927f);
  room.objects[0].box_world.center = room.objects[0].position_world;
  room.objects[1].box_world.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f(1, 2, 3).normalized()));
  room.objects[1].box_world.center = room.objects[1].position_world;
  const std::string text = room_to_json(room);
  const Result<Room> again = parse_room(text, "written.json");
  REQUIRE(again.status.message() == "");
  CHECK(same_room(room, again.value));
  // And a second pass is byte-identical.
  CHECK(room_to_json(again.value) == text);

  char dir[] = "/tmp/deixis-scene-XXXXXX";
  REQUIRE(mkdtemp(dir) != nullptr);
  const std::string path = std::string(dir) + "/room.json";
  REQUIRE(save_room(path, room));
  const Result<Room> loaded = load_room(path);
  REQUIRE(loaded.status.message() == "");
  CHECK(same_room(room, loaded.value));
  CHECK(load_room(std::string(dir) + "/missing.json").status.message().find("missing.json: cannot open") != std::string::npos);
  CHECK(load_room(dir).status.message().find("is a directory") != std::string::npos);
  std::remove(path.c_str());
  rmdir(dir);
}

TEST_CASE("run-time changes: add, move, remove keep the room valid", "[scene][room]") {
  Room room = parse(valid_doc()).value;
  const auto rev = room.revision;
  SceneObject lamp;
  lamp.id = "lamp";
  lamp.label = "lamp";
  lamp.position_world = Eigen::Vector3f(-1, 1.5f, 2);
  lamp.box_world.center = lamp.position_world;
  REQUIRE(add_object(room, lamp));
  CHECK(room.revision == rev + 1);
  CHECK(room.find("lamp") == 2);
  CHECK(add_object(room, lamp).message().find("an object 'lamp' exists already") != std::string::npos);
  SceneObject bad = lamp;
  bad.id = "bad";
  bad.box_world.half_extents.x() = 0.0f;
  CHECK(add_object(room, bad).message().find("object 'bad': box.size") != std::string::npos);
  CHECK(room.objects.size() == 3);

  // Move the TV (position at its box centre, normal -z, yaw 180) and turn it 90 deg.
  const Eigen::Quaternionf turn(Eigen::AngleAxisf(3.14159265f / 2, Eigen::Vector3f::UnitY()));
  const Eigen::Quaternionf new_rotation = turn * room.objects[0].box_world.rotation;
  REQUIRE(move_object(room, "tv", Eigen::Vector3f(0, 1, 5), new_rotation));
  const SceneObject& tv = room.objects[0];
  CHECK(tv.position_world == Eigen::Vector3f(0, 1, 5));
  CHECK(tv.box_world.center.isApprox(Eigen::Vector3f(0, 1, 5)));
  CHECK(tv.surface_normal_world.isApprox(turn * Eigen::Vector3f(0, 0, -1), 1e-5f));
  // The button's box centre is 5 mm off its position: the offset turns with the box.
  REQUIRE(move_object(room, "button", Eigen::Vector3f(1, 1, 1), turn));
  CHECK(room.objects[1].box_world.center.isApprox(Eigen::Vector3f(1, 1, 1) + turn * Eigen::Vector3f(0, 0, 0.005f), 1e-5f));
  CHECK(move_object(room, "nothing", Eigen::Vector3f::Zero(), turn).message().find("no object 'nothing' to move") !=
        std::string::npos);
  CHECK(move_object(room, "tv", Eigen::Vector3f(0, 0, 1000), turn).message().find("move refused") != std::string::npos);
  CHECK(room.objects[0].position_world == Eigen::Vector3f(0, 1, 5));  // unchanged by the refused move

  REQUIRE(remove_object(room, "button"));
  CHECK(room.find("button") == -1);
  CHECK(room.find("lamp") == 1);
  CHECK(remove_object(room, "button").message().find("no object 'button' to remove") != std::string::npos);
  // Full room.
  Room full;
  for (int i = 0; i < kMaxObjects; ++i) {
    SceneObject o = lamp;
    o.id = "o" + std::to_string(i);
    REQUIRE(add_object(full, o));
  }
  SceneObject one_more = lamp;
  one_more.id = "extra";
  CHECK(add_object(full, one_more).message().find("limit of 128") != std::string::npos);
}
