# tests for service/ (issue 11): the link, the daemon's parts, and deixisd end to end on loopback.
deixis_add_test(service_link_test SOURCES link_test.cpp LIBS deixis::link)
deixis_add_test(service_two_sites_test SOURCES two_sites_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
                LIBS deixis_service ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(service_two_sites_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(service_two_sites_test deixis)
