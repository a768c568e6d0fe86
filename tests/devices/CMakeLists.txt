# tests for devices/ (issue 5). Capture tests read ../shared/fixtures/vive at
# run time and exit 77 (skipped) when it is absent.
find_package(ZLIB REQUIRED)
deixis_add_test(devices_parsers_test SOURCES parsers_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_pcap_test SOURCES pcap_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_files_test SOURCES files_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_motion_test SOURCES motion_test.cpp LIBS deixis::devices)
deixis_add_test(devices_captures_test SOURCES captures_test.cpp LIBS deixis::devices)
deixis_add_test(devices_realtime_test SOURCES realtime_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp LIBS deixis::devices ${CMAKE_DL_LIBS} Threads::Threads)
deixis_add_test(devices_cli_test SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(devices_cli_test deixis)
deixis_add_test(devices_transport_test SOURCES transport_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_hostile_input_test SOURCES hostile_input_test.cpp LIBS deixis::devices ZLIB::ZLIB)
add_dependencies(devices_hostile_input_test deixis)

# Short libFuzzer runs (DEIXIS_FUZZ=ON with clang): 20000 inputs each from the
# synthetic seeds; new inputs go to a scratch folder, never into the seeds.
if(TARGET deixis_fuzz_seeds)
  set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
  add_test(NAME fuzz_seeds COMMAND deixis_fuzz_seeds ${seed_dir})
  set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  foreach(target ${DEIXIS_FUZZ_TARGETS})
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_${target})
    file(MAKE_DIRECTORY ${scratch})
    # The tracker target solves poses (a few ms per input under ASan): fewer runs.
    set(runs 20000)
    if(target STREQUAL "light_tracker")
      set(runs 300)
    endif()
    add_test(NAME fuzz_${target}_short
             COMMAND fuzz_${target} -runs=${runs} -seed=1 -max_len=4096 ${scratch} ${seed_dir}/${target})
    set_tests_properties(fuzz_${target}_short PROPERTIES FIXTURES_REQUIRED fuzz_seeds)
  endforeach()
endif()
target_include_directories(devices_realtime_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
deixis_add_test(devices_poses_test OPTIMISED SOURCES poses_test.cpp LIBS deixis::devices)
deixis_add_test(devices_lighthouse_test SOURCES lighthouse_test.cpp LIBS deixis::devices ZLIB::ZLIB)
