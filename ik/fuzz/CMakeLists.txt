# libFuzzer targets for the skeleton JSON and BVH readers (clang,
# DEIXIS_FUZZ=ON). The short ctest runs are registered in
# tests/ik/CMakeLists.txt; the seeds are committed in seeds/<target>/.
set(DEIXIS_IK_FUZZ_TARGETS skeleton_json bvh CACHE INTERNAL "")
foreach(target ${DEIXIS_IK_FUZZ_TARGETS})
  deixis_add_fuzzer(fuzz_${target} fuzz_${target}.cpp deixis::ik nlohmann_json::nlohmann_json)
endforeach()
