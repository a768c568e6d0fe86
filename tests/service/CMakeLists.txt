# tests for service/ (issue 11): the link, the daemon's parts, and deixisd end to end on loopback.
deixis_add_test(service_link_test SOURCES link_test.cpp LIBS deixis::link)
deixis_add_test(service_two_sites_test SOURCES two_sites_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
                LIBS deixis_service ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(service_two_sites_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(service_two_sites_test deixis)
deixis_add_test(service_three_sites_test SOURCES three_sites_test.cpp LIBS deixis_service)
target_include_directories(service_three_sites_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(service_three_sites_test deixis)
# The two-site cases, one ctest entry each (each well under a minute).
add_test(NAME service_two_sites_lossless COMMAND service_two_sites_test "lossless*")
add_test(NAME service_two_sites_flood COMMAND service_two_sites_test "a flood*")
add_test(NAME service_two_sites_faults COMMAND service_two_sites_test "10 %*")
set_tests_properties(service_two_sites_test PROPERTIES DISABLED TRUE)
