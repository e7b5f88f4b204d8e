"""Wing planforms as contiguous quadrilateral segments (dissertation section 2.2).

Axes (DESIGN.md): x aft, y outboard along the semispan with the root at y = 0, z up;
inches and degrees.  A :class:`Segment` (:mod:`engine.geometry.segment`) is a
trapezoid between two spanwise stations with streamwise (constant-y) root and tip
chords; its corners in counter-clockwise order seen from +z are (root LE) -> (root TE)
-> (tip TE) -> (tip LE), which is the corner order of
``engine.structures.ritz.mapping.BilinearMap`` (edge 1 = root chord, edge 2 = trailing
edge, edge 3 = tip chord, edge 4 = leading edge).

Within a segment chord, leading-edge x and twist vary linearly in y, and the section
is the linear blend (:func:`engine.geometry.airfoil.blend`) of the root and tip
airfoils; ``tc(y)`` is the linear interpolation of their t/c.

Twist: degrees, positive nose up, a rotation of the section about its quarter-chord
point (x_le + c/4, z = 0) - the OpenVSP default twist location - so the quarter-chord
line is unchanged by twist.  The planform functions (``x_le``, ``chord``, ...) describe
the untwisted planform; :meth:`Planform.section_points` applies the twist (for the
aerodynamics).  The structure (surface heights, depths) ignores twist: the equivalent
plate's reference plane is z = 0.

Design-file form (``Planform.to_dict`` / ``Planform.from_dict``), the ``"planform"``
object of a wing design.  Simple (one trapezoid, root LE at x = 0, y = 0)::

    {"semispan": 192,            in, > 0
     "root_chord": 72,           in, > 0
     "tip_chord": 35,            in, > 0   (or "taper": tip/root; default 1)
     "sweep_le_deg": 0,          deg, LE sweep (or "sweep_c4_deg", quarter-chord sweep)
     "twist_deg": [0, 0],        deg, [root, tip] or one number for both; default 0
     "airfoils": {"root": "NACA0015", "tip": "NACA0006"},   or "airfoil": one for both
     "tc": [0.15, 0.06]}         optional: scale the airfoils to these t/c ([root, tip] or one)

Cranked (segments continue from the previous tip; the first root LE is at x = 0, y = 0)::

    {"segments": [{"span": 100, "root_chord": 90, "tip_chord": 60, "sweep_le_deg": 30,
                   "twist_deg": [2, 0], "airfoils": {"root": ..., "tip": ...}, "tc": ...},
                  {"span": 92, "tip_chord": 35, "sweep_le_deg": 25, ...}]}

In a segment after the first, ``root_chord`` and ``airfoils.root`` may be omitted and
``twist_deg`` may be ``[null, tip]`` (they continue the previous tip; an omitted
``twist_deg`` continues the previous tip twist unchanged); if given, the root chord
and twist must equal the previous tip's (otherwise ValueError: segments must be
contiguous).  ``taper`` is tip/root of that segment.  Airfoil forms: see
:func:`engine.geometry.airfoil.airfoil_from_spec` (default NACA 0012).

Informational keys, kept by ``from_dict`` and written back by ``to_dict``:
``"origin"`` ([x, y, z] in of the root LE in an outside frame, e.g. OpenVSP's),
``"stations"`` (per-station data of an import) and ``"source"`` (where it came from).

The dissertation's named planforms (``henson_uniform``, ``henson_swept``,
``business_jet``) are in :mod:`engine.geometry.reference_planforms`.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from .airfoil import Airfoil, airfoil_from_spec
from .segment import SEGMENT_KEYS, Segment, default_airfoil, r12, segment_from_dict

__all__ = ["Planform", "TWIST_AXIS"]

#: Chord fraction of the twist axis (the quarter chord).
TWIST_AXIS = 0.25

_INFO_KEYS = ("origin", "stations", "source")
_SIMPLE_KEYS = {"semispan", "root_chord", "tip_chord", "taper", "sweep_le_deg", "sweep_c4_deg",
                "twist_deg", "airfoils", "airfoil", "tc", *_INFO_KEYS}


class Planform:
    """A half wing: contiguous :class:`Segment` s from the root (y = 0) to the tip.

    Span-wise functions ``chord``, ``x_le``, ``x_te``, ``twist``, ``tc`` take arrays of
    y (in) and dispatch to the segment holding each y (a y on a break belongs to the
    outboard segment).  ``y`` outside [0, semispan] raises ValueError.
    """

    def __init__(self, segments: Sequence[Segment], info: dict | None = None, tol: float = 1e-6):
        segs = list(segments)
        if not segs:
            raise ValueError("a planform needs at least one segment")
        scale = max(max(s.chord_root, s.chord_tip, s.span) for s in segs)
        eps = tol * scale
        if abs(segs[0].y_root) > eps:
            raise ValueError(f"the first segment's root must be at y = 0 (got y = {segs[0].y_root})")
        for i in range(1, len(segs)):
            a, b = segs[i - 1], segs[i]
            for what, va, vb, t in (("y", a.y_tip, b.y_root, eps), ("leading-edge x", a.x_le_tip, b.x_le_root, eps),
                                    ("chord", a.chord_tip, b.chord_root, eps),
                                    ("twist (deg)", a.twist_tip, b.twist_root, 1e-9)):
                if abs(va - vb) > t:
                    raise ValueError(f"segments {i - 1} and {i} are not contiguous: tip {what} "
                                     f"{va:.9g} of segment {i - 1} != root {what} {vb:.9g} of segment {i}")
        self.segments = segs
        self.info = dict(info or {})
        self._y = np.array([segs[0].y_root] + [s.y_tip for s in segs])
        self._xle = np.array([segs[0].x_le_root] + [s.x_le_tip for s in segs])
        self._c = np.array([segs[0].chord_root] + [s.chord_tip for s in segs])
        self._tw = np.array([segs[0].twist_root] + [s.twist_tip for s in segs])
        self._tc_r = np.array([s.airfoil_root.max_thickness for s in segs])
        self._tc_t = np.array([s.airfoil_tip.max_thickness for s in segs])

    # -- constructors ------------------------------------------------------------------
    @classmethod
    def simple(cls, semispan: float, root_chord: float, tip_chord: float | None = None,
               sweep_le_deg: float = 0.0, twist_root: float = 0.0, twist_tip: float = 0.0,
               root_airfoil=None, tip_airfoil=None) -> "Planform":
        """One trapezoid with its root LE at (0, 0): semispan, chords in inches, LE sweep
        and twists in degrees; airfoils (objects or specs) default NACA 0012, tip = root."""
        tip_chord = root_chord if tip_chord is None else tip_chord
        ra = airfoil_from_spec(root_airfoil) if root_airfoil is not None else default_airfoil()
        ta = ra if tip_airfoil is None else airfoil_from_spec(tip_airfoil)
        seg = Segment(0.0, semispan, 0.0, semispan * math.tan(math.radians(sweep_le_deg)),
                      root_chord, tip_chord, twist_root, twist_tip, ra, ta)
        return cls([seg])

    @classmethod
    def from_segments(cls, segments: Sequence[Segment], info: dict | None = None) -> "Planform":
        """From segments; raises ValueError if consecutive ones are not contiguous."""
        return cls(segments, info)

    # -- geometry ---------------------------------------------------------------------
    @property
    def semispan(self) -> float:
        return float(self._y[-1])

    @property
    def breaks(self) -> np.ndarray:
        """Stations of the segment ends, root to tip (in)."""
        return self._y.copy()

    @property
    def area(self) -> float:
        """Half-wing planform area (in^2)."""
        return float(sum(s.area for s in self.segments))

    @property
    def area_full(self) -> float:
        """Both halves (in^2)."""
        return 2.0 * self.area

    @property
    def mac(self) -> float:
        """Mean aerodynamic chord: integral c^2 dy / S (in)."""
        return float(sum(s.int_c2 for s in self.segments) / self.area)

    @property
    def y_mac(self) -> float:
        """Spanwise station of the MAC (the half-wing's area centroid) (in)."""
        return float(sum(s.area * s.y_mac for s in self.segments) / self.area)

    @property
    def x_le_mac(self) -> float:
        """Leading-edge x of the MAC (area-weighted over the segments) (in)."""
        return float(sum(s.area * s.x_le_mac for s in self.segments) / self.area)

    @property
    def aspect_ratio(self) -> float:
        """Full-wing aspect ratio (2 s)^2 / (2 S_half)."""
        return (2.0 * self.semispan) ** 2 / (2.0 * self.area)

    @property
    def root_chord(self) -> float:
        return float(self._c[0])

    @property
    def tip_chord(self) -> float:
        return float(self._c[-1])

    @property
    def taper(self) -> float:
        """Tip chord / root chord."""
        return self.tip_chord / self.root_chord

    def _check_y(self, y) -> np.ndarray:
        y = np.asarray(y, float)
        eps = 1e-9 * max(self.semispan, 1.0)
        if np.any(y < -eps) or np.any(y > self.semispan + eps) or np.any(~np.isfinite(y)):
            raise ValueError(f"y must lie in [0, {self.semispan:g}] in (the semispan)")
        return y

    def segment_index(self, y) -> np.ndarray:
        """Index of the segment holding each y (breaks belong to the outboard segment)."""
        y = self._check_y(y)
        return np.clip(np.searchsorted(self._y, y, side="right") - 1, 0, len(self.segments) - 1)

    def chord(self, y):
        return np.interp(self._check_y(y), self._y, self._c)

    def x_le(self, y):
        return np.interp(self._check_y(y), self._y, self._xle)

    def x_te(self, y):
        return self.x_le(y) + self.chord(y)

    def x_at(self, f, y):
        """x of chord fraction f at station y (broadcast)."""
        return self.x_le(y) + np.asarray(f, float) * self.chord(y)

    def chord_fraction(self, x, y):
        """Chord fraction s = (x - x_le(y)) / c(y) of planform points (x, y)."""
        return (np.asarray(x, float) - self.x_le(y)) / self.chord(y)

    def twist(self, y):
        """Twist (deg, nose up about the quarter chord)."""
        return np.interp(self._check_y(y), self._y, self._tw)

    def tc(self, y):
        """t/c: linear within each segment between its root and tip airfoils' t/c."""
        y = self._check_y(y)
        k = self.segment_index(y)
        y0, y1 = self._y[k], self._y[k + 1]
        f = (y - y0) / (y1 - y0)
        return self._tc_r[k] + (self._tc_t[k] - self._tc_r[k]) * f

    def airfoil(self, y: float) -> Airfoil:
        """The (blended) section at a scalar station y."""
        k = int(self.segment_index(float(y)))
        return self.segments[k].airfoil(float(y))

    def sweep(self, f: float = 0.25) -> list[float]:
        """Sweep (deg) of the chord-fraction-f line, one value per segment."""
        return [s.sweep(f) for s in self.segments]

    @property
    def sweep_le(self) -> list[float]:
        return self.sweep(0.0)

    def corners(self) -> list[np.ndarray]:
        """The (4, 2) counter-clockwise corners of each segment."""
        return [s.corners() for s in self.segments]

    def outline(self) -> np.ndarray:
        """(2 n_breaks, 2) [x, y] polygon of the half wing, counter-clockwise:
        root LE, root TE, the TE outboard, tip LE, the LE inboard."""
        te = np.column_stack([self._xle + self._c, self._y])
        le = np.column_stack([self._xle, self._y])[::-1]
        return np.vstack([le[-1:], te, le[:-1]])

    # -- sections (vectorised over y and s) --------------------------------------------
    def _section(self, method: str, y, s) -> np.ndarray:
        """``method`` of the blended section at each (y, s), broadcast; chord fractions."""
        y, s = np.broadcast_arrays(self._check_y(y), np.asarray(s, float))
        out = np.empty(y.shape)
        k = self.segment_index(y)
        for i, seg in enumerate(self.segments):
            m = k == i
            if not np.any(m):
                continue
            f = np.clip(seg.fraction(y[m]), 0.0, 1.0)
            ra = getattr(seg.airfoil_root, method)(s[m])
            if seg.airfoil_tip is seg.airfoil_root:
                out[m] = ra
            else:
                out[m] = (1 - f) * ra + f * getattr(seg.airfoil_tip, method)(s[m])
        return out

    def surface_z(self, y, s, which: str = "upper") -> np.ndarray:
        """z (in) of the ``"upper"`` or ``"lower"`` surface, or the ``"camber"`` line, at
        chord fraction s of station y (untwisted; broadcast over y and s)."""
        if which not in ("upper", "lower", "camber"):
            raise ValueError(f"which must be 'upper', 'lower' or 'camber', got {which!r}")
        return self._section(which, y, s) * self.chord(y)

    def surface_z_xy(self, x, y, which: str = "upper") -> np.ndarray:
        """z (in) of a surface (or the camber line) at planform points (x, y) (in):
        ``surface_z(y, chord_fraction(x, y), which)``; x outside the chord extrapolates."""
        return self.surface_z(y, self.chord_fraction(x, y), which)

    def depth(self, y, s) -> np.ndarray:
        """Section depth (in) at chord fraction s of station y: (upper - lower) * chord."""
        return (self._section("upper", y, s) - self._section("lower", y, s)) * self.chord(y)

    def camber_slope(self, y, s) -> np.ndarray:
        """dz/dx of the mean line (dimensionless, untwisted)."""
        return self._section("camber_slope", y, s)

    def section_points(self, y, s, which: str = "camber", twist: bool = True):
        """(x, z) in inches of the points at chord fraction s of station y on the mean line
        (``"camber"``) or a surface, rotated nose up by ``twist(y)`` about the quarter
        chord (x_le + c/4, z = 0) when ``twist``.  Broadcast over y and s."""
        y, s = np.broadcast_arrays(np.asarray(y, float), np.asarray(s, float))
        c = self.chord(y)
        xr = self.x_le(y) + TWIST_AXIS * c
        dx = (s - TWIST_AXIS) * c
        dz = self.surface_z(y, s, which)
        if not twist:
            return xr + dx, dz
        t = np.radians(self.twist(y))
        return xr + dx * np.cos(t) + dz * np.sin(t), -dx * np.sin(t) + dz * np.cos(t)

    # -- design file ----------------------------------------------------------------------
    @property
    def is_simple(self) -> bool:
        s = self.segments[0]
        return len(self.segments) == 1 and s.x_le_root == 0.0 and s.y_root == 0.0

    def to_dict(self) -> dict:
        """The ``"planform"`` design-file object (module docstring); simple form for a
        single trapezoid with its root LE at the origin, segments form otherwise."""
        if self.is_simple:
            s = self.segments[0]
            d: dict[str, Any] = {"semispan": s.span, "root_chord": s.chord_root, "tip_chord": s.chord_tip,
                                 "sweep_le_deg": r12(s.sweep_le), "twist_deg": [s.twist_root, s.twist_tip],
                                 "airfoils": {"root": s.airfoil_root.to_spec(), "tip": s.airfoil_tip.to_spec()}}
        else:
            if self.segments[0].x_le_root != 0.0:
                raise ValueError("the segments form puts the root LE at x = 0; shift the planform")
            d = {"segments": [s.to_dict() for s in self.segments]}
        for k in _INFO_KEYS:
            if k in self.info:
                d[k] = self.info[k]
        return d

    @classmethod
    def from_dict(cls, d: dict, base_dir=None) -> "Planform":
        """Read the ``"planform"`` object (module docstring).  ``base_dir`` resolves
        relative airfoil file paths."""
        if not isinstance(d, dict):
            raise ValueError(f"planform: expected a JSON object, got {type(d).__name__}")
        info = {k: d[k] for k in _INFO_KEYS if k in d}
        if "segments" in d:
            extra = set(d) - {"segments", *_INFO_KEYS}
            if extra:
                raise ValueError(f"planform: with 'segments' only {sorted({'segments', *_INFO_KEYS})} "
                                 f"are allowed, got also {sorted(extra)}")
            segs_in = d["segments"]
            if not isinstance(segs_in, list) or not segs_in:
                raise ValueError("planform.segments: expected a non-empty list of segment objects")
            segs: list[Segment] = []
            y = x = 0.0
            prev: Segment | None = None
            for i, sd in enumerate(segs_in):
                seg = segment_from_dict(sd, f"planform.segments[{i}]", y, x, prev, base_dir)
                segs.append(seg)
                y, x, prev = seg.y_tip, seg.x_le_tip, seg
            return cls(segs, info)
        unknown = set(d) - _SIMPLE_KEYS
        if unknown:
            raise ValueError(f"planform: unknown key(s) {sorted(unknown)}; allowed: "
                             f"{sorted(_SIMPLE_KEYS | {'segments'})}")
        if "semispan" not in d:
            raise ValueError("planform: 'semispan' (in) is required (or give 'segments')")
        sd = {k: v for k, v in d.items() if k in SEGMENT_KEYS}
        sd["span"] = d["semispan"]
        return cls([segment_from_dict(sd, "planform", 0.0, 0.0, None, base_dir, span_key="semispan")], info)

    def __repr__(self) -> str:
        return (f"Planform({len(self.segments)} segment(s), semispan={self.semispan:g} in, "
                f"area={self.area:g} in^2)")
