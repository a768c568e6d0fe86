# tests for ik/
deixis_add_test(ik_skeleton_test SOURCES test_skeleton.cpp LIBS deixis::ik nlohmann_json::nlohmann_json)
deixis_add_test(ik_solver_test SOURCES test_solver.cpp test_validate.cpp LIBS deixis::ik)
deixis_add_test(ik_bvh_test SOURCES test_bvh.cpp LIBS deixis::ik)
deixis_add_test(ik_no_alloc_test SOURCES test_no_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp LIBS deixis::ik ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(ik_no_alloc_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(ik_no_alloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
deixis_add_test(ik_official_outputs_test SOURCES test_official_outputs.cpp LIBS deixis::ik nlohmann_json::nlohmann_json)
