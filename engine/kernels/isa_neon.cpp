// The hot kernels compiled for NEON, the Advanced SIMD every AArch64 core
// has (no flags and no run-time check needed; engine/CMakeLists.txt builds
// this file in place of isa_sse2.cpp on aarch64).
#include "network_kernels.hpp"

#if !defined(DEIXIS_SIMD_NEON)
#error "isa_neon.cpp needs an AArch64 compiler with NEON (__aarch64__, __ARM_NEON)"
#endif

namespace deixis {
const NetworkKernels& network_kernels_neon() noexcept { return DEIXIS_SIMD_NS::network_kernels_table(); }
}  // namespace deixis
