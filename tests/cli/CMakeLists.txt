deixis_add_test(cli_retarget_test SOURCES retarget_cli_test.cpp LIBS deixis::engine deixis::weights deixis::ik)
target_include_directories(cli_retarget_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(cli_retarget_test PRIVATE DEIXIS_CLI="$<TARGET_FILE:deixis>")
add_dependencies(cli_retarget_test deixis)
deixis_add_test(cli_retarget_official_test SHARED_DATA SOURCES retarget_official_test.cpp LIBS deixis::engine deixis::weights deixis::ik)
target_include_directories(cli_retarget_official_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(cli_retarget_official_test PRIVATE DEIXIS_CLI="$<TARGET_FILE:deixis>")
add_dependencies(cli_retarget_official_test deixis)
# Blender's own BVH importer reads what --bvh writes (skipped without Blender).
add_test(NAME cli_bvh_blender_import
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/blender_bvh_import.sh $<TARGET_FILE:deixis>
                 ${CMAKE_CURRENT_SOURCE_DIR}/blender_bvh_import.py ${PROJECT_SOURCE_DIR}/examples/demo-session.csv
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_bvh_blender_import PROPERTIES SKIP_RETURN_CODE 77)
# A long session for the memory test and the whole-command figures (bench/README.md); generated, never committed.
add_executable(make_long_session make_long_session.cpp)
target_link_libraries(make_long_session PRIVATE deixis::engine deixis_warnings)
target_include_directories(make_long_session PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Hostile input and file systems (issue 15): about 100 runs of deixis; the memory case retargets
# 110,000 rows (about 3 s of CPU, more wall time for the fsync of its 110 MB of output).
deixis_add_test(cli_hostile_test SOURCES hostile_cli_test.cpp LIBS deixis::engine)
target_include_directories(cli_hostile_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(cli_hostile_test PRIVATE DEIXIS_CLI="$<TARGET_FILE:deixis>"
                           DEIXIS_MAKE_LONG_SESSION="$<TARGET_FILE:make_long_session>")
add_dependencies(cli_hostile_test deixis make_long_session)
# A short run of the session CSV fuzzer (sanitizer build with DEIXIS_FUZZ; a few seconds).
if(TARGET fuzz_session_csv)
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_session_csv)
  file(MAKE_DIRECTORY ${scratch})
  add_test(NAME fuzz_session_csv_short
           COMMAND fuzz_session_csv -runs=20000 -seed=1 -max_len=8192 ${scratch} ${PROJECT_SOURCE_DIR}/cli/fuzz/seeds)
endif()
# The CSV number parser and printer on their own (a fraction of a second).
deixis_add_test(cli_csv_number_test SOURCES csv_number_test.cpp)
target_include_directories(cli_csv_number_test PRIVATE ${PROJECT_SOURCE_DIR})
add_executable(peak_rss peak_rss.cpp)
target_link_libraries(peak_rss PRIVATE deixis_warnings)
target_compile_definitions(cli_hostile_test PRIVATE DEIXIS_PEAK_RSS="$<TARGET_FILE:peak_rss>")
add_dependencies(cli_hostile_test peak_rss)
