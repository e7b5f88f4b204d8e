"""One planform segment: a trapezoid between two spanwise stations, and its
design-file form.

Axes as in :mod:`engine.geometry.planform`: x aft, y outboard, z up; inches and
degrees.  A :class:`Segment` has streamwise (constant-y) root and tip chords; its
corners in counter-clockwise order seen from +z are (root LE) -> (root TE) -> (tip TE)
-> (tip LE).  Chord, leading-edge x and twist (deg, nose up about the quarter chord)
vary linearly in y; the section is the linear blend of the root and tip airfoils.

:func:`segment_from_dict` reads one segment object of the ``"planform"`` design-file
form (lengths in in, sweeps and twists in deg; see :mod:`engine.geometry.planform`),
continuing from the previous segment's tip; :data:`SEGMENT_KEYS` are its keys,
:func:`default_airfoil` the default section (NACA 0012) and :func:`r12` the
12-significant-digit rounding of the sweeps written back.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .airfoil import NACA4, Airfoil, Box, airfoil_from_spec, blend

__all__ = ["Segment", "SEGMENT_KEYS", "segment_from_dict", "default_airfoil", "r12"]

SEGMENT_KEYS = {"span", "root_chord", "tip_chord", "taper", "sweep_le_deg", "sweep_c4_deg",
                "twist_deg", "airfoils", "airfoil", "tc"}


def r12(v: float) -> float:
    """12 significant digits: the sweep recovered by atan(dx/dy) carries 1e-15 noise."""
    return float(f"{v:.12g}")


def default_airfoil() -> Airfoil:
    return NACA4("0012")


@dataclass
class Segment:
    """One trapezoidal planform piece between stations ``y_root`` < ``y_tip`` (in).

    ``x_le_*`` leading-edge x (in), ``chord_*`` (in), ``twist_*`` (deg, nose up about the
    quarter chord), ``airfoil_*`` the sections at the two ends.
    """
    y_root: float
    y_tip: float
    x_le_root: float
    x_le_tip: float
    chord_root: float
    chord_tip: float
    twist_root: float = 0.0
    twist_tip: float = 0.0
    airfoil_root: Airfoil = field(default_factory=default_airfoil)
    airfoil_tip: Airfoil | None = None

    def __post_init__(self):
        for k in ("y_root", "y_tip", "x_le_root", "x_le_tip", "chord_root", "chord_tip",
                  "twist_root", "twist_tip"):
            v = float(getattr(self, k))
            if not math.isfinite(v):
                raise ValueError(f"Segment.{k} must be finite, got {v}")
            setattr(self, k, v)
        if not self.y_tip > self.y_root:
            raise ValueError(f"Segment: y_tip ({self.y_tip}) must exceed y_root ({self.y_root})")
        if self.chord_root <= 0 or self.chord_tip <= 0:
            raise ValueError(f"Segment: chords must be > 0, got {self.chord_root}, {self.chord_tip}")
        self.airfoil_root = airfoil_from_spec(self.airfoil_root)
        self.airfoil_tip = self.airfoil_root if self.airfoil_tip is None else airfoil_from_spec(self.airfoil_tip)

    # -- span-wise functions (vectorised over y) --------------------------------
    @property
    def span(self) -> float:
        """y_tip - y_root (in)."""
        return self.y_tip - self.y_root

    def fraction(self, y) -> np.ndarray:
        """(y - y_root) / span."""
        return (np.asarray(y, float) - self.y_root) / self.span

    def _lin(self, a, b, y):
        f = self.fraction(y)
        return a + (b - a) * f

    def chord(self, y):
        return self._lin(self.chord_root, self.chord_tip, y)

    def x_le(self, y):
        return self._lin(self.x_le_root, self.x_le_tip, y)

    def x_te(self, y):
        return self.x_le(y) + self.chord(y)

    def x_at(self, f, y):
        """x of chord fraction f at station y."""
        return self.x_le(y) + np.asarray(f, float) * self.chord(y)

    def twist(self, y):
        return self._lin(self.twist_root, self.twist_tip, y)

    def tc(self, y):
        """t/c, linear between the root and tip airfoils' t/c."""
        return self._lin(self.airfoil_root.max_thickness, self.airfoil_tip.max_thickness, y)

    def airfoil(self, y: float) -> Airfoil:
        """The section at (scalar) y: the blend of the root and tip airfoils."""
        return blend(self.airfoil_root, self.airfoil_tip, float(np.clip(self.fraction(y), 0, 1)))

    # -- integral properties -------------------------------------------------------
    @property
    def taper(self) -> float:
        return self.chord_tip / self.chord_root

    @property
    def area(self) -> float:
        """Planform area (in^2)."""
        return 0.5 * self.span * (self.chord_root + self.chord_tip)

    def sweep(self, f: float = 0.25) -> float:
        """Sweep (deg) of the line at chord fraction f; default the quarter chord."""
        dx = self.x_at(f, self.y_tip) - self.x_at(f, self.y_root)
        return math.degrees(math.atan2(float(dx), self.span))

    @property
    def sweep_le(self) -> float:
        return self.sweep(0.0)

    @property
    def sweep_c4(self) -> float:
        return self.sweep(0.25)

    @property
    def mac(self) -> float:
        """Mean aerodynamic chord, (2/3) c_r (1 + l + l^2)/(1 + l) (in)."""
        lam = self.taper
        return 2.0 / 3.0 * self.chord_root * (1 + lam + lam ** 2) / (1 + lam)

    @property
    def y_mac(self) -> float:
        """Station of the MAC (= the area centroid's y)."""
        lam = self.taper
        return self.y_root + self.span / 3.0 * (1 + 2 * lam) / (1 + lam)

    @property
    def x_le_mac(self) -> float:
        return float(self.x_le(self.y_mac))

    @property
    def int_c2(self) -> float:
        """Integral of c^2 dy (in^3)."""
        a, b = self.chord_root, self.chord_tip
        return self.span * (a * a + a * b + b * b) / 3.0

    def corners(self) -> np.ndarray:
        """(4, 2) [x, y]: root LE, root TE, tip TE, tip LE (counter-clockwise from +z)."""
        return np.array([[self.x_le_root, self.y_root],
                         [self.x_le_root + self.chord_root, self.y_root],
                         [self.x_le_tip + self.chord_tip, self.y_tip],
                         [self.x_le_tip, self.y_tip]])

    def to_dict(self) -> dict:
        """The segment's design-file form (see the module docstring)."""
        return {"span": self.span, "root_chord": self.chord_root, "tip_chord": self.chord_tip,
                "sweep_le_deg": r12(self.sweep_le), "twist_deg": [self.twist_root, self.twist_tip],
                "airfoils": {"root": self.airfoil_root.to_spec(), "tip": self.airfoil_tip.to_spec()}}


