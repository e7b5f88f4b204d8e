"""Lattice stations of the vortex lattice: spanwise strip edges, control stations and
chordwise panel edges on a :class:`engine.geometry.planform.Planform` (inches).

* **Strips.**  ``n_span`` spanwise strips from the root (y = 0) to the semispan s.  The
  strip edges always include the segment breaks (cranks); the strips are shared out among
  the segments in proportion to the segment's share of the spacing variable u (largest
  remainder, at least one strip per segment - so the number of strips may exceed the
  request for very many segments), then spaced uniformly in u within each segment:

  - ``"cosine"``:  y = s (1 - cos(pi u))/2, u = theta/pi (clusters at root and tip);
  - ``"sine"``:    y = s sin(pi u / 2) (clusters at the tip only);
  - ``"uniform"``: y = s u.

* **Control stations** (one per strip): the strip's midpoint in u.  For cosine spacing
  this is the semicircle rule - half-way in theta between the trailing legs - which makes
  CL and CDi converge with a dozen strips and reproduces AVL's cosine-spaced results; for
  uniform spacing it is the strip mid-span.
* **Chordwise** panel edges as chord fractions 0 .. 1: ``"uniform"`` or ``"cosine"``
  t = (1 - cos(pi k/n))/2 (clusters at LE and TE).

The lattice itself (:class:`engine.aero.vlm.VortexLattice`) numbers panel
p = j * n_chord + k (strip j from the root, row k from the leading edge), puts the bound
vortex at each panel's quarter chord and the collocation point at its three-quarter
chord at the strip's control station.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["span_edges", "chord_edges", "control_stations", "SPAN_SPACINGS", "CHORD_SPACINGS"]

SPAN_SPACINGS = ("cosine", "sine", "uniform")
CHORD_SPACINGS = ("uniform", "cosine")


# -- spacing ---------------------------------------------------------------------------

def _fwd(t, spacing):
    """Spacing variable of normalised station t = y/s in [0, 1]."""
    t = np.clip(t, 0.0, 1.0)
    if spacing == "cosine":
        return np.arccos(1.0 - 2.0 * t) / math.pi
    if spacing == "sine":
        return np.arcsin(t) / (0.5 * math.pi)
    return t


def _inv(u, spacing):
    if spacing == "cosine":
        return 0.5 * (1.0 - np.cos(math.pi * u))
    if spacing == "sine":
        return np.sin(0.5 * math.pi * u)
    return u


def span_edges(breaks, n_span: int, spacing: str = "cosine") -> np.ndarray:
    """Strip edges (in) from 0 to the semispan that include every segment break.

    ``n_span`` strips are shared out among the segments by the largest-remainder rule in
    proportion to each segment's interval of the spacing variable (at least one each),
    then spaced uniformly in that variable inside the segment, so that for one segment
    the edges are exactly the cosine/sine/uniform distribution."""
    if spacing not in SPAN_SPACINGS:
        raise ValueError(f"spacing_span must be one of {SPAN_SPACINGS}, got {spacing!r}")
    b = np.asarray(breaks, float)
    s = b[-1]
    u = _fwd(b / s, spacing)
    du = np.diff(u)
    nseg = len(du)
    n_span = max(int(n_span), nseg)
    share = du / du.sum() * n_span
    n = np.maximum(np.floor(share).astype(int), 1)
    while n.sum() < n_span:
        n[np.argmax(share - n)] += 1
    while n.sum() > n_span:
        cand = np.where(n > 1, n - share, -np.inf)
        n[np.argmax(cand)] -= 1
    out = [np.array([b[0]])]
    for i in range(nseg):
        ui = np.linspace(u[i], u[i + 1], n[i] + 1)[1:]
        yi = _inv(ui, spacing) * s
        yi[-1] = b[i + 1]
        out.append(yi)
    y = np.concatenate(out)
    y[0] = 0.0
    return y


def control_stations(y_edges, semispan: float, spacing: str = "cosine") -> np.ndarray:
    """Spanwise stations of the collocation points, one per strip: the midpoint of the
    strip in the spacing variable (theta for "cosine"/"sine", y for "uniform").

    For cosine spacing this is the semicircle rule (control points half-way in theta
    between the trailing legs; cf. Hough 1973, Lan's quasi-vortex-lattice method), which
    makes CL and the Trefftz drag converge with very few strips; for uniform spacing it
    is the strip mid-span."""
    u = _fwd(np.asarray(y_edges, float) / semispan, spacing)
    return _inv(0.5 * (u[:-1] + u[1:]), spacing) * semispan


def chord_edges(n_chord: int, spacing: str = "uniform") -> np.ndarray:
    """Chord fractions of the panel edges, 0 .. 1 (``n_chord + 1`` values)."""
    if spacing not in CHORD_SPACINGS:
        raise ValueError(f"spacing_chord must be one of {CHORD_SPACINGS}, got {spacing!r}")
    t = np.linspace(0.0, 1.0, int(n_chord) + 1)
    return t if spacing == "uniform" else 0.5 * (1.0 - np.cos(math.pi * t))
