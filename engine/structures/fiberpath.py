"""Linearly varying tow paths phi<T0|T1> (Gurdal & Olmedo 1993, Tatting & Gurdal 2002).

The reference fibre angle varies linearly with the distance |x'| from the path's
origin along the rotated axis x'::

    x'       = (x - xc) cos(phi) + (y - yc) sin(phi)
    theta(x') = phi + T0 + (T1 - T0) |x'| / d

so theta = phi + T0 on the axis through the origin and phi + T1 at |x'| = d.
All angles in degrees at the interface, radians inside; lengths in inches.

The path y'(x') of a fibre satisfies dy'/dx' = tan(theta - phi); its curvature is

    kappa(x') = d(theta)/ds = (T1 - T0)/d * cos(theta(x') - phi)   [1/in]

(the derivative of the angle along the arc, ds = dx'/cos(theta - phi)), which is
the dissertation's eq. 4 with a = 2d.  The minimum steering radius is 1/max|kappa|.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinearTowPath:
    """phi<T0|T1> about the origin (xc, yc); angles in degrees, d in inches."""
    phi: float
    T0: float
    T1: float
    d: float
    xc: float = 0.0
    yc: float = 0.0

    def __post_init__(self):
        if not (np.isfinite(self.d) and self.d > 0):
            raise ValueError(f"tow path characteristic distance d must be > 0 in, got {self.d!r}")

    def xprime(self, x, y):
        """Coordinate along the axis of variation, in."""
        p = np.radians(self.phi)
        return (np.asarray(x, float) - self.xc) * np.cos(p) + (np.asarray(y, float) - self.yc) * np.sin(p)

    def angle(self, x, y):
        """Local fibre angle theta(x, y) in degrees (from +x, counter-clockwise)."""
        xp = np.abs(self.xprime(x, y))
        return self.phi + self.T0 + (self.T1 - self.T0) * xp / self.d

    def curvature(self, x, y):
        """Fibre path curvature |kappa| (1/in) at (x, y)."""
        th = np.radians(self.angle(x, y) - self.phi)
        return np.abs(np.radians(self.T1 - self.T0) / self.d * np.cos(th))

    def min_radius(self, extent: float | None = None) -> float:
        """Minimum steering radius (in) over |x'| <= extent (default d).

        |kappa| = |dT|/d |cos(T0 + dT s)|, s in [0, extent/d]; its maximum is at an end
        of the interval or where the cosine peaks (theta - phi = k*180 deg).
        """
        extent = self.d if extent is None else float(extent)
        dT = np.radians(self.T1 - self.T0)
        if dT == 0.0:
            return float("inf")
        s_end = extent / self.d
        a0, a1 = np.radians(self.T0), np.radians(self.T0) + dT * s_end
        cands = [abs(np.cos(a0)), abs(np.cos(a1))]
        lo, hi = min(a0, a1), max(a0, a1)
        k = np.ceil(lo / np.pi)
        if k * np.pi <= hi:
            cands.append(1.0)
        kmax = abs(dT) / self.d * max(cands)
        return float("inf") if kmax == 0 else float(1.0 / kmax)
