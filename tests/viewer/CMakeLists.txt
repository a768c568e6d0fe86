# The report writer (C++), and the viewer in a real browser (node + Debian's
# chromium through playwright-core; skipped with 77 when either is missing).
deixis_add_test(viewer_report_test SOURCES report_test.cpp LIBS deixis_viewer_report nlohmann_json::nlohmann_json)
add_test(NAME viewer_make_report_test
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/make_report_test.sh $<TARGET_FILE:make_report> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(viewer_make_report_test PROPERTIES SKIP_RETURN_CODE 77)

# The readers and measures of the viewer in node, no browser (analytic cases).
find_program(DEIXIS_TEST_NODE NAMES node nodejs)
if(DEIXIS_TEST_NODE)
  add_test(NAME viewer_units_test COMMAND ${DEIXIS_TEST_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/units_test.mjs)
else()
  add_test(NAME viewer_units_test COMMAND sh -c "echo 'skipped: node not found'; exit 77")
endif()
set_tests_properties(viewer_units_test PROPERTIES SKIP_RETURN_CODE 77)

find_program(DEIXIS_CHROMIUM NAMES chromium chromium-browser)
if(NOT DEIXIS_CHROMIUM)
  set(DEIXIS_CHROMIUM /usr/bin/chromium)
endif()
set(viewer_test_args
  --node-modules "${DEIXIS_VIEWER_NODE_MODULES}" --chromium "${DEIXIS_CHROMIUM}"
  --deixis $<TARGET_FILE:deixis> --make-report $<TARGET_FILE:make_report>
  --source-dir "${PROJECT_SOURCE_DIR}" --viewer-js "${PROJECT_BINARY_DIR}/viewer/generated/viewer.js")
if(DEIXIS_VIEWER_BUNDLE AND DEIXIS_NODE AND DEIXIS_VIEWER_NODE_MODULES)
  add_test(NAME viewer_browser_test
           COMMAND ${DEIXIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs ${viewer_test_args}
                   --out-dir ${CMAKE_CURRENT_BINARY_DIR}/artefacts)
  # A performance check, apart from the unit tests: 18,000 frames load in under 2 s and play at 60 fps.
  add_test(NAME viewer_performance_test
           COMMAND ${DEIXIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/performance_test.mjs ${viewer_test_args}
                   --out-dir ${CMAKE_CURRENT_BINARY_DIR}/artefacts-performance)
  set_tests_properties(viewer_performance_test PROPERTIES LABELS performance RUN_SERIAL TRUE TIMEOUT 600)
  set_tests_properties(viewer_browser_test PROPERTIES TIMEOUT 600)
  set_tests_properties(viewer_browser_test viewer_performance_test PROPERTIES SKIP_RETURN_CODE 77)
else()
  foreach(t viewer_browser_test viewer_performance_test)
    add_test(NAME ${t} COMMAND sh -c "echo 'skipped: this build has no viewer bundle (node or npm not found, or DEIXIS_VIEWER_BUNDLE=OFF)'; exit 77")
    set_tests_properties(${t} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
  set_tests_properties(viewer_performance_test PROPERTIES LABELS performance)
endif()
