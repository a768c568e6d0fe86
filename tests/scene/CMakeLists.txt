# tests for scene/ (issue 10).
deixis_add_test(scene_room_test SOURCES room_test.cpp LIBS deixis::scene)
deixis_add_test(scene_geometry_test SOURCES geometry_test.cpp LIBS deixis::scene)
deixis_add_test(scene_inference_test SOURCES inference_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
                LIBS deixis::scene ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(scene_inference_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# The proof (scene/README.md): generated sessions (Python, the training
# generator) and scene_eval, which asserts the thresholds. Release only: the
# sanitizer build would take minutes for the same figures.
add_executable(scene_eval scene_eval.cpp)
target_link_libraries(scene_eval PRIVATE deixis::scene deixis::engine deixis::weights deixis_warnings)
if(DEIXIS_PYTHON AND NOT DEIXIS_SANITIZE)
  set(proof_dir ${CMAKE_CURRENT_BINARY_DIR}/proof-sessions)
  add_test(NAME scene_inference_proof_sessions
           COMMAND ${DEIXIS_PYTHON} ${PROJECT_SOURCE_DIR}/scene/eval/make_sessions.py --out ${proof_dir}
                   --seed 3 --people 4 --rooms 4 --motions 8)
  set_tests_properties(scene_inference_proof_sessions PROPERTIES FIXTURES_SETUP scene_proof_sessions)
  add_test(NAME scene_inference_proof COMMAND scene_eval ${proof_dir}/manifest.json --check --glide=0 --avatar-bound=1.5)
  set_tests_properties(scene_inference_proof PROPERTIES FIXTURES_REQUIRED scene_proof_sessions)
endif()

# A short libFuzzer run of the room parser (DEIXIS_FUZZ=ON with clang), from
# the committed seeds; new inputs go to a scratch folder.
if(TARGET fuzz_room_parser)
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_room_parser)
  file(MAKE_DIRECTORY ${scratch})
  add_test(NAME fuzz_room_parser_short
           COMMAND fuzz_room_parser -runs=20000 -seed=1 -max_len=8192 ${scratch} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds)
endif()
