# libFuzzer targets for the two weights readers (clang, DEIXIS_FUZZ=ON). The
# short ctest runs are registered in tests/weights/CMakeLists.txt; the seeds
# are committed in seeds/<target>/.
set(DEIXIS_WEIGHTS_FUZZ_TARGETS weights_json weights_binary CACHE INTERNAL "")
foreach(target ${DEIXIS_WEIGHTS_FUZZ_TARGETS})
  deixis_add_fuzzer(fuzz_${target} fuzz_${target}.cpp deixis::weights)
endforeach()
