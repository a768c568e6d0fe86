# libFuzzer targets for every packet and file parser of the daemon (clang, DEIXIS_FUZZ=ON).
set(DEIXIS_SERVICE_FUZZ_TARGETS datagram packets pose_packet text control CACHE INTERNAL "")
set(DEIXIS_SERVICE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(sources ${DEIXIS_LINK_SOURCES} daemon/config.cpp daemon/pose_packet.cpp daemon/render_packet.cpp daemon/websocket.cpp daemon/daemon.cpp)
list(TRANSFORM sources PREPEND ${PROJECT_SOURCE_DIR}/service/)
add_library(deixis_service_fuzzing STATIC ${sources})
target_include_directories(deixis_service_fuzzing PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(deixis_service_fuzzing PRIVATE ${DEIXIS_SERVICE_FUZZ_FLAGS})
# The fuzzers drive packets and control lines, not the device drivers.
target_compile_definitions(deixis_service_fuzzing PRIVATE DEIXIS_SERVICE_DEVICES=0)
target_link_libraries(deixis_service_fuzzing PUBLIC Eigen3::Eigen deixis::io deixis::scene deixis::pipeline deixis::engine deixis::weights
                      deixis::ik nlohmann_json::nlohmann_json PkgConfig::ENET PkgConfig::SODIUM PRIVATE deixis_warnings)
add_executable(deixis_service_fuzz_seeds make_seeds.cpp)
target_link_libraries(deixis_service_fuzz_seeds PRIVATE deixis_service deixis_warnings)
foreach(target ${DEIXIS_SERVICE_FUZZ_TARGETS})
  add_executable(fuzz_service_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_service_${target} PRIVATE ${DEIXIS_SERVICE_FUZZ_FLAGS})
  target_link_options(fuzz_service_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_libraries(fuzz_service_${target} PRIVATE deixis_service_fuzzing deixis_warnings)
endforeach()
# The short ctest runs are registered in tests/service/CMakeLists.txt.
