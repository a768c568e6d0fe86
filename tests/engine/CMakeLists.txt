deixis_add_test(engine_network_test SOURCES network_test.cpp LIBS deixis::engine deixis::weights)
target_include_directories(engine_network_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
deixis_add_test(engine_retargeter_test SOURCES retargeter_test.cpp LIBS deixis::engine deixis::weights)
target_include_directories(engine_retargeter_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
deixis_add_test(engine_realtime_test SOURCES realtime_test.cpp LIBS deixis::engine deixis::weights ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(engine_realtime_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# The test replaces the global allocation functions (malloc/free underneath);
# GCC's mismatched-new-delete heuristic cannot see the replacement and warns.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(engine_realtime_test PRIVATE -Wno-mismatched-new-delete)
endif()
