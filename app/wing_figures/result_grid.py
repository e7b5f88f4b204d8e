"""Fields on the engine's result grid, for the plan views and the 3D mode.

The result's ``grid`` holds per planform segment the arrays ``x`` (aft, in) and ``y``
(spanwise, in) of the points at which fields (mode shapes, deflection w in in, margins)
are given: :func:`segment_arrays` pairs them with a field, :func:`outline_from_grid`
traces the planform outline along the grid's boundary, :func:`zero_contour` traces where a
field is zero (a mode's nodal lines) and :func:`resample_segments`
resamples a field onto one Cartesian plan-view grid (:data:`RESAMPLE` points along y
and x), NaN outside the planform.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

__all__ = ["RESAMPLE", "segment_arrays", "outline_from_grid", "resample_segments", "zero_contour"]

#: plan-view resampling of fields (points along y and x)
RESAMPLE = (133, 81)


def segment_arrays(grid: Mapping, field) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    xs, ys = grid.get("x") or [], grid.get("y") or []
    out = []
    for X, Y, W in zip(xs, ys, field or []):
        X, Y, W = (np.asarray(a, float) for a in (X, Y, W))
        if X.shape == Y.shape == W.shape and X.ndim == 2:
            out.append((X, Y, W))
    return out


def outline_from_grid(segs) -> np.ndarray:
    """The planform outline (x, y) traced along the result grid's boundary."""
    pts_le = np.concatenate([np.column_stack([X[:, 0], Y[:, 0]]) for X, Y, _ in segs])
    pts_te = np.concatenate([np.column_stack([X[:, -1], Y[:, -1]]) for X, Y, _ in segs])
    return np.vstack([pts_le, pts_te[::-1], pts_le[:1]])


def _mapped_interp(X, Y, W, gx, gy):
    """Bilinear interpolation in the grid's own (chord fraction, row) coordinates, for
    grids whose rows are stations of constant y with x increasing along them (the
    engine's wing grid); NaN outside.  None if the grid is not of that form."""
    yr = Y[:, 0]
    tol = 1e-9 * max(1.0, float(np.ptp(Y)), float(np.ptp(X)))
    if (np.ptp(Y, axis=1).max() > tol or np.any(np.diff(yr) <= 0)
            or np.any(np.diff(X, axis=1) <= 0)):
        return None
    width = X[:, -1] - X[:, 0]
    S = (X - X[:, :1]) / width[:, None]
    if np.ptp(S, axis=0).max() > 1e-9:
        return None
    s_ax = S[0]
    i = np.clip(np.searchsorted(yr, gy, side="right") - 1, 0, len(yr) - 2)
    t = (gy - yr[i]) / (yr[i + 1] - yr[i])
    xl = (1 - t) * X[i, 0] + t * X[i + 1, 0]
    xr = (1 - t) * X[i, -1] + t * X[i + 1, -1]
    s = (gx - xl) / (xr - xl)
    j = np.clip(np.searchsorted(s_ax, s, side="right") - 1, 0, len(s_ax) - 2)
    u = (s - s_ax[j]) / (s_ax[j + 1] - s_ax[j])
    w = ((1 - t) * ((1 - u) * W[i, j] + u * W[i, j + 1])
         + t * ((1 - u) * W[i + 1, j] + u * W[i + 1, j + 1]))
    eps = 1e-9
    inside = (t >= -eps) & (t <= 1 + eps) & (s >= -eps) & (s <= 1 + eps)
    return np.where(inside, w, np.nan)


def resample_segments(segs, n: tuple[int, int] = RESAMPLE):
    """A field given per segment on mapped ny × nx grids -> ``(ys, xs, Z)`` on one
    Cartesian grid over the planform's bounding box (Z[i, j] at y = ys[i], x = xs[j]),
    bilinear in each segment's grid coordinates, NaN outside the planform."""
    allx = np.concatenate([X.ravel() for X, _, _ in segs])
    ally = np.concatenate([Y.ravel() for _, Y, _ in segs])
    ys = np.linspace(ally.min(), ally.max(), n[0])
    xs = np.linspace(allx.min(), allx.max(), n[1])
    gx, gy = np.meshgrid(xs, ys)
    Z = np.full(gx.shape, np.nan)
    for X, Y, W in segs:
        zi = _mapped_interp(X, Y, W, gx, gy)
        if zi is None:  # any other grid: linear on a triangulation of its points
            from scipy.interpolate import griddata

            ok = np.isfinite(X) & np.isfinite(Y) & np.isfinite(W)
            zi = griddata((X[ok], Y[ok]), W[ok], (gx, gy), method="linear")
        Z = np.where(np.isnan(Z), zi, Z)
    return ys, xs, Z


