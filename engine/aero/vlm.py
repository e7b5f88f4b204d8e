"""Vortex-lattice aerodynamics of a half wing (symmetric flight): the lattice object
(:class:`VortexLattice`) - panel geometry, boundary condition, LU-factorised solve,
trim - and the post-processing of circulations into a :class:`VLMResult`.

Model (linear potential flow; DESIGN.md axes: x aft, y outboard with the root at
y = 0, z up; inches, lbf, psi, degrees at the interface):

* **Lattice.**  ``n_span`` spanwise strips x ``n_chord`` chordwise panels on the
  planform of :class:`engine.geometry.planform.Planform`; strip edges, control stations
  and chordwise edges as in :mod:`engine.aero.lattice` (segment breaks always strip
  edges; cosine / sine / uniform spanwise, uniform / cosine chordwise spacing).  Panel
  p = j * n_chord + k (strip j from the root, row k from the leading edge).  Bound
  vortex on the panel's quarter-chord line (inboard to outboard edge), collocation
  point at the panel three-quarter chord at the strip's control station.
* **Horseshoe vortices and symmetry.**  Semi-infinite straight trailing legs along +x;
  Biot-Savart with a core cutoff ``core`` (in; default 1e-9 x semispan); the mirror
  image in y = 0 of every horseshoe in the influence matrix - :mod:`engine.aero.influence`.
* **Surface.**  ``surface="planar"`` (default): vortices and collocation points in
  z = 0, camber and twist enter only through the boundary condition - the
  small-disturbance lifting-surface model of Falkner / Bertin & Cummings, consistent
  with thin-airfoil theory.  ``surface="camber"``: the points lie on the twisted mean
  camber surface (``Planform.section_points(..., "camber", twist=True)``).
* **Boundary condition** (flow tangency at each collocation point i): the local normal of
  the twisted mean camber surface is n_i = (-sin d_i, 0, cos d_i) with surface angle
  d_i = atan(dz_c/dx) - twist (nose-up twist lowers the surface slope).  The induced
  velocity cancels the normal component of the onset flow
  V (cos alpha, 0, sin alpha) plus any extra normalwash:
  ``sum_j A_ij Gamma_j / V = -(cos a n_x,i + sin a n_z,i) - extra_i``; this vector is
  :meth:`VortexLattice.rhs`.  ``extra_normalwash`` is an *additional onset normal
  velocity / V*, positive up through the surface like an angle of attack: for a
  structural deflection w(x, y) pass ``-dw/dx`` at the collocation points (a nose-up
  structural twist theta gives ``+theta``).
* **Compressibility** (0 <= M < 1; M >= 1 raises ValueError): the Prandtl-Glauert /
  Goethert transformation.  The influence matrix is built for the wing stretched in x by
  1/beta, beta = sqrt(1 - M^2), with the *same* normalwash (the perturbation potential is
  the same function, phi(x, y, z) = phi'(x/beta, y, z)); the circulation Gamma is then the
  compressible potential jump and the pressures are Cp = Cp'_stretched / beta.  Kutta-
  Joukowski with the physical span of each bound segment, L = rho V Gamma dy, already
  includes that factor (the stretched panel area is A/beta), so no further correction is
  applied.  The law: **CL(M) of a wing = CL(0) of the wing stretched by 1/beta in x (based
  on the stretched area), divided by beta** - for a high aspect ratio this is the
  1/beta scaling; for a finite AR the stretched wing has the aspect ratio beta AR, which
  is why Helmbold's compressible CL_alpha = 2 pi AR / (2 + sqrt(AR^2 beta^2 + 4)) grows
  less than 1/beta.
* **Forces.**  Kutta-Joukowski on the bound segments: the lift of panel p is
  rho V^2 g_p dy_j = 2 q g_p dy_j with g = Gamma/V (in) - normal to the freestream for any
  sweep; in linear theory this is also the panel's normal force, and the panel pressure
  difference is dCp_p = 2 g_p dy_j / A_p (lower minus upper surface pressure / q).  Force
  points are the bound-segment midpoints (the panel quarter chord at mid strip), which is
  also where the moments are taken.  Panel centres (the mid-chord point at mid strip)
  and areas are given for pressure loads p = dCp q uniformly over the panel.
* **Induced drag** in the Trefftz plane: the trailing vortices (strip-edge jumps of the
  strip circulations, with their mirror images) as 2-D point vortices; the downwash
  w_T at the strips' control stations and D = -(rho/2) int Gamma w_T dy.  Not the near-field
  (KJ with the local induced velocity) drag.
* **Lift curve and trim.**  The right-hand side is linear in sin(alpha) and cos(alpha),
  so CL(alpha) = Cs sin(alpha) + Cc cos(alpha) + Ce exactly; two back-substitutions give
  Cs, Cc (a third Ce for an extra normalwash) and :meth:`VortexLattice.trim` inverts
  this for the required CL (or half-wing lift) without iteration.  Beyond |CL| > 1.2
  or |alpha| > 12 deg (``CL_LINEAR_MAX``, ``ALPHA_LINEAR_MAX_DEG``) the result carries a
  ``warning`` string: the lattice has no stall.
* **Reference values** (overridable): S_ref = full-wing area 2 S_half, c_ref = MAC,
  b_ref = 2 semispan, moment reference x_ref = quarter chord of the MAC.  Coefficients are
  full-wing (= half-wing) values; forces and moments are *half-wing* values.
* **Span loads** at the strip edges ``y_edges`` (root first): shear V(y) (lbf, up
  positive) = sum of the panel forces outboard of y; bending moment M(y) (lbf in) about
  the streamwise line (x direction) through station y, = sum F (y_p - y), positive tip
  up; torque T(y) (lbf in) about the line parallel to y through the point
  (x_ref(y), y), positive nose up, T = -sum F (x_p - x_ref(y)); x_ref(y) is the local
  quarter chord by default, or ``torque_axis`` = a chord fraction or a callable x_ea(y).
  These are the statical resultants at the cut y = const.

API::

    lat = VortexLattice(planform, n_chord=10, n_span=40, spacing_span="cosine",
                        spacing_chord="uniform", mach=0.0)
    res = lat.solve(alpha_deg, q_psi=1.0, extra_normalwash=None)    # VLMResult
    g = lat.solve_rhs(lat.rhs(alpha_deg, extra))                    # Gamma/V per panel
    res = lat.result(g, alpha_deg, q_psi)                           # post-process any g
    tr = lat.trim(CL_required=0.5)  or  lat.trim(lift_lbf=..., q_psi=...)

The influence matrix is LU-factorised once (scipy.linalg.lu_factor) and every solve is
a back-substitution, so alpha sweeps and aeroelastic iterations cost O(n^2) each.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from .influence import influence_matrix
from .lattice import chord_edges, control_stations, span_edges
from .vlm_result import VLMResult

__all__ = ["VortexLattice", "CL_LINEAR_MAX", "ALPHA_LINEAR_MAX_DEG"]

#: Linear-range limits: results beyond them carry a warning (the VLM has no stall).
CL_LINEAR_MAX = 1.2
ALPHA_LINEAR_MAX_DEG = 12.0


# -- the lattice -----------------------------------------------------------------------

class VortexLattice:
    """A horseshoe vortex lattice on a half wing, factorised once (module docstring).

    Parameters: ``planform`` (:class:`~engine.geometry.planform.Planform`), ``n_chord``,
    ``n_span`` (strips; at least one per segment), ``spacing_span`` in ``("cosine",
    "sine", "uniform")``, ``spacing_chord`` in ``("uniform", "cosine")``, ``mach``
    (0 <= M < 1), ``surface`` ``"planar"`` or ``"camber"``, reference values ``S_ref``
    (full wing, in^2), ``c_ref`` (in), ``b_ref`` (in), ``x_ref`` (in, moment reference),
    ``core`` (in; vortex core cutoff, default 1e-9 semispan).
    """

    def __init__(self, planform, n_chord: int = 10, n_span: int = 40, spacing_span: str = "cosine",
                 spacing_chord: str = "uniform", mach: float = 0.0, surface: str = "planar",
                 S_ref: float | None = None, c_ref: float | None = None, b_ref: float | None = None,
                 x_ref: float | None = None, core: float | None = None):
        mach = float(mach)
        if not math.isfinite(mach) or mach < 0:
            raise ValueError(f"mach must be >= 0, got {mach}")
        if mach >= 1.0:
            raise ValueError(f"mach = {mach:g}: the vortex lattice with the Prandtl-Glauert "
                             "transformation is for subsonic flow only (0 <= M < 1); "
                             "M >= 1 needs a supersonic method")
        if int(n_chord) < 1 or int(n_span) < 1:
            raise ValueError(f"n_chord and n_span must be >= 1, got {n_chord}, {n_span}")
        if surface not in ("planar", "camber"):
            raise ValueError(f"surface must be 'planar' or 'camber', got {surface!r}")
        self.planform = planform
        self.mach = mach
        self.beta = math.sqrt(1.0 - mach * mach)
        self.surface = surface
        self.spacing_span, self.spacing_chord = spacing_span, spacing_chord
        semispan = planform.semispan
        self.S_ref = float(S_ref) if S_ref is not None else 2.0 * planform.area
        self.c_ref = float(c_ref) if c_ref is not None else planform.mac
        self.b_ref = float(b_ref) if b_ref is not None else 2.0 * semispan
        self.x_ref = float(x_ref) if x_ref is not None else planform.x_le_mac + 0.25 * planform.mac
        self.core = float(core) if core is not None else 1e-9 * semispan

        ye = span_edges(planform.breaks, n_span, spacing_span)
        se = chord_edges(n_chord, spacing_chord)
        self.y_edges, self.s_edges = ye, se
        self.n_span, self.n_chord = len(ye) - 1, len(se) - 1
        ns, nc = self.n_span, self.n_chord
        self.n_panels = ns * nc
        ym = 0.5 * (ye[:-1] + ye[1:])
        yc = control_stations(ye, planform.semispan, spacing_span)
        dy = np.diff(ye)
        ds = np.diff(se)
        # planform at the strip edges: exact trapezoids (no strip crosses a break)
        xle_e, c_e = planform.x_le(ye), planform.chord(ye)
        s_bound = se[:-1] + 0.25 * ds                  # (nc,)
        s_col = se[:-1] + 0.75 * ds
        s_mid = se[:-1] + 0.5 * ds
        xb_e = xle_e[:, None] + s_bound[None, :] * c_e[:, None]     # (ns+1, nc)
        xc_e = xle_e[:, None] + s_col[None, :] * c_e[:, None]
        xm_e = xle_e[:, None] + s_mid[None, :] * c_e[:, None]
        A = np.zeros((ns, nc, 3))
        B = np.zeros((ns, nc, 3))
        C = np.zeros((ns, nc, 3))
        Y = np.broadcast_to(yc[:, None], (ns, nc))
        Sc = np.broadcast_to(s_col[None, :], (ns, nc))
        if surface == "planar":
            A[..., 0], A[..., 1] = xb_e[:-1], ye[:-1, None]
            B[..., 0], B[..., 1] = xb_e[1:], ye[1:, None]
            fr = ((yc - ye[:-1]) / dy)[:, None]          # x_le and chord are linear in a strip
            C[..., 0], C[..., 1] = (1.0 - fr) * xc_e[:-1] + fr * xc_e[1:], yc[:, None]
        else:
            for P, yy, ss in ((A, ye[:-1], s_bound), (B, ye[1:], s_bound)):
                Yb, Sb = np.broadcast_arrays(yy[:, None], ss[None, :])
                x, z = planform.section_points(Yb, Sb, "camber", twist=True)
                P[..., 0], P[..., 1], P[..., 2] = x, Yb, z
            x, z = planform.section_points(Y, Sc, "camber", twist=True)
            C[..., 0], C[..., 1], C[..., 2] = x, Y, z
        self.A, self.B, self.C = (a.reshape(-1, 3) for a in (A, B, C))
        # surface angle and normal at the collocation points
        slope = np.asarray(planform.camber_slope(Y, Sc), float)
        twist = np.radians(np.asarray(planform.twist(Y), float))
        self.surface_angle = (np.arctan(slope) - twist).reshape(-1)     # rad
        d = self.surface_angle
        self.normal = np.stack([-np.sin(d), np.zeros_like(d), np.cos(d)], axis=1)
        # panels
        self.strip_of_panel = np.repeat(np.arange(ns), nc)
        self.dy_panel = np.repeat(dy, nc)
        self.area = (np.outer(0.5 * (c_e[:-1] + c_e[1:]) * dy, ds)).reshape(-1)
        self.x_center = (0.5 * (xm_e[:-1] + xm_e[1:])).reshape(-1)
        self.y_center = np.repeat(ym, nc)
        self.x_force = 0.5 * (self.A[:, 0] + self.B[:, 0])
        self.y_force = 0.5 * (self.A[:, 1] + self.B[:, 1])
        self.y_strip, self.dy_strip, self.y_control = ym, dy, yc
        self.chord_strip = 0.5 * (c_e[:-1] + c_e[1:])          # mean chord (area / width)
        self.chord_control = np.asarray(planform.chord(yc), float)   # chord at the control station
        self.x_le_strip = 0.5 * (xle_e[:-1] + xle_e[1:])
        self.x_collocation, self.y_collocation = self.C[:, 0], self.C[:, 1]
        self.s_collocation = Sc.reshape(-1)
        # influence matrix with the mirror horseshoes (engine.aero.influence), factorised once
        aic = influence_matrix(self.C, self.A, self.B, self.normal, self.beta, self.core, surface, ns, nc)
        self.aic = aic
        self._lu = lu_factor(aic, check_finite=False)
        # Trefftz-plane kernel: downwash at the strips' control stations per unit shed
        # strength (2-D point vortices at the strip edges, + images)
        yv = ye[1:]                                  # edges 1..n (the root edge sheds nothing)
        self._trefftz = (1.0 / (yc[:, None] - yv[None, :]) - 1.0 / (yc[:, None] + yv[None, :])) / (2.0 * math.pi)
        self._basis = None

    # -- geometry accessors --------------------------------------------------------------
    @property
    def collocation(self) -> np.ndarray:
        """(n_panels, 2) [x, y] (in) of the collocation points, where an aeroelastic loop
        evaluates the structure's slope for ``extra_normalwash``."""
        return self.C[:, :2].copy()

    def panel_corners(self) -> np.ndarray:
        """(n_panels, 4, 2) planform corners [x, y] (in) of each panel, counter-clockwise
        seen from +z: inboard LE, inboard TE, outboard TE, outboard LE (untwisted)."""
        ye, se = self.y_edges, self.s_edges
        xle, c = self.planform.x_le(ye), self.planform.chord(ye)
        x = xle[:, None] + se[None, :] * c[:, None]            # (ns+1, nc+1)
        ns, nc = self.n_span, self.n_chord
        out = np.empty((ns, nc, 4, 2))
        out[..., 0, 0], out[..., 0, 1] = x[:-1, :-1], ye[:-1, None]
        out[..., 1, 0], out[..., 1, 1] = x[:-1, 1:], ye[:-1, None]
        out[..., 2, 0], out[..., 2, 1] = x[1:, 1:], ye[1:, None]
        out[..., 3, 0], out[..., 3, 1] = x[1:, :-1], ye[1:, None]
        return out.reshape(-1, 4, 2)

    # -- solving ------------------------------------------------------------------------
    def rhs(self, alpha_deg: float, extra_normalwash=None) -> np.ndarray:
        """The normalwash the lattice must induce (per V): -(V_onset . n)/V - extra."""
        a = math.radians(float(alpha_deg))
        r = -(math.cos(a) * self.normal[:, 0] + math.sin(a) * self.normal[:, 2])
        if extra_normalwash is not None:
            e = np.asarray(extra_normalwash, float)
            if e.shape != (self.n_panels,):
                raise ValueError(f"extra_normalwash must have shape ({self.n_panels},), got {e.shape}")
            r = r - e
        return r

    def solve_rhs(self, rhs) -> np.ndarray:
        """Gamma/V (in) per panel for normalwash right-hand side(s) (n_panels,) or
        (n_panels, k), by back-substitution with the stored LU factors."""
        r = np.asarray(rhs, float)
        if r.shape[0] != self.n_panels:
            raise ValueError(f"rhs must have {self.n_panels} rows, got shape {r.shape}")
        return lu_solve(self._lu, r, check_finite=False)

    def solve(self, alpha_deg: float, q_psi: float = 1.0, extra_normalwash=None,
              torque_axis=None) -> VLMResult:
        """Solve at ``alpha_deg`` (deg) and post-process at dynamic pressure ``q_psi``
        (forces scale with it).  ``extra_normalwash``: see the module docstring;
        ``torque_axis``: None (local quarter chord), a chord fraction, or callable
        x_ea(y) (in)."""
        g = self.solve_rhs(self.rhs(alpha_deg, extra_normalwash))
        return self.result(g, alpha_deg, q_psi, torque_axis)

    def sweep(self, alphas_deg, q_psi: float = 1.0, extra_normalwash=None, torque_axis=None) -> list[VLMResult]:
        """Solutions at several angles with one multi-column back-substitution."""
        alphas = [float(a) for a in np.atleast_1d(alphas_deg)]
        R = np.column_stack([self.rhs(a, extra_normalwash) for a in alphas])
        G = self.solve_rhs(R)
        return [self.result(G[:, i], a, q_psi, torque_axis) for i, a in enumerate(alphas)]

    # -- coefficients from circulations (cheap, used by trim) -------------------------------
    def _CL(self, g) -> float:
        return float(4.0 * np.dot(g, self.dy_panel) / self.S_ref)

    def strip_circulation(self, g) -> np.ndarray:
        """Sum of Gamma/V over each strip (in)."""
        return np.asarray(g).reshape(self.n_span, self.n_chord).sum(axis=1)

    def _torque_x(self, y, torque_axis):
        if torque_axis is None:
            torque_axis = 0.25
        if callable(torque_axis):
            return np.asarray(torque_axis(y), float) * np.ones_like(y)
        f = float(torque_axis)
        return self.planform.x_le(y) + f * self.planform.chord(y)

    def result(self, g, alpha_deg: float = float("nan"), q_psi: float = 1.0, torque_axis=None,
               extra_warning: str | None = None) -> VLMResult:
        """Post-process circulations ``g`` = Gamma/V (in) into a :class:`VLMResult`."""
        g = np.asarray(g, float)
        if g.shape != (self.n_panels,):
            raise ValueError(f"g must have shape ({self.n_panels},), got {g.shape}")
        q = float(q_psi)
        G = self.strip_circulation(g)
        dcp = 2.0 * g * self.dy_panel / self.area     # KJ: rho V Gamma dy / (q A)
        Fq = dcp * self.area                          # panel force per unit q (in^2)
        F = q * Fq
        S_half = 0.5 * self.S_ref
        CL = float(Fq.sum() / S_half)
        L = q * float(Fq.sum())
        shed = G - np.append(G[1:], 0.0)             # strengths at edges 1..n (+x sense)
        wT = self._trefftz @ shed                     # Trefftz downwash / V at the control stations
        CDi = float(-2.0 * np.dot(G * self.dy_strip, wT) / self.S_ref)
        Myq = float(-np.dot(Fq, self.x_force - self.x_ref))
        Cm = Myq / (S_half * self.c_ref)
        My = q * Myq
        AR = self.b_ref ** 2 / self.S_ref
        e = CL * CL / (math.pi * AR * CDi) if CDi > 0 else float("nan")
        # span loads at the strip edges
        ns, nc = self.n_span, self.n_chord
        Fs = F.reshape(ns, nc)
        ye = self.y_edges
        xt = self._torque_x(ye, torque_axis)
        Fstrip = Fs.sum(axis=1)
        Fy = (Fs * self.y_force.reshape(ns, nc)).sum(axis=1)
        Fx = (Fs * self.x_force.reshape(ns, nc)).sum(axis=1)
        cum = lambda a: np.append(np.cumsum(a[::-1])[::-1], 0.0)   # noqa: E731 - sum over strips >= e
        V_sh, SFy, SFx = cum(Fstrip), cum(Fy), cum(Fx)
        Mb = SFy - V_sh * ye
        T = -(SFx - V_sh * xt)
        cl = 2.0 * G / self.chord_control
        warn = []
        a_ok = math.isfinite(alpha_deg)
        if a_ok and abs(alpha_deg) > ALPHA_LINEAR_MAX_DEG:
            warn.append(f"alpha = {alpha_deg:.2f} deg exceeds the linear range "
                        f"(|alpha| <= {ALPHA_LINEAR_MAX_DEG:g} deg); the lattice has no stall")
        if abs(CL) > CL_LINEAR_MAX:
            warn.append(f"CL = {CL:.3f} exceeds the linear range (|CL| <= {CL_LINEAR_MAX:g}); "
                        "the lattice has no stall")
        if extra_warning:
            warn.insert(0, extra_warning)
        return VLMResult(
            alpha_deg=float(alpha_deg), mach=self.mach, q_psi=q, CL=float(CL), CDi=CDi, Cm=float(Cm),
            e=float(e), lift_lbf=L, drag_induced_lbf=q * S_half * CDi, moment_lbf_in=My,
            S_ref=self.S_ref, c_ref=self.c_ref, b_ref=self.b_ref, x_ref=self.x_ref,
            gamma=g, dcp=dcp, force_lbf=F, x_force=self.x_force, y_force=self.y_force,
            x_center=self.x_center, y_center=self.y_center, area=self.area,
            y_strip=self.y_strip, y_control=self.y_control, chord_strip=self.chord_strip, cl=cl,
            ccl_cref=2.0 * G / self.c_ref,
            lift_per_span=2.0 * q * G, y_edges=ye, shear_lbf=V_sh, bending_lbf_in=Mb, torque_lbf_in=T,
            x_torque_axis=xt, downwash_trefftz=wT, n_chord=nc, n_span=ns, warning="; ".join(warn) or None)

    # -- lift curve and trim -------------------------------------------------------------------
    def _basis_solutions(self):
        """Gamma/V for the unit sin(alpha) and cos(alpha) right-hand sides (cached)."""
        if self._basis is None:
            G = self.solve_rhs(np.column_stack([-self.normal[:, 2], -self.normal[:, 0]]))
            self._basis = (G[:, 0], G[:, 1])
        return self._basis

    def lift_curve(self, extra_normalwash=None) -> dict:
        """CL(alpha) = Cs sin(alpha) + Cc cos(alpha) + Ce exactly (the right-hand side is
        linear in sin and cos): returns Cs, Cc, Ce, ``alpha0_deg`` (zero lift) and
        ``CL_alpha_per_rad``/``_per_deg`` at zero lift."""
        gs, gc = self._basis_solutions()
        Cs, Cc = self._CL(gs), self._CL(gc)
        Ce = 0.0
        if extra_normalwash is not None:
            Ce = self._CL(self.solve_rhs(-np.asarray(extra_normalwash, float)))
        R, phi = math.hypot(Cs, Cc), math.atan2(Cc, Cs)
        if abs(Ce) > R:
            a0 = float("nan")
        else:
            a0 = math.asin(-Ce / R) - phi
        return {"Cs": Cs, "Cc": Cc, "Ce": Ce, "alpha0_deg": math.degrees(a0),
                "CL_alpha_per_rad": R * math.cos(a0 + phi) if math.isfinite(a0) else float("nan"),
                "CL_alpha_per_deg": R * math.cos(a0 + phi) * math.pi / 180 if math.isfinite(a0) else float("nan")}

    def trim(self, CL_required: float | None = None, lift_lbf: float | None = None, q_psi: float = 1.0,
             extra_normalwash=None, torque_axis=None, CL_max: float = CL_LINEAR_MAX,
             alpha_max_deg: float = ALPHA_LINEAR_MAX_DEG) -> VLMResult:
        """Find alpha for a required CL, or a required *half-wing* lift ``lift_lbf`` at
        ``q_psi`` (CL = lift / (q S_ref/2)), and return the solution there.

        Exact in the linear model with two solves (the sin and cos basis solutions; a
        third for ``extra_normalwash``).  ``result.trim`` holds ``CL_required``,
        ``alpha_deg``, ``CL_alpha_per_rad``/``_per_deg`` (local slope at trim),
        ``alpha0_deg``, ``in_linear_range``.  Beyond ``CL_max`` or ``alpha_max_deg`` the
        result is still returned but ``result.warning`` says so and ``in_linear_range``
        is False.  Raises ValueError if no angle gives the CL at all."""
        if (CL_required is None) == (lift_lbf is None):
            raise ValueError("give exactly one of CL_required and lift_lbf")
        if lift_lbf is not None:
            if not q_psi > 0:
                raise ValueError(f"q_psi must be > 0 to trim for a lift, got {q_psi}")
            CL_required = float(lift_lbf) / (float(q_psi) * 0.5 * self.S_ref)
        CLt = float(CL_required)
        lc = self.lift_curve(extra_normalwash)
        R, phi = math.hypot(lc["Cs"], lc["Cc"]), math.atan2(lc["Cc"], lc["Cs"])
        arg = (CLt - lc["Ce"]) / R
        if abs(arg) > 1.0:
            raise ValueError(f"trim: CL = {CLt:.4g} cannot be reached at any angle of attack "
                             f"(the linear model's largest CL is {R + lc['Ce']:.4g})")
        a = math.asin(arg) - phi
        a_deg = math.degrees(a)
        slope = R * math.cos(a + phi)
        warn = []
        if abs(CLt) > CL_max:
            warn.append(f"trim: required CL = {CLt:.3f} exceeds the linear-range limit |CL| <= {CL_max:g}")
        if abs(a_deg) > alpha_max_deg:
            warn.append(f"trim: alpha = {a_deg:.2f} deg exceeds the linear-range limit "
                        f"|alpha| <= {alpha_max_deg:g} deg")
        res = self.solve(a_deg, q_psi, extra_normalwash, torque_axis)
        if warn:      # the trim's own wording replaces the (same) range warnings of solve
            res.warning = "; ".join(warn)
        res.trim = {"CL_required": CLt, "alpha_deg": a_deg, "CL_alpha_per_rad": slope,
                    "CL_alpha_per_deg": slope * math.pi / 180.0, "alpha0_deg": lc["alpha0_deg"],
                    "in_linear_range": not warn, "lift_lbf_required": None if lift_lbf is None else float(lift_lbf)}
        return res

    def __repr__(self) -> str:
        return (f"VortexLattice({self.n_span} x {self.n_chord} panels, M = {self.mach:g}, "
                f"{self.spacing_span}/{self.spacing_chord}, {self.surface})")
