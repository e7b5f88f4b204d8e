"""Minimum skin weight sizing of the wing with exact sensitivities (dissertation ch. 5-6).

Design vector (one planform segment; upper and lower skins linked or not):

* thickness: Legendre coefficients t_ij (shape nt = (n_xi, n_eta)) of each independent
  layer group — one layer with fixed ply percentages (t_0 = p0 t, t_+45 = t_-45 = p45 t / 2,
  t_90 = p90 t), or four layers with +45/-45 linked (three groups) or not (four);
* angles (degrees from +y towards the LE): UD none (theta = 0), UDrot one (theta0 = theta1),
  VAT two (theta0, theta1), per skin unless linked.

Every skin layer sits at the surface offset, so K = K_sub + sum_g sum_c x_gc K_gc with
K_gc the stiffness of unit coefficient c of group g: thickness derivatives are those
matrices, exactly (dq = -K^-1 K_gc q for fixed loads; d lambda = phi^T (K_gc - lambda M_gc) phi
for M-normalised modes).  Angle derivatives use dQbar/dtheta analytically (one extra
assembly per layer).  Panel buckling factors are differentiated exactly through the
panel states (D, S, N) and the buckling modes (`panel_buckling`).

Loads: the design's static load cases (fixed), and vortex-lattice cases trimmed to
n W / 2 at each requested load factor or at fixed angles of attack — rigid (fixed
loads) or elastic (the coupled wing solved exactly at every design by
`engine.aeroloads`, with exact derivatives of the displacements, trim angles and
lifts).  Constraints: see `engine.constraints`; with fixed-alpha cases a lift
requirement L >= n W / 2.  The optimiser is scipy's SLSQP.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from . import constraints as CN
from .laminate import SHEAR_CORRECTION
from .materials import mass_density, qbar, qbar_shear, strain_to_material
from .ritz.assembly import STRAIN_TERMS, VAL, RitzSpace
from .ritz import solvers
from .ritz.basis import tensor_basis
from .wing import WingModel, _put
from .wing_analysis import build_model, load_vector, mode_labels, mode_participation, planform_of

FAMILIES = ("UD", "UDrot", "VAT")
PHIS = (0.0, 45.0, -45.0, 90.0)


class Cancelled(Exception):
    """Raised by a progress callback to stop an optimisation."""


T_MIN_DEFAULT = {4: 0.005, 1: 0.020}   # minimum gauge per layer (in) when SizingOptions.t_min is None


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
    allowables: CN.Allowables = field(default_factory=CN.Allowables)
    flutter_ratio: float = 8.0
    flutter_on: str = "eigenvalues"
    t_min: float | None = None                  # per layer; default 0.005 (4 layers) / 0.020 (1)
    theta_bounds: tuple = (-60.0, 60.0)
    t_max: float = 2.0
    load_factors: tuple = ()                    # vortex-lattice loads trimmed to n W / 2 at these n
    alpha_cases: tuple = ()                     # vortex-lattice loads at these fixed angles (deg)
    aero_loads: str = "rigid"                   # "rigid" (fixed loads) or "elastic" (coupled, exact)
    lift_factor: float | None = None            # lift requirement of the alpha cases: L >= n W / 2
    use_design_loads: bool = True
    n_modes: int = 8
    check_points: tuple = (5, 8)                # chordwise x spanwise strain points in the box
    panel_order: int = 7                        # Ritz order of the skin-panel buckling models (k within 0.1 %)
    maxiter: int = 100
    ftol: float = 1e-6
    restarts: int = 2                           # SLSQP restarts after a failed subproblem / line search
    aggregate: str = "none"                     # "none": every point constraint; "ks": one KS value per type
    aggregate_types: tuple = ("strain", "buckling")
    ks_rho: float = 50.0                        # KS draw-down: KS - max g <= ln(n) / rho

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
        if self.t_min is not None and not self.t_min > 0:
            raise ValueError(f"t_min must be > 0 in, got {self.t_min}")
        if self.aggregate not in ("none", "ks"):
            raise ValueError(f"aggregate must be 'none' or 'ks', got {self.aggregate!r}")
        if not self.ks_rho > 0:
            raise ValueError(f"ks_rho must be > 0, got {self.ks_rho}")
        if not (isinstance(self.restarts, int) and self.restarts >= 0):
            raise ValueError(f"restarts must be a whole number >= 0, got {self.restarts!r}")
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

    def to_dict(self) -> dict:
        return {"variables": self.variables, "weight": self.weight, "weight_breakdown": self.weight_breakdown,
                "constraints": self.constraints, "active": self.active, "converged": self.converged,
                "feasible": self.feasible, "message": self.message, "iterations": self.iterations,
                "history": self.history, "seconds": self.seconds, "design": self.design,
                "units": {"weight": "lb", "angles": "deg", "thickness": "in"}}


def _dqbar(mat, theta_deg):
    """dQbar/dtheta (per degree) from the invariant form."""
    from .materials import invariants
    U1, U2, U3, U4, U5 = invariants(mat)
    t = np.radians(np.asarray(theta_deg, float))
    s2, s4, c2, c4 = np.sin(2 * t), np.sin(4 * t), np.cos(2 * t), np.cos(4 * t)
    out = np.zeros(t.shape + (3, 3))
    out[..., 0, 0] = -2 * U2 * s2 - 4 * U3 * s4
    out[..., 1, 1] = 2 * U2 * s2 - 4 * U3 * s4
    out[..., 0, 1] = out[..., 1, 0] = 4 * U3 * s4
    out[..., 2, 2] = 4 * U3 * s4
    out[..., 0, 2] = out[..., 2, 0] = U2 * c2 + 4 * U3 * c4
    out[..., 1, 2] = out[..., 2, 1] = U2 * c2 - 4 * U3 * c4
    return out * (math.pi / 180.0)


def _dqbar_shear(mat, theta_deg):
    t = np.radians(np.asarray(theta_deg, float))
    s2, c2 = np.sin(2 * t), np.cos(2 * t)
    out = np.zeros(t.shape + (2, 2))
    out[..., 0, 0] = (mat.G13 - mat.G23) * s2
    out[..., 1, 1] = -(mat.G13 - mat.G23) * s2
    out[..., 0, 1] = out[..., 1, 0] = (mat.G13 - mat.G23) * c2
    return out * (math.pi / 180.0)


class SizingProblem:
    """The wing, its fixed substructure, the parametrised skins, loads and constraints."""

    def __init__(self, design, options: SizingOptions | None = None):
        from . import spec
        self.design = spec.from_dict(design) if isinstance(design, dict) else design
        self.opts = o = options or SizingOptions()
        st = self.design.structure
        if st.kind == "solid":
            raise ValueError("sizing needs a skinned wing (structure kind 'builtup' or 'core')")
        self.pf = planform_of(self.design)
        if len(self.pf.segments) != 1:
            raise ValueError("the sizing optimiser handles one planform segment (this planform has "
                             f"{len(self.pf.segments)}); merge the segments or size each wing part separately")
        self.base = build_model(self.design)
        self.sub = WingModel(self.base.segments, layers=[], members=self.base.members, core=self.base.core,
                             order=self.base.order, quad_order=self.base.spaces[0].quad_order,
                             root_support=self.base.root_support)
        self.sp: RitzSpace = self.sub.spaces[0]
        self.cons = self.sub.constraints
        self.s = self.pf.semispan
        self.mat = st.skin_material
        self.t_min = o.t_min if o.t_min is not None else T_MIN_DEFAULT[o.n_layers]
        self.layers = [(surf, phi) for surf in ("upper", "lower") for phi in PHIS]
        self._groups()
        self._basis()
        self._loads()
        self._check_points()
        if self.opts.buckling:
            self._panels()
        self._cache_x = None
        self._cache = None
        self.history: list = []

    # ------------------------------------------------------------------ parametrisation
    def _groups(self):
        o = self.opts
        skins = [("upper", "lower")] if o.link_skins else [("upper",), ("lower",)]
        if o.n_layers == 1:
            p0, p45, p90 = (p / 100.0 for p in o.ply_percent)
            share = {0.0: p0, 45.0: p45 / 2, -45.0: p45 / 2, 90.0: p90}
            groups = [(sk, {phi: share[phi] for phi in PHIS}) for sk in skins]
        else:
            sets = [{0.0: 1.0}, {45.0: 1.0, -45.0: 1.0}, {90.0: 1.0}] if o.link_pm45 else \
                [{phi: 1.0} for phi in PHIS]
            groups = [(sk, s) for sk in skins for s in sets]
        self.groups = groups
        nl, ng = len(self.layers), len(groups)
        self.mix = np.zeros((nl, ng))   # layer thickness = sum_g mix[l, g] * t_g
        for g, (sk, share) in enumerate(groups):
            for l, (surf, phi) in enumerate(self.layers):
                if surf in sk and phi in share:
                    self.mix[l, g] = share[phi]
        self.nc = int(np.prod(o.nt))
        self.n_t = ng * self.nc
        self.angle_skins = [("upper", "lower")] if o.link_skins else [("upper",), ("lower",)]
        self.n_ang = {"UD": 0, "UDrot": 1, "VAT": 2}[o.family] * len(self.angle_skins)
        self.nx = self.n_t + self.n_ang

    def thickness_coeffs(self, x) -> np.ndarray:
        """(ngroups, nt0, nt1) coefficients."""
        return np.asarray(x[:self.n_t]).reshape(len(self.groups), *self.opts.nt)

    def angles_of(self, x) -> dict:
        """{surface: (theta0, theta1)} in degrees."""
        o = self.opts
        a = np.asarray(x[self.n_t:], float)
        out = {}
        for k, sk in enumerate(self.angle_skins):
            if o.family == "UD":
                th = (0.0, 0.0)
            elif o.family == "UDrot":
                th = (a[k], a[k])
            else:
                th = (a[2 * k], a[2 * k + 1])
            for surf in sk:
                out[surf] = (float(th[0]), float(th[1]))
        return out

    def _basis(self):
        qf = self.sp.quad
        P0 = np.polynomial.legendre.legvander(qf.xi, self.opts.nt[0] - 1)
        P1 = np.polynomial.legendre.legvander(qf.eta, self.opts.nt[1] - 1)
        self.Bq = (P0[:, :, None] * P1[:, None, :]).reshape(qf.npts, -1)     # (npts, nc)
        self.zu, self.zl = self.sub._surfaces[0]
        # weight of a unit coefficient c of one layer: rho_w int B_c dA
        self.w_unit = self.mat.density * (self.Bq * qf.weight[:, None]).sum(0)

    def layer_angle(self, surf, phi, th, y):
        """Engine angle (from +x, deg) of a layer at spanwise y."""
        t0, t1 = th[surf]
        return 90.0 + phi + t0 + (t1 - t0) * np.asarray(y, float) / self.s

    # ------------------------------------------------------------------ matrices
    def _unit_constitutive(self, surf, phi, th, deriv=False):
        qf = self.sp.quad
        ang = self.layer_angle(surf, phi, th, qf.y)
        z = self.zu if surf == "upper" else self.zl
        Q = _dqbar(self.mat, ang) if deriv else qbar(self.mat, ang)
        Qs = _dqbar_shear(self.mat, ang) if deriv else qbar_shear(self.mat, ang)
        C = _put(np.zeros((qf.npts, 8, 8)), Q, Q * z[:, None, None], Q * (z * z)[:, None, None],
                 SHEAR_CORRECTION * Qs)
        rho = 0.0 if deriv else mass_density(self.mat)
        I = rho * np.array([np.ones_like(z), z, z * z])
        return C, I

    def _quad_operators(self):
        """Full strain operator E (npts, 8, ndof) and field values N (npts, 5, ndof) at the
        quadrature points (built once)."""
        if getattr(self, "_Eq", None) is None:
            qf, sp = self.sp.quad, self.sp
            E = np.zeros((qf.npts, 8, sp.ndof))
            for r, f, d in STRAIN_TERMS:
                E[:, r, f * sp.nb:(f + 1) * sp.nb] += qf.G[d]
            Nf = np.zeros((qf.npts, 5, sp.ndof))
            for f in range(5):
                Nf[:, f, f * sp.nb:(f + 1) * sp.nb] = qf.G[VAL]
            self._Eq, self._Nq = E, Nf
        return self._Eq, self._Nq

    def layer_thickness(self, x) -> np.ndarray:
        """t_l at the quadrature points, (nlayers, npts)."""
        tc = self.thickness_coeffs(x).reshape(len(self.groups), -1)
        return (self.mix @ tc) @ self.Bq.T

    def matrices(self, x):
        """Reduced K and M of the wing at x (skins assembled with their thickness fields)."""
        th = self.angles_of(x)
        t = self.layer_thickness(x)
        K, M = self.sub.Kr.copy(), self.sub.Mr.copy()
        for l, (surf, phi) in enumerate(self.layers):
            if not np.any(self.mix[l]):
                continue
            C, I = self._unit_constitutive(surf, phi, th)
            K += self.cons.reduce(self.sp.stiffness(C * t[l][:, None, None]))
            M += self.cons.reduce(self.sp.mass(I * t[l][None, :]))
        return K, M

    def _angle_weights(self):
        """d(layer angle)/d(angle variable) at the quadrature points, (n_ang, nlayers, npts)."""
        y = self.sp.quad.y
        return np.array([[self._angle_sensitivity(surf, y)[k] for (surf, _) in self.layers]
                         for k in range(self.n_ang)]) if self.n_ang else np.zeros((0, len(self.layers), len(y)))

    def force_derivatives(self, x, Q):
        """dK/dx_j q for every design variable j and displacement column q of Q (full
        coordinates, (ndof, ncase)): returned reduced, (nfree, nx, ncase).  Matrix-free:
        f = sum_q w_q E_q^T (dC_q eps_q) with dC the layer stiffness per unit thickness
        times the coefficient's basis function (thickness) or dQbar/dtheta times t_l
        (angles)."""
        E, _ = self._quad_operators()
        th = self.angles_of(x)
        t = self.layer_thickness(x)
        w = self.sp.quad.weight
        nq = len(w)
        E2 = E.reshape(nq * 8, -1)
        eps = (E2 @ Q).reshape(nq, 8, -1)                              # (npts, 8, ncase)
        ncase = Q.shape[1]
        out = np.zeros((self.sp.ndof, self.nx, ncase))
        Sg = np.zeros((len(self.groups), len(w), 8, ncase))
        aw = self._angle_weights()
        Sa = np.zeros((self.n_ang, len(w), 8, ncase))
        for l, (surf, phi) in enumerate(self.layers):
            if not np.any(self.mix[l]):
                continue
            C, _ = self._unit_constitutive(surf, phi, th)
            sig = np.einsum("qrs,qsc->qrc", C, eps)
            for g in np.flatnonzero(self.mix[l]):
                Sg[g] += self.mix[l, g] * sig
            if self.n_ang:
                dC, _ = self._unit_constitutive(surf, phi, th, deriv=True)
                dsig = np.einsum("qrs,qsc->qrc", dC, eps) * t[l][:, None, None]
                for k in range(self.n_ang):
                    Sa[k] += aw[k, l][:, None, None] * dsig
        for g in range(len(self.groups)):
            Wg = (Sg[g] * w[:, None, None])[:, :, None, :] * self.Bq[:, None, :, None]   # (q, 8, nc, ncase)
            out[:, g * self.nc:(g + 1) * self.nc, :] = (E2.T @ Wg.reshape(nq * 8, -1)).reshape(-1, self.nc, ncase)
        for k in range(self.n_ang):
            out[:, self.n_t + k, :] = E2.T @ (Sa[k] * w[:, None, None]).reshape(nq * 8, -1)
        T = self.cons
        return np.stack([T.reduce_vector(out[:, j, :]) for j in range(self.nx)], axis=1)

    def eigen_derivatives(self, x, phi_full, lam):
        """d lambda_i / dx_j = phi_i^T (dK_j - lambda_i dM_j) phi_i for M-normalised modes,
        matrix-free at the quadrature points; (nmodes, nx)."""
        E, Nf = self._quad_operators()
        th = self.angles_of(x)
        t = self.layer_thickness(x)
        w = self.sp.quad.weight
        nq = len(w)
        eps = (E.reshape(nq * 8, -1) @ phi_full).reshape(nq, 8, -1)   # (npts, 8, nm)
        fv = (Nf.reshape(nq * 5, -1) @ phi_full).reshape(nq, 5, -1)   # (npts, 5, nm): u v w px py
        u, v, ww, px, py = (fv[:, i] for i in range(5))
        out = np.zeros((len(lam), self.nx))
        aw = self._angle_weights()
        rho = mass_density(self.mat)
        for l, (surf, phi) in enumerate(self.layers):
            if not np.any(self.mix[l]):
                continue
            C, _ = self._unit_constitutive(surf, phi, th)
            z = self.zu if surf == "upper" else self.zl
            strain_e = np.einsum("qrm,qrs,qsm->qm", eps, C, eps)      # per unit thickness
            kin = rho * ((u * u + v * v + ww * ww) + 2 * z[:, None] * (u * px + v * py)
                         + (z * z)[:, None] * (px * px + py * py))
            dens = (strain_e - lam[None, :] * kin) * w[:, None]       # (npts, nm)
            for g in np.flatnonzero(self.mix[l]):
                out[:, g * self.nc:(g + 1) * self.nc] += self.mix[l, g] * (dens.T @ self.Bq)
            if self.n_ang:
                dC, _ = self._unit_constitutive(surf, phi, th, deriv=True)
                de = np.einsum("qrm,qrs,qsm->qm", eps, dC, eps) * (t[l] * w)[:, None]
                for k in range(self.n_ang):
                    out[:, self.n_t + k] += aw[k, l] @ de
        return out

    # ------------------------------------------------------------------ loads and points
    def _loads(self):
        """Fixed load vectors (the design's load cases, and rigid lattice loads) and the
        elastic lattice cases (solved with the structure at each design, see
        `engine.aeroloads`)."""
        from .aeroloads import AeroCase, AeroOperators
        o = self.opts
        F = []
        self.case_names = []
        if o.use_design_loads:
            for c in self.design.load_cases:
                F.append(self.cons.reduce_vector(load_vector(self.sub, self.pf, c)))
                self.case_names.append(c.name)
        kind = o.aero_loads
        cases = [AeroCase(f"{n:+g} g trimmed ({kind} aero)", load_factor=float(n)) for n in o.load_factors]
        cases += [AeroCase(f"alpha {a:g} deg ({kind} aero)", alpha_deg=float(a)) for a in o.alpha_cases]
        self.aero_cases, self.aero = cases, None
        self.flight_weight = None
        if cases:
            from .aeroelastic import flight_condition
            if self.design.flight is None:
                raise ValueError("aerodynamic load cases (load_factors, alpha_cases) need the design's flight condition")
            fl = flight_condition(self.design.flight)
            self.flight_weight = fl.weight_lb or float(self.design.flight.get("trim", {}).get("weight_lb", 0.0)) or None
            if (o.load_factors or o.lift_factor is not None) and not self.flight_weight:
                raise ValueError("trimmed cases and the lift requirement need flight.trim.weight_lb")
            self.aero = AeroOperators(self.sub, self.pf, fl)
            if kind == "rigid":      # loads independent of the design: fixed columns
                sol = self.aero.solve_cases(None, cases, self.flight_weight, elastic=False)
                F += list((self.aero.B @ sol["a"]).T)
                self.case_names += [c.name for c in cases]
                self.rigid_aero = {"alpha": sol["alpha"], "lift": sol["lift"]}
                self.aero_cases = []
            else:
                self.case_names += [c.name for c in cases]
        if not F and not self.aero_cases:
            raise ValueError("no load cases: give the design load_cases, load_factors or alpha_cases")
        self.Fr = np.column_stack(F) if F else np.zeros((self.cons.nfree, 0))

    def _check_points(self):
        nx, ny = self.opts.check_points
        st = self.design.structure
        from .geometry.substructure import Spars
        fr = Spars(st.spars.count, st.spars.positions).fractions if st.spars else np.array([0.1, 0.9])
        xi = np.linspace(2 * fr.min() - 1, 2 * fr.max() - 1, nx)
        eta = np.linspace(-1.0, 0.9, ny)
        XI, ETA = np.meshgrid(xi, eta, indexing="ij")
        qf = self.sp.points(XI.ravel(), ETA.ravel())
        self.pts = qf
        T = self.cons.T
        E = np.zeros((qf.npts, 8, self.sp.ndof))
        for r, f, d in STRAIN_TERMS:
            E[:, r, f * self.sp.nb:(f + 1) * self.sp.nb] += qf.G[d]
        Er = E @ T                                                   # reduced strain operator
        zu = self.sub.segments[0].z_upper(qf.x, qf.y)
        zl = self.sub.segments[0].z_lower(qf.x, qf.y)
        self.E_surf = {"upper": Er[:, :3] + zu[:, None, None] * Er[:, 3:6],
                       "lower": Er[:, :3] + zl[:, None, None] * Er[:, 3:6]}   # (npts, 3, nfree)
        # gauge and ply-percentage rows on the whole planform (the stiffness is integrated
        # over all of it: a layer must not go below gauge ahead of or behind the box either)
        g1 = np.linspace(-1.0, 1.0, max(2 * self.opts.nt[0] + 1, 5))
        g2 = np.linspace(-1.0, 1.0, max(2 * self.opts.nt[1] + 1, 7))
        GX, GE = np.meshgrid(g1, g2, indexing="ij")
        self.gauge_B = CN.gauge_rows(self.opts.nt, GX.ravel(), GE.ravel())   # (npts, nc)

    def _panels(self):
        """Skin panels between the spars and ribs: batched buckling data and, per panel,
        the reduced strain operators at its averaging points and the thickness rows."""
        from .geometry.substructure import Ribs, Spars
        from .panels import PanelSet, panel_geometries
        st = self.design.structure
        spars = Spars(st.spars.count, st.spars.positions)
        ribs = Ribs(st.ribs.count, st.ribs.positions) if st.ribs else Ribs(0)
        self.pset = PanelSet(panel_geometries(self.pf, spars, ribs), order=self.opts.panel_order)
        T = self.cons.T
        ops, rows, ys, cen = [], [], [], []
        for k, pg in enumerate(self.pset.panels):
            x, y = self.pset.avg_xy[k]
            xs = np.append(x, pg.centroid[0])
            yy = np.append(y, pg.centroid[1])
            _, xi, eta = self.sub.locate(xs, yy)
            qf = self.sp.points(xi, eta)
            E = np.zeros((qf.npts, 8, self.sp.ndof))
            for r, f, d in STRAIN_TERMS:
                E[:, r, f * self.sp.nb:(f + 1) * self.sp.nb] += qf.G[d]
            Er = E @ T
            seg = self.sub.segments[0]
            z = (seg.z_upper if pg.surface == "upper" else seg.z_lower)(qf.x, qf.y)
            ops.append(Er[:, :3] + z[:, None, None] * Er[:, 3:6])          # surface strain (pts, 3, nfree)
            rows.append(CN.gauge_rows(self.opts.nt, xi, eta))               # thickness rows (pts, nc)
            ys.append(qf.y)
        self.p_ops, self.p_rows, self.p_y = ops, rows, ys

    def panel_buckling(self, x, Qr, dQ=None):
        """Lowest buckling factor of every panel for every load case, (ncase, npanels);
        with dQ (nfree, nx, ncase) also its exact derivatives (ncase, npanels, nx).

        Chain rule through the panel state: lambda(D, S, N) with D = A h^2 / 12 and
        S = 5/6 sum Qbar_s t at the centroid and N = sum_p w_p A_p eps_p averaged over the
        panel; dA = sum_l (Qbar_l dt_l + dQbar_l/dtheta t_l dtheta_l), deps = E dq, and
        d lambda / d(D, S, N) from the buckling mode (`PanelSet.buckling_sensitivity`)."""
        th = self.angles_of(x)
        tc = self.thickness_coeffs(x).reshape(len(self.groups), -1)
        nP, nc_ = len(self.pset), Qr.shape[1]
        grad = dQ is not None
        nx = self.nx
        D = np.zeros((nP, 3, 3))
        S = np.zeros((nP, 2, 2))
        N = np.zeros((nc_, nP, 3))
        if grad:
            dD = np.zeros((nP, 3, 3, nx))
            dS = np.zeros((nP, 2, 2, nx))
            dN = np.zeros((nc_, nP, 3, nx))
        for k, pg in enumerate(self.pset.panels):
            npt = len(self.p_y[k])
            A = np.zeros((npt, 3, 3))
            Sh = np.zeros((npt, 2, 2))
            h = np.zeros(npt)
            if grad:
                dA = np.zeros((npt, 3, 3, nx))
                dSh = np.zeros((npt, 2, 2, nx))
                dh = np.zeros((npt, nx))
                dang = self._angle_sensitivity(pg.surface, self.p_y[k])      # per angle variable
            for l, (surf, phi) in enumerate(self.layers):
                if surf != pg.surface or not np.any(self.mix[l]):
                    continue
                t = self.p_rows[k] @ (self.mix[l] @ tc)
                ang = self.layer_angle(surf, phi, th, self.p_y[k])
                Qb, Qs = qbar(self.mat, ang), qbar_shear(self.mat, ang)
                A += Qb * t[:, None, None]
                Sh += Qs * t[:, None, None]
                h += t
                if grad:
                    dt = np.zeros((npt, nx))
                    for g in np.flatnonzero(self.mix[l]):
                        dt[:, g * self.nc:(g + 1) * self.nc] = self.mix[l, g] * self.p_rows[k]
                    dA += Qb[..., None] * dt[:, None, None, :]
                    dSh += Qs[..., None] * dt[:, None, None, :]
                    dh += dt
                    if self.n_ang:
                        dQb = _dqbar(self.mat, ang) * t[:, None, None]
                        dQs = _dqbar_shear(self.mat, ang) * t[:, None, None]
                        for a, da in enumerate(dang):
                            dA[..., self.n_t + a] += dQb * da[:, None, None]
                            dSh[..., self.n_t + a] += dQs * da[:, None, None]
            eps = np.einsum("pij,jc->pci", self.p_ops[k], Qr)                # (pts, ncase, 3)
            w = self.pset.avg_w[k]
            N[:, k] = np.einsum("p,pij,pcj->ci", w, A[:-1], eps[:-1])
            D[k] = A[-1] * h[-1] ** 2 / 12          # smeared stacking at the centroid
            S[k] = SHEAR_CORRECTION * Sh[-1]
            if grad:
                deps = np.einsum("pij,jxc->pcix", self.p_ops[k][:-1], dQ)     # (pts, ncase, 3, nx)
                dN[:, k] = (np.einsum("p,pijx,pcj->cix", w, dA[:-1], eps[:-1])
                            + np.einsum("p,pij,pcjx->cix", w, A[:-1], deps))
                dD[k] = dA[-1] * h[-1] ** 2 / 12 + A[-1][..., None] * (h[-1] * dh[-1] / 6)
                dS[k] = SHEAR_CORRECTION * dSh[-1]
        if not grad:
            return np.array([self.pset.buckling(D, S, N[c])[:, 0] for c in range(nc_)])
        comp = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]
        dcoef = np.stack([dD[:, i, j] for i, j in comp] + [dS[:, i, j] for i, j in ((0, 0), (0, 1), (1, 1))],
                         axis=1)                                             # (np, 9, nx)
        lams, dlams = [], []
        for c in range(nc_):
            lam, dk, dn = self.pset.buckling_sensitivity(D, S, N[c])
            lams.append(lam)
            dlams.append(np.einsum("pk,pkx->px", dk, dcoef) + np.einsum("pk,pkx->px", dn, dN[c]))
        return np.array(lams), np.array(dlams)

    # ------------------------------------------------------------------ evaluation
    def _responses(self, x, K, Kf):
        """Displacements Qr (nfree, ncase) of every load case — fixed loads first, then
        the elastic lattice cases — the elastic solution, and a function returning their
        exact design derivatives dQ (nfree, nx, ncase)."""
        nfix = self.Fr.shape[1]
        parts = [solvers.static(Kf, self.Fr)] if nfix else []
        aero = None
        if self.aero_cases:
            try:
                aero = self.aero.solve_cases(K, self.aero_cases, self.flight_weight)
            except ValueError as exc:
                raise TrimError(str(exc)) from None
            parts.append(aero["q"])
        Qr = np.hstack(parts)

        def dQ_of():
            d = []
            if nfix:
                rhs = self.force_derivatives(x, self.cons.expand(Qr[:, :nfix]))   # (nfree, nx, nfix)
                d.append(-solvers.static(Kf, rhs.reshape(rhs.shape[0], -1)).reshape(rhs.shape))
            if aero is not None:
                dKZ = self.force_derivatives(x, self.cons.expand(aero["Z"]))     # (nfree, nx, 2)
                dq, aero["dlift"] = self.aero.sensitivities(aero, self.aero_cases, dKZ)
                d.append(dq)
            return np.concatenate(d, axis=2)
        return Qr, aero, dQ_of

    def _alpha_case_lift(self, aero, grad):
        """Half-wing lift (lbf) of the fixed-alpha cases and its derivatives (nx, ncase)."""
        if aero is not None:
            idx = [i for i, c in enumerate(self.aero_cases) if not c.trimmed]
            lift = aero["lift"][idx]
            dlift = aero["dlift"][:, idx].T if grad else None
        else:
            na = len(self.opts.alpha_cases)
            lift = self.rigid_aero["lift"][len(self.rigid_aero["lift"]) - na:]
            dlift = np.zeros((na, self.nx)) if grad else None
        return lift, dlift

    def _aero_report(self, aero) -> list:
        """alpha (deg) and half-wing lift (lbf) of every aerodynamic case."""
        o = self.opts
        if not (o.load_factors or o.alpha_cases):
            return []
        src = aero if aero is not None else self.rigid_aero
        names = self.case_names[len(self.case_names) - len(src["alpha"]):]
        return [{"case": n, "alpha_deg": math.degrees(a), "lift_lbf": float(L), "loads": o.aero_loads}
                for n, a, L in zip(names, src["alpha"], src["lift"])]

    def evaluate(self, x, grad: bool = True) -> dict:
        x = np.asarray(x, float)
        if self._cache_x is not None and np.array_equal(x, self._cache_x) and (self._cache["grad"] or not grad):
            return self._cache
        o = self.opts
        K, M = self.matrices(x)
        try:
            Kf = solvers.factor(K)
            if o.flutter:
                solvers.factor(M)
            Qr, aero, dQ_of = self._responses(x, K, Kf)
        except (solvers.MechanismError, TrimError):
            if self._cache is None:
                raise
            # a trial point with negative thickness somewhere (between gauge check points),
            # or so soft that the elastic wing cannot trim: report it as strongly
            # infeasible so the line search backs off
            ng = sum(n for _, n in self._cache["names"])
            return {"grad": grad, "weight": float(self.weight(x)), "dweight": self.weight_gradient(),
                    "g": np.full(ng, 1e3), "dg": np.zeros((ng, self.nx)),
                    "names": self._cache["names"], "q": None,
                    "strain_max": 1e3, "singular": True}
        th = self.angles_of(x)
        out = {"grad": grad, "weight": float(self.weight(x)), "dweight": self.weight_gradient(),
               "aero": self._aero_report(aero)}
        g_parts, dg_parts, names = [], [], []
        dQ = dQ_of() if grad and (o.strain or o.buckling or o.lift_factor is not None) else None
        # lift requirement of the fixed-alpha cases (trimmed cases meet theirs exactly)
        if o.lift_factor is not None:
            Lreq = 0.5 * o.lift_factor * self.flight_weight
            lift, dlift = self._alpha_case_lift(aero, grad)
            gl, dgl = CN.lift_constraints(lift, Lreq, dlift)
            g_parts.append(gl)
            names.append(("lift", len(lift)))
            out["lift"] = {"required": Lreq, "lift": lift.tolist(), "units": "lbf (half wing)"}
            if grad:
                dg_parts.append(dgl)
        # strains
        if o.strain:
            gs, dgs = [], []
            for l, (surf, phi) in enumerate(self.layers):
                if not np.any(self.mix[l]):
                    continue
                ang = self.layer_angle(surf, phi, th, self.pts.y)
                eps = np.einsum("pij,jc->pci", self.E_surf[surf], Qr)   # (npts, ncase, 3)
                em = strain_to_material(eps, ang[:, None])
                gs.append(CN.strain_constraints(em, o.allowables))
                if grad:
                    de = np.einsum("pij,jxc->pcix", self.E_surf[surf], dQ)   # (npts, ncase, 3, nx)
                    dem = np.stack([strain_to_material(de[..., j], ang[:, None]) for j in range(de.shape[-1])], -1)
                    if self.n_ang:
                        h = 1e-4
                        drot = (strain_to_material(eps, ang[:, None] + h) - strain_to_material(eps, ang[:, None] - h)) / (2 * h)
                        for k, dadv in enumerate(self._angle_sensitivity(surf, self.pts.y)):
                            dem[..., self.n_t + k] += drot * dadv[:, None, None]
                    dgs.append(CN.strain_constraint_gradients(em, dem, o.allowables))
            g = np.stack(gs)                                              # (nl, npts, ncase, 3)
            g_parts.append(g.ravel())
            names.append(("strain", g.size))
            if grad:
                dg_parts.append(np.stack(dgs).reshape(-1, self.nx))
            out["strain_max"] = float(g.max())
        # flutter frequency separation
        if o.flutter:
            lam, phi = solvers.modes(K, M, o.n_modes, refine=True)
            q = self.cons.expand(phi)
            model_view = self.base
            labels = mode_labels([mode_participation(model_view, q[:, j]) for j in range(q.shape[1])])
            fs = CN.frequency_separation(np.sqrt(np.maximum(lam, 0)) / (2 * math.pi), labels, o.flutter_ratio,
                                         o.flutter_on)
            g_parts.append(np.array([fs["g"]]))
            names.append(("flutter", 1))
            out["flutter"] = fs
            out["labels"] = labels
            if grad:
                ib, it = fs["bending_mode"], fs["torsion_mode"]
                dl = self.eigen_derivatives(x, q[:, [ib, it]], lam[[ib, it]])
                lb, lt = lam[ib], lam[it]
                dratio = (dl[1] * lb - lt * dl[0]) / lb ** 2      # d(lambda_t / lambda_b)
                if o.flutter_on != "eigenvalues":
                    dratio = dratio / (2 * math.sqrt(lt / lb))
                dg_parts.append((-dratio / o.flutter_ratio)[None, :])
        # panel buckling: g = 1 - lambda, exact derivatives through the panel states
        if o.buckling:
            if grad:
                lam_b, dlam_b = self.panel_buckling(x, Qr, dQ)
            else:
                lam_b = self.panel_buckling(x, Qr)
            gb = CN.buckling_constraints(lam_b).ravel()
            clipped = gb < -10.0                  # panels in tension or far from critical
            gb = np.maximum(gb, -10.0)
            g_parts.append(gb)
            names.append(("buckling", gb.size))
            out["buckling_min_factor"] = float(np.min(lam_b))
            if grad:
                dgb = -dlam_b.reshape(-1, self.nx)
                dgb[clipped] = 0.0
                dg_parts.append(dgb)

        # tow curvature (closed form, finite differences in 2 variables are exact enough)
        if o.curvature and o.family == "VAT":
            gc, dgc = [], []
            for k, sk in enumerate(self.angle_skins):
                t0, t1 = th[sk[0]]
                gc.append(CN.curvature_constraint(t0, t1, self.s))
                if grad:
                    row = np.zeros(self.nx)
                    for j in range(2):
                        e = np.zeros(2)
                        e[j] = 1e-4
                        row[self.n_t + 2 * k + j] = (CN.curvature_constraint(t0 + e[0], t1 + e[1], self.s)
                                                     - CN.curvature_constraint(t0 - e[0], t1 - e[1], self.s)) / 2e-4
                    dgc.append(row)
            g_parts.append(np.array(gc))
            names.append(("curvature", len(gc)))
            if grad:
                dg_parts.append(np.array(dgc))
        out["true_max"] = {nm: float(np.max(gp)) if len(gp) else None for (nm, _), gp in zip(names, g_parts)}
        if o.aggregate == "ks":
            g_parts, dg_parts, names = self._aggregate(g_parts, dg_parts if grad else None, names)
        out["g"] = np.concatenate(g_parts) if g_parts else np.zeros(0)
        out["dg"] = np.vstack(dg_parts) if (grad and dg_parts) else np.zeros((0, self.nx))
        out["names"] = names
        out["q"] = self.cons.expand(Qr)
        self._cache_x, self._cache = x.copy(), out
        return out

    def _aggregate(self, g_parts, dg_parts, names):
        """Each group of point constraints named in `aggregate_types` becomes one
        Kreisselmeier-Steinhauser value KS = g_max + ln(sum exp(rho (g - g_max))) / rho,
        max g <= KS <= max g + ln(n) / rho (conservative), with its exact gradient."""
        o = self.opts
        G, DG, N = [], [] if dg_parts is not None else None, []
        for i, ((nm, n), gp) in enumerate(zip(names, g_parts)):
            if nm in o.aggregate_types and n > 1:
                G.append(np.array([CN.ks(gp, o.ks_rho)]))
                if DG is not None:
                    DG.append(CN.ks_gradient(gp, dg_parts[i], o.ks_rho)[None, :])
                N.append((nm, 1))
            else:
                G.append(gp)
                if DG is not None:
                    DG.append(dg_parts[i])
                N.append((nm, n))
        return G, DG, N

    def _angle_sensitivity(self, surf, y):
        """d(layer angle)/d(angle variable) at spanwise y, for each angle variable."""
        o = self.opts
        out = []
        if not self.n_ang:
            return out
        for k, sk in enumerate(self.angle_skins):
            per = 1 if o.family == "UDrot" else 2
            for which in range(per):
                if surf not in sk:
                    out.append(np.zeros_like(y))
                elif o.family == "UDrot":
                    out.append(np.ones_like(y))
                else:
                    out.append((1 - y / self.s) if which == 0 else y / self.s)
        return out

    def weight_gradient(self) -> np.ndarray:
        g = np.zeros(self.nx)
        per_group = self.mix.sum(axis=0)                                 # layers a group feeds
        for gi in range(len(self.groups)):
            g[gi * self.nc:(gi + 1) * self.nc] = per_group[gi] * self.w_unit
        return g

    def weight(self, x) -> float:
        """Skin weight (lb), linear in the thickness coefficients."""
        return float(self.weight_gradient() @ np.asarray(x, float))

    # ------------------------------------------------------------------ linear constraints
    def linear_constraints(self):
        """(A, lb) with A x >= lb: minimum gauge per layer group, ply percentages, ply drop."""
        o = self.opts
        B = self.gauge_B
        rows, lbs = [], []
        for gi in range(len(self.groups)):
            R = np.zeros((B.shape[0], self.nx))
            R[:, gi * self.nc:(gi + 1) * self.nc] = B
            rows.append(R)
            share = min(v for v in self.groups[gi][1].values() if v > 0)
            lbs.append(np.full(B.shape[0], self.t_min / share if o.n_layers == 1 else self.t_min))
        if o.ply_percent_bounds and o.n_layers == 4:
            PL, PU = o.ply_percent_bounds
            for sk_groups in self._skin_group_sets():
                tot = np.zeros((B.shape[0], self.nx))
                for gi in sk_groups:
                    tot[:, gi * self.nc:(gi + 1) * self.nc] += B * sum(self.groups[gi][1].values())
                for gi in sk_groups:
                    tk = np.zeros_like(tot)
                    tk[:, gi * self.nc:(gi + 1) * self.nc] = B * max(self.groups[gi][1].values())
                    rows += [tk - PL * tot, PU * tot - tk]
                    lbs += [np.zeros(B.shape[0]), np.zeros(B.shape[0])]
        if o.ply_drop:
            d = CN.ply_drop_rows(o.nt, self.pts.xi, self.pts.eta, 2.0 / self.s)
            for gi in range(len(self.groups)):
                R = np.zeros((d.shape[0], self.nx))
                R[:, gi * self.nc:(gi + 1) * self.nc] = d
                rows += [R, -R]
                lbs += [np.full(d.shape[0], -o.ply_drop)] * 2
        return np.vstack(rows), np.concatenate(lbs)

    def _skin_group_sets(self):
        sets = {}
        for gi, (sk, _) in enumerate(self.groups):
            sets.setdefault(sk, []).append(gi)
        return list(sets.values())

    # ------------------------------------------------------------------ start and bounds
    def initial_x(self) -> np.ndarray:
        """The design's own upper-skin layers projected on the parametrisation (a group
        takes the thickness of the layers it stands for; one layer takes the total), then
        all thicknesses scaled up until every constraint holds (a feasible start)."""
        st = self.design.structure
        nt = self.opts.nt

        def coeffs(t):
            c = np.zeros(nt)
            if t.coefficients is not None:
                m = np.array(t.coefficients[0])
                a, b = min(m.shape[0], nt[0]), min(m.shape[1], nt[1])
                c[:a, :b] = m[:a, :b]
            else:
                c[0, 0] = 0.5 * (t.root + t.tip)
                if nt[1] > 1:
                    c[0, 1] = 0.5 * (t.tip - t.root)
            return c

        by_phi = {ly.phi: coeffs(ly.thickness) for ly in st.upper.layers}
        total = sum(by_phi.values())
        x = np.zeros(self.nx)
        for gi, (sk, share) in enumerate(self.groups):
            if self.opts.n_layers == 1:
                c = total
            else:
                phis = [p for p in share if share[p] > 0]
                c = sum(by_phi.get(p, total / 4) for p in phis) / len(phis)
            x[gi * self.nc:(gi + 1) * self.nc] = np.asarray(c).ravel()
        if self.opts.family == "UDrot":
            x[self.n_t:] = st.upper.theta0
        elif self.opts.family == "VAT":
            for k in range(len(self.angle_skins)):
                x[self.n_t + 2 * k:self.n_t + 2 * k + 2] = (st.upper.theta0, st.upper.theta1)
        A, lb = self.linear_constraints()
        for _ in range(12):
            lin = A @ x - lb
            r = self.evaluate(x, grad=False)
            gmax = float(r["g"].max()) if len(r["g"]) else -1.0
            if gmax <= -0.02 and (not len(lin) or lin.min() >= 0):
                break
            x[:self.n_t] *= 1.0 + max(gmax, 0.0) + 0.1
        return x

    def bounds(self):
        lo = np.full(self.nx, -self.opts.t_max)
        hi = np.full(self.nx, self.opts.t_max)
        for gi in range(len(self.groups)):
            lo[gi * self.nc] = 0.0                       # mean thickness coefficient t00 >= 0
        lo[self.n_t:], hi[self.n_t:] = self.opts.theta_bounds
        return list(zip(lo, hi))

    def describe(self, x) -> dict:
        tc = self.thickness_coeffs(x)
        names = []
        for sk, share in self.groups:
            names.append("+".join(sk) + ":" + "/".join(f"{int(p):+d}" for p in share))
        return {"thickness_coefficients": {n: tc[i].tolist() for i, n in enumerate(names)},
                "angles": self.angles_of(x), "family": self.opts.family, "n_layers": self.opts.n_layers,
                "nt": list(self.opts.nt)}

    def sized_design(self, x) -> dict:
        """The design file with the optimised skins (per-layer Legendre coefficients)."""
        from . import spec
        d = spec.to_dict(self.design)
        tc = self.thickness_coeffs(x).reshape(len(self.groups), -1)
        th = self.angles_of(x)
        skins = d["structure"]["skins"]
        for surf in ("upper", "lower"):
            layers = []
            for l, (s, phi) in enumerate(self.layers):
                if s != surf:
                    continue
                c = (self.mix[l] @ tc).reshape(self.opts.nt)
                layers.append({"phi": phi, "thickness": {"coefficients": [c.tolist()]}})
            skins[surf] = {"theta0": th[surf][0], "theta1": th[surf][1], "layers": layers}
        return d


SLSQP_RESTART = {4, 6, 8}     # incompatible constraints, singular LSQ matrix, positive directional derivative


def optimize(design, options: SizingOptions | None = None, callback=None, x0=None) -> SizingResult:
    """Minimise skin weight with SLSQP.  `callback(record)` is called after every
    iteration with the history record; raising `Cancelled` stops the run (the result
    then says so)."""
    t0 = time.perf_counter()
    prob = SizingProblem(design, options)
    o = prob.opts
    x = prob.initial_x() if x0 is None else np.asarray(x0, float)
    w0 = max(prob.weight(x), 1e-9)
    scale = np.ones(prob.nx)
    if prob.n_ang:
        scale[prob.n_t:] = 30.0                             # angles in units of 30 deg
    A, lb = prob.linear_constraints()
    history = []

    def unpack(z):
        return z * scale

    def f(z):
        return prob.weight(unpack(z)) / w0

    def df(z):
        return prob.weight_gradient() * scale / w0

    def g(z):
        r = prob.evaluate(unpack(z))
        return -r["g"]

    def dg(z):
        r = prob.evaluate(unpack(z))
        return -r["dg"] * scale[None, :]

    def record(z):
        xx = unpack(z)
        r = prob.evaluate(xx, grad=False)
        rec = {"iteration": len(history) + 1, "weight": prob.weight(xx), "x": xx.tolist(),
               "max_constraint": _max_by_type(r), "time_s": time.perf_counter() - t0}
        history.append(rec)
        if callback is not None:
            callback(rec)

    cons = [{"type": "ineq", "fun": g, "jac": dg},
            {"type": "ineq", "fun": lambda z: A @ unpack(z) - lb, "jac": lambda z: A * scale[None, :]}]
    bnds = [(lo / s, hi / s) for (lo, hi), s in zip(prob.bounds(), scale)]
    message, cancelled = "", False
    try:
        z, nit, restarts = x / scale, 0, 0
        while True:
            res = minimize(f, z, jac=df, method="SLSQP", bounds=bnds, constraints=cons, callback=record,
                           options={"maxiter": max(o.maxiter - nit, 1), "ftol": o.ftol})
            nit += int(res.nit)
            # SLSQP's quadratic subproblem can fail far from the optimum (incompatible
            # linearised constraints, a failed line search, a singular LSQ matrix) with a
            # quasi-Newton Hessian gone stale: restart from where it stopped with a fresh one
            if res.success or res.status not in SLSQP_RESTART or restarts >= o.restarts or nit >= o.maxiter:
                break
            restarts += 1
            z = res.x
        xopt, success = unpack(res.x), bool(res.success)
        message = str(res.message) + (f" (after {restarts} restart{'s' if restarts > 1 else ''})" if restarts else "")
    except Cancelled:
        cancelled = True
        xopt = np.array(history[-1]["x"]) if history else x
        message, success, nit = "cancelled by the user", False, len(history)
    r = prob.evaluate(xopt, grad=False)
    lin = A @ xopt - lb
    gmax = max(float(r["g"].max()) if len(r["g"]) else -np.inf, float(-lin.min()) if len(lin) else -np.inf)
    feasible = gmax <= 1e-4
    active = _active(r, lin)
    breakdown = {surf: sum(prob.mix[l] @ (prob.thickness_coeffs(xopt).reshape(len(prob.groups), -1) @ prob.w_unit)
                           for l, (s, _) in enumerate(prob.layers) if s == surf) for surf in ("upper", "lower")}
    return SizingResult(
        x=xopt, variables=prob.describe(xopt), weight=prob.weight(xopt), weight_breakdown=breakdown,
        constraints={"max": _max_by_type(r) | {"linear": float(-lin.min()) if len(lin) else None},
                     "cases": prob.case_names, "flutter": r.get("flutter"), "aero": r.get("aero") or [],
                     "lift": r.get("lift"), "buckling_min_factor": r.get("buckling_min_factor")},
        active=active, converged=success and feasible and not cancelled, feasible=feasible,
        message=("infeasible: the constraints cannot all be met (max g = %.3g); " % gmax if not feasible else "")
        + str(message), iterations=nit, history=history, seconds=time.perf_counter() - t0,
        design=prob.sized_design(xopt))


def _max_by_type(r) -> dict:
    """The true maximum of each constraint type (not its KS aggregate)."""
    if r.get("true_max"):
        return dict(r["true_max"])
    out, k = {}, 0
    for name, n in r["names"]:
        out[name] = float(np.max(r["g"][k:k + n])) if n else None
        k += n
    return out


def _active(r, lin, tol: float = 1e-3) -> list:
    act, k = [], 0
    for name, n in r["names"]:
        if n and np.max(r["g"][k:k + n]) > -tol:
            act.append(name)
        k += n
    if len(lin) and lin.min() < tol * max(1.0, np.abs(lin).max()):
        act.append("gauge/ply")
    return act
