deixis_header_module(engine DEPS deixis::features)

# The hot kernels (engine/kernels/) compiled three times, for the x86-64
# baseline (SSE2), AVX2 + FMA and AVX-512, and chosen once at start-up from
# cpuid (kernels/dispatch.hpp). Each build's code lives in its own namespace
# (simd/vec.hpp), so the three never share a symbol. On AArch64 once, for
# NEON (kernels/isa_neon.cpp; every ARMv8-A core has it). Elsewhere
# isa_sse2.cpp compiles to plain floats.
add_library(deixis_engine_kernels STATIC kernels/dispatch.cpp)
add_library(deixis::engine_kernels ALIAS deixis_engine_kernels)
set_target_properties(deixis_engine_kernels PROPERTIES EXPORT_NAME engine_kernels POSITION_INDEPENDENT_CODE ON)
target_include_directories(deixis_engine_kernels PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(deixis_engine_kernels PUBLIC cxx_std_17)
target_compile_definitions(deixis_engine_kernels PUBLIC DEIXIS_ENGINE_DISPATCH=1)
target_link_libraries(deixis_engine_kernels PRIVATE $<BUILD_INTERFACE:deixis_warnings>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(deixis_engine_kernels PRIVATE kernels/isa_sse2.cpp kernels/isa_avx2.cpp kernels/isa_avx512.cpp)
  target_compile_definitions(deixis_engine_kernels PRIVATE DEIXIS_KERNELS_X86=1)
  set_source_files_properties(kernels/isa_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set(avx512_flags -mavx512f -mavx512vl -mavx512bw -mavx512dq -mavx2 -mfma)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12's own avx512fintrin.h trips -Wuninitialized (GCC bug 105593, fixed in 13).
    list(APPEND avx512_flags -Wno-uninitialized -Wno-maybe-uninitialized)
  endif()
  set_source_files_properties(kernels/isa_avx512.cpp PROPERTIES COMPILE_OPTIONS "${avx512_flags}")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  target_sources(deixis_engine_kernels PRIVATE kernels/isa_neon.cpp)
  target_compile_definitions(deixis_engine_kernels PRIVATE DEIXIS_KERNELS_NEON=1)
else()
  # Plain floats, one per "register": the forced unrolls would multiply the
  # statements by the lanes they stand for (GCC spent over 9 CPU-minutes on
  # this file for aarch64 without NEON), for no gain in registers.
  target_sources(deixis_engine_kernels PRIVATE kernels/isa_sse2.cpp)
  set_property(SOURCE kernels/isa_sse2.cpp APPEND PROPERTY COMPILE_DEFINITIONS DEIXIS_NO_FORCED_UNROLL=1)
endif()
# Sanitizer builds leave the kernel builds uninstrumented: clang with ASan and
# UBSan spends tens of CPU-minutes on each of these files (measured: over 5
# for isa_sse2.cpp alone without finishing), and their arithmetic is checked
# against the plain path by tests/engine/kernels_test.cpp in the Release pass.
if(DEIXIS_SANITIZE)
  foreach(isa_source kernels/isa_sse2.cpp kernels/isa_avx2.cpp kernels/isa_avx512.cpp kernels/isa_neon.cpp)
    set_property(SOURCE ${isa_source} APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=address,undefined)
  endforeach()
endif()
target_link_libraries(deixis_engine INTERFACE deixis_engine_kernels)
install(TARGETS deixis_engine_kernels EXPORT deixisTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
