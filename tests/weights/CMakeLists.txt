deixis_add_test(weights_official_parity SHARED_DATA
  SOURCES official_parity_test.cpp
  LIBS deixis::weights)
deixis_add_test(weights_loader_test SOURCES loader_test.cpp LIBS deixis::weights)
target_include_directories(weights_loader_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
if(DEIXIS_PYTHON)
  add_test(NAME weights_export_test COMMAND ${DEIXIS_PYTHON} -m unittest -v test_export
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(weights_export_test PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()
deixis_add_test(weights_default_model_test SOURCES default_model_test.cpp LIBS deixis::weights)
deixis_add_test(weights_hostile_input_test SOURCES hostile_input_test.cpp LIBS deixis::weights)
target_include_directories(weights_hostile_input_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
if(TARGET deixis)
  target_compile_definitions(weights_hostile_input_test PRIVATE DEIXIS_CLI="$<TARGET_FILE:deixis>")
  add_dependencies(weights_hostile_input_test deixis)
endif()
# Short libFuzzer runs (DEIXIS_FUZZ=ON with clang) from the committed seeds;
# new inputs go to a scratch folder, never into the seeds.
foreach(target ${DEIXIS_WEIGHTS_FUZZ_TARGETS})
  if(TARGET fuzz_${target})
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_${target})
    file(MAKE_DIRECTORY ${scratch})
    add_test(NAME fuzz_${target}_short
             COMMAND fuzz_${target} -runs=2000 -seed=1 -max_len=160000 ${scratch}
                     ${PROJECT_SOURCE_DIR}/weights/fuzz/seeds/${target})
  endif()
endforeach()
