"""Legendre polynomial Ritz basis on the natural square [-1, 1]^2.

B_k(xi, eta) = P_i(xi) P_j(eta), k = i*Np + j, i, j = 0..Np-1 (dissertation eq. 2.2,
Appendix B eq. 23).  Values and derivatives come from numpy's Legendre Vandermonde
matrix and the exact coefficient-space derivative operator, so no recurrences are
differentiated numerically.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as L


@lru_cache(maxsize=64)
def _derivative_operator(n: int, order: int) -> np.ndarray:
    """Matrix D (n x n) with V @ D = d^order/dx^order of the Vandermonde columns."""
    D = np.zeros((n, n))
    for k in range(n):
        c = np.zeros(n)
        c[k] = 1.0
        dc = L.legder(c, order) if order else c
        D[: len(dc), k] = dc
    return D


def legendre_1d(n: int, x, derivs: int = 1):
    """P_0..P_{n-1} and derivatives at x.

    Returns a list [V, V', V'', ...] of arrays of shape (len(x), n), derivs + 1 long.
    """
    x = np.atleast_1d(np.asarray(x, float))
    V = L.legvander(x, n - 1)
    out = [V]
    for d in range(1, derivs + 1):
        out.append(V @ _derivative_operator(n, d))
    return out


def tensor_basis(n: int, xi, eta):
    """2D basis at points (xi, eta): (B, B_xi, B_eta), each (npts, n*n)."""
    Px, dPx = legendre_1d(n, xi)
    Py, dPy = legendre_1d(n, eta)
    B = (Px[:, :, None] * Py[:, None, :]).reshape(len(Px), n * n)
    Bxi = (dPx[:, :, None] * Py[:, None, :]).reshape(len(Px), n * n)
    Beta = (Px[:, :, None] * dPy[:, None, :]).reshape(len(Px), n * n)
    return B, Bxi, Beta


def tensor_basis_grid(n: int, xi_1d, eta_1d):
    """Basis on the tensor grid xi_1d x eta_1d (points ordered xi-major), as tensor_basis."""
    XI, ETA = np.meshgrid(np.asarray(xi_1d, float), np.asarray(eta_1d, float), indexing="ij")
    return tensor_basis(n, XI.ravel(), ETA.ravel())
