find_package(Catch2 2 REQUIRED)

# The sanitizer pass compiles the tests unoptimised (the libraries they link,
# and the fuzzers, stay at -O1): a test's translation unit holds the
# header-only engine, IK and readers inline, and optimising them was a third
# of that pass's CPU time. Tests that run long computations in that inline
# code (IK sessions, whole captures) are marked OPTIMISED and keep -O1: at
# -O0 they ran 3 to 28 times longer than the compile saved.
if(DEIXIS_SANITIZE)
  add_compile_options(-O0)
endif()

# Catch2 2.x is one header: its implementation (about 30 CPU-s to compile
# under the sanitizers) is built once and both mains link it.
add_library(deixis_catch_impl STATIC catch_impl.cpp)
target_link_libraries(deixis_catch_impl PUBLIC Catch2::Catch2)
add_library(deixis_catch_main STATIC catch_main.cpp)
target_link_libraries(deixis_catch_main PUBLIC deixis_catch_impl)
add_library(deixis_catch_main_shared STATIC shared_data_main.cpp)
target_link_libraries(deixis_catch_main_shared PUBLIC deixis_catch_impl)
target_compile_definitions(deixis_catch_main_shared PRIVATE DEIXIS_SHARED_DIR="${DEIXIS_SHARED_DIR}")

# deixis_add_test(name SOURCES ... LIBS ... [SHARED_DATA] [OPTIMISED]): one Catch2
# executable, one ctest entry. SHARED_DATA tests define `deixis_required_shared_path`
# and exit with 77 ("skipped" to ctest) when ../shared does not have it. OPTIMISED:
# compiled at -O1 in the sanitizer pass too (see above).
function(deixis_add_test name)
  cmake_parse_arguments(T "SHARED_DATA;OPTIMISED" "" "SOURCES;LIBS;ARGS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(DEIXIS_SANITIZE AND T_OPTIMISED)
    target_compile_options(${name} PRIVATE -O1)  # after the directory's -O0: the last -O wins
  endif()
  if(T_SHARED_DATA)
    target_link_libraries(${name} PRIVATE deixis_catch_main_shared)
  else()
    target_link_libraries(${name} PRIVATE deixis_catch_main)
  endif()
  target_link_libraries(${name} PRIVATE deixis_warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    DEIXIS_SHARED_DIR="${DEIXIS_SHARED_DIR}"
    DEIXIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DEIXIS_BINARY_DIR="${PROJECT_BINARY_DIR}"
    DEIXIS_PYTHON="${DEIXIS_PYTHON}")
  add_test(NAME ${name} COMMAND ${name} ${T_ARGS})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

add_subdirectory(features)
add_subdirectory(engine)
add_subdirectory(weights)
add_subdirectory(ik)
if(DEIXIS_BUILD_DEVICES)
  add_subdirectory(devices)
endif()
foreach(area io scene pipeline capi service viewer aarch64 embed)
  if(area STREQUAL "service" AND NOT DEIXIS_BUILD_SERVICE)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
add_subdirectory(cli)
if(NOT DEIXIS_SANITIZE)
  add_subdirectory(install)
endif()
if(DEIXIS_PYTHON)
  add_subdirectory(training)
endif()

# The IK-only avatar of the naturalness evaluation (weights/EVALUATION.md); built on request:
# cmake --build DIR --target ik_avatar.
add_executable(ik_avatar EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/weights/training/tools/ik_avatar.cpp)
target_link_libraries(ik_avatar PRIVATE deixis::ik deixis::engine deixis_warnings)

# The demo session of the README's first command is generated, not hand-made.
add_executable(make_demo_session support/make_demo_session.cpp)
target_link_libraries(make_demo_session PRIVATE deixis::engine deixis_warnings)
target_include_directories(make_demo_session PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# (Release build only: another compiler may round the synthetic motion's last digits differently.)
if(NOT DEIXIS_SANITIZE)
add_test(NAME demo_session_regenerates
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:make_demo_session>
                 -DCOMMITTED=${PROJECT_SOURCE_DIR}/examples/demo-session.csv
                 -DOUT=${PROJECT_BINARY_DIR}/tests/demo-session.csv
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/support/compare_demo_session.cmake)
endif()
