deixis_header_module(weights DEPS deixis::engine deixis::io nlohmann_json::nlohmann_json)
if(DEIXIS_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
endif()
