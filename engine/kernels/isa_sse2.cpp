// The hot kernels compiled for sse2 (flags set in engine/CMakeLists.txt).
#include "network_kernels.hpp"

namespace deixis {
const NetworkKernels& network_kernels_sse2() noexcept { return DEIXIS_SIMD_NS::network_kernels_table(); }
}  // namespace deixis
