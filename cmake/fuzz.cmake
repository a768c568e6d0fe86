# libFuzzer targets (DEIXIS_FUZZ=ON, clang). The service's libraries (link,
# daemon) carry libFuzzer's coverage themselves (deixis_fuzz_coverage), so one
# build of them serves both the tests and the fuzzers; the devices' fuzzers
# have a second build of the parsers (devices/fuzz/CMakeLists.txt says why);
# the header-only parsers (weights, skeleton, BVH, session CSV, rooms) get it
# through the fuzzer's own translation unit.
set(DEIXIS_FUZZ_COMPILE_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
set(DEIXIS_FUZZ_ENABLED OFF)
if(DEIXIS_FUZZ)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(DEIXIS_FUZZ_ENABLED ON)
  else()
    message(WARNING "DEIXIS_FUZZ needs clang (libFuzzer); fuzz targets not built")
  endif()
endif()

# Coverage for a library the fuzzers link. Outside a fuzz build, nothing.
function(deixis_fuzz_coverage target)
  if(DEIXIS_FUZZ_ENABLED)
    target_compile_options(${target} PRIVATE ${DEIXIS_FUZZ_COMPILE_FLAGS})
    # Whatever links the instrumented library needs the sanitizers' runtime
    # (without libFuzzer, the coverage hooks are the runtime's no-ops).
    target_link_options(${target} INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined>)
  endif()
endfunction()

# deixis_add_fuzzer(name source lib...): one libFuzzer executable.
function(deixis_add_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${DEIXIS_FUZZ_COMPILE_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_libraries(${name} PRIVATE ${ARGN} deixis_warnings)
endfunction()
