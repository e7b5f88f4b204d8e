"""The plate design file (``"kind": "plate"``): a quadrilateral laminated panel,
validated into dataclasses and written back in canonical form.

Units: inch, lbf, psi, weight density lb/in^3, angles in degrees.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Optional

from . import limits
from .fields import (
    MISSING,
    Material,
    SpecError,
    _f,
    _fmt,
    _integer,
    _item,
    _key,
    _letters,
    _list,
    _material,
    _material_to_dict,
    _number,
    _obj,
    _pair,
    _present,
    _pt,
    _string,
    _suggest,
)
from .presets import laminates


@dataclass(frozen=True)
class Ply:
    """A straight ply (``angle``) or a linearly steered one phi<T0|T1> (degrees, in).

    ``d`` is the characteristic distance of the tow path; None means half the
    panel's extent along x'.  ``material`` None means the design's material.
    """
    thickness: float
    angle: Optional[float] = None
    phi: Optional[float] = None
    T0: Optional[float] = None
    T1: Optional[float] = None
    d: Optional[float] = None
    material: Optional[Material] = None

    @property
    def steered(self) -> bool:
        return self.angle is None


@dataclass(frozen=True)
class PointLoad:
    """A transverse point force ``fz`` (lbf, +z) at (x, y) (in)."""
    x: float
    y: float
    fz: float


@dataclass(frozen=True)
class PlateLoads:
    """Uniform in-plane edge load state (lbf/in), transverse pressure (psi, +z), point loads."""
    Nx: float = 0.0
    Ny: float = 0.0
    Nxy: float = 0.0
    pressure: float = 0.0
    point_loads: tuple[PointLoad, ...] = ()


@dataclass(frozen=True)
class PlateDesign:
    """A quadrilateral laminated panel (``"kind": "plate"``)."""
    name: str
    corners: tuple[tuple[float, float], ...]
    material: Material
    plies: tuple[Ply, ...]
    bc: str = "SSSS"
    loads: PlateLoads = field(default_factory=PlateLoads)
    analyses: tuple[str, ...] = ("buckling", "modes", "static")
    order: int = 10
    n_modes: int = 10
    n_buckling: int = 5
    probes: tuple[tuple[float, float], ...] = ()
    inplane: Optional[str] = None
    quad_order: Optional[int] = None
    kind: str = "plate"


ANALYSES = ("buckling", "modes", "static")
BC_LETTERS = "SCF"
INPLANE_LETTERS = "TX"
ORDER_RANGE = (2, 30)
N_MODES_RANGE = (1, 100)
N_BUCKLING_RANGE = (1, 50)
QUAD_ORDER_MAX = 80

_REL_TOL = 1e-9      # degenerate-area / coincident-corner tolerance, relative to panel size
_SIN_TOL = 1e-6      # |sin(angle)| below this at a corner: the three corners are collinear
_INSIDE_TOL = 1e-6   # a point may lie this far (relative to panel size) outside an edge

_PLY_KEYS = ("thickness", "angle", "phi", "T0", "T1", "d", "material")
_LOADS_KEYS = {"Nx": "lbf/in", "Ny": "lbf/in", "Nxy": "lbf/in", "pressure": "psi"}
_PLATE_REQUIRED = ("name", "corners", "material")
_PLATE_OPTIONAL = ("kind", "plies", "laminate", "bc", "loads", "analyses", "order",
                   "n_modes", "n_buckling", "probes", "inplane", "quad_order")


# -- plies -------------------------------------------------------------------

def _ply(v, path: str) -> Ply:
    d = _obj(v, path, required=("thickness",), optional=_PLY_KEYS[1:])
    thickness = _number(d["thickness"], _key(path, "thickness"), "in", positive=True)
    steer_keys = [k for k in ("phi", "T0", "T1", "d") if _present(d, k)]
    straight = _present(d, "angle")
    form = "a ply is straight ('angle', deg) or steered ('T0' and 'T1', deg; optional 'phi', deg, and 'd' > 0, in)"
    if straight and steer_keys:
        raise SpecError(path, v, f"{form}, not both: it has 'angle' and {', '.join(map(repr, steer_keys))}")
    if not straight and not steer_keys:
        raise SpecError(path, v, f"{form}: it has neither")
    material = None
    if _present(d, "material"):
        material = _material(d["material"], _key(path, "material"))
    if straight:
        return Ply(thickness=thickness, angle=_number(d["angle"], _key(path, "angle"), "deg"),
                   material=material)
    for k in ("T0", "T1"):
        if not _present(d, k):
            raise SpecError(_key(path, k), MISSING, "a steered ply needs both T0 and T1 (deg)")
    return Ply(
        thickness=thickness,
        phi=_number(d["phi"], _key(path, "phi"), "deg") if _present(d, "phi") else 0.0,
        T0=_number(d["T0"], _key(path, "T0"), "deg"),
        T1=_number(d["T1"], _key(path, "T1"), "deg"),
        d=_number(d["d"], _key(path, "d"), "in", positive=True) if _present(d, "d") else None,
        material=material,
    )


def _plies(d: Mapping, material: Material) -> tuple[Ply, ...]:
    has_plies, has_lam = _present(d, "plies"), _present(d, "laminate")
    if has_plies and has_lam:
        raise SpecError("laminate", d["laminate"], "give either 'plies' or 'laminate', not both")
    if not has_plies and not has_lam:
        raise SpecError("plies", MISSING,
                        "required: a list of plies (bottom to top) or 'laminate': {'preset': NAME}")
    if has_plies:
        raw = _list(d["plies"], "plies", "a non-empty list of ply objects (bottom to top)")
        if not raw:
            raise SpecError("plies", d["plies"], "a non-empty list of ply objects (bottom to top)")
        plies = [_ply(p, _item("plies", i)) for i, p in enumerate(raw)]
    else:
        plies = [_ply(p, _item("laminate.preset", i)) for i, p in enumerate(_laminate(d["laminate"]))]
    # a ply material equal to the design's is the design's (same physics, same hash)
    return tuple(replace(p, material=None) if p.material == material else p for p in plies)


def _laminate(v) -> list[dict]:
    d = _obj(v, "laminate", required=("preset",), optional=("ply_thickness",))
    name = d["preset"]
    known = laminates.names()
    match = next((k for k in known if isinstance(name, str) and k.upper() == name.strip().upper()), None)
    if match is None:
        raise SpecError("laminate.preset", name, f"one of {', '.join(known)}{_suggest(name, known)}")
    t = None
    if _present(d, "ply_thickness"):
        t = _number(d["ply_thickness"], "laminate.ply_thickness", "in", positive=True)
    return laminates.laminate(match, t)


# -- geometry ----------------------------------------------------------------

def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _dist(a, b) -> float:
    return math.hypot(b[0] - a[0], b[1] - a[1])


def _size(pts) -> float:
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return max(max(xs) - min(xs), max(ys) - min(ys))


def _crosses(p, q, r, s) -> bool:
    """Segments pq and rs cross at an interior point of both."""
    d1, d2 = _cross(p, q, r), _cross(p, q, s)
    d3, d4 = _cross(r, s, p), _cross(r, s, q)
    return d1 * d2 < 0 and d3 * d4 < 0


def signed_area(corners) -> float:
    """Shoelace signed area (in^2): positive for counter-clockwise corners."""
    n = len(corners)
    return 0.5 * sum(corners[i][0] * corners[(i + 1) % n][1] - corners[(i + 1) % n][0] * corners[i][1]
                     for i in range(n))


def _corners(v, path: str = "corners") -> tuple[tuple[float, float], ...]:
    want = "exactly 4 corners [[x, y], ...] (in), counter-clockwise"
    raw = _list(v, path, want)
    if len(raw) != 4:
        raise SpecError(path, v, f"{want}; got {len(raw)}")
    pts = tuple(_pair(c, _item(path, i)) for i, c in enumerate(raw))
    L = _size(pts)
    for i in range(4):
        for j in range(i + 1, 4):
            if _dist(pts[i], pts[j]) <= _REL_TOL * L:
                raise SpecError(path, v, f"4 distinct corners; corners[{i}] and corners[{j}] coincide")
    for i in range(4):
        a, b, c = pts[i - 1], pts[i], pts[(i + 1) % 4]
        if abs(_cross(a, b, c)) <= _SIN_TOL * _dist(a, b) * _dist(b, c):
            raise SpecError(path, v, f"a non-degenerate quadrilateral; corners[{(i - 1) % 4}], "
                                     f"corners[{i}] and corners[{(i + 1) % 4}] are collinear")
    if _crosses(pts[0], pts[1], pts[2], pts[3]):
        raise SpecError(path, v, "a simple quadrilateral; edges 1 and 3 cross (a bow-tie): "
                                 "swap corners[1] and corners[2]")
    if _crosses(pts[1], pts[2], pts[3], pts[0]):
        raise SpecError(path, v, "a simple quadrilateral; edges 2 and 4 cross (a bow-tie): "
                                 "swap corners[2] and corners[3]")
    area = signed_area(pts)
    turns = [_cross(pts[i - 1], pts[i], pts[(i + 1) % 4]) for i in range(4)]
    reflex = [i for i, t in enumerate(turns) if (t > 0) != (area > 0)]
    if reflex:
        k = reflex[0]
        raise SpecError(path, v, f"a convex quadrilateral; the interior angle at corners[{k}] exceeds "
                                 "180 deg, so the bilinear map from the reference square is not "
                                 "invertible (its Jacobian changes sign): move that corner or split "
                                 "the panel into convex quadrilaterals")
    if area < 0:
        rev = [list(pts[0]), list(pts[3]), list(pts[2]), list(pts[1])]
        raise SpecError(path, v, f"counter-clockwise corners; these are clockwise (signed area "
                                 f"{area:g} in^2): reverse them, e.g. {_fmt(rev)} "
                                 "(and reverse the bc string to keep each edge's condition)")
    if area <= _REL_TOL * L * L:
        raise SpecError(path, v, f"a quadrilateral of positive area; area {area:g} in^2 is "
                                 f"degenerate for its size {L:g} in")
    return pts



def _inside(pt, corners, path: str, value) -> tuple[float, float]:
    """Reject a point outside the convex, counter-clockwise panel (small tolerance)."""
    tol = _INSIDE_TOL * _size(corners)
    for i in range(4):
        a, b = corners[i], corners[(i + 1) % 4]
        dist = _cross(a, b, pt) / _dist(a, b)
        if dist < -tol:
            raise SpecError(path, value, f"a point inside the panel {_fmt([list(c) for c in corners])}; "
                                         f"it lies {-dist:g} in outside edge {i + 1} "
                                         f"(corners[{i}] -> corners[{(i + 1) % 4}])")
    return pt


# -- loads, analyses, numerics -------------------------------------------------

def _point_load(v, path: str, corners) -> PointLoad:
    d = _obj(v, path, required=("x", "y", "fz"))
    x, y = _number(d["x"], _key(path, "x"), "in"), _number(d["y"], _key(path, "y"), "in")
    _inside((x, y), corners, path, v)
    return PointLoad(x=x, y=y, fz=_number(d["fz"], _key(path, "fz"), "lbf"))


def _loads(v, corners) -> PlateLoads:
    d = _obj(v, "loads", optional=tuple(_LOADS_KEYS) + ("point_loads",))
    vals = {k: _number(d[k], _key("loads", k), unit) for k, unit in _LOADS_KEYS.items() if k in d}
    pls = _list(d.get("point_loads", []), "loads.point_loads",
                "a list of point loads {'x': in, 'y': in, 'fz': lbf}")
    return PlateLoads(**vals, point_loads=tuple(
        _point_load(p, _item("loads.point_loads", i), corners) for i, p in enumerate(pls)))


def _analyses(v) -> tuple[str, ...]:
    want = f"a non-empty list of distinct names from {', '.join(map(repr, ANALYSES))}"
    raw = _list(v, "analyses", want)
    if not raw:
        raise SpecError("analyses", v, want)
    for i, a in enumerate(raw):
        if a not in ANALYSES:
            raise SpecError(_item("analyses", i), a, f"one of {', '.join(map(repr, ANALYSES))}"
                                                     f"{_suggest(a, ANALYSES)}")
        if a in raw[:i]:
            raise SpecError(_item("analyses", i), a, f"{want}; {a!r} is listed twice")
    return tuple(sorted(raw))


def _plate_from_dict(d: Mapping) -> PlateDesign:
    _obj(d, "", required=_PLATE_REQUIRED, optional=_PLATE_OPTIONAL)
    name = _string(d["name"], "name")
    corners = _corners(d["corners"])
    material = _material(d["material"], "material")
    plies = _plies(d, material)
    default = PlateDesign(name=name, corners=corners, material=material, plies=plies)
    bc = _letters(d.get("bc", default.bc), "bc", BC_LETTERS,
                  "S simply supported, C clamped, F free")
    inplane = None
    if d.get("inplane") is not None:
        inplane = _letters(d["inplane"], "inplane", INPLANE_LETTERS,
                           "in-plane edge conditions: T traction, X held u = v = 0")
    analyses = _analyses(d["analyses"]) if "analyses" in d else default.analyses
    order = _integer(d.get("order", default.order), "order", *ORDER_RANGE)
    n_modes = _integer(d.get("n_modes", default.n_modes), "n_modes", *N_MODES_RANGE)
    n_buckling = _integer(d.get("n_buckling", default.n_buckling), "n_buckling", *N_BUCKLING_RANGE)
    quad_order = None
    if d.get("quad_order") is not None:
        quad_order = _integer(d["quad_order"], "quad_order", order + 1, QUAD_ORDER_MAX)
    probes = _list(d.get("probes", []), "probes", "a list of points [[x, y], ...] (in)")
    limits.check("probes", len(probes), "probes")
    probes = tuple(_inside(_pair(p, _item("probes", i)), corners, _item("probes", i), p)
                   for i, p in enumerate(probes))
    loads = _loads(d["loads"], corners) if "loads" in d else PlateLoads()
    if "buckling" in analyses and loads.Nx == loads.Ny == loads.Nxy == 0.0:
        raise SpecError("loads", d.get("loads", MISSING),
                        "nothing to buckle: 'buckling' needs an in-plane load: at least one of Nx, Ny, Nxy "
                        "(lbf/in) non-zero (or remove 'buckling' from analyses)")
    return PlateDesign(name=name, corners=corners, material=material, plies=plies, bc=bc,
                       loads=loads, analyses=analyses, order=order, n_modes=n_modes,
                       n_buckling=n_buckling, probes=probes, inplane=inplane,
                       quad_order=quad_order)


# -- writing -----------------------------------------------------------------
def _ply_to_dict(p: Ply) -> dict:
    return {"thickness": _f(p.thickness), "angle": _f(p.angle), "phi": _f(p.phi),
            "T0": _f(p.T0), "T1": _f(p.T1), "d": _f(p.d),
            "material": None if p.material is None else _material_to_dict(p.material)}


def _plate_to_dict(p: PlateDesign) -> dict:
    L = p.loads
    return {
        "kind": "plate",
        "name": p.name,
        "corners": [_pt(c) for c in p.corners],
        "material": _material_to_dict(p.material),
        "plies": [_ply_to_dict(q) for q in p.plies],
        "bc": p.bc,
        "loads": {"Nx": _f(L.Nx), "Ny": _f(L.Ny), "Nxy": _f(L.Nxy), "pressure": _f(L.pressure),
                  "point_loads": [{"x": _f(q.x), "y": _f(q.y), "fz": _f(q.fz)}
                                  for q in L.point_loads]},
        "analyses": list(p.analyses),
        "order": int(p.order),
        "n_modes": int(p.n_modes),
        "n_buckling": int(p.n_buckling),
        "probes": [_pt(q) for q in p.probes],
        "inplane": p.inplane,
        "quad_order": None if p.quad_order is None else int(p.quad_order),
    }

