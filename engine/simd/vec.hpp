#pragma once
// Fixed-width float vectors for the engine's hot kernels, built from the
// widest registers the translation unit is compiled for: AVX-512 (zmm),
// AVX2 + FMA (ymm), SSE2 (xmm, the x86-64 baseline), NEON (the 128-bit
// Advanced SIMD every AArch64 core has), or plain floats elsewhere. Vec<8> holds the gating GRU's 6 units (padded), Vec<16> the
// latent width; the same kernel source serves every instruction set.
//
// Everything here lives in a namespace named after the instruction set
// (deixis::simd_avx512, simd_avx2, simd_sse2, simd_neon, simd_scalar), so translation
// units compiled with different flags never share a symbol (no ODR clash,
// no AVX-512 code reached from a baseline caller). No Eigen and no standard
// library templates inside: their instantiations would be shared.
//
// fma(a, b, c) = a * b + c: fused (one rounding) where the ISA has FMA
// (AVX2, AVX-512, NEON), a multiply then an add on SSE2, so results differ
// between ISAs by float rounding only.
#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <immintrin.h>
#elif defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#endif

#if defined(__AVX512F__) && defined(__AVX2__) && defined(__FMA__)
#define DEIXIS_SIMD_NS simd_avx512
#define DEIXIS_SIMD_MAX_LANES 16
#elif defined(__AVX2__) && defined(__FMA__)
#define DEIXIS_SIMD_NS simd_avx2
#define DEIXIS_SIMD_MAX_LANES 8
#elif defined(__SSE2__)
#define DEIXIS_SIMD_NS simd_sse2
#define DEIXIS_SIMD_MAX_LANES 4
#elif defined(__aarch64__) && defined(__ARM_NEON)
#define DEIXIS_SIMD_NS simd_neon
#define DEIXIS_SIMD_MAX_LANES 4
#define DEIXIS_SIMD_NEON 1
#else
#define DEIXIS_SIMD_NS simd_scalar
#define DEIXIS_SIMD_MAX_LANES 1
#endif

#if defined(__GNUC__)
#define DEIXIS_SIMD_INLINE inline __attribute__((always_inline))
#else
#define DEIXIS_SIMD_INLINE inline
#endif

// Fully unrolled loops: the kernels' loops run over register arrays (gates,
// accumulators), which stay in registers only when every index is a constant.
// Sanitizer builds leave the unrolling to the compiler: clang at -O1 with
// ASan takes many minutes over the forced unrolls, and can refuse them
// (-Wpass-failed); the arithmetic is the same either way.
#if defined(DEIXIS_NO_FORCED_UNROLL)
#define DEIXIS_UNROLL
#elif defined(__clang__)
#define DEIXIS_UNROLL _Pragma("unroll")
#elif defined(__GNUC__)
#define DEIXIS_UNROLL _Pragma("GCC unroll 64")
#else
#define DEIXIS_UNROLL
#endif

