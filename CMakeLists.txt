cmake_minimum_required(VERSION 3.16)
project(deixis VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEIXIS_WERROR "Treat warnings as errors" OFF)
option(DEIXIS_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(DEIXIS_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DEIXIS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DEIXIS_BUILD_DEVICES "Build the HID device drivers (hidapi, libusb, zlib)" ON)
option(DEIXIS_BUILD_SERVICE "Build deixisd, the service between sites (libenet, libsodium)" ON)
option(DEIXIS_FUZZ "Build libFuzzer targets (clang only)" OFF)
set(DEIXIS_ARCH "" CACHE STRING
    "Target instruction set for the project's own programs, e.g. x86-64-v3 or native (default: the compiler's baseline)")
set(DEIXIS_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Reference material (official checkpoints, device captures); read by tests at run time only")

include(GNUInstallDirs)
include(cmake/header_module.cmake)
include(cmake/fuzz.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Warnings apply to the project's own compiled code, not to consumers of the headers.
add_library(deixis_warnings INTERFACE)
target_compile_options(deixis_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${DEIXIS_WERROR}>:-Werror>)
if(DEIXIS_ARCH)
  add_compile_options(-march=${DEIXIS_ARCH})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized (GCC bug 105593).
    add_compile_options(-Wno-uninitialized -Wno-maybe-uninitialized)
  endif()
endif()
if(DEIXIS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_definitions(DEIXIS_NO_FORCED_UNROLL=1)  # engine/simd/vec.hpp
  add_link_options(-fsanitize=address,undefined)
endif()

# The Debian python3 that has torch (python3-torch); training, export and parity tests use it.
find_program(DEIXIS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEIXIS_PYTHON)
  find_program(DEIXIS_PYTHON NAMES python3)
endif()

# Data flow: devices -> features -> engine -> ik -> output.
add_subdirectory(io)
add_subdirectory(features)
add_subdirectory(engine)
add_subdirectory(ik)
add_subdirectory(weights)
if(DEIXIS_BUILD_DEVICES)
  add_subdirectory(devices)
endif()
# Later layers, each in its own folder, join when present.
foreach(layer scene pipeline capi service viewer)
  if(layer STREQUAL "service" AND NOT DEIXIS_BUILD_SERVICE)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
add_subdirectory(cli)

if(DEIXIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEIXIS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Installation: header-only targets plus a package config for find_package(deixis).
include(CMakePackageConfigHelpers)
install(TARGETS deixis_io deixis_features deixis_engine deixis_ik deixis_weights
        EXPORT deixisTargets)
set(DEIXIS_EXPORTED_DEVICES OFF)
if(TARGET deixis_devices)
  install(TARGETS deixis_devices EXPORT deixisTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY devices/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/deixis/devices FILES_MATCHING PATTERN "*.hpp"
          PATTERN fuzz EXCLUDE)
  set(DEIXIS_EXPORTED_DEVICES ON)
endif()
# The built-in weights as a file too (the same bytes that are compiled in), and the licence.
install(FILES weights/deixis-default.bin weights/deixis-default.provenance.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/deixis)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/deixis)
install(EXPORT deixisTargets NAMESPACE deixis:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/deixis)
configure_package_config_file(cmake/deixisConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/deixisConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/deixis)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/deixisConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/deixisConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/deixisConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/deixis)
