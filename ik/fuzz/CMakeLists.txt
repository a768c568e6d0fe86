# libFuzzer targets for the skeleton JSON and BVH readers (clang,
# DEIXIS_FUZZ=ON). The short ctest runs are registered in
# tests/ik/CMakeLists.txt; the seeds are committed in seeds/<target>/.
set(DEIXIS_IK_FUZZ_TARGETS skeleton_json bvh CACHE INTERNAL "")
foreach(target ${DEIXIS_IK_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                         -fno-omit-frame-pointer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_libraries(fuzz_${target} PRIVATE deixis::ik nlohmann_json::nlohmann_json deixis_warnings)
endforeach()
