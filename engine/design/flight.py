"""The flight condition of a wing design file (its ``flight`` object), validated into
a `Flight`: Mach number, density, speed and dynamic pressure, and a fixed angle of
attack or a trim to a load factor, with the lattice and coupling options.

Keys (units in their names): ``mach`` (0 <= M < 1), ``altitude_ft`` (ISA) or
``density_slug_ft3``, ``speed_ft_s`` or ``q_psi`` (default: speed = M a(altitude), a at
sea level when only a density is given), and either ``alpha_deg`` or a trim
``{"load_factor": n, "weight_lb": W}``; optional ``vlm`` {n_chord, n_span, spacing_span,
spacing_chord, surface}, reference values ``S_ref_in2``, ``c_ref_in``, ``b_ref_in``, and
``coupling`` {relaxation, tol, max_iter, aitken}: the displacement update of the
iterative aero-structural loop is q <- q + omega (q_new - q), omega the given
relaxation, adapted each iteration by Aitken's Delta^2 rule unless ``aitken`` is false.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from ..atmosphere import isa
from . import limits
from .fields import SpecError, _integer, _key, _number, _obj


@dataclass(frozen=True)
class Flight:
    mach: float
    q_psi: float
    density_slug_ft3: float
    speed_ft_s: float
    alpha_deg: Optional[float] = None
    load_factor: Optional[float] = None
    weight_lb: Optional[float] = None
    n_chord: int = 10
    n_span: int = 40
    spacing_span: str = "cosine"
    spacing_chord: str = "uniform"
    surface: str = "planar"
    S_ref_in2: Optional[float] = None
    c_ref_in: Optional[float] = None
    b_ref_in: Optional[float] = None
    relaxation: float = 1.0
    aitken: bool = True
    tol: float = 1e-5
    max_iter: int = 30

    @property
    def trimmed(self) -> bool:
        return self.alpha_deg is None


_FLIGHT_KEYS = ("mach", "altitude_ft", "density_slug_ft3", "speed_ft_s", "q_psi", "alpha_deg", "trim",
                "load_factor", "weight_lb", "vlm", "S_ref_in2", "c_ref_in", "b_ref_in", "coupling", "notes")


def flight_condition(v, path: str = "flight") -> Flight:
    """Validate a flight object (see the module docstring) into a Flight."""
    d = _obj(v, path, required=("mach",), optional=_FLIGHT_KEYS)
    mach = _number(d["mach"], _key(path, "mach"))
    if not 0.0 <= mach < 1.0:
        raise SpecError(_key(path, "mach"), d["mach"], "a subsonic Mach number 0 <= M < 1 (the lattice uses Prandtl-Glauert)")
    if "altitude_ft" in d and "density_slug_ft3" in d:
        raise SpecError(path, v, "altitude_ft or density_slug_ft3, not both")
    if "density_slug_ft3" in d:
        rho = _number(d["density_slug_ft3"], _key(path, "density_slug_ft3"), "slug/ft^3", positive=True)
        a = isa(0.0)["a_ft_s"]
    else:
        h = _number(d.get("altitude_ft", 0.0), _key(path, "altitude_ft"), "ft")
        try:
            st = isa(h)
        except ValueError as exc:
            raise SpecError(_key(path, "altitude_ft"), h, str(exc)) from None
        rho, a = st["rho_slug_ft3"], st["a_ft_s"]
    if "speed_ft_s" in d and "q_psi" in d:
        raise SpecError(path, v, "speed_ft_s or q_psi, not both")
    if "q_psi" in d:
        q = _number(d["q_psi"], _key(path, "q_psi"), "psi", positive=True)
        V = math.sqrt(2 * q * 144.0 / rho)
    else:
        V = _number(d["speed_ft_s"], _key(path, "speed_ft_s"), "ft/s", positive=True) if "speed_ft_s" in d \
            else mach * a
        if not V > 0:
            raise SpecError(_key(path, "speed_ft_s"), V, "a speed > 0 ft/s (or a Mach number > 0)")
        q = 0.5 * rho * V * V / 144.0
    trim = d.get("trim")
    if trim is not None:
        t = _obj(trim, _key(path, "trim"), required=("load_factor", "weight_lb"))
        n = _number(t["load_factor"], _key(path, "trim.load_factor"), "g")
        W = _number(t["weight_lb"], _key(path, "trim.weight_lb"), "lb", positive=True)
    elif "load_factor" in d or "weight_lb" in d:
        n = _number(d.get("load_factor", 1.0), _key(path, "load_factor"), "g")
        W = _number(d.get("weight_lb"), _key(path, "weight_lb"), "lb", positive=True)
    else:
        n = W = None
    alpha = _number(d["alpha_deg"], _key(path, "alpha_deg"), "deg") if "alpha_deg" in d else None
    if alpha is not None and n is not None:
        raise SpecError(path, v, "either alpha_deg (fixed) or a trim (load_factor, weight_lb), not both")
    if alpha is None and n is None:
        raise SpecError(path, v, "alpha_deg, or a trim {load_factor, weight_lb}: the half wing then carries n W / 2")
    vl = _obj(d.get("vlm", {}), _key(path, "vlm"),
              optional=("n_chord", "n_span", "spacing_span", "spacing_chord", "surface"))
    cp = _obj(d.get("coupling", {}), _key(path, "coupling"), optional=("relaxation", "aitken", "tol", "max_iter"))
    aitken = cp.get("aitken", True)
    if not isinstance(aitken, bool):
        raise SpecError(_key(path, "coupling.aitken"), aitken, "true (Aitken dynamic relaxation) or false (fixed)")
    relax = _number(cp.get("relaxation", 1.0), _key(path, "coupling.relaxation"))
    if not 0.0 < relax <= 1.5:
        raise SpecError(_key(path, "coupling.relaxation"), relax, "a relaxation factor 0 < omega <= 1.5")
    ref = {k: _number(d[k], _key(path, k), "in", positive=True) for k in ("S_ref_in2", "c_ref_in", "b_ref_in") if k in d}
    n_chord = _integer(vl.get("n_chord", 10), _key(path, "vlm.n_chord"), 1, 60)
    n_span = _integer(vl.get("n_span", 40), _key(path, "vlm.n_span"), 2, 400)
    limits.check("panels", n_chord * n_span, _key(path, "vlm"))
    return Flight(mach=mach, q_psi=q, density_slug_ft3=rho, speed_ft_s=V, alpha_deg=alpha, load_factor=n,
                  weight_lb=W,
                  n_chord=n_chord, n_span=n_span,
                  spacing_span=str(vl.get("spacing_span", "cosine")),
                  spacing_chord=str(vl.get("spacing_chord", "uniform")),
                  surface=str(vl.get("surface", "planar")), relaxation=relax, aitken=aitken,
                  tol=_number(cp.get("tol", 1e-5), _key(path, "coupling.tol"), positive=True),
                  max_iter=_integer(cp.get("max_iter", 30), _key(path, "coupling.max_iter"), 1, 500), **ref)

