# deixis::scene: rooms, object correspondence and the user's inferred target
# (issue 10). Header-only on Eigen; the room parser uses nlohmann-json.
deixis_header_module(scene DEPS deixis::features deixis::io nlohmann_json::nlohmann_json)
if(DEIXIS_FUZZ_ENABLED)
  add_subdirectory(fuzz)
endif()
