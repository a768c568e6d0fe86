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
