"""Spars, ribs and the skin panels they cut (dissertation sections 2.4-2.5, Table 2-1,
Appendix A eqs. 31-34).

* Spars lie at constant chord fractions f: the spar line is x(y) = x_le(y) + f c(y),
  straight within each planform segment (it is xi = 2 f - 1 in the segment's mapped
  domain), kinked at cranks.
* Ribs are streamwise: chordwise lines at constant span stations y_r = eta_r * semispan,
  from the leading to the trailing edge.
* Defaults where the dissertation says "equal chord/span distribution" (section 2.4):
  ``Spars(n)`` puts the spars at f = k/(n + 1), k = 1..n (Table 6-1: 8 spars at
  0.11 ... 0.88 = k/9); ``Ribs(n)`` puts n ribs evenly from root to tip *including*
  both ends, eta = linspace(0, 1, n) (Table 6-1: 10 ribs at 0, 0.11, ..., 0.88, 1.0).
* Member sizes default to Table 2-1: cap width 2.0 in, cap thickness 0.20 in, web
  thickness 0.20 in; the web height follows the wing depth.
* Heights (eq. 31-32): the skins' outer surfaces are z_U, z_L (the airfoil, untwisted);
  the caps sit inside the skins, the upper cap between z_U - t_U - t_c and z_U - t_U, the
  lower between z_L + t_L and z_L + t_L + t_c, the web between the caps.  Skin thickness
  t_U, t_L defaults to 0 (the geometry alone).

Design-file form (``to_dict`` / ``from_dict``; the same as ``engine.design.wing``'s
``structure.spars`` / ``structure.ribs``)::

    "spars": {"count": 5,
              "positions": [0.2, ...],   chord fractions (optional; null = the default)
              "front": 0.15, "rear": 0.75,   optional instead of positions: evenly between
              "cap": {"width": 2.0, "thickness": 0.2},  in (Table 2-1 defaults)
              "web": {"thickness": 0.2},                in
              "material": null}          a name or material object; null = the design's
    "ribs":  {"count": 10, "positions": [...] (span fractions), "include_ends": true,
              "cap": {...}, "web": {...}, "material": null}

The flat keys ``cap_width``, ``cap_thickness``, ``web_thickness`` are accepted too.
Positions lie in [0, 1] and increase strictly; a spar at 0 or 1 sits on the LE / TE.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from .planform import Planform

__all__ = [
    "Member", "Spars", "Ribs", "SkinPanel", "spar_x", "spar_lines", "rib_stations", "rib_lines",
    "web_height", "cap_offsets", "web_extent", "skin_panels", "business_jet_substructure",
    "henson_tow_steered_substructure",
]

_MEMBER_KEYS = ("cap_width", "cap_thickness", "web_thickness", "material")


@dataclass(frozen=True)
class Member:
    """Cap and web sizes of a spar or rib (in), Table 2-1 nominal values by default.

    ``material``: a material name or a material dict (as in the design file); None means
    the design's substructure material.
    """
    cap_width: float = 2.0
    cap_thickness: float = 0.2
    web_thickness: float = 0.2
    material: Any = None

    def __post_init__(self):
        for k in ("cap_width", "cap_thickness", "web_thickness"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"Member.{k}: expected a number >= 0 (in), got {v!r}")
            object.__setattr__(self, k, float(v))

    def to_dict(self) -> dict:
        """Nested design-file form: cap {width, thickness}, web {thickness}, material."""
        return {"cap": {"width": self.cap_width, "thickness": self.cap_thickness},
                "web": {"thickness": self.web_thickness}, "material": self.material}

    @classmethod
    def from_dict(cls, d: dict, path: str = "member") -> "Member":
        """From the nested (cap/web) or flat (cap_width, ...) keys of ``d``."""
        kw = {k: d[k] for k in _MEMBER_KEYS if k in d}
        for key, sub in (("cap", ("width", "thickness")), ("web", ("thickness",))):
            if key in d:
                v = d[key]
                if not isinstance(v, dict) or set(v) - set(sub):
                    raise ValueError(f"{path}.{key}: expected an object with keys {list(sub)}, got {v!r}")
                for k in sub:
                    if k in v:
                        kw[f"{key}_{k}"] = v[k]
        try:
            return cls(**kw)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None


def _fractions(v, path, what: str) -> tuple[float, ...]:
    a = np.asarray(v, float)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"{path}: expected a non-empty list of numbers, got {v!r}")
    if np.any(a < 0) or np.any(a > 1):
        raise ValueError(f"{path}: {what} must lie in [0, 1], got {a.tolist()}")
    if np.any(np.diff(a) <= 0):
        raise ValueError(f"{path}: positions must increase strictly, got {a.tolist()}")
    return tuple(float(x) for x in a)


@dataclass
class Spars:
    """``count`` spars at chord fractions ``positions``.

    Default positions: k/(count + 1), k = 1..count (equal chord distribution, Table 6-1);
    or evenly from ``front`` to ``rear`` when both are given (one spar: at ``front``).
    """
    count: int
    positions: Sequence[float] | None = None
    member: Member = field(default_factory=Member)
    front: float | None = None
    rear: float | None = None

    def __post_init__(self):
        if isinstance(self.count, bool) or not isinstance(self.count, (int, np.integer)) or self.count < 0:
            raise ValueError(f"Spars.count: expected an integer >= 0, got {self.count!r}")
        self.count = int(self.count)
        if self.positions is None and self.count == 0:
            self.positions = ()
        elif self.positions is None:
            if self.front is not None or self.rear is not None:
                if self.front is None or self.rear is None:
                    raise ValueError("Spars: give both 'front' and 'rear' (chord fractions)")
                pos = np.linspace(self.front, self.rear, self.count) if self.count > 1 else [self.front]
            else:
                pos = np.arange(1, self.count + 1) / (self.count + 1)
            self.positions = _fractions(pos, "spars.positions", "chord fractions")
        else:
            self.positions = _fractions(self.positions, "spars.positions", "chord fractions") \
                if len(self.positions) else ()
            if len(self.positions) != self.count:
                raise ValueError(f"spars: count {self.count} but {len(self.positions)} positions")

    @property
    def fractions(self) -> np.ndarray:
        return np.array(self.positions)

    def to_dict(self) -> dict:
        return {"count": self.count, "positions": list(self.positions), **self.member.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "Spars":
        allowed = {"count", "positions", "front", "rear", "cap", "web", *_MEMBER_KEYS}
        if not isinstance(d, dict) or set(d) - allowed:
            raise ValueError(f"spars: expected an object with keys from {sorted(allowed)}, got {d!r}")
        count = d.get("count", len(d["positions"]) if d.get("positions") is not None else None)
        if count is None:
            raise ValueError("spars.count: required (or give 'positions')")
        return cls(count, d.get("positions"), Member.from_dict(d, "spars"), d.get("front"), d.get("rear"))


@dataclass
class Ribs:
    """``count`` streamwise ribs at span fractions ``positions`` (eta = y / semispan).

    Default positions: ``linspace(0, 1, count)`` including the root and tip
    (``include_ends=True``, Table 6-1; a single rib goes to the tip) or k/(count + 1),
    k = 1..count, excluding them.
    """
    count: int
    positions: Sequence[float] | None = None
    member: Member = field(default_factory=Member)
    include_ends: bool = True

    def __post_init__(self):
        if isinstance(self.count, bool) or not isinstance(self.count, (int, np.integer)) or self.count < 0:
            raise ValueError(f"Ribs.count: expected an integer >= 0, got {self.count!r}")
        self.count = int(self.count)
        if self.positions is None:
            if self.count == 0:
                self.positions = ()
                return
            if self.include_ends:
                pos = np.linspace(0.0, 1.0, self.count) if self.count > 1 else [1.0]
            else:
                pos = np.arange(1, self.count + 1) / (self.count + 1)
            self.positions = _fractions(pos, "ribs.positions", "span fractions")
        else:
            self.positions = _fractions(self.positions, "ribs.positions", "span fractions") if len(self.positions) else ()
            if len(self.positions) != self.count:
                raise ValueError(f"ribs: count {self.count} but {len(self.positions)} positions")

    @property
    def fractions(self) -> np.ndarray:
        return np.array(self.positions, float)

    def to_dict(self) -> dict:
        return {"count": self.count, "positions": list(self.positions), **self.member.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "Ribs":
        allowed = {"count", "positions", "include_ends", "cap", "web", *_MEMBER_KEYS}
        if not isinstance(d, dict) or set(d) - allowed:
            raise ValueError(f"ribs: expected an object with keys from {sorted(allowed)}, got {d!r}")
        count = d.get("count", len(d["positions"]) if d.get("positions") is not None else None)
        if count is None:
            raise ValueError("ribs.count: required (or give 'positions')")
        return cls(count, d.get("positions"), Member.from_dict(d, "ribs"), bool(d.get("include_ends", True)))


# -- geometry queries ---------------------------------------------------------------

def spar_x(planform: Planform, f, y) -> np.ndarray:
    """x (in) of the spar at chord fraction f at stations y: x_le(y) + f c(y)."""
    return planform.x_at(f, y)


def spar_lines(planform: Planform, spars: Spars) -> list[np.ndarray]:
    """Each spar as an (n_breaks, 2) [x, y] polyline through the planform's segment
    breaks (exact: the spar is straight within a segment)."""
    y = planform.breaks
    return [np.column_stack([planform.x_at(f, y), y]) for f in spars.positions]


def rib_stations(planform: Planform, ribs: Ribs) -> np.ndarray:
    """Span stations y_r = eta_r * semispan (in)."""
    return ribs.fractions * planform.semispan


def rib_lines(planform: Planform, ribs: Ribs) -> list[np.ndarray]:
    """Each rib as a (2, 2) [x, y] chordwise line from the LE to the TE."""
    out = []
    for yr in rib_stations(planform, ribs):
        out.append(np.array([[float(planform.x_le(yr)), yr], [float(planform.x_te(yr)), yr]]))
    return out


def web_height(planform: Planform, f, y) -> np.ndarray:
    """Full local depth (in) at chord fraction f of station y: (upper - lower) * chord
    (broadcast: a spar is f fixed over y, a rib y fixed over f)."""
    return planform.depth(y, f)


def cap_offsets(planform: Planform, f, y, member: Member | None = None,
                t_skin_upper=0.0, t_skin_lower=0.0) -> tuple[np.ndarray, np.ndarray]:
    """z (in) of the upper and lower cap centroids at chord fraction f, station y:
    ``z_U - t_U - t_c/2`` and ``z_L + t_L + t_c/2`` (eq. 31; skins default to zero
    thickness, so the caps hang half their thickness inside the surfaces)."""
    m = member or Member()
    zu = planform.surface_z(y, f, "upper")
    zl = planform.surface_z(y, f, "lower")
    h = 0.5 * m.cap_thickness
    return zu - t_skin_upper - h, zl + t_skin_lower + h


def web_extent(planform: Planform, f, y, member: Member | None = None,
               t_skin_upper=0.0, t_skin_lower=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(z_bottom, z_top) (in) of the web between the caps (eq. 32):
    ``z_L + t_L + t_c`` to ``z_U - t_U - t_c``."""
    m = member or Member()
    zu = planform.surface_z(y, f, "upper")
    zl = planform.surface_z(y, f, "lower")
    return zl + t_skin_lower + m.cap_thickness, zu - t_skin_upper - m.cap_thickness


