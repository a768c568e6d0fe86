# libFuzzer target for the session CSV reader (clang, DEIXIS_FUZZ=ON); seeds in seeds/.
# The short ctest run is registered in tests/cli/CMakeLists.txt.
add_executable(fuzz_session_csv fuzz_session_csv.cpp)
target_compile_options(fuzz_session_csv PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
target_link_options(fuzz_session_csv PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_libraries(fuzz_session_csv PRIVATE deixis::engine deixis_warnings)
