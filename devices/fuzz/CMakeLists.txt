# libFuzzer targets, one per parser (clang only, DEIXIS_FUZZ=ON). The parser
# sources are rebuilt with coverage instrumentation for them.
set(DEIXIS_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
list(TRANSFORM DEIXIS_DEVICES_PARSER_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/devices/ OUTPUT_VARIABLE fuzz_sources)
add_library(deixis_devices_fuzzing STATIC ${fuzz_sources})
target_include_directories(deixis_devices_fuzzing PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(deixis_devices_fuzzing PRIVATE ${DEIXIS_FUZZ_FLAGS})
target_link_libraries(deixis_devices_fuzzing
  PUBLIC Eigen3::Eigen
  PRIVATE deixis_warnings nlohmann_json::nlohmann_json ZLIB::ZLIB)

add_executable(deixis_fuzz_seeds make_seeds.cpp)
target_link_libraries(deixis_fuzz_seeds PRIVATE deixis_devices deixis_warnings)

set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds)
if(DEIXIS_BUILD_TESTS)
  add_test(NAME fuzz_seeds COMMAND deixis_fuzz_seeds ${seed_dir})
  set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
endif()

foreach(target vive_config vive_imu watchman buttons light pcap glove_files)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE ${DEIXIS_FUZZ_FLAGS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE deixis_devices_fuzzing deixis_warnings)
  if(DEIXIS_BUILD_TESTS)
    # A short run from the seeds; new inputs go to a scratch folder, not the seeds.
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch_${target})
    add_test(NAME fuzz_${target}_short
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                     $<TARGET_FILE:fuzz_${target}> -runs=20000 -seed=1 -max_len=4096 ${scratch} ${seed_dir}/${target})
    set_tests_properties(fuzz_${target}_short PROPERTIES FIXTURES_REQUIRED fuzz_seeds)
    file(MAKE_DIRECTORY ${scratch})
  endif()
endforeach()
