#pragma once
// Vectorised exp, logistic, tanh and ELU for the hot kernels (vec.hpp).
//
// exp(x): x is clamped to [-87.3, 88.3] (so 2^n stays a normal float), then
// split as x = n ln2 + r with n = round(x / ln2) and |r| <= ln2 / 2, r taken
// in two parts (ln2 = C1 + C2, C1 exact in 9 bits) so n C1 is exact;
// exp(r) = 1 + r + r^2 P(r), P the degree-5 polynomial fit of
// (exp(r) - 1 - r) / r^2 (Cephes' expf coefficients); exp(x) = 2^n exp(r),
// 2^n built in the exponent bits. Relative error <= 2 ulp on the clamped
// range (tests/engine/vec_math_test.cpp measures it against double).
//
// logistic(x) = 1 / (1 + exp(-x)): absolute error <= 1.5e-7.
// tanh(x) = 1 - 2 / (1 + exp(2x)): absolute error <= 3e-7 (it is absolute,
// not relative, near 0; the network only adds and multiplies tanh values
// of order 1). Both saturate correctly: the clamp keeps exp finite.
// elu(x) = max(x, 0) + (exp(min(x, 0)) - 1), alpha = 1: exp(0) is exactly 1,
// so the second term vanishes for x >= 0; absolute error <= 1.5e-7.
#include "vec.hpp"

namespace deixis::DEIXIS_SIMD_NS {

template <int N>
DEIXIS_SIMD_INLINE Vec<N> exp(Vec<N> x) {
  using V = Vec<N>;
  x = min(max(x, V::set1(-87.3f)), V::set1(88.3f));
  V n, pow2n;
  round_pow2(x * V::set1(1.44269504088896341f), n, pow2n);
  V r = fma(n, V::set1(-0.693359375f), x);
  r = fma(n, V::set1(2.12194440e-4f), r);
  // P(r) by Estrin's scheme (three pairs, then r^2 and r^4): a shorter
  // dependency chain than Horner's, the same polynomial.
  const V r2 = r * r;
  const V p01 = fma(V::set1(1.6666665459e-1f), r, V::set1(5.0000001201e-1f));
  const V p23 = fma(V::set1(8.3334519073e-3f), r, V::set1(4.1665795894e-2f));
  const V p45 = fma(V::set1(1.9875691500e-4f), r, V::set1(1.3981999507e-3f));
  const V r4 = r2 * r2;
  const V p = fma(r4, p45, fma(r2, p23, p01));
  const V e = fma(p, r2, r + V::set1(1.0f));
  return e * pow2n;
}

template <int N>
DEIXIS_SIMD_INLINE Vec<N> logistic(Vec<N> x) {
  using V = Vec<N>;
  return V::set1(1.0f) / (V::set1(1.0f) + exp(V::zero() - x));
}

template <int N>
DEIXIS_SIMD_INLINE Vec<N> tanh(Vec<N> x) {
  using V = Vec<N>;
  return V::set1(1.0f) - V::set1(2.0f) / (V::set1(1.0f) + exp(x + x));
}

template <int N>
DEIXIS_SIMD_INLINE Vec<N> elu(Vec<N> x) {
  using V = Vec<N>;
  return max(x, V::zero()) + (exp(min(x, V::zero())) - V::set1(1.0f));
}

}  // namespace deixis::DEIXIS_SIMD_NS
