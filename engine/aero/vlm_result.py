"""The result record of one vortex-lattice solution (:class:`VLMResult`) and its
JSON-ready form.

Units (``VLMResult.units`` lists them per field): in, in^2, lbf, lbf in, psi, deg.
Coefficients are full-wing values on S_ref (full-wing area), c_ref; forces and moments
are half-wing values at the dynamic pressure q_psi.  Derived values: the panel pressure
difference p = dCp q (psi, lower minus upper surface, acting upward) and the root
shear / bending / torque (the first entries of the station arrays).  The numbers are
computed by :meth:`engine.aero.vlm.VortexLattice.result`, whose module docstring gives
the equations, signs and axes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["VLMResult"]

@dataclass
class VLMResult:
    """One solution.  Coefficients are full-wing values on the reference S_ref, c_ref;
    forces (lbf) and moments (lbf in) are for the half wing at ``q_psi``.

    Panel arrays (n_panels,), panel p = j n_chord + k: ``gamma`` (Gamma/V, in), ``dcp``
    (lower - upper pressure over q), ``force_lbf`` (normal force = lift in linear theory),
    ``x_force``/``y_force`` (bound-segment midpoints, where the force acts), ``x_center``/
    ``y_center`` (panel centres), ``area`` (in^2).  Strip arrays (n_span,): ``y_strip``
    (mid-span), ``chord_strip`` (mean chord = area/width), ``y_control`` (the collocation
    station, where the strip circulation samples the spanwise circulation), ``cl`` (section
    lift coefficient 2 Gamma / (V c(y_control))), ``ccl_cref`` (c cl / c_ref =
    2 Gamma / (V c_ref)), ``lift_per_span`` (lbf/in).  Station arrays (n_span + 1,) at ``y_edges``: ``shear_lbf``,
    ``bending_lbf_in``, ``torque_lbf_in`` (see :mod:`engine.aero.vlm` for signs and axes).
    ``downwash_trefftz``: the Trefftz-plane w_T/V at ``y_control``.
    """
    alpha_deg: float
    mach: float
    q_psi: float
    CL: float
    CDi: float
    Cm: float
    e: float
    lift_lbf: float
    drag_induced_lbf: float
    moment_lbf_in: float
    S_ref: float
    c_ref: float
    b_ref: float
    x_ref: float
    gamma: np.ndarray
    dcp: np.ndarray
    force_lbf: np.ndarray
    x_force: np.ndarray
    y_force: np.ndarray
    x_center: np.ndarray
    y_center: np.ndarray
    area: np.ndarray
    y_strip: np.ndarray
    y_control: np.ndarray
    chord_strip: np.ndarray
    cl: np.ndarray
    ccl_cref: np.ndarray
    lift_per_span: np.ndarray
    y_edges: np.ndarray
    shear_lbf: np.ndarray
    bending_lbf_in: np.ndarray
    torque_lbf_in: np.ndarray
    x_torque_axis: np.ndarray
    downwash_trefftz: np.ndarray
    n_chord: int
    n_span: int
    warning: str | None = None
    trim: dict | None = None
    units: dict = field(default_factory=lambda: dict(_UNITS))

    @property
    def root_shear_lbf(self) -> float:
        return float(self.shear_lbf[0])

    @property
    def root_bending_lbf_in(self) -> float:
        return float(self.bending_lbf_in[0])

    @property
    def root_torque_lbf_in(self) -> float:
        return float(self.torque_lbf_in[0])

    @property
    def pressure_psi(self) -> np.ndarray:
        """Panel pressure difference dCp q (psi), lower minus upper (acts upward)."""
        return self.dcp * self.q_psi

    def to_dict(self) -> dict:
        """JSON-ready: arrays as lists, non-finite numbers as None, plus the root values."""
        d = {}
        for f in fields(self):
            d[f.name] = _jsonable(getattr(self, f.name))
        d["root_shear_lbf"] = self.root_shear_lbf
        d["root_bending_lbf_in"] = self.root_bending_lbf_in
        d["root_torque_lbf_in"] = self.root_torque_lbf_in
        return d


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()] if v.dtype.kind == "f" else v.tolist()
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    return v


_UNITS = {"alpha_deg": "deg", "q_psi": "psi", "lift_lbf": "lbf (half wing)",
          "drag_induced_lbf": "lbf (half wing)", "moment_lbf_in": "lbf in (half wing, nose up)",
          "S_ref": "in^2 (full wing)", "c_ref": "in", "b_ref": "in", "x_ref": "in", "gamma": "in (Gamma/V)",
          "dcp": "-", "force_lbf": "lbf", "x_force": "in", "y_force": "in", "x_center": "in",
          "y_center": "in", "area": "in^2", "y_strip": "in", "y_control": "in",
          "downwash_trefftz": "- (w/V)", "chord_strip": "in", "cl": "-",
          "ccl_cref": "-", "lift_per_span": "lbf/in", "y_edges": "in", "shear_lbf": "lbf",
          "bending_lbf_in": "lbf in", "torque_lbf_in": "lbf in", "x_torque_axis": "in"}
