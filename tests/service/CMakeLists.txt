# tests for service/ (issue 11): the link, the daemon's parts, and deixisd end to end on loopback.
deixis_add_test(service_link_test SOURCES link_test.cpp LIBS deixis::link)
deixis_add_test(service_two_sites_test SOURCES two_sites_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
                LIBS deixis_service ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(service_two_sites_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(service_two_sites_test deixis)
deixis_add_test(service_three_sites_test SOURCES three_sites_test.cpp LIBS deixis_service)
target_include_directories(service_three_sites_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(service_three_sites_test deixis)
if(TARGET deixis::devices)
  deixis_add_test(service_device_source_test SOURCES device_source_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
                  LIBS deixis_service ${CMAKE_DL_LIBS} Threads::Threads)
  target_include_directories(service_device_source_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_dependencies(service_device_source_test deixis)
endif()
# The two-site cases, one ctest entry each (each well under a minute).
add_test(NAME service_two_sites_lossless COMMAND service_two_sites_test "lossless*")
add_test(NAME service_two_sites_inferred COMMAND service_two_sites_test "inferred*")
add_test(NAME service_two_sites_flood COMMAND service_two_sites_test "a flood*")
add_test(NAME service_two_sites_faults COMMAND service_two_sites_test "10 %*")
add_test(NAME service_two_sites_soak COMMAND service_two_sites_test "soak*")
set_tests_properties(service_two_sites_test PROPERTIES DISABLED TRUE)

# Short libFuzzer runs of the service parsers (DEIXIS_FUZZ=ON with clang), from generated seeds.
if(TARGET deixis_service_fuzz_seeds)
  set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
  add_test(NAME service_fuzz_seeds COMMAND deixis_service_fuzz_seeds ${seed_dir})
  set_tests_properties(service_fuzz_seeds PROPERTIES FIXTURES_SETUP service_fuzz_seeds)
  foreach(target ${DEIXIS_SERVICE_FUZZ_TARGETS})
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_${target})
    file(MAKE_DIRECTORY ${scratch})
    add_test(NAME fuzz_service_${target}_short
             COMMAND fuzz_service_${target} -runs=20000 -seed=1 -max_len=4096 ${scratch} ${seed_dir}/${target})
    set_tests_properties(fuzz_service_${target}_short PROPERTIES FIXTURES_REQUIRED service_fuzz_seeds)
  endforeach()
endif()
deixis_add_test(service_deixisd_process_test SOURCES deixisd_process_test.cpp LIBS deixis_service)
target_include_directories(service_deixisd_process_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(service_deixisd_process_test deixisd)
