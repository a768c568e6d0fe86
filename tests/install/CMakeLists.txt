# The installed package works for a consumer: find_package(deixis), headers
# under <deixis/...>, one frame through the Retargeter.
add_executable(install_test_weights make_weights.cpp)
target_link_libraries(install_test_weights PRIVATE deixis::weights deixis_warnings)
target_include_directories(install_test_weights PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_test(NAME install_weights COMMAND install_test_weights ${PROJECT_BINARY_DIR}/tests/install-random.bin)
set_tests_properties(install_weights PROPERTIES FIXTURES_SETUP install_weights)
add_test(NAME install_find_package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/tests/install-random.bin)
set_tests_properties(install_find_package PROPERTIES FIXTURES_REQUIRED install_weights)
