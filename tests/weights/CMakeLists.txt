deixis_add_test(weights_official_parity SHARED_DATA
  SOURCES official_parity_test.cpp
  LIBS deixis::weights)
deixis_add_test(weights_loader_test SOURCES loader_test.cpp LIBS deixis::weights)
target_include_directories(weights_loader_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
