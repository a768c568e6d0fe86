# libFuzzer targets for the two weights readers (clang, DEIXIS_FUZZ=ON). The
# short ctest runs are registered in tests/weights/CMakeLists.txt; the seeds
# are committed in seeds/<target>/.
set(DEIXIS_WEIGHTS_FUZZ_TARGETS weights_json weights_binary CACHE INTERNAL "")
foreach(target ${DEIXIS_WEIGHTS_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                         -fno-omit-frame-pointer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_libraries(fuzz_${target} PRIVATE deixis::weights deixis_warnings)
endforeach()
