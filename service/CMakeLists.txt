# service/: deixisd, the headset-side daemon, and the link between sites (issue 11).
# ENet (libenet-dev) and libsodium (libsodium-dev), both through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENET REQUIRED IMPORTED_TARGET libenet)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

set(DEIXIS_LINK_SOURCES link/seal.cpp link/packets.cpp link/udp_socket.cpp link/enet_pool.cpp link/link.cpp)
add_library(deixis_link STATIC ${DEIXIS_LINK_SOURCES})
add_library(deixis::link ALIAS deixis_link)
target_include_directories(deixis_link PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(deixis_link PUBLIC cxx_std_17)
target_link_libraries(deixis_link PUBLIC Eigen3::Eigen deixis::io PRIVATE deixis_warnings PkgConfig::ENET PkgConfig::SODIUM)
