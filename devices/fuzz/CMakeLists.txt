# libFuzzer targets, one per parser (clang only, DEIXIS_FUZZ=ON). Unlike the
# service's, they link a second build of the parser sources with libFuzzer's
# coverage: with the coverage in deixis_devices itself, the three tests that
# solve whole captures ran 2.5x slower under the sanitizers (devices_poses_test
# 313 s instead of 118, at load 3 instead of 2; 2026-12-15), which cost more
# than this second compile (about 200 CPU-s).
set(DEIXIS_FUZZ_TARGETS vive_config vive_imu watchman buttons light pcap glove_files libsurvive_log light_tracker base_stations CACHE INTERNAL "")
list(TRANSFORM DEIXIS_DEVICES_PARSER_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/devices/ OUTPUT_VARIABLE fuzz_sources)
add_library(deixis_devices_fuzzing STATIC ${fuzz_sources})
target_include_directories(deixis_devices_fuzzing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(deixis_devices_fuzzing
  PUBLIC Eigen3::Eigen
  PRIVATE deixis_warnings nlohmann_json::nlohmann_json ZLIB::ZLIB)
deixis_fuzz_coverage(deixis_devices_fuzzing)

add_executable(deixis_fuzz_seeds make_seeds.cpp)
target_link_libraries(deixis_fuzz_seeds PRIVATE deixis_devices deixis_warnings)

foreach(target ${DEIXIS_FUZZ_TARGETS})
  deixis_add_fuzzer(fuzz_${target} fuzz_${target}.cpp deixis_devices_fuzzing)
endforeach()
# The short ctest runs are registered in tests/devices/CMakeLists.txt (after enable_testing()).
