# The Avatar pipeline. avatar.cpp is compiled into the test itself, with
# EIGEN_RUNTIME_NO_MALLOC, so that the no-allocation check reaches inside it.
deixis_add_test(pipeline_avatar_test
  SOURCES avatar_test.cpp ${PROJECT_SOURCE_DIR}/pipeline/avatar.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS deixis::engine deixis::ik deixis::weights deixis::io ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(pipeline_avatar_test PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR})
target_compile_definitions(pipeline_avatar_test PRIVATE EIGEN_RUNTIME_NO_MALLOC
  DEIXIS_DEMO_SESSION="${PROJECT_SOURCE_DIR}/examples/demo-session.csv")
if(TARGET deixis_devices)
  target_compile_definitions(pipeline_avatar_test PRIVATE DEIXIS_HAVE_DEVICES=1)
endif()
