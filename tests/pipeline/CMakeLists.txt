# The Avatar pipeline. avatar.cpp is compiled into the test itself, with
# EIGEN_RUNTIME_NO_MALLOC, so that the no-allocation check reaches inside it
# (Eigen's own allocations bypass operator new). The sanitizer pass links
# deixis_pipeline's avatar.cpp instead: it checks memory errors, the Release
# and aarch64 passes check the allocations, and avatar.cpp is the project's
# slowest unit to compile under the sanitizers (about 90 CPU-s).
if(DEIXIS_SANITIZE)
  deixis_add_test(pipeline_avatar_test OPTIMISED
    SOURCES avatar_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
    LIBS deixis::pipeline deixis::engine deixis::ik deixis::weights deixis::io ${CMAKE_DL_LIBS} Threads::Threads)
else()
  deixis_add_test(pipeline_avatar_test
    SOURCES avatar_test.cpp ${PROJECT_SOURCE_DIR}/pipeline/avatar.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
    LIBS deixis::engine deixis::ik deixis::weights deixis::io ${CMAKE_DL_LIBS} Threads::Threads)
  target_compile_definitions(pipeline_avatar_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
endif()
target_include_directories(pipeline_avatar_test PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR})
target_compile_definitions(pipeline_avatar_test PRIVATE
  DEIXIS_DEMO_SESSION="${PROJECT_SOURCE_DIR}/examples/demo-session.csv")
if(TARGET deixis_devices)
  target_compile_definitions(pipeline_avatar_test PRIVATE DEIXIS_HAVE_DEVICES=1)
endif()
