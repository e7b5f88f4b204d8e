"""Design constraints in the normalised form g <= 0 (DESIGN.md; dissertation chapter 5,
with its three inverted formulas corrected).

* strain, per layer in material axes (1, 2, 12), separate tension and compression
  allowables and a knock-down factor k on all of them::

      g = e11 / (k e1t) - 1   (e11 > 0)      g = -e11 / (k e1c) - 1   (e11 < 0)
      g = e22 / (k e2t) - 1   ...            g = |g12| / (k g12a) - 1

* panel buckling: g = 1 - lambda_b for every skin panel and load case;
* flutter-frequency separation (a first-order surrogate): g = 1 - (ratio / r) with
  ratio = lambda_torsion / lambda_bending on eigenvalues (omega^2, the dissertation's
  lambda) or f_torsion / f_bending on frequencies, r = 8 by default; the modes are the
  first ones *labelled* torsion and bending by shape, not by index;
* minimum gauge t_k(xi, eta) >= t_min at check points: linear in the thickness
  coefficients: rows of `gauge_rows` for scipy's LinearConstraint;
* ply percentage P_L <= t_k / sum(t) <= P_U, written linearly as
  t_k - P_L sum t >= 0 and P_U sum t - t_k >= 0;
* tow curvature kappa = (pi/180) |theta1 - theta0| / s |cos(theta(y) - theta_axis)|
  <= kappa_max (default 1/25 in^-1) — the spanwise law's steering curvature;
* ply-drop rate |dt_k/dy| <= r_u at check points (linear);
* lift requirement (when the flight is not trimmed): g = 1 - L / L_required.

Point constraints may be aggregated with the Kreisselmeier-Steinhauser function
KS(g) = g_max + ln(sum exp(rho (g - g_max))) / rho >= max(g) (conservative); every
evaluation also keeps the true maximum.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre as L

DEFAULT_ALLOWABLES = {"e1t": 0.0018, "e1c": 0.0018, "e2t": 0.0018, "e2c": 0.0018, "g12": 0.0027}


@dataclass(frozen=True)
class Allowables:
    e1t: float = 0.0018
    e1c: float = 0.0018
    e2t: float = 0.0018
    e2c: float = 0.0018
    g12: float = 0.0027
    knockdown: float = 1.0

    def __post_init__(self):
        for k in ("e1t", "e1c", "e2t", "e2c", "g12", "knockdown"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"allowable {k} must be > 0, got {v!r}")


def strain_constraints(e_mat: np.ndarray, allow: Allowables = Allowables()) -> np.ndarray:
    """g for material-axis strains e_mat (..., 3) = (e11, e22, g12): shape (..., 3)."""
    e = np.asarray(e_mat, float)
    k = allow.knockdown
    g1 = np.where(e[..., 0] >= 0, e[..., 0] / (k * allow.e1t), -e[..., 0] / (k * allow.e1c)) - 1.0
    g2 = np.where(e[..., 1] >= 0, e[..., 1] / (k * allow.e2t), -e[..., 1] / (k * allow.e2c)) - 1.0
    g3 = np.abs(e[..., 2]) / (k * allow.g12) - 1.0
    return np.stack([g1, g2, g3], axis=-1)


def strain_constraint_gradients(e_mat: np.ndarray, de_mat: np.ndarray, allow: Allowables = Allowables()):
    """dg/dx from strains (..., 3) and their derivatives (..., 3, nx)."""
    e = np.asarray(e_mat, float)
    k = allow.knockdown
    s1 = np.where(e[..., 0] >= 0, 1.0 / (k * allow.e1t), -1.0 / (k * allow.e1c))
    s2 = np.where(e[..., 1] >= 0, 1.0 / (k * allow.e2t), -1.0 / (k * allow.e2c))
    s3 = np.sign(e[..., 2]) / (k * allow.g12)
    return np.stack([s1[..., None] * de_mat[..., 0, :], s2[..., None] * de_mat[..., 1, :],
                     s3[..., None] * de_mat[..., 2, :]], axis=-2)


def buckling_constraints(factors: np.ndarray) -> np.ndarray:
    """g = 1 - lambda_b (inf factors -> -inf: a panel in tension cannot buckle)."""
    return 1.0 - np.asarray(factors, float)


def frequency_separation(freqs_hz, labels, r: float = 8.0, on: str = "eigenvalues") -> dict:
    """g = 1 - ratio / r with the first torsion and first bending modes found by label."""
    f = np.asarray(freqs_hz, float)
    ib = next((i for i, s in enumerate(labels) if s.endswith("bending") and "in-plane" not in s), None)
    it = next((i for i, s in enumerate(labels) if s.endswith("torsion")), None)
    if ib is None or it is None:
        raise ValueError("flutter constraint: no mode labelled bending and torsion among the computed modes "
                         f"({', '.join(labels)}); compute more modes")
    ratio = (f[it] / f[ib]) ** 2 if on == "eigenvalues" else f[it] / f[ib]
    return {"g": 1.0 - ratio / r, "ratio": float(ratio), "on": on, "r": r, "bending_mode": ib,
            "torsion_mode": it}


def gauge_rows(coeff_shape: tuple[int, int], xi, eta) -> np.ndarray:
    """Rows R (npts, nt_xi * nt_eta) with t(xi, eta) = R @ c.ravel() (c indexed [i, j])."""
    Vx = L.legvander(np.asarray(xi, float), coeff_shape[0] - 1)
    Ve = L.legvander(np.asarray(eta, float), coeff_shape[1] - 1)
    return (Vx[:, :, None] * Ve[:, None, :]).reshape(len(Vx), -1)


def ply_drop_rows(coeff_shape: tuple[int, int], xi, eta, d_eta_dy: float) -> np.ndarray:
    """Rows with dt/dy = R @ c.ravel() along the span (eta) direction of a segment."""
    Vx = L.legvander(np.asarray(xi, float), coeff_shape[0] - 1)
    Ve = L.legvander(np.asarray(eta, float), coeff_shape[1] - 1)
    D = np.zeros((coeff_shape[1], coeff_shape[1]))
    for k in range(coeff_shape[1]):
        c = np.zeros(coeff_shape[1])
        c[k] = 1.0
        dc = L.legder(c)
        D[:len(dc), k] = dc
    dVe = Ve @ D
    return (Vx[:, :, None] * dVe[:, None, :]).reshape(len(Vx), -1) * d_eta_dy


def tow_curvature(theta0_deg: float, theta1_deg: float, semispan: float, y=None) -> np.ndarray:
    """|kappa| (1/in) of the spanwise steering law theta(y) = theta0 + (theta1 - theta0) y/s
    (deg from +y): a fibre's heading changes at d(theta)/dy along y, i.e.
    kappa = |d theta/dy| |cos theta| along the arc."""
    y = np.linspace(0.0, semispan, 21) if y is None else np.asarray(y, float)
    th = np.radians(theta0_deg + (theta1_deg - theta0_deg) * y / semispan)
    return np.abs(np.radians(theta1_deg - theta0_deg) / semispan * np.cos(th))


def curvature_constraint(theta0_deg, theta1_deg, semispan, kappa_max: float = 1.0 / 25.0) -> float:
    return float(tow_curvature(theta0_deg, theta1_deg, semispan).max() / kappa_max - 1.0)


def lift_constraints(lift_lbf, required_lbf: float, dlift=None):
    """(g, dg): g = 1 - L / L_required for each fixed-alpha case (L half-wing lift, lbf)
    and, from dlift (ncase, nx), dg = -dL / L_required (None without dlift)."""
    if not required_lbf > 0:
        raise ValueError(f"the required lift must be > 0 lbf, got {required_lbf}")
    g = 1.0 - np.asarray(lift_lbf, float) / required_lbf
    return g, (None if dlift is None else -np.asarray(dlift, float) / required_lbf)


def ks(g: np.ndarray, rho: float = 50.0) -> float:
    """Kreisselmeier-Steinhauser aggregate (an upper bound of max g, within ln(n)/rho)."""
    g = np.asarray(g, float).ravel()
    g = g[np.isfinite(g)]
    if not len(g):
        return -np.inf
    m = g.max()
    return float(m + np.log(np.sum(np.exp(rho * (g - m)))) / rho)


def ks_gradient(g: np.ndarray, dg: np.ndarray, rho: float = 50.0) -> np.ndarray:
    """d KS / dx from g (n,) and dg (n, nx)."""
    g = np.asarray(g, float).ravel()
    ok = np.isfinite(g)
    w = np.zeros_like(g)
    w[ok] = np.exp(rho * (g[ok] - g[ok].max()))
    w /= w.sum()
    return w @ np.asarray(dg).reshape(len(g), -1)
