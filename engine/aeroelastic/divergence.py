"""Static divergence of the coupled wing at the flight Mach number.

The aerodynamic stiffness is linear in the dynamic pressure: A(q) = (q / q0) A0 with A0
the operator at the flight's q0 (`engine.aeroelastic.operators`).  Divergence is the
smallest q > 0 at which K - A(q) is singular: K v = mu A0 v with q_div = mu q0 for the
smallest real mu > 0, i.e. the largest real eigenvalue lambda = 1 / mu of K^-1 A0
(K symmetric positive definite: solved by its Cholesky factor).  Complex eigenvalues
do not make K - A singular on the real q axis and are ignored; so is a real lambda <= 0
(a wing that stiffens with q).  The divergence speed is V = sqrt(2 q_div / rho) at the
flight density, and the equivalent airspeed sqrt(2 q_div / rho_0) at sea level.

Beyond divergence (q >= q_div) the linear static solution exists but is not a state the
wing can reach: det(K - A) has changed sign.  `beyond_divergence` tells that from the LU
factors of K - A in O(n).  Units: psi, ft/s, slug/ft^3.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import LinAlgError, cho_factor, cho_solve, eigvals, solve

RHO_SL_SLUG_FT3 = 0.0023768924       # ISA sea level (slug/ft^3), for the equivalent airspeed
_REAL_TOL = 1e-7                     # |Im lambda| / |lambda| below this: a real eigenvalue


class DivergenceError(ValueError):
    """The elastic wing is at or beyond its static divergence dynamic pressure."""


def divergence(K: np.ndarray, A0: np.ndarray, q0_psi: float, rho_slug_ft3: float) -> dict:
    """The divergence dynamic pressure of the reduced stiffness K and aerodynamic
    stiffness A0 at q0 (psi): {q_psi, ratio (q_div / q0), speed_ft_s, eas_ft_s,
    margin (q_div / q0 - 1)}; all None when no real positive root exists."""
    try:
        KA = cho_solve(cho_factor(K, check_finite=False), A0, check_finite=False)
    except LinAlgError:                      # not positive definite: a general solve
        KA = solve(K, A0, check_finite=False)
    lam = eigvals(KA, check_finite=False)
    real = lam[np.abs(lam.imag) <= _REAL_TOL * np.maximum(np.abs(lam), 1e-300)].real
    pos = real[real > 0]
    out = {"q_psi": None, "ratio": None, "margin": None, "speed_ft_s": None, "eas_ft_s": None,
           "units": {"q_psi": "psi", "speed_ft_s": "ft/s (at the flight density and Mach number)",
                     "eas_ft_s": "ft/s equivalent airspeed", "ratio": "q_div / q"}}
    if not len(pos):
        return out
    ratio = float(1.0 / pos.max())
    q_div = ratio * q0_psi
    out.update(q_psi=q_div, ratio=ratio, margin=ratio - 1.0,
               speed_ft_s=math.sqrt(2.0 * q_div * 144.0 / rho_slug_ft3),
               eas_ft_s=math.sqrt(2.0 * q_div * 144.0 / RHO_SL_SLUG_FT3))
    return out


def beyond_divergence(lu) -> bool:
    """True when det(K - A) < 0 from its LU factors (scipy.linalg.lu_factor): an odd number
    of real eigenvalues have crossed zero since q = 0, where det K > 0."""
    lu_mat, piv = lu
    d = np.diag(lu_mat)
    if np.any(d == 0):
        return True
    swaps = int(np.count_nonzero(piv != np.arange(len(piv))))
    negative = int(np.count_nonzero(d < 0))
    return (negative + swaps) % 2 == 1


def divergence_warning(div: dict, q_psi: float) -> str | None:
    """One line when the flight is at or beyond divergence, or within 20 % of it."""
    if div.get("q_psi") is None:
        return None
    r = div["ratio"]
    if r <= 1.0:
        return (f"beyond static divergence: q = {q_psi:.4g} psi >= q_div = {div['q_psi']:.4g} psi "
                f"(V_div = {div['speed_ft_s']:.4g} ft/s): the linear static solution is not a state the wing can reach")
    if r < 1.2:
        return (f"close to static divergence: q_div = {div['q_psi']:.4g} psi is only {100 * (r - 1):.3g} % "
                f"above the flight's q = {q_psi:.4g} psi")
    return None
