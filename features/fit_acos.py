#!/usr/bin/python3
"""Fits the polynomial of acos_lanes.hpp: asin(s) ~ s + s z P(z), z = s^2, on
s in [0, 1/2], P of degree D. Lawson-weighted least squares (towards
minimax) on the relative error of asin, since acos is then pi/2 - asin(x)
for |x| <= 1/2 and 2 asin(sqrt((1 - |x|) / 2)) (or pi minus it) above.
Prints the coefficients and the largest error of acos over [-1, 1] with
float32 coefficients and evaluation.

    /usr/bin/python3 features/fit_acos.py
"""
import numpy as np

D = 4


def fit(iterations=300):
    s = np.linspace(0.0, 0.5, 40001)[1:]
    z = s * s
    target = (np.arcsin(s) - s) / (s * z)  # P(z)
    w, best = np.ones_like(s), None
    cols = z[:, None] ** np.arange(D + 1)
    for _ in range(iterations):
        sol, *_ = np.linalg.lstsq(cols * w[:, None], target * w, rcond=None)
        err = (s + s * z * (cols @ sol)) - np.arcsin(s)
        worst = np.abs(err / s).max()
        if best is None or worst < best[0]:
            best = (worst, sol.copy())
        w = w * (np.abs(err / s) / worst + 1e-3)
        w /= w.mean()
    return best


def acos32(x, c):
    x = x.astype(np.float32)
    a = np.abs(x)
    big = a > np.float32(0.5)
    z = np.where(big, (np.float32(1) - a) * np.float32(0.5), a * a).astype(np.float32)
    s = np.where(big, np.sqrt(z), a).astype(np.float32)
    p = np.float32(0)
    for k in c[::-1]:
        p = (p * z + np.float32(k)).astype(np.float32)
    r = (s + s * z * p).astype(np.float32)  # asin(s)
    half_pi, pi = np.float32(np.pi / 2), np.float32(np.pi)
    big_r = np.where(x < 0, pi - np.float32(2) * r, np.float32(2) * r)
    small_r = half_pi - np.where(x < 0, -r, r)
    return np.where(big, big_r, small_r).astype(np.float32)


if __name__ == '__main__':
    worst, c = fit()
    print('P:', ', '.join(f'{k:.9e}' for k in c))
    x = np.concatenate([np.linspace(-1, 1, 2000001), 1 - np.logspace(-12, -1, 20001), -1 + np.logspace(-12, -1, 20001)]).astype(np.float32)
    err = np.abs(acos32(x, c).astype(np.float64) - np.arccos(x.astype(np.float64)))
    print(f'asin max relative error {worst:.3g} exact; acos max |error| {err.max():.3g} rad in float32 (at x = {x[err.argmax()]:.7g})')
    ref32 = np.arccos(x).astype(np.float32)
    err32 = np.abs(ref32.astype(np.float64) - np.arccos(x.astype(np.float64)))
    print(f'correctly rounded float32 acos itself: max |error| {err32.max():.3g} rad')
