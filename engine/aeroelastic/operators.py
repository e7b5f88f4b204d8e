"""Linear aero-structural operators of a Ritz wing for sizing: rigid and elastic
vortex-lattice loads, trimmed or at a fixed angle of attack, and their exact design
sensitivities.

The lattice is linear in its right-hand side, and the right-hand side is linear in
(sin alpha, cos alpha) and in the wing's slopes (`engine.aeroelastic.loads`): with
g = Gamma/V = AIC^-1 (N a + S q), a = (sin alpha, cos alpha), N = (-n_z, -n_x) the
onset terms, S the streamwise slope w,x of the Ritz basis at the collocation points
(extra normalwash -w,x enters the right-hand side with a minus sign) and the panel
force f = 2 q_inf dy g (Kutta-Joukowski on the bound segment), the generalised loads
and the half-wing lift are

    F(q, a) = B a + A q,   B = q_inf P diag(2 dy) AIC^-1 N,   A = q_inf P diag(2 dy) AIC^-1 S
    L(q, a) = l_a . a + l_q . q

with P the Ritz point-force operator at the bound-vortex midpoints.  All of these
depend only on the planform, the lattice, the flight condition and the Ritz basis,
never on the skins, so they are built once per sizing problem.

Elastic equilibrium K q = F(q, a) gives q = Z a with Z = (K - A)^-1 B (two solves of
one LU of the non-symmetric K - A), and L(a) = Ls sin(alpha) + Lc cos(alpha) with
(Ls, Lc) = l_a + l_q Z.  Trim at a required lift L* is then exact in closed form,
alpha = asin(L*/R) - phi, R = hypot(Ls, Lc), phi = atan2(Lc, Ls) — the fixed point of
the iterative loop of `engine.aeroelastic.loop.StaticAeroelastic`, without iterating.
Rigid loads are the same with A = 0 (q does not feed back).

Sensitivities with respect to a design variable x_j that changes only K (skin
thickness or fibre angle): dZ = -(K - A)^-1 (dK_j Z); dLs, dLc = l_q dZ; trimmed:
d alpha = -(dLs sin + dLc cos) / (Ls cos - Lc sin), dq = dZ a + Z a'(alpha) d alpha;
fixed alpha: dq = dZ a, dL = dLs sin + dLc cos.  Units: lbf, in, psi, rad.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ..design.flight import Flight
from .divergence import DivergenceError, beyond_divergence, divergence
from .loads import lattice_for


@dataclass(frozen=True)
class AeroCase:
    """One aerodynamic load case: trimmed to a load factor (half-wing lift n W / 2) or
    at a fixed angle of attack (deg)."""
    name: str
    load_factor: float | None = None
    alpha_deg: float | None = None

    @property
    def trimmed(self) -> bool:
        return self.alpha_deg is None


class AeroOperators:
    """B, A, l_a, l_q of the module docstring in the reduced coordinates of `model`."""

    def __init__(self, model, planform, flight: Flight, lattice=None):
        self.flight = flight
        self.lattice = lat = lattice if lattice is not None else lattice_for(planform, flight)
        C = model.constraints
        T = C.T                                                        # full = T reduced
        S = model.slope_operator(lat.x_collocation, lat.y_collocation) @ T     # (npan, nfree)
        P = T.T @ model.point_force_operator(lat.x_force, lat.y_force)         # (nfree, npan)
        onset = np.column_stack([-lat.normal[:, 2], -lat.normal[:, 0]])        # sin, cos columns
        G_on = lat.solve_rhs(onset)                                            # (npan, 2)
        G_q = lat.solve_rhs(S)                                                 # (npan, nfree)
        f = 2.0 * flight.q_psi * lat.dy_panel                                  # lbf per unit g
        self.B = P @ (f[:, None] * G_on)
        self.A = P @ (f[:, None] * G_q)
        self.l_a = f @ G_on
        self.l_q = f @ G_q
        self.nfree = C.nfree

    # -------------------------------------------------------------------------- solves
    def flight_case(self) -> AeroCase:
        """The flight condition's own case: trimmed to its load factor or at its alpha."""
        fl = self.flight
        if fl.trimmed:
            return AeroCase("flight", load_factor=fl.load_factor)
        return AeroCase("flight", alpha_deg=fl.alpha_deg)

    def coupled(self, K: np.ndarray, elastic: bool = True, check_divergence: bool = True):
        """LU of K - A (elastic) or K (rigid) and Z with q = Z a.  DivergenceError when the
        elastic wing is at or beyond static divergence (det(K - A) <= 0): its linear
        static solution is then not a state the wing can reach."""
        Kc = K - self.A if elastic else K
        lu = lu_factor(Kc, check_finite=False)
        if elastic and check_divergence and beyond_divergence(lu):
            raise DivergenceError(self._divergence_message(K))
        return lu, lu_solve(lu, self.B, check_finite=False)

    def divergence(self, K: np.ndarray) -> dict:
        """The divergence dynamic pressure and speed of stiffness K at the flight Mach
        number (`engine.aeroelastic.divergence.divergence`)."""
        return divergence(K, self.A, self.flight.q_psi, self.flight.density_slug_ft3)

    def _divergence_message(self, K) -> str:
        div = self.divergence(K)
        at = (f"q_div = {div['q_psi']:.4g} psi, V_div = {div['speed_ft_s']:.4g} ft/s"
              if div["q_psi"] is not None else "no real divergence root found")
        return (f"the elastic wing is beyond static divergence at the flight's q = {self.flight.q_psi:.4g} psi "
                f"({at}); stiffen the wing or lower q")

    def lift_coefficients(self, Z, elastic: bool = True) -> np.ndarray:
        """(Ls, Lc): half-wing lift (lbf) per sin(alpha) and per cos(alpha)."""
        return self.l_a + (self.l_q @ Z if elastic else 0.0)

    @staticmethod
    def trim_alpha(Lsc, lift_required: float) -> float:
        """alpha (rad) with Ls sin(alpha) + Lc cos(alpha) = lift_required, the branch of
        positive lift-curve slope; ValueError if the linear model cannot reach it."""
        Ls, Lc = float(Lsc[0]), float(Lsc[1])
        R, phi = math.hypot(Ls, Lc), math.atan2(Lc, Ls)
        if not R > 0 or abs(lift_required) > R:
            raise ValueError(f"trim: a half-wing lift of {lift_required:.4g} lbf cannot be reached "
                             f"at any angle of attack (the linear model's largest is {R:.4g} lbf)")
        return math.asin(lift_required / R) - phi

    def solve_cases(self, K, cases: list[AeroCase], weight_lb: float | None, elastic: bool = True,
                    check_divergence: bool = True) -> dict:
        """Displacements (nfree, ncase), alpha (rad), half-wing lift (lbf) and the
        factors for the sensitivities.  Rigid loads do not need the structure: with
        K = None only alpha, lift and a = (sin, cos) are returned (q is None)."""
        if not elastic and K is None:
            lu, Z, Lsc = None, None, self.l_a
        else:
            lu, Z = self.coupled(K, elastic, check_divergence)
            Lsc = self.lift_coefficients(Z, elastic)
        alphas, lifts = [], []
        for c in cases:
            if c.trimmed:
                if not weight_lb:
                    raise ValueError("trimmed aerodynamic cases need the flight weight (flight.trim.weight_lb)")
                Lreq = 0.5 * c.load_factor * weight_lb
                a = self.trim_alpha(Lsc, Lreq)
            else:
                a = math.radians(c.alpha_deg)
            alphas.append(a)
            lifts.append(float(Lsc @ [math.sin(a), math.cos(a)]))
        al = np.array(alphas)
        Aa = np.vstack([np.sin(al), np.cos(al)])                             # (2, ncase)
        q = Z @ Aa if elastic else (None if lu is None else lu_solve(lu, self.B @ Aa, check_finite=False))
        return {"lu": lu, "Z": Z, "Lsc": Lsc, "alpha": al, "lift": np.array(lifts), "q": q, "a": Aa,
                "elastic": elastic}

    def sensitivities(self, sol: dict, cases: list[AeroCase], dKZ: np.ndarray):
        """dq (nfree, nx, ncase) and dlift (nx, ncase) of an elastic solution from
        dKZ = dK_j Z, (nfree, nx, 2).  (Rigid loads do not depend on the design: their
        cases are fixed load vectors.)"""
        if not sol["elastic"]:
            raise ValueError("sensitivities are for elastic solutions; rigid loads are fixed")
        lu = sol["lu"]
        nf, nx = dKZ.shape[0], dKZ.shape[1]
        dZ = -lu_solve(lu, dKZ.reshape(nf, -1), check_finite=False).reshape(nf, nx, 2)
        dLsc = np.einsum("f,fxk->xk", self.l_q, dZ)                        # (nx, 2)
        Ls, Lc = sol["Lsc"]
        Z = sol["Z"]
        dq = np.zeros((nf, nx, len(cases)))
        dL = np.zeros((nx, len(cases)))
        for i, c in enumerate(cases):
            s, co = sol["a"][:, i]
            dq[:, :, i] = np.einsum("fxk,k->fx", dZ, [s, co])
            dLa = dLsc @ [s, co]                                              # at fixed alpha
            if c.trimmed:
                dalpha = -dLa / (Ls * co - Lc * s)
                dq[:, :, i] += np.outer(Z @ [co, -s], dalpha)
            else:
                dL[:, i] = dLa
        return dq, dL
