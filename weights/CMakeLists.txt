deixis_header_module(weights DEPS deixis::engine deixis::io nlohmann_json::nlohmann_json)
if(DEIXIS_FUZZ_ENABLED)
  add_subdirectory(fuzz)
endif()
