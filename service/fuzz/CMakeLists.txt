# libFuzzer targets for every packet and file parser of the daemon (clang,
# DEIXIS_FUZZ=ON), over deixis_link and deixis_service themselves (they carry
# the coverage in a fuzz build, cmake/fuzz.cmake).
set(DEIXIS_SERVICE_FUZZ_TARGETS datagram packets pose_packet text control CACHE INTERNAL "")
add_executable(deixis_service_fuzz_seeds make_seeds.cpp)
target_link_libraries(deixis_service_fuzz_seeds PRIVATE deixis_service deixis_warnings)
foreach(target ${DEIXIS_SERVICE_FUZZ_TARGETS})
  deixis_add_fuzzer(fuzz_service_${target} fuzz_${target}.cpp deixis_service)
endforeach()
# The short ctest runs are registered in tests/service/CMakeLists.txt.
