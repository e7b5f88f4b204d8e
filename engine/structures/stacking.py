"""Bending stiffness of a skin panel from its layers: smeared, or a stacking sequence.

A skin is a set of layers k (thickness t_k, lamina stiffness Qbar_k at the panel
centroid) at one offset in the wing model, which knows no stacking sequence.  For panel
buckling the bending stiffness is D = sum_k Qbar_k W_k(t) with the bending weight W_k of
layer k:

* ``"smeared"``: every layer spread through the thickness, W_k = t_k h^2 / 12
  (h = sum t_k): D = A h^2 / 12, the limit of a finely interleaved stack;
* ``"repeat-N"`` (N = 1, 2, ...): the symmetric stack [(L_1 / L_2 / ... / L_m)_N]_s, the
  skin's layers in their design order (0, +45, -45, 90), outermost first, repeated N
  times from the outer surface to the mid-plane and mirrored below it; each ply of layer
  k is t_k / (2N) thick.  W_k = 2 sum over the plies of k in the upper half of
  (z_top^3 - z_bot^3) / 3 (classical lamination theory); as N grows it tends to the
  smeared value.

The weights are cubic in the thicknesses; `bending_weights` also returns dW_k/dt_m
exactly (z is linear in t).  Units: in, in^3.
"""
from __future__ import annotations

import re

import numpy as np

STACKINGS = ("smeared", "repeat-N")


def repeats(stacking: str) -> int | None:
    """N of ``"repeat-N"``, None for ``"smeared"``; ValueError otherwise."""
    if stacking == "smeared":
        return None
    m = re.fullmatch(r"repeat-([1-9][0-9]?)", str(stacking))
    if not m:
        raise ValueError(f"stacking must be 'smeared' or 'repeat-N' with N = 1..99, got {stacking!r}")
    return int(m.group(1))


def bending_weights(t: np.ndarray, stacking: str = "smeared") -> tuple[np.ndarray, np.ndarray]:
    """W (..., m) and dW/dt (..., m, m) of layers with thicknesses t (..., m), in order."""
    t = np.asarray(t, float)
    m = t.shape[-1]
    h = t.sum(axis=-1, keepdims=True)
    n = repeats(stacking)
    if n is None:
        W = t * h ** 2 / 12
        dW = (np.eye(m) * (h ** 2 / 12)[..., None]) + (t * h / 6)[..., :, None] * np.ones(m)
        return W, dW
    W = np.zeros_like(t)
    dW = np.zeros(t.shape + (m,))
    z_top = h[..., 0] / 2                                  # from the outer surface inwards
    dz_top = np.full(t.shape, 0.5)                         # dz/dt_m: z = h/2 - sum of plies above
    for _ in range(n):
        for k in range(m):
            tau = t[..., k] / (2 * n)
            z_bot = z_top - tau
            dz_bot = dz_top.copy()
            dz_bot[..., k] -= 1.0 / (2 * n)
            W[..., k] += 2 * (z_top ** 3 - z_bot ** 3) / 3
            dW[..., k, :] += 2 * (z_top[..., None] ** 2 * dz_top - z_bot[..., None] ** 2 * dz_bot)
            z_top, dz_top = z_bot, dz_bot
    return W, dW
