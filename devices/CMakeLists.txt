# devices/: HID drivers for Lighthouse (Vive) devices and Hi5 gloves (issue 5).
# A compiled library: hidapi for live devices, zlib for configuration streams
# and gzipped captures. libusb is not needed: everything goes through hidapi.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI IMPORTED_TARGET hidapi-hidraw)
if(NOT HIDAPI_FOUND)
  pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-libusb)
endif()
find_package(ZLIB REQUIRED)

set(DEIXIS_DEVICES_PARSER_SOURCES
  capture_devices.cpp
  capture_summary.cpp
  glove.cpp
  gzip_file.cpp
  libsurvive_log.cpp
  raw_recording.cpp
  reconnecting_device.cpp
  usbmon_capture.cpp
  vive_buttons.cpp
  vive_config.cpp
  vive_driver.cpp
  vive_imu.cpp
  vive_light.cpp
  vive_watchman.cpp
  tracking_frame.cpp
  base_station.cpp
  ootx.cpp
  lh2_angles.cpp
  light_solver.cpp
  pose_filter.cpp
  light_tracker.cpp
  pose_replay.cpp
  station_calibration.cpp
  tracking_source.cpp
  lh1_angles.cpp)

add_library(deixis_devices STATIC ${DEIXIS_DEVICES_PARSER_SOURCES} hidapi_device.cpp)
add_library(deixis::devices ALIAS deixis_devices)
set_target_properties(deixis_devices PROPERTIES EXPORT_NAME devices POSITION_INDEPENDENT_CODE ON)
target_include_directories(deixis_devices PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/deixis>)
target_compile_features(deixis_devices PUBLIC cxx_std_17)
target_link_libraries(deixis_devices
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:deixis_warnings> nlohmann_json::nlohmann_json ZLIB::ZLIB PkgConfig::HIDAPI Threads::Threads)

# libFuzzer targets: one per parser, clang only. Each also runs briefly under ctest.
if(DEIXIS_FUZZ_ENABLED)
  add_subdirectory(fuzz)
endif()
