# Consumers of an installed deixis, as engines and services use it.
#   DEIXIS_CONSUMER_KIND=engine: find_package(deixis COMPONENTS engine), the
#     header-only engine with the built-in model's binary loader, compiled
#     -fno-exceptions -fno-rtti, with nlohmann-json made unfindable.
#   full (default): find_package(deixis), the header-only targets, the
#     README's Avatar snippet on deixis::pipeline, and deixis::c.
cmake_minimum_required(VERSION 3.16)
project(deixis_consumer C CXX)
set(CMAKE_CXX_STANDARD 17)
set(DEIXIS_CONSUMER_KIND full CACHE STRING "engine or full")
if(DEIXIS_CONSUMER_KIND STREQUAL "engine")
  find_package(deixis REQUIRED COMPONENTS engine)
  add_executable(consumer_engine engine_only.cpp)
  target_compile_options(consumer_engine PRIVATE -fno-exceptions -fno-rtti)
  target_link_libraries(consumer_engine PRIVATE deixis::engine)
else()
  find_package(deixis REQUIRED)
  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE deixis::engine deixis::weights deixis::ik)
  add_executable(consumer_snippet ${README_SNIPPET})
  target_compile_options(consumer_snippet PRIVATE -fno-exceptions -fno-rtti)
  target_link_libraries(consumer_snippet PRIVATE deixis::pipeline)
  add_executable(consumer_c c_client.c)
  set_target_properties(consumer_c PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_compile_options(consumer_c PRIVATE -Wall -Wextra -Werror -pedantic)
  target_link_libraries(consumer_c PRIVATE deixis::c)
  if(TARGET deixis::devices)
    add_executable(consumer_devices devices.cpp)
    target_link_libraries(consumer_devices PRIVATE deixis::devices)
  endif()
endif()
