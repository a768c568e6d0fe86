deixis_add_test(weights_official_parity SHARED_DATA
  SOURCES official_parity_test.cpp
  LIBS deixis::weights)
