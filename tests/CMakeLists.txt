find_package(Catch2 2 REQUIRED)

add_library(deixis_catch_main STATIC catch_main.cpp)
target_link_libraries(deixis_catch_main PUBLIC Catch2::Catch2)

# deixis_add_test(name SOURCES ... LIBS ... [SHARED_DATA]): one Catch2 executable,
# one ctest entry. Exit code 77 means "skipped" (used when ../shared is absent).
function(deixis_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;ARGS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE deixis_catch_main deixis_warnings ${T_LIBS})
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
add_subdirectory(cli)
