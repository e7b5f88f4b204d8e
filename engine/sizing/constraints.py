"""Design constraints in the normalised form g <= 0 (DESIGN.md; dissertation chapter 5,
with its three inverted formulas corrected).

* strain, per layer in material axes (1, 2, 12): `engine.structures.allowables` (the
  same criterion gives the analysis' strain margins);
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

import numpy as np
from numpy.polynomial import legendre as L


def buckling_constraints(factors: np.ndarray, target: float = 1.0) -> np.ndarray:
    """g = target - lambda_b, target 1 unless raised to cover an unconverged panel order
    (inf factors -> -inf: a panel in tension cannot buckle)."""
    return target - np.asarray(factors, float)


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