def _num(v, path, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{path}: expected a number, got {v!r}")
    if positive and v <= 0:
        raise ValueError(f"{path}: must be > 0, got {v!r}")
    return float(v)


def _pair(v, path):
    if isinstance(v, (list, tuple)):
        if len(v) != 2:
            raise ValueError(f"{path}: expected [root, tip], got {v!r}")
        return _num(v[0], f"{path}[0]"), _num(v[1], f"{path}[1]")
    x = _num(v, path)
    return x, x


def segment_from_dict(sd, path, y0, x0, prev: Segment | None, base_dir, span_key="span") -> Segment:
    if not isinstance(sd, dict):
        raise ValueError(f"{path}: expected a segment object, got {sd!r}")
    unknown = set(sd) - SEGMENT_KEYS
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)}; allowed: {sorted(SEGMENT_KEYS)}")
    if "span" not in sd:
        raise ValueError(f"{path}.{span_key}: required (in)")
    span = _num(sd["span"], f"{path}.{span_key}", positive=True)
    # chords
    if "root_chord" in sd:
        cr = _num(sd["root_chord"], f"{path}.root_chord", positive=True)
        if prev is not None and abs(cr - prev.chord_tip) > 1e-6 * max(cr, prev.chord_tip):
            raise ValueError(f"{path}.root_chord: {cr:g} != previous segment's tip chord "
                             f"{prev.chord_tip:g}; segments must be contiguous")
    elif prev is not None:
        cr = prev.chord_tip
    else:
        raise ValueError(f"{path}.root_chord: required (in)")
    if "tip_chord" in sd and "taper" in sd:
        raise ValueError(f"{path}: give 'tip_chord' or 'taper', not both")
    if "tip_chord" in sd:
        ct = _num(sd["tip_chord"], f"{path}.tip_chord", positive=True)
    elif "taper" in sd:
        ct = cr * _num(sd["taper"], f"{path}.taper", positive=True)
    else:
        ct = cr
    # sweep
    if "sweep_le_deg" in sd and "sweep_c4_deg" in sd:
        raise ValueError(f"{path}: give 'sweep_le_deg' or 'sweep_c4_deg', not both")
    if "sweep_c4_deg" in sd:
        lam = _num(sd["sweep_c4_deg"], f"{path}.sweep_c4_deg")
        dx = span * math.tan(math.radians(lam)) - 0.25 * (ct - cr)
    else:
        lam = _num(sd.get("sweep_le_deg", 0.0), f"{path}.sweep_le_deg")
        dx = span * math.tan(math.radians(lam))
    if abs(lam) >= 89:
        raise ValueError(f"{path}: sweep {lam} deg must be within (-89, 89)")
    # twist
    if "twist_deg" in sd:
        tw = sd["twist_deg"]
        if prev is not None and isinstance(tw, (list, tuple)) and len(tw) == 2 and tw[0] is None:
            t0, t1 = prev.twist_tip, _num(tw[1], f"{path}.twist_deg[1]")
        else:
            t0, t1 = _pair(tw, f"{path}.twist_deg")
    else:
        t0 = t1 = prev.twist_tip if prev is not None else 0.0
    if prev is not None and abs(t0 - prev.twist_tip) > 1e-9:
        raise ValueError(f"{path}.twist_deg: root twist {t0:g} != previous segment's tip twist "
                         f"{prev.twist_tip:g}; segments must be contiguous")
    # airfoils
    if "airfoils" in sd and "airfoil" in sd:
        raise ValueError(f"{path}: give 'airfoils' or 'airfoil', not both")
    if "airfoil" in sd:
        ra = ta = _airfoil(sd["airfoil"], f"{path}.airfoil", base_dir)
    elif "airfoils" in sd:
        af = sd["airfoils"]
        if not isinstance(af, dict) or set(af) - {"root", "tip"}:
            raise ValueError(f"{path}.airfoils: expected {{'root': ..., 'tip': ...}}, got {af!r}")
        if "root" in af:
            ra = _airfoil(af["root"], f"{path}.airfoils.root", base_dir)
        elif prev is not None:
            ra = prev.airfoil_tip
        else:
            ra = default_airfoil()
        ta = _airfoil(af["tip"], f"{path}.airfoils.tip", base_dir) if "tip" in af else ra
    else:
        ra = ta = prev.airfoil_tip if prev is not None else default_airfoil()
    # thickness scaling
    if "tc" in sd:
        from .airfoil import ScaledAirfoil
        tr, tt = _pair(sd["tc"], f"{path}.tc")
        for v, w in ((tr, "root"), (tt, "tip")):
            if not 0 < v < 1:
                raise ValueError(f"{path}.tc: {w} t/c must be in (0, 1), got {v}")
        ra = Box(tr) if isinstance(ra, Box) else ScaledAirfoil(_unscaled(ra), tr)
        ta = Box(tt) if isinstance(ta, Box) else ScaledAirfoil(_unscaled(ta), tt)
    return Segment(y0, y0 + span, x0, x0 + dx, cr, ct, t0, t1, ra, ta)


def _unscaled(a: Airfoil) -> Airfoil:
    from .airfoil import ScaledAirfoil
    return a.base if isinstance(a, ScaledAirfoil) else a


def _airfoil(spec, path, base_dir) -> Airfoil:
    try:
        return airfoil_from_spec(spec, base_dir)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
