"""Mode shapes of a Ritz wing by kind: the bending, torsion and chordwise shares of w
and the in-plane kinetic share of each mode, and labels ('1st bending', '1st torsion',
'in-plane', ...) by the dominant share.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .ritz.assembly import W
from .wing import WingModel

ORDINALS = ("1st", "2nd", "3rd")


def ordinal(n: int) -> str:
    return ORDINALS[n - 1] if n <= 3 else f"{n}th"


def mode_participation(model: WingModel, q: np.ndarray, n_xi: int = 11, n_eta: int = 21) -> dict:
    """Bending, twist and chordwise shares of a mode's w, and its in-plane kinetic share.

    At each spanwise station the chordwise profile of w is fitted by a + b (x - x_mid):
    `bending` is the share of sum a^2, `torsion` of sum (b c / 2)^2 (twist times the
    half chord), `chordwise` of the fit residual; `inplane` is the kinetic-energy
    fraction in u and v.
    """
    sums = np.zeros(3)
    s_xi = np.linspace(-1, 1, n_xi)
    for s, sp in enumerate(model.spaces):
        XI, ETA = np.meshgrid(s_xi, np.linspace(-1, 1, n_eta), indexing="xy")
        qf = sp.points(XI.ravel(), ETA.ravel())
        w = sp.field(q[5 * s * model.nb:5 * (s + 1) * model.nb], W, qf).reshape(XI.shape)
        x = qf.x.reshape(XI.shape)
        xm = x.mean(axis=1, keepdims=True)
        dx = x - xm
        b = (w * dx).sum(1) / np.maximum((dx * dx).sum(1), 1e-300)
        a = w.mean(1)
        c = x.max(1) - x.min(1)
        resid = w - a[:, None] - b[:, None] * dx
        sums += [np.sum(a ** 2), np.sum((b * c / 2) ** 2), np.sum(resid ** 2) / n_xi]
    tot = sums.sum()
    share = sums / tot if tot > 0 else np.zeros(3)
    ke = model.kinetic_fractions(q)
    return {"bending": float(share[0]), "torsion": float(share[1]), "chordwise": float(share[2]),
            "inplane": float(ke["u"] + ke["v"])}


def mode_labels(participations: Sequence[dict]) -> list[str]:
    """'1st bending', '1st torsion', '2nd bending', ..., 'in-plane' by dominant share."""
    counts: dict[str, int] = {}
    labels = []
    for p in participations:
        if p["inplane"] > 0.5:
            fam = "in-plane"
        else:
            fam = max(("bending", "torsion", "chordwise"), key=lambda k: p[k])
        counts[fam] = counts.get(fam, 0) + 1
        labels.append(f"{ordinal(counts[fam])} {fam}")
    return labels
