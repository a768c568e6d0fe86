# libFuzzer target for the session CSV reader (clang, DEIXIS_FUZZ=ON); seeds in seeds/.
# The short ctest run is registered in tests/cli/CMakeLists.txt.
deixis_add_fuzzer(fuzz_session_csv fuzz_session_csv.cpp deixis::engine)
