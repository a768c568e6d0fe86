deixis_add_test(features_test SOURCES features_test.cpp LIBS deixis::features)
