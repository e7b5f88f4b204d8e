"""Static aero-structural coupling and trim (dissertation section 3.4, Figure 3-4).

The loop: vortex-lattice loads -> panel pressures dCp q, applied to the Ritz wing
through its continuous basis (point forces p A at each panel's load point, the
midpoint of its bound vortex) ->
Ritz deflection w(x, y) -> its streamwise slope at the lattice collocation points moves
the lattice normals (extra normalwash -dw/dx, i.e. structural twist and camber) ->
new loads, until the displacement changes by less than a tolerance.  With trim the
angle of attack is re-found each iteration so that the half wing carries n W / 2.

The loop is linear in the end (linear structure, linear aerodynamics), so its fixed
point also solves one linear system; `solve_direct` computes it and the tests check
that the iteration converges to it whatever the relaxation factor.  The exact coupled
operators of `engine.aeroelastic.operators` are the implementation the analysis and the
sizing use; this loop is kept as the independent check on them.

The flight condition is read by `engine.design.flight`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..design.flight import Flight
from .loads import aero_solve, aero_summary, lattice_for, panel_forces


@dataclass
class CoupledResult:
    rigid: object
    elastic: object
    q: np.ndarray                 # Ritz coefficients of the converged deflection
    q_rigid: np.ndarray           # deflection under the rigid loads (first iteration)
    history: list = field(default_factory=list)
    converged: bool = False
    seconds: float = 0.0


class StaticAeroelastic:
    """The coupled wing: a Ritz model, its planform and a vortex lattice (factorised once)."""

    def __init__(self, model, planform, flight: Flight):
        self.model = model
        self.planform = planform
        self.flight = flight
        self.lattice = lattice_for(planform, flight)
        # basis rows once: w,x at the collocation points and w at the tip LE/TE
        s = planform.semispan
        xle = float(planform.x_le(np.array([s]))[0])
        c = float(planform.chord(np.array([s]))[0])
        self.tip_points = (np.array([xle, xle + c]), np.array([s, s]), c)

    def loads(self, res) -> np.ndarray:
        x, y, f = panel_forces(res)
        return self.model.point_forces(x, y, f)

    def normalwash(self, q: np.ndarray) -> np.ndarray:
        """Extra normalwash of the deflection q at the collocation points: -dw/dx."""
        wx, _ = self.model.slopes_at(q, self.lattice.x_collocation, self.lattice.y_collocation)
        return -wx

    def tip(self, q):
        x, y, c = self.tip_points
        w = self.model.fields_at(q, x, y)["w"]
        return {"w_le": float(w[0]), "w_te": float(w[1]), "w_mid": float(0.5 * (w[0] + w[1])),
                "twist_deg": float(np.degrees(np.arctan2(w[0] - w[1], c)))}

    def iterate(self, relaxation: float | None = None, tol: float | None = None,
                max_iter: int | None = None) -> CoupledResult:
        fl = self.flight
        omega = fl.relaxation if relaxation is None else relaxation
        tol = fl.tol if tol is None else tol
        max_iter = fl.max_iter if max_iter is None else max_iter
        t0 = time.perf_counter()
        rigid = aero_solve(self.lattice, fl)
        q = self.model.solve(self.loads(rigid))
        q_rigid = q.copy()
        hist = [{"iteration": 1, **self.tip(q), "alpha_deg": _alpha(rigid), "CL": float(rigid.CL),
                 "lift": float(rigid.lift_lbf), "change": 1.0}]
        res, converged = rigid, False
        r_prev = None
        w = omega
        for it in range(2, max_iter + 1):
            res = aero_solve(self.lattice, fl, self.normalwash(q))
            q_new = self.model.solve(self.loads(res))
            r = q_new - q
            if self.flight.aitken and r_prev is not None:
                # Aitken's dynamic relaxation (Irons & Tuck 1969; Kuettler & Wall 2008)
                dr = r - r_prev
                den = float(dr @ dr)
                if den > 0:
                    w = float(np.clip(-w * float(r_prev @ dr) / den, 0.05, 2.0))
            r_prev = r
            q_next = q + w * r
            ref = max(abs(self.tip(q_next)["w_mid"]), 1e-30)
            change = abs(self.tip(q_next)["w_mid"] - self.tip(q)["w_mid"]) / ref
            dq = np.linalg.norm(q_next - q) / max(np.linalg.norm(q_next), 1e-300)
            q = q_next
            hist.append({"iteration": it, **self.tip(q), "alpha_deg": _alpha(res), "CL": float(res.CL),
                         "lift": float(res.lift_lbf), "change": float(max(change, dq)), "relaxation": w})
            if max(change, dq) < tol:
                converged = True
                break
        # the loads of the converged shape
        res = aero_solve(self.lattice, fl, self.normalwash(q))
        return CoupledResult(rigid, res, q, q_rigid, hist, converged, time.perf_counter() - t0)

    def solve_direct(self) -> np.ndarray:
        """The fixed point of the loop as one linear solve (fixed alpha only):
        q = K^-1 F(extra(q)), F affine in q."""
        fl = self.flight
        if fl.trimmed:
            raise ValueError("solve_direct is for a fixed angle of attack")
        model, lat = self.model, self.lattice
        F0 = self.loads(lat.solve(fl.alpha_deg, q_psi=fl.q_psi))
        zero = lat.solve(0.0, q_psi=fl.q_psi, extra_normalwash=np.zeros(lat.n_panels))
        # loads per unit extra normalwash: F(extra) - F(0) is linear in extra
        base = self.loads(zero)
        # linear operator q -> K^-1 (F(extra(q)) - base) assembled column by column in reduced space
        C = model.constraints
        n = C.nfree
        Qcols = C.expand(np.eye(n))
        A = np.empty((n, n))
        for j in range(n):
            resj = lat.solve(0.0, q_psi=fl.q_psi, extra_normalwash=self.normalwash(Qcols[:, j]))
            A[:, j] = C.reduce_vector(self.loads(resj) - base)
        from scipy.linalg import solve
        qr = solve(model.Kr - A, C.reduce_vector(F0))
        return C.expand(qr)


def _alpha(res) -> float:
    return float(res.trim["alpha_deg"]) if res.trim else float(res.alpha_deg)


def coupled_results(c: CoupledResult, sa: StaticAeroelastic) -> dict:
    """JSON blocks: `aero` (the elastic, converged solution), `aero_rigid` and `aeroelastic`."""
    rt, el = sa.tip(c.q_rigid), sa.tip(c.q)
    return {
        "aero": aero_summary(c.elastic),
        "aero_rigid": aero_summary(c.rigid),
        "aeroelastic": {
            "iterations": len(c.history), "converged": c.converged, "history": c.history,
            "tip_deflection": el["w_mid"], "tip_twist_deg": el["twist_deg"],
            "tip_rigid_loads": rt, "tip_elastic": el,
            "alpha_deg": {"rigid": _alpha(c.rigid), "elastic": _alpha(c.elastic)},
            "relaxation": sa.flight.relaxation, "tol": sa.flight.tol, "seconds": c.seconds,
            "units": {"tip_deflection": "in (mean of LE and TE at the tip)", "tip_twist_deg": "deg, nose up"},
        },
    }