@dataclass(frozen=True)
class SkinPanel:
    """A skin panel: ``corners`` (4, 2) [x, y] in counter-clockwise order (front inboard,
    aft inboard, aft outboard, front outboard), chordwise bay ``i`` (0 = the first bay
    aft of the leading edge if included, else aft of the front spar), spanwise rib bay
    ``j`` (0 at the root) and ``k`` the piece of that bay when a planform crank splits it
    (0 otherwise).  ``f0, f1`` chord fractions, ``y0, y1`` stations bounding it."""
    corners: np.ndarray
    i: int
    j: int
    k: int
    f0: float
    f1: float
    y0: float
    y1: float

    @property
    def area(self) -> float:
        c = self.corners
        x, y = c[:, 0], c[:, 1]
        return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))

    @property
    def index(self) -> tuple[int, int]:
        return self.i, self.j


def skin_panels(planform: Planform, spars: Spars, ribs: Ribs,
                include_le: bool = False, include_te: bool = False) -> list[SkinPanel]:
    """The skin quadrilaterals cut by the spar and rib lines (one skin; upper and lower
    share the planform).  Chordwise bays run between consecutive spars, plus the LE ->
    front spar and rear spar -> TE bays when ``include_le`` / ``include_te``; spanwise
    bays between consecutive ribs with the root (y = 0) and tip as bounds (so a wing
    without root/tip ribs still has its end bays), split at the planform's cranks so
    every piece is a true quadrilateral.  Ordered by j, k, then i.
    """
    f = list(spars.positions)
    if include_le:
        f = [0.0] + f
    if include_te:
        f = f + [1.0]
    f = sorted(set(f))
    if len(f) < 2:
        return []
    s = planform.semispan
    yb = np.unique(np.concatenate([[0.0, s], rib_stations(planform, ribs)]))
    brk = planform.breaks[1:-1]
    out: list[SkinPanel] = []
    for j in range(len(yb) - 1):
        ya, yz = yb[j], yb[j + 1]
        inner = brk[(brk > ya + 1e-12 * s) & (brk < yz - 1e-12 * s)]
        ys = np.concatenate([[ya], inner, [yz]])
        for k in range(len(ys) - 1):
            y0, y1 = float(ys[k]), float(ys[k + 1])
            # evaluate x at the piece's ends from the segment holding its interior
            seg = planform.segments[int(planform.segment_index(0.5 * (y0 + y1)))]
            for i in range(len(f) - 1):
                fa, fb = f[i], f[i + 1]
                c = np.array([[seg.x_at(fa, y0), y0], [seg.x_at(fb, y0), y0],
                              [seg.x_at(fb, y1), y1], [seg.x_at(fa, y1), y1]], float)
                out.append(SkinPanel(c, i, j, k, fa, fb, y0, y1))
    return out


# -- the dissertation's layouts ------------------------------------------------------------

def business_jet_substructure() -> tuple[Spars, Ribs]:
    """Table 6-1: 8 spars at chord fractions k/9 (printed 0.11 ... 0.88), 10 ribs at span
    fractions 0, 1/9, ..., 8/9, 1 (printed 0.0/0.11/.../0.88/1.0); caps 2.0 x 0.2 in,
    webs 0.2 in."""
    return Spars(8), Ribs(10)


def henson_tow_steered_substructure() -> tuple[Spars, Ribs]:
    """Section 4.1 tow-steered validation wing: "5 evenly distributed spars and 10 ribs",
    taken as spars at k/6 and ribs at linspace(0, 1, 10); Table 2-1 member sizes."""
    return Spars(5), Ribs(10)
