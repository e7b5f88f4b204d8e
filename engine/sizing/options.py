"""Options and results of the skin sizing: the laminate family, layers and links, the
constraint switches and their limits, the aerodynamic load cases, the optimiser
settings (`SizingOptions`), and what a sizing returns (`SizingResult`).  Units: in,
lb, degrees."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..structures.allowables import Allowables
from ..structures.stacking import repeats

FAMILIES = ("UD", "UDrot", "VAT")

PHIS = (0.0, 45.0, -45.0, 90.0)


class Cancelled(Exception):
    """Raised by a progress callback to stop an optimisation."""


GAUGE_RULES = ("layer", "laminate")
#: the dissertation's gauge rule (section 6.2): each ply layer >= 0.005 in, "unless the
#: laminate was modeled as a single layer, in which case it was constrained to a value of
#: 0.020 inches" -- the whole laminate
GAUGE_DEFAULT = {4: "layer", 1: "laminate"}
T_MIN_BY_RULE = {"layer": 0.005, "laminate": 0.020}      # in
T_MIN_DEFAULT = {n: T_MIN_BY_RULE[GAUGE_DEFAULT[n]] for n in (4, 1)}   # when SizingOptions.t_min is None


class TrimError(ValueError):
    """The elastic wing cannot carry the required lift at any angle of attack."""


@dataclass
class SizingOptions:
    family: str = "VAT"
    n_layers: int = 4
    ply_percent: tuple = (60.0, 30.0, 10.0)     # 0 / +-45 / 90, for n_layers = 1
    link_pm45: bool = True
    link_skins: bool = True
    nt: tuple = (3, 3)
    strain: bool = True
    flutter: bool = False
    ply_percent_bounds: tuple | None = None     # (P_L, P_U) e.g. (0.1, 0.6)
    buckling: bool = False
    curvature: bool = True
    ply_drop: float | None = None               # r_u (in/in) or None
    allowables: Allowables = field(default_factory=Allowables)
    flutter_ratio: float = 8.0
    flutter_on: str = "eigenvalues"
    t_min: float | None = None                  # in; default by the gauge rule: 0.005 (layer) / 0.020 (laminate)
    gauge: str | None = None                    # "layer": every ply layer >= t_min; "laminate": each skin's
                                                # total >= t_min (and every layer >= 0); None: GAUGE_DEFAULT
    theta_bounds: tuple = (-60.0, 60.0)
    t_max: float = 2.0                          # in: the peak thickness of each skin's laminate
    load_factors: tuple = ()                    # vortex-lattice loads trimmed to n W / 2 at these n
    alpha_cases: tuple = ()                     # vortex-lattice loads at these fixed angles (deg)
    aero_loads: str = "rigid"                   # "rigid" (fixed loads) or "elastic" (coupled, exact)
    lift_factor: float | None = None            # lift requirement of the alpha cases: L >= n W / 2
    use_design_loads: bool = True
    n_modes: int = 8
    check_points: tuple = (9, 12)               # chordwise x spanwise strain points over the whole planform
    strain_points: tuple = ()                   # extra strain check points ((xi, eta), ...)
    strain_skins: tuple = ("upper", "lower")    # skins whose strain is constrained and verified
    stacking: str = "smeared"                   # panel bending stiffness: "smeared" or "repeat-N"
                                                # (engine.structures.stacking)
    panel_order: int = 7                        # starting Ritz order of the skin-panel buckling models
    panel_convergence: float | None = 0.01      # raise the panel order by 2 until factors move less
    panel_order_max: int = 15                   # than this from p to p + 2 (None: keep panel_order)
    starts: tuple | None = (-45.0, -20.0, 0.0, 20.0)   # theta0 starts (deg) of the angle variables; None:
                                                # the design's own path only (UD has no angles)
    start_maxiter: int = 6                      # SLSQP iterations of each start before the best goes on
    start_processes: int = 2                    # parallel processes for the starts (1: in this process)
    refine_rounds: int = 6                      # active-set rounds: verify densely, add violated points, re-solve
    verify_grid: tuple = (31, 41)               # chordwise x spanwise points of the dense verification
    verify_tol: float = 1e-3                    # verified g <= this (0.1 % of an allowable) to be feasible
    maxiter: int = 100
    ftol: float = 1e-6
    restarts: int = 2                           # SLSQP restarts after a failed subproblem / line search
    aggregate: str = "none"                     # "none": every point constraint; "ks": one KS value per type
    aggregate_types: tuple = ("strain", "buckling")
    ks_rho: float = 50.0                        # KS draw-down: KS - max g <= ln(n) / rho

    @property
    def gauge_rule(self) -> str:
        """The gauge rule in force: `gauge`, or the dissertation's default for `n_layers`."""
        return self.gauge or GAUGE_DEFAULT[self.n_layers]

    @property
    def gauge_min(self) -> float:
        """The minimum gauge in force (in): `t_min`, or the rule's default."""
        return self.t_min if self.t_min is not None else T_MIN_BY_RULE[self.gauge_rule]

    def __post_init__(self):
        if self.family not in FAMILIES:
            raise ValueError(f"family must be one of {FAMILIES}, got {self.family!r}")
        if self.n_layers not in (1, 4):
            raise ValueError(f"n_layers must be 1 or 4, got {self.n_layers!r}")
        if self.n_layers == 1 and abs(sum(self.ply_percent) - 100.0) > 1e-6:
            raise ValueError(f"ply percentages must sum to 100, got {self.ply_percent}")
        if self.aero_loads not in ("rigid", "elastic"):
            raise ValueError(f"aero_loads must be 'rigid' or 'elastic', got {self.aero_loads!r}")
        if self.lift_factor is not None and not self.alpha_cases:
            raise ValueError("lift_factor is the lift requirement of fixed-alpha cases: give alpha_cases "
                             "(trimmed cases carry n W / 2 by construction)")
        lo, hi = self.theta_bounds
        if not lo < hi:
            raise ValueError(f"theta_bounds must be (low, high) with low < high, got {self.theta_bounds}")
        if self.gauge is not None and self.gauge not in GAUGE_RULES:
            raise ValueError(f"gauge must be one of {GAUGE_RULES} (or None), got {self.gauge!r}")
        if not self.t_max > 0:
            raise ValueError(f"t_max must be > 0 in, got {self.t_max}")
        if self.t_min is not None and not self.t_min > 0:
            raise ValueError(f"t_min must be > 0 in, got {self.t_min}")
        if self.aggregate not in ("none", "ks"):
            raise ValueError(f"aggregate must be 'none' or 'ks', got {self.aggregate!r}")
        if not self.ks_rho > 0:
            raise ValueError(f"ks_rho must be > 0, got {self.ks_rho}")
        if not (isinstance(self.restarts, int) and self.restarts >= 0):
            raise ValueError(f"restarts must be a whole number >= 0, got {self.restarts!r}")
        if not set(self.strain_skins) <= {"upper", "lower"} or not self.strain_skins:
            raise ValueError(f"strain_skins must be a non-empty subset of ('upper', 'lower'), got {self.strain_skins!r}")
        if self.starts is not None:
            if not len(self.starts) or not all(isinstance(t, (int, float)) and math.isfinite(t) for t in self.starts):
                raise ValueError(f"starts must be a non-empty list of angles in degrees (or None), got {self.starts!r}")
        if not (isinstance(self.start_processes, int) and self.start_processes >= 1):
            raise ValueError(f"start_processes must be a whole number >= 1, got {self.start_processes!r}")
        if not (isinstance(self.refine_rounds, int) and self.refine_rounds >= 0):
            raise ValueError(f"refine_rounds must be a whole number >= 0, got {self.refine_rounds!r}")
        if self.panel_convergence is not None and not self.panel_convergence > 0:
            raise ValueError(f"panel_convergence must be > 0 (or None), got {self.panel_convergence}")
        repeats(self.stacking)                      # ValueError naming the allowed forms
        if not self.verify_tol > 0:
            raise ValueError(f"verify_tol must be > 0, got {self.verify_tol}")
        if self.ply_drop is not None and not self.ply_drop > 0:
            raise ValueError(f"ply_drop must be > 0 in/in (or None), got {self.ply_drop}")


@dataclass
class SizingResult:
    x: np.ndarray
    variables: dict
    weight: float
    weight_breakdown: dict
    constraints: dict
    active: list
    converged: bool
    feasible: bool
    message: str
    iterations: int
    history: list
    seconds: float
    design: dict
    verification: dict = field(default_factory=dict)   # the dense re-check (`engine.sizing.verify`)
    refinement: list = field(default_factory=list)     # active-set rounds: points added, panel order
    strain_points: tuple = ()                          # the check points added by the refinement
    panel_order: int | None = None                     # the converged panel order (buckling)
    starts: list = field(default_factory=list)         # every start: theta0, weight, angles, feasible

    def to_dict(self) -> dict:
        return {"variables": self.variables, "weight": self.weight, "weight_breakdown": self.weight_breakdown,
                "constraints": self.constraints, "active": self.active, "converged": self.converged,
                "feasible": self.feasible, "message": self.message, "iterations": self.iterations,
                "history": self.history, "seconds": self.seconds, "design": self.design,
                "verification": self.verification, "refinement": self.refinement,
                "strain_points": [list(p) for p in self.strain_points], "panel_order": self.panel_order,
                "starts": self.starts,
                "units": {"weight": "lb", "angles": "deg", "thickness": "in"}}
