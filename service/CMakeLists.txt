# service/: deixisd, the headset-side daemon, and the link between sites (issue 11).
# ENet (libenet-dev) and libsodium (libsodium-dev), both through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENET REQUIRED IMPORTED_TARGET libenet)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

set(DEIXIS_LINK_SOURCES link/seal.cpp link/packets.cpp link/udp_socket.cpp link/enet_pool.cpp link/link.cpp link/room_packet.cpp)
add_library(deixis_link STATIC ${DEIXIS_LINK_SOURCES})
add_library(deixis::link ALIAS deixis_link)
target_include_directories(deixis_link PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(deixis_link PUBLIC cxx_std_17)
target_link_libraries(deixis_link PUBLIC Eigen3::Eigen deixis::io deixis::scene PRIVATE deixis_warnings PkgConfig::ENET PkgConfig::SODIUM)

# The daemon's parts as a library (tests and fuzzers link it), and deixisd.
add_library(deixis_service STATIC daemon/config.cpp daemon/pose_packet.cpp daemon/render_packet.cpp
            daemon/websocket.cpp daemon/daemon.cpp)
target_link_libraries(deixis_service PUBLIC deixis_link deixis::pipeline deixis::engine deixis::weights deixis::ik deixis::scene
                      nlohmann_json::nlohmann_json PRIVATE deixis_warnings PkgConfig::SODIUM)
# The `devices` source needs the device drivers (DEIXIS_BUILD_DEVICES).
if(TARGET deixis::devices)
  target_sources(deixis_service PRIVATE daemon/device_source.cpp)
  target_link_libraries(deixis_service PUBLIC deixis::devices)
  target_compile_definitions(deixis_service PRIVATE DEIXIS_SERVICE_DEVICES=1)
else()
  target_compile_definitions(deixis_service PRIVATE DEIXIS_SERVICE_DEVICES=0)
endif()
add_executable(deixisd deixisd.cpp)
target_link_libraries(deixisd PRIVATE deixis_service deixis_warnings)
install(TARGETS deixisd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

deixis_fuzz_coverage(deixis_link)
deixis_fuzz_coverage(deixis_service)
if(DEIXIS_FUZZ_ENABLED)
  add_subdirectory(fuzz)
endif()

# bench/bench_service.cpp: the daemon's per-frame pieces (bench/README.md, "## Service").
if(DEIXIS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bench_service ${PROJECT_SOURCE_DIR}/bench/bench_service.cpp)
  target_link_libraries(bench_service PRIVATE benchmark::benchmark deixis_service deixis_warnings)
  target_compile_definitions(bench_service PRIVATE DEIXIS_DEMO_SESSION="${PROJECT_SOURCE_DIR}/examples/demo-session.csv")
endif()