def _crossing(pa, pb, wa, wb):
    """The point where the linear interpolation of w from ``pa`` (wa) to ``pb`` (wb) is zero."""
    t = min(max(wa / (wa - wb), 0.0), 1.0)
    return pa + t * (pb - pa)


def zero_contour(segs) -> tuple[list, list]:
    """The lines where the field is zero (marching squares on each segment's own grid, linear
    along the cell edges; a saddle cell is split by the sign of its centre value), as
    ``(x, y)`` point lists with ``None`` between line pieces (plotly's gaps).

    A value within 1e-6 of the field's largest magnitude counts as zero: the line passes
    through such a grid point when the cell has both signs around it, and a row of them (a
    clamped root, where w is zero up to round-off) is no line of its own (a line meeting it
    ends one cell short)."""
    out_x: list = []
    out_y: list = []
    finite = [np.abs(W[np.isfinite(W)]) for _, _, W in segs]
    scale = max((float(a.max()) for a in finite if a.size), default=0.0)
    tol = 1e-6 * scale
    for X, Y, W in segs:
        P = np.stack([X, Y], axis=-1)
        sign = np.where(W > tol, 1, np.where(W < -tol, -1, 0))
        ny, nx = W.shape
        for i in range(ny - 1):
            for j in range(nx - 1):
                corners = ((i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j))   # round the cell
                signs = [int(sign[c]) for c in corners]
                if not (1 in signs and -1 in signs) or not all(np.isfinite([W[c] for c in corners])):
                    continue
                cuts, zeros = [], []
                for k in range(4):                     # corner k, then the edge k -> k+1
                    a, b = corners[k], corners[(k + 1) % 4]
                    if signs[k] == 0:
                        zeros.append(P[a])
                    if signs[k] * signs[(k + 1) % 4] < 0:
                        cuts.append(_crossing(P[a], P[b], W[a], W[b]))
                if len(cuts) == 4:                     # a saddle: pair the crossings by the centre
                    centre_pos = sum(W[c] for c in corners) / 4.0 >= 0
                    pieces = [(cuts[0], cuts[1]), (cuts[2], cuts[3])] if centre_pos != (signs[1] > 0) \
                        else [(cuts[0], cuts[3]), (cuts[1], cuts[2])]
                elif len(cuts) == 2:
                    pieces = [tuple(cuts)]
                elif len(cuts) + len(zeros) == 2:      # through a zero corner (or two)
                    pieces = [tuple(zeros + cuts)]
                else:                                  # a cell along a zero edge: no line of its own
                    pieces = []
                for piece in pieces:
                    out_x += [float(q[0]) for q in piece] + [None]
                    out_y += [float(q[1]) for q in piece] + [None]
        # grid lines that are zero end to end, between a positive and a negative cell (a nodal
        # line through the grid's own points; an edge of the grid is never one)
        for (i, j), (di, dj) in _zero_edges(sign):
            side = [_cell_sign(sign, i + a, j + b) for a, b in ((-dj, -di), (0, 0))]
            if side[0] * side[1] < 0:
                a, b = P[i, j], P[i + di, j + dj]
                out_x += [float(a[0]), float(b[0]), None]
                out_y += [float(a[1]), float(b[1]), None]
    return out_x, out_y


def _zero_edges(sign):
    """The grid edges ((i, j), (di, dj)) whose two end values are both zero."""
    ny, nx = sign.shape
    for i in range(ny):
        for j in range(nx):
            if sign[i, j]:
                continue
            if j + 1 < nx and not sign[i, j + 1]:
                yield (i, j), (0, 1)
            if i + 1 < ny and not sign[i + 1, j]:
                yield (i, j), (1, 0)


def _cell_sign(sign, i, j) -> int:
    """+1 (-1) if the cell (i, j) has only positive (negative) values besides zeros, else 0
    (mixed, all zero, or no such cell)."""
    ny, nx = sign.shape
    if not (0 <= i < ny - 1 and 0 <= j < nx - 1):
        return 0
    vals = {int(v) for v in sign[i:i + 2, j:j + 2].ravel()} - {0}
    return vals.pop() if len(vals) == 1 else 0
