#pragma once
// Which build of the hot kernels runs. Linked with the compiled
// deixis_engine_kernels library (the project's own build: DEIXIS_ENGINE_DISPATCH
// is set by it), the choice is made once, at start-up, from cpuid: AVX-512
// (F, VL, BW, DQ) if the CPU and the OS support it, else AVX2 + FMA, else the
// SSE2 baseline; on AArch64 it is the NEON build (every core has NEON).
// Header-only, the kernels are compiled inline for whatever
// flags the including code uses (-mavx2 -mfma, -march=native, ...).
#include "kernel_table.hpp"

#if !defined(DEIXIS_ENGINE_DISPATCH)
#include "network_kernels.hpp"
#endif

namespace deixis {

#if defined(DEIXIS_ENGINE_DISPATCH)
/// The fastest table this CPU runs (chosen once; the reference stays valid).
const NetworkKernels& best_network_kernels() noexcept;
/// The table for `isa` ("avx512", "avx2", "sse2", "neon"), or nullptr when
/// it was not built or this CPU cannot run it (tests compare every one it
/// can). "sse2" also names the baseline build of a non-x86 architecture.
const NetworkKernels* network_kernels_for(const char* isa) noexcept;
#else
inline const NetworkKernels& best_network_kernels() noexcept { return DEIXIS_SIMD_NS::network_kernels_table(); }
inline const NetworkKernels* network_kernels_for(const char* isa) noexcept {
  const char* mine = DEIXIS_SIMD_NS::kIsaName;
  for (int k = 0;; ++k) {
    if (isa[k] != mine[k]) return nullptr;
    if (isa[k] == '\0') return &best_network_kernels();
  }
}
#endif

}  // namespace deixis
