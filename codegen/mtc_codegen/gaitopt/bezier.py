"""FROST Bezier curves (value, least-squares fit), the same definition as runtime/bezier.rs."""
import math

import numpy as np


def basis(m, s):
    s = np.atleast_1d(np.asarray(s, float))
    return np.stack([math.comb(m, j) * s**j * (1 - s) ** (m - j) for j in range(m + 1)], axis=-1)


def bezier(a, s):
    a = np.asarray(a, float)
    v = basis(len(a) - 1, s) @ a
    return float(v[0]) if np.ndim(s) == 0 else v


def fit(s, y, m):
    """Least-squares coefficients (m + 1) of y(s) and the RMS residual."""
    Bm = basis(m, s)
    a = np.linalg.lstsq(Bm, np.asarray(y, float), rcond=None)[0]
    return a, float(np.sqrt(np.mean((Bm @ a - y) ** 2)))
