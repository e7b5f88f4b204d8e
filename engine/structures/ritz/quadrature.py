"""Gauss-Legendre quadrature on [-1, 1] and the natural square."""
from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def gauss_1d(n: int):
    """n-point Gauss-Legendre nodes and weights on [-1, 1] (exact to degree 2n-1)."""
    x, w = np.polynomial.legendre.leggauss(int(n))
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def gauss_2d(n: int, m: int | None = None):
    """Tensor-product rule on [-1, 1]^2: (xi, eta, weight), each of length n*m, xi-major."""
    m = n if m is None else m
    x, wx = gauss_1d(n)
    y, wy = gauss_1d(m)
    XI, ETA = np.meshgrid(x, y, indexing="ij")
    W = np.outer(wx, wy)
    return XI.ravel(), ETA.ravel(), W.ravel()
