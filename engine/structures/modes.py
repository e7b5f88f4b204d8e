"""Mode shapes of a Ritz wing by kind: the bending, torsion (about the structural box
axis) and chordwise shares of w and the in-plane kinetic share of each mode, and labels
('1st bending', '1st torsion', 'in-plane', ...) by the dominant share.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .wing import WingModel

ORDINALS = ("1st", "2nd", "3rd")


def ordinal(n: int) -> str:
    return ORDINALS[n - 1] if n <= 3 else f"{n}th"


def box_axes(model: WingModel) -> list[tuple[np.ndarray, np.ndarray]]:
    """The structural box axis of each segment, (root point, tip point) in inches: the line
    midway between the front and rear spars (natural xi of the outermost spar members),
    or the mid-chord line of a segment with fewer than two spars."""
    axes = []
    for s, sp in enumerate(model.spaces):
        xs = [m.value for m in model.members if m.kind == "spar" and m.segment == s]
        mid = 0.5 * (min(xs) + max(xs)) if len(xs) >= 2 else 0.0
        ends = sp.map.xy(np.array([mid, mid]), np.array([-1.0, 1.0]))
        axes.append((ends[0], ends[1]))
    return axes


def _section_interval(corners: np.ndarray, a: np.ndarray, n: np.ndarray) -> tuple[float, float] | None:
    """The range of r for which a + r n lies inside the convex, counter-clockwise
    quadrilateral `corners` (None if the line misses it)."""
    lo, hi = -np.inf, np.inf
    for k in range(4):
        p, q = corners[k], corners[(k + 1) % 4]
        e = q - p
        # inside: cross(e, x - p) >= 0 with x = a + r n  ->  c0 + r c1 >= 0
        c0 = e[0] * (a[1] - p[1]) - e[1] * (a[0] - p[0])
        c1 = e[0] * n[1] - e[1] * n[0]
        if abs(c1) < 1e-14:
            if c0 < 0:
                return None
        elif c1 > 0:
            lo = max(lo, -c0 / c1)
        else:
            hi = min(hi, -c0 / c1)
    return (lo, hi) if hi > lo else None


def _sections(model: WingModel, n_xi: int, n_eta: int) -> list:
    """Per segment: the operator W (npts, ndof) giving w at the section points normal to
    the box axis, and the points' distances R (nsec, n_xi) from their section's centre.
    Geometry only: cached on the model."""
    cache = model.__dict__.setdefault("_section_operators", {})
    key = (n_xi, n_eta)
    if key in cache:
        return cache[key]
    out = []
    r01 = np.linspace(0.0, 1.0, n_xi)
    for s, (root, tip) in enumerate(box_axes(model)):
        corners = model.spaces[s].map.corners
        e = tip - root
        e = e / np.hypot(*e)
        n = np.array([e[1], -e[0]])                     # normal to the axis in the plane
        xs, ys, lens = [], [], []
        for t in (np.arange(n_eta) + 0.5) / n_eta:
            a = root + t * (tip - root)
            span = _section_interval(corners, a, n)
            if span is None:
                continue
            r0, r1 = span
            pad = 1e-9 * (r1 - r0)
            r = r0 + pad + (r1 - r0 - 2 * pad) * r01
            xs.append(a[0] + r * n[0])
            ys.append(a[1] + r * n[1])
            lens.append(r - r.mean())
        if xs:
            X, Y = np.concatenate(xs), np.concatenate(ys)
            out.append((model.point_force_operator(X, Y).T, np.array(lens)))   # w = P^T q
    cache[key] = out
    return out


def mode_participation(model: WingModel, q: np.ndarray, n_xi: int = 11, n_eta: int = 21) -> dict:
    """Bending, twist and chordwise shares of a mode's w, and its in-plane kinetic share.

    Sections are taken normal to the structural box axis (`box_axes`) at n_eta stations
    along it, each sampled at n_xi points across the segment; on each section the profile
    of w is fitted by a + b r (r along the section from its centre): `bending` is the share
    of sum a^2, `torsion` of sum (b c / 2)^2 (the section rotation about the box axis times
    the half section length c / 2), `chordwise` of the fit residual.  On a swept wing the
    bending of the box axis then shows as bending, not as a streamwise twist.  `inplane`
    is the kinetic-energy fraction in u and v.
    """
    sums = np.zeros(3)
    for W, R in _sections(model, n_xi, n_eta):
        w = (W @ q).reshape(R.shape)
        b = (w * R).sum(1) / np.maximum((R * R).sum(1), 1e-300)
        a0 = w.mean(1)
        c = R.max(1) - R.min(1)
        resid = w - a0[:, None] - b[:, None] * R
        sums += [np.sum(a0 ** 2), np.sum((b * c / 2) ** 2), np.sum(resid ** 2) / n_xi]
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
