#pragma once
// acos and 2-D normalisation of many floats at once, four lanes per
// instruction (SSE2 on x86-64, NEON on AArch64, plain floats elsewhere), so
// the 14 angles of one input row (angle_features.hpp) take a few vector
// instructions instead of 14 calls of std::acos and 8 scalar norms. Neither
// GCC nor Eigen vectorises these by themselves (sqrt under errno rules;
// Eigen's select is scalar, its vector sqrt an estimate).
//
// acos accuracy: at most 3.0e-7 rad from the exact acos over [-1, 1], less
// than float32 rounding of values near pi (3.3e-7); tests/features/
// features_test.cpp checks it against acos in double.
#include <cmath>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define DEIXIS_FEATURE_LANES_SSE2 1
#elif defined(__ARM_NEON) && defined(__aarch64__)
#include <arm_neon.h>
#define DEIXIS_FEATURE_LANES_NEON 1
#endif

namespace deixis {
namespace feature_lanes {

/// Four floats and the operations acos and normalisation need; every
/// operation is correctly rounded (sqrt and division included), so a lane
/// computes what the scalar expression would.
struct Lane4 {
#if defined(DEIXIS_FEATURE_LANES_SSE2)
  __m128 v;
  static Lane4 load(const float* p) noexcept { return {_mm_loadu_ps(p)}; }
  static Lane4 set1(float x) noexcept { return {_mm_set1_ps(x)}; }
  void store(float* p) const noexcept { _mm_storeu_ps(p, v); }
  friend Lane4 operator+(Lane4 a, Lane4 b) noexcept { return {_mm_add_ps(a.v, b.v)}; }
  friend Lane4 operator-(Lane4 a, Lane4 b) noexcept { return {_mm_sub_ps(a.v, b.v)}; }
  friend Lane4 operator*(Lane4 a, Lane4 b) noexcept { return {_mm_mul_ps(a.v, b.v)}; }
  friend Lane4 operator/(Lane4 a, Lane4 b) noexcept { return {_mm_div_ps(a.v, b.v)}; }
  friend Lane4 sqrt(Lane4 a) noexcept { return {_mm_sqrt_ps(a.v)}; }
  friend Lane4 abs(Lane4 a) noexcept { return {_mm_andnot_ps(_mm_set1_ps(-0.0f), a.v)}; }
  friend Lane4 greater(Lane4 a, Lane4 b) noexcept { return {_mm_cmpgt_ps(a.v, b.v)}; }  ///< all-ones where a > b
  /// mask ? a : b, lane by lane (mask from greater()).
  friend Lane4 select(Lane4 mask, Lane4 a, Lane4 b) noexcept {
    return {_mm_or_ps(_mm_and_ps(mask.v, a.v), _mm_andnot_ps(mask.v, b.v))};
  }
#elif defined(DEIXIS_FEATURE_LANES_NEON)
  float32x4_t v;
  static Lane4 load(const float* p) noexcept { return {vld1q_f32(p)}; }
  static Lane4 set1(float x) noexcept { return {vdupq_n_f32(x)}; }
  void store(float* p) const noexcept { vst1q_f32(p, v); }
  friend Lane4 operator+(Lane4 a, Lane4 b) noexcept { return {vaddq_f32(a.v, b.v)}; }
  friend Lane4 operator-(Lane4 a, Lane4 b) noexcept { return {vsubq_f32(a.v, b.v)}; }
  friend Lane4 operator*(Lane4 a, Lane4 b) noexcept { return {vmulq_f32(a.v, b.v)}; }
  friend Lane4 operator/(Lane4 a, Lane4 b) noexcept { return {vdivq_f32(a.v, b.v)}; }
  friend Lane4 sqrt(Lane4 a) noexcept { return {vsqrtq_f32(a.v)}; }
  friend Lane4 abs(Lane4 a) noexcept { return {vabsq_f32(a.v)}; }
  friend Lane4 greater(Lane4 a, Lane4 b) noexcept { return {vreinterpretq_f32_u32(vcgtq_f32(a.v, b.v))}; }
  friend Lane4 select(Lane4 mask, Lane4 a, Lane4 b) noexcept {
    return {vbslq_f32(vreinterpretq_u32_f32(mask.v), a.v, b.v)};
  }
#else
  float v[4];
  static Lane4 load(const float* p) noexcept { return {{p[0], p[1], p[2], p[3]}}; }
  static Lane4 set1(float x) noexcept { return {{x, x, x, x}}; }
  void store(float* p) const noexcept {
    for (int k = 0; k < 4; ++k) p[k] = v[k];
  }
  template <typename F>
  static Lane4 map(Lane4 a, Lane4 b, F f) noexcept {
    return {{f(a.v[0], b.v[0]), f(a.v[1], b.v[1]), f(a.v[2], b.v[2]), f(a.v[3], b.v[3])}};
  }
  friend Lane4 operator+(Lane4 a, Lane4 b) noexcept { return map(a, b, [](float x, float y) { return x + y; }); }
  friend Lane4 operator-(Lane4 a, Lane4 b) noexcept { return map(a, b, [](float x, float y) { return x - y; }); }
  friend Lane4 operator*(Lane4 a, Lane4 b) noexcept { return map(a, b, [](float x, float y) { return x * y; }); }
  friend Lane4 operator/(Lane4 a, Lane4 b) noexcept { return map(a, b, [](float x, float y) { return x / y; }); }
  friend Lane4 sqrt(Lane4 a) noexcept { return map(a, a, [](float x, float) { return std::sqrt(x); }); }
  friend Lane4 abs(Lane4 a) noexcept { return map(a, a, [](float x, float) { return std::fabs(x); }); }
  /// 1 where a > b (the plain form of a mask), else 0.
  friend Lane4 greater(Lane4 a, Lane4 b) noexcept { return map(a, b, [](float x, float y) { return x > y ? 1.0f : 0.0f; }); }
  friend Lane4 select(Lane4 mask, Lane4 a, Lane4 b) noexcept {
    return {{mask.v[0] != 0.0f ? a.v[0] : b.v[0], mask.v[1] != 0.0f ? a.v[1] : b.v[1],
             mask.v[2] != 0.0f ? a.v[2] : b.v[2], mask.v[3] != 0.0f ? a.v[3] : b.v[3]}};
  }
#endif
};

/// acos of four lanes in [-1, 1]. |x| <= 1/2: pi/2 - asin(x); above:
/// 2 asin(sqrt((1 - |x|) / 2)), mirrored about pi/2 for negative x, which
/// keeps the accuracy where acos is steep (x near +-1). asin(s) = s + s z P(z),
/// z = s^2, s in [0, 1/2]: P of degree 4 fitted by features/fit_acos.py.
inline Lane4 acos4(Lane4 x) noexcept {
  const Lane4 half = Lane4::set1(0.5f), two = Lane4::set1(2.0f), zero = Lane4::set1(0.0f);
  const Lane4 a = abs(x);
  const Lane4 big = greater(a, half);
  const Lane4 z = select(big, (Lane4::set1(1.0f) - a) * half, a * a);
  const Lane4 s = select(big, sqrt(z), a);
  Lane4 p = Lane4::set1(4.213034294e-02f) * z + Lane4::set1(2.421011370e-02f);
  p = p * z + Lane4::set1(4.546151608e-02f);
  p = p * z + Lane4::set1(7.495400412e-02f);
  p = p * z + Lane4::set1(1.666674855e-01f);
  const Lane4 asin_s = s + s * z * p;
  const Lane4 negative = greater(zero, x);
  const Lane4 outer = select(negative, Lane4::set1(3.14159265358979f) - two * asin_s, two * asin_s);
  const Lane4 inner = Lane4::set1(1.57079632679490f) - select(negative, zero - asin_s, asin_s);
  return select(big, outer, inner);
}

}  // namespace feature_lanes

/// out[k] = acos(x[k]) for N (a multiple of 4) floats in [-1, 1].
template <int N>
inline void acos_lanes(const float (&x)[N], float (&out)[N]) noexcept {
  static_assert(N % 4 == 0, "whole groups of four lanes");
  for (int k = 0; k < N; k += 4) feature_lanes::acos4(feature_lanes::Lane4::load(x + k)).store(out + k);
}

/// Each (u[k], w[k]) divided by its length sqrt(u^2 + w^2), or (0, 0) when
/// that is 0: for N (a multiple of 4) 2-D vectors, correctly rounded as the
/// scalar expression.
template <int N>
inline void normalize2_lanes(float (&u)[N], float (&w)[N]) noexcept {
  static_assert(N % 4 == 0, "whole groups of four lanes");
  using feature_lanes::Lane4;
  for (int k = 0; k < N; k += 4) {
    const Lane4 a = Lane4::load(u + k), b = Lane4::load(w + k);
    const Lane4 n = sqrt(a * a + b * b);
    const Lane4 nonzero = greater(n, Lane4::set1(0.0f));
    const Lane4 one = Lane4::set1(1.0f);
    const Lane4 safe_n = select(nonzero, n, one);  // no 0/0 in the lanes that are dropped
    select(nonzero, a / safe_n, Lane4::set1(0.0f)).store(u + k);
    select(nonzero, b / safe_n, Lane4::set1(0.0f)).store(w + k);
  }
}

}  // namespace deixis
