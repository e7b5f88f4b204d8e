"""Solvers for the reduced Ritz systems: static, free vibration, linear buckling."""
from __future__ import annotations

import numpy as np
from scipy.linalg import LinAlgError, cho_factor, cho_solve, eigh


class MechanismError(ValueError):
    """The supports leave a rigid-body mechanism (the reduced stiffness is singular)."""


def factor(K: np.ndarray):
    """Cholesky factor of a symmetric positive definite stiffness, or MechanismError."""
    try:
        return cho_factor(K, lower=False, check_finite=False)
    except LinAlgError as exc:
        raise MechanismError("the supports leave a rigid-body mechanism: the stiffness "
                             "matrix is not positive definite") from exc


def static(Kf, F: np.ndarray) -> np.ndarray:
    """Solve K q = F with a factor from `factor` (F may have several columns)."""
    return cho_solve(Kf, F, check_finite=False)


def modes(K: np.ndarray, M: np.ndarray, n: int, refine: bool = False, Kf=None):
    """Lowest n eigenpairs of K phi = omega^2 M phi.

    Returns (omega^2 (n,), phi (nfree, n)) with phi M-orthonormal.  The dense solver's
    absolute error is about eps ||L^-1 K L^-T||, which for the stiff Ritz systems is a
    relative error of 1e-9 or so on the lowest modes; ``refine`` applies one step of
    subspace inverse iteration (K^-1 M on the n vectors, then a Rayleigh-Ritz
    projection), which recovers nearly full relative precision (needed when
    eigenvalues are differenced).  ``Kf``: K's factor from `factor`, if the caller has it.
    LinAlgError when M is not positive definite.
    """
    n = min(int(n), K.shape[0])
    lam, phi = eigh(K, M, subset_by_index=[0, n - 1], check_finite=False, driver="gvx")
    if refine:
        psi = cho_solve(Kf if Kf is not None else factor(K), M @ phi, check_finite=False)
        Kp, Mp = psi.T @ K @ psi, psi.T @ M @ psi
        lam, a = eigh(0.5 * (Kp + Kp.T), 0.5 * (Mp + Mp.T))
        phi = psi @ a
    return lam, phi


def buckling(K: np.ndarray, G: np.ndarray, active: slice, n: int):
    """Linear buckling (K + lambda G) phi = 0 where G is nonzero only on `active` DOF.

    The other DOF carry no geometric stiffness, so they are condensed exactly:
    S = K_aa - K_ao K_oo^-1 K_oa, then -G_aa phi_a = mu S phi_a with mu = 1/lambda.
    Returns (positive factors ascending, negative factors by magnitude, modes
    (nfree, n) for the positive factors, recovered on all DOF).
    """
    idx = np.arange(K.shape[0])
    a = idx[active]
    o = np.setdiff1d(idx, a)
    Kaa = K[np.ix_(a, a)]
    if len(o):
        Koa = K[np.ix_(o, a)]
        Kof = factor(K[np.ix_(o, o)])
        X = cho_solve(Kof, Koa, check_finite=False)  # K_oo^-1 K_oa
        S = Kaa - Koa.T @ X
    else:
        X = np.zeros((0, len(a)))
        S = Kaa
    try:
        mu, vec = eigh(-G[np.ix_(a, a)], S, check_finite=False)
    except LinAlgError as exc:
        raise MechanismError("the supports leave a rigid-body mechanism in w") from exc
    scale = np.abs(mu).max() if len(mu) else 0.0
    pos = mu > 1e-12 * max(scale, 1e-300)
    neg = mu < -1e-12 * max(scale, 1e-300)
    order_p = np.argsort(-mu[pos])
    lam_p = 1.0 / mu[pos][order_p]
    lam_n = 1.0 / mu[neg][np.argsort(mu[neg])]
    vp = vec[:, pos][:, order_p][:, :n]
    full = np.zeros((K.shape[0], vp.shape[1]))
    full[a] = vp
    if len(o):
        full[o] = -X @ vp
    return lam_p[:n], lam_n[:n], full
