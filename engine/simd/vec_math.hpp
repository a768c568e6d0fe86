#pragma once
// Vectorised exp, logistic, tanh and ELU for the hot kernels (vec.hpp).
//
// exp(x): x is clamped to [-87.3, 88.3] (so 2^n stays a normal float), then
// split as x = n ln2 + r with n = round(x / ln2) and |r| <= ln2 / 2, r taken
// in two parts (ln2 = C1 + C2, C1 exact in 9 bits) so n C1 is exact;
// exp(r) = 1 + r + r^2 P(r), P the degree-5 polynomial fit of
// (exp(r) - 1 - r) / r^2 (Cephes' expf coefficients); exp(x) = 2^n exp(r),
// 2^n built in the exponent bits. Relative error <= 2 ulp on the clamped
// range (tests/engine/kernels_test.cpp measures it against double).
//
// tanh(x) = x P(x^2) / Q(x^2) for |x| <= 9, the sign of x beyond (where
// tanh rounds to +-1 in float): P of degree 5, Q of degree 3 in x^2, a
// rational fit of our own (weighted least squares iterated towards the
// minimax, 6e-8 in exact arithmetic; fit_tanh.py beside this file), evaluated
// by Estrin's scheme; absolute error <= 4e-7 in float. No exp: the GRU step
// has a logistic and a tanh on its critical path, and this is about 40 %
// shorter than 1 - 2 / (1 + e^2x).
// logistic(x) = 1/2 + tanh(x/2) / 2: absolute error <= 2e-7.
// Both errors are absolute, not relative, near 0; the network only adds and
// multiplies these values of order 1.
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
DEIXIS_SIMD_INLINE Vec<N> tanh(Vec<N> x) {
  using V = Vec<N>;
  x = min(max(x, V::set1(-9.0f)), V::set1(9.0f));
  const V u = x * x, u2 = u * u, u4 = u2 * u2;
  const V p01 = fma(V::set1(1.291098125e-01f), u, V::set1(9.999997468e-01f));
  const V p23 = fma(V::set1(9.196781899e-06f), u, V::set1(2.912270296e-03f));
  const V p45 = fma(V::set1(1.783777790e-11f), u, V::set1(-1.259352368e-08f));
  const V q01 = fma(V::set1(4.624421787e-01f), u, V::set1(1.0f));
  const V q23 = fma(V::set1(2.269734512e-04f), u, V::set1(2.372741732e-02f));
  const V p = fma(u4, p45, fma(u2, p23, p01));
  const V q = fma(u2, q23, q01);
  return (x * p) / q;
}

template <int N>
DEIXIS_SIMD_INLINE Vec<N> logistic(Vec<N> x) {
  using V = Vec<N>;
  return fma(tanh(x * V::set1(0.5f)), V::set1(0.5f), V::set1(0.5f));
}

template <int N>
DEIXIS_SIMD_INLINE Vec<N> elu(Vec<N> x) {
  using V = Vec<N>;
  return max(x, V::zero()) + (exp(min(x, V::zero())) - V::set1(1.0f));
}

}  // namespace deixis::DEIXIS_SIMD_NS