namespace deixis::DEIXIS_SIMD_NS {

/// The instruction set this namespace was compiled for.
#if defined(DEIXIS_SIMD_NEON)
inline constexpr const char* kIsaName = "neon";
#else
inline constexpr const char* kIsaName =
    DEIXIS_SIMD_MAX_LANES == 16 ? "avx512" : DEIXIS_SIMD_MAX_LANES == 8 ? "avx2" : DEIXIS_SIMD_MAX_LANES == 4 ? "sse2" : "scalar";
#endif

// One native register of L lanes and its operations.
template <int L>
struct Reg;

#if defined(DEIXIS_SIMD_NEON)
// NEON: fused multiply-add (vfmaq_f32, one rounding, as FMA on AVX2); the
// exp's n rounds to nearest, ties to even (vcvtnq_s32_f32), as SSE's
// _mm_cvtps_epi32 does under the default rounding mode.
template <>
struct Reg<4> {
  float32x4_t v;
  static DEIXIS_SIMD_INLINE Reg load(const float* p) { return {vld1q_f32(p)}; }
  DEIXIS_SIMD_INLINE void store(float* p) const { vst1q_f32(p, v); }
  static DEIXIS_SIMD_INLINE Reg set1(float x) { return {vdupq_n_f32(x)}; }
  friend DEIXIS_SIMD_INLINE Reg operator+(Reg a, Reg b) { return {vaddq_f32(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator-(Reg a, Reg b) { return {vsubq_f32(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator*(Reg a, Reg b) { return {vmulq_f32(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator/(Reg a, Reg b) { return {vdivq_f32(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg fma(Reg a, Reg b, Reg c) { return {vfmaq_f32(c.v, a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg max(Reg a, Reg b) { return {vmaxq_f32(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg min(Reg a, Reg b) { return {vminq_f32(a.v, b.v)}; }
  /// n = round-to-nearest(y) as a float, and 2^n (for |n| <= 126).
  friend DEIXIS_SIMD_INLINE void round_pow2(Reg y, Reg& n, Reg& pow2n) {
    const int32x4_t i = vcvtnq_s32_f32(y.v);
    n.v = vcvtq_f32_s32(i);
    pow2n.v = vreinterpretq_f32_s32(vshlq_n_s32(vaddq_s32(i, vdupq_n_s32(127)), 23));
  }
};
#elif DEIXIS_SIMD_MAX_LANES >= 4
template <>
struct Reg<4> {
  __m128 v;
  static DEIXIS_SIMD_INLINE Reg load(const float* p) { return {_mm_loadu_ps(p)}; }
  DEIXIS_SIMD_INLINE void store(float* p) const { _mm_storeu_ps(p, v); }
  static DEIXIS_SIMD_INLINE Reg set1(float x) { return {_mm_set1_ps(x)}; }
  friend DEIXIS_SIMD_INLINE Reg operator+(Reg a, Reg b) { return {_mm_add_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator-(Reg a, Reg b) { return {_mm_sub_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator*(Reg a, Reg b) { return {_mm_mul_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator/(Reg a, Reg b) { return {_mm_div_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg fma(Reg a, Reg b, Reg c) {
#if defined(__FMA__)
    return {_mm_fmadd_ps(a.v, b.v, c.v)};
#else
    return {_mm_add_ps(_mm_mul_ps(a.v, b.v), c.v)};
#endif
  }
  friend DEIXIS_SIMD_INLINE Reg max(Reg a, Reg b) { return {_mm_max_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg min(Reg a, Reg b) { return {_mm_min_ps(a.v, b.v)}; }
  /// n = round-to-nearest(y) as a float, and 2^n (for |n| <= 126).
  friend DEIXIS_SIMD_INLINE void round_pow2(Reg y, Reg& n, Reg& pow2n) {
    const __m128i i = _mm_cvtps_epi32(y.v);
    n.v = _mm_cvtepi32_ps(i);
    pow2n.v = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(i, _mm_set1_epi32(127)), 23));
  }
};
#endif

#if DEIXIS_SIMD_MAX_LANES >= 8
template <>
struct Reg<8> {
  __m256 v;
  static DEIXIS_SIMD_INLINE Reg load(const float* p) { return {_mm256_loadu_ps(p)}; }
  DEIXIS_SIMD_INLINE void store(float* p) const { _mm256_storeu_ps(p, v); }
  static DEIXIS_SIMD_INLINE Reg set1(float x) { return {_mm256_set1_ps(x)}; }
  friend DEIXIS_SIMD_INLINE Reg operator+(Reg a, Reg b) { return {_mm256_add_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator-(Reg a, Reg b) { return {_mm256_sub_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator*(Reg a, Reg b) { return {_mm256_mul_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator/(Reg a, Reg b) { return {_mm256_div_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg fma(Reg a, Reg b, Reg c) { return {_mm256_fmadd_ps(a.v, b.v, c.v)}; }
  friend DEIXIS_SIMD_INLINE Reg max(Reg a, Reg b) { return {_mm256_max_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg min(Reg a, Reg b) { return {_mm256_min_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE void round_pow2(Reg y, Reg& n, Reg& pow2n) {
    const __m256i i = _mm256_cvtps_epi32(y.v);
    n.v = _mm256_cvtepi32_ps(i);
    pow2n.v = _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_add_epi32(i, _mm256_set1_epi32(127)), 23));
  }
};
#endif

#if DEIXIS_SIMD_MAX_LANES >= 16
template <>
struct Reg<16> {
  __m512 v;
  static DEIXIS_SIMD_INLINE Reg load(const float* p) { return {_mm512_loadu_ps(p)}; }
  DEIXIS_SIMD_INLINE void store(float* p) const { _mm512_storeu_ps(p, v); }
  static DEIXIS_SIMD_INLINE Reg set1(float x) { return {_mm512_set1_ps(x)}; }
  friend DEIXIS_SIMD_INLINE Reg operator+(Reg a, Reg b) { return {_mm512_add_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator-(Reg a, Reg b) { return {_mm512_sub_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator*(Reg a, Reg b) { return {_mm512_mul_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg operator/(Reg a, Reg b) { return {_mm512_div_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg fma(Reg a, Reg b, Reg c) { return {_mm512_fmadd_ps(a.v, b.v, c.v)}; }
#if defined(__GNUC__)
  /// a * (*b) + c with *b broadcast by the fma itself ({1to16}: one fused
  /// uop instead of a broadcast and an fma; GCC does not fold set1 into it).
  friend DEIXIS_SIMD_INLINE Reg fma_broadcast(Reg a, const float* b, Reg c) {
    __asm__("vfmadd231ps %[b]%{1to16%}, %[a], %[c]" : [c] "+v"(c.v) : [a] "v"(a.v), [b] "m"(*b));
    return c;
  }
#endif
  friend DEIXIS_SIMD_INLINE Reg max(Reg a, Reg b) { return {_mm512_max_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE Reg min(Reg a, Reg b) { return {_mm512_min_ps(a.v, b.v)}; }
  friend DEIXIS_SIMD_INLINE void round_pow2(Reg y, Reg& n, Reg& pow2n) {
    const __m512i i = _mm512_cvtps_epi32(y.v);
    n.v = _mm512_cvtepi32_ps(i);
    pow2n.v = _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_add_epi32(i, _mm512_set1_epi32(127)), 23));
  }
};
#endif

#if DEIXIS_SIMD_MAX_LANES == 1
template <>
struct Reg<1> {
  float v;
  static DEIXIS_SIMD_INLINE Reg load(const float* p) { return {*p}; }
  DEIXIS_SIMD_INLINE void store(float* p) const { *p = v; }
  static DEIXIS_SIMD_INLINE Reg set1(float x) { return {x}; }
  friend DEIXIS_SIMD_INLINE Reg operator+(Reg a, Reg b) { return {a.v + b.v}; }
  friend DEIXIS_SIMD_INLINE Reg operator-(Reg a, Reg b) { return {a.v - b.v}; }
  friend DEIXIS_SIMD_INLINE Reg operator*(Reg a, Reg b) { return {a.v * b.v}; }
  friend DEIXIS_SIMD_INLINE Reg operator/(Reg a, Reg b) { return {a.v / b.v}; }
  friend DEIXIS_SIMD_INLINE Reg fma(Reg a, Reg b, Reg c) { return {a.v * b.v + c.v}; }
  friend DEIXIS_SIMD_INLINE Reg max(Reg a, Reg b) { return {a.v > b.v ? a.v : b.v}; }
  friend DEIXIS_SIMD_INLINE Reg min(Reg a, Reg b) { return {a.v < b.v ? a.v : b.v}; }
  friend DEIXIS_SIMD_INLINE void round_pow2(Reg y, Reg& n, Reg& pow2n) {
    const int i = static_cast<int>(y.v >= 0.0f ? y.v + 0.5f : y.v - 0.5f);
    n.v = static_cast<float>(i);
    const unsigned bits = static_cast<unsigned>(i + 127) << 23;
    __builtin_memcpy(&pow2n.v, &bits, sizeof bits);
  }
};
#endif

/// N floats as N / L native registers of L lanes (L = min(N, widest)).
template <int N>
struct Vec {
  static constexpr int L = N < DEIXIS_SIMD_MAX_LANES ? N : DEIXIS_SIMD_MAX_LANES;
  static constexpr int R = N / L;
  static_assert(N % L == 0, "a width the registers divide");
  Reg<L> r[R];

  static DEIXIS_SIMD_INLINE Vec load(const float* p) {
    Vec o;
    DEIXIS_UNROLL for (int k = 0; k < R; ++k) o.r[k] = Reg<L>::load(p + k * L);
    return o;
  }
  DEIXIS_SIMD_INLINE void store(float* p) const {
    DEIXIS_UNROLL for (int k = 0; k < R; ++k) r[k].store(p + k * L);
  }
  static DEIXIS_SIMD_INLINE Vec set1(float x) {
    Vec o;
    DEIXIS_UNROLL for (int k = 0; k < R; ++k) o.r[k] = Reg<L>::set1(x);
    return o;
  }
  static DEIXIS_SIMD_INLINE Vec zero() { return set1(0.0f); }
};

#define DEIXIS_VEC_BINARY(OP)                                        \
  template <int N>                                                   \
  DEIXIS_SIMD_INLINE Vec<N> operator OP(Vec<N> a, Vec<N> b) {        \
    Vec<N> o;                                                        \
    DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) o.r[k] = a.r[k] OP b.r[k];   \
    return o;                                                        \
  }
DEIXIS_VEC_BINARY(+)
DEIXIS_VEC_BINARY(-)
DEIXIS_VEC_BINARY(*)
DEIXIS_VEC_BINARY(/)
#undef DEIXIS_VEC_BINARY

template <int N>
DEIXIS_SIMD_INLINE Vec<N> fma(Vec<N> a, Vec<N> b, Vec<N> c) {
  Vec<N> o;
  DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) o.r[k] = fma(a.r[k], b.r[k], c.r[k]);
  return o;
}
/// a * (*b) + c, *b broadcast.
template <int N>
DEIXIS_SIMD_INLINE Vec<N> fma_broadcast(Vec<N> a, const float* b, Vec<N> c) {
  Vec<N> o;
#if DEIXIS_SIMD_MAX_LANES == 16 && defined(__GNUC__)
  if constexpr (Vec<N>::L == 16) {
    DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) o.r[k] = fma_broadcast(a.r[k], b, c.r[k]);
    return o;
  }
#endif
  const Reg<Vec<N>::L> bb = Reg<Vec<N>::L>::set1(*b);
  DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) o.r[k] = fma(a.r[k], bb, c.r[k]);
  return o;
}
template <int N>
DEIXIS_SIMD_INLINE Vec<N> max(Vec<N> a, Vec<N> b) {
  Vec<N> o;
  DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) o.r[k] = max(a.r[k], b.r[k]);
  return o;
}
template <int N>
DEIXIS_SIMD_INLINE Vec<N> min(Vec<N> a, Vec<N> b) {
  Vec<N> o;
  DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) o.r[k] = min(a.r[k], b.r[k]);
  return o;
}
template <int N>
DEIXIS_SIMD_INLINE void round_pow2(Vec<N> y, Vec<N>& n, Vec<N>& pow2n) {
  DEIXIS_UNROLL for (int k = 0; k < Vec<N>::R; ++k) round_pow2(y.r[k], n.r[k], pow2n.r[k]);
}

}  // namespace deixis::DEIXIS_SIMD_NS
