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
