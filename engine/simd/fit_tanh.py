#!/usr/bin/python3
"""Fits the rational tanh of vec_math.hpp: tanh(x) ~ x P(x^2) / Q(x^2) on
[0, 9], P of degree 5 and Q of degree 3 in x^2, Q(0) = 1.

Weighted linear least squares on x P - tanh(x) Q = 0 (the denominator of the
previous iterate divided out, Loeb's method), iterated with weights raised
where the error is largest (Lawson's), which moves the fit towards the
minimax one. The fit is done in s = (x / 9)^2 for conditioning, then
rescaled to powers of x^2. Prints the coefficients and the maximum error in
exact arithmetic and with float32 coefficients and evaluation.

    /usr/bin/python3 engine/simd/fit_tanh.py
"""
import numpy as np

C, NP, NQ = 9.0, 5, 3


def fit(iterations=200):
    x = np.linspace(0.0, C, 40001)[1:]
    s = (x / C) ** 2
    f = np.tanh(x)
    w, q_prev, best = np.ones_like(x), np.ones_like(x), None
    for _ in range(iterations):
        a_cols = x[:, None] * s[:, None] ** np.arange(NP + 1)
        b_cols = -(f[:, None] * s[:, None] ** np.arange(1, NQ + 1))
        m = np.hstack([a_cols, b_cols]) * (w / q_prev)[:, None]
        sol, *_ = np.linalg.lstsq(m, f * w / q_prev, rcond=None)
        a, b = sol[:NP + 1], np.concatenate([[1.0], sol[NP + 1:]])
        p = (s[:, None] ** np.arange(NP + 1)) @ a
        q = (s[:, None] ** np.arange(NQ + 1)) @ b
        err = x * p / q - f
        worst = np.abs(err).max()
        if np.all(q > 0) and (best is None or worst < best[0]):
            best = (worst, a.copy(), b.copy())
        q_prev = np.abs(q)
        w = w * (np.abs(err) / worst + 1e-3)
        w /= w.mean()
    worst, a, b = best
    return worst, a / C ** (2 * np.arange(NP + 1)), b / C ** (2 * np.arange(NQ + 1))


def float32_error(a, b):
    x = np.linspace(-C, C, 800001).astype(np.float32)
    u = x * x
    p = np.float32(0)
    for c in a[::-1]:
        p = p * u + np.float32(c)
    q = np.float32(0)
    for c in b[::-1]:
        q = q * u + np.float32(c)
    return np.abs((x * p / q).astype(np.float64) - np.tanh(x.astype(np.float64))).max()


if __name__ == '__main__':
    worst, a, b = fit()
    print('P:', ', '.join(f'{c:.9e}' for c in a))
    print('Q:', ', '.join(f'{c:.9e}' for c in b))
    print(f'max |error| {worst:.3g} exact, {float32_error(a, b):.3g} in float32 (Horner, no fma)')
