"""Strain allowables and the strain criterion of a skin layer, per material axis
(1, 2, 12), with separate tension and compression allowables and a knock-down factor k
on all of them (DESIGN.md; dissertation chapter 5, its inverted formulas corrected)::

    g = e11 / (k e1t) - 1   (e11 > 0)      g = -e11 / (k e1c) - 1   (e11 < 0)
    g = e22 / (k e2t) - 1   ...            g = |g12| / (k g12a) - 1

g <= 0 is feasible; the strain margin of the analysis is 1 / (g + 1) - 1.  Strains in
in/in.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
