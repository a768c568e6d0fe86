# libFuzzer targets, one per parser (clang only, DEIXIS_FUZZ=ON). The parser
# sources are rebuilt with coverage instrumentation for them.
set(DEIXIS_FUZZ_TARGETS vive_config vive_imu watchman buttons light pcap glove_files libsurvive_log light_tracker base_stations CACHE INTERNAL "")
set(DEIXIS_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
list(TRANSFORM DEIXIS_DEVICES_PARSER_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/devices/ OUTPUT_VARIABLE fuzz_sources)
add_library(deixis_devices_fuzzing STATIC ${fuzz_sources})
target_include_directories(deixis_devices_fuzzing PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(deixis_devices_fuzzing PRIVATE ${DEIXIS_FUZZ_FLAGS})
target_link_libraries(deixis_devices_fuzzing
  PUBLIC Eigen3::Eigen
  PRIVATE deixis_warnings nlohmann_json::nlohmann_json ZLIB::ZLIB)

add_executable(deixis_fuzz_seeds make_seeds.cpp)
target_link_libraries(deixis_fuzz_seeds PRIVATE deixis_devices deixis_warnings)

foreach(target ${DEIXIS_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE ${DEIXIS_FUZZ_FLAGS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_libraries(fuzz_${target} PRIVATE deixis_devices_fuzzing deixis_warnings)
endforeach()
# The short ctest runs are registered in tests/devices/CMakeLists.txt (after enable_testing()).
