// Start-up choice of the kernels' instruction set (dispatch.hpp).
#include "dispatch.hpp"

#include <cstring>

namespace deixis {

#if defined(DEIXIS_KERNELS_NEON)
const NetworkKernels& network_kernels_neon() noexcept;
#else
const NetworkKernels& network_kernels_sse2() noexcept;
#endif
#if defined(DEIXIS_KERNELS_X86)
const NetworkKernels& network_kernels_avx2() noexcept;
const NetworkKernels& network_kernels_avx512() noexcept;
#endif

namespace {

// The build every CPU of this architecture runs: SSE2 on x86-64, NEON on
// AArch64 (part of ARMv8-A), plain floats elsewhere (isa_sse2.cpp compiled
// without SSE).
const NetworkKernels& baseline_kernels() noexcept {
#if defined(DEIXIS_KERNELS_NEON)
  return network_kernels_neon();
#else
  return network_kernels_sse2();
#endif
}

// __builtin_cpu_supports checks the OS's register support (XCR0) too.
[[maybe_unused]] bool cpu_has_avx512() noexcept {
#if defined(DEIXIS_KERNELS_X86)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

[[maybe_unused]] bool cpu_has_avx2() noexcept {
#if defined(DEIXIS_KERNELS_X86)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

const NetworkKernels& choose() noexcept {
#if defined(DEIXIS_KERNELS_X86)
  if (cpu_has_avx512()) return network_kernels_avx512();
  if (cpu_has_avx2()) return network_kernels_avx2();
#endif
  return baseline_kernels();
}

}  // namespace

const NetworkKernels& best_network_kernels() noexcept {
  static const NetworkKernels& chosen = choose();
  return chosen;
}

const NetworkKernels* network_kernels_for(const char* isa) noexcept {
  // "sse2" also names the baseline of other architectures (the tests ask for it).
  if (std::strcmp(isa, "sse2") == 0 || std::strcmp(isa, baseline_kernels().isa) == 0) return &baseline_kernels();
#if defined(DEIXIS_KERNELS_X86)
  if (std::strcmp(isa, "avx2") == 0) return cpu_has_avx2() ? &network_kernels_avx2() : nullptr;
  if (std::strcmp(isa, "avx512") == 0) return cpu_has_avx512() ? &network_kernels_avx512() : nullptr;
#endif
  return nullptr;
}

namespace {
// Chosen at start-up, so no frame pays for the first call.
[[maybe_unused]] const bool g_chosen_at_startup = (best_network_kernels(), true);
}  // namespace

}  // namespace deixis
