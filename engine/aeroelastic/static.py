"""The static aeroelastic solution of a wing at its flight condition, as the analysis
reports it: the exact coupled solve of `engine.aeroelastic.operators` (the same
operators and closed-form trim the sizing uses), checked by the iterative loop of
`engine.aeroelastic.loop`.

q = (K - A)^-1 B a(alpha), alpha from the closed-form trim (or the flight's own alpha);
the elastic lattice solution is then the lattice at that alpha with the deflection's
extra normalwash -w,x.  The loop runs from the rigid loads to its tolerance; its
converged tip deflection must agree with the exact one (``loop_check.difference``,
relative).  The divergence dynamic pressure and speed at the flight Mach number are
reported with every solution (`engine.aeroelastic.divergence`); beyond divergence the
linear solution is still returned, with a warning that the wing cannot reach it.
Units: in, lbf, deg, psi, ft/s.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .divergence import divergence_warning
from .loads import aero_solve
from .loop import CoupledResult, StaticAeroelastic, coupled_results
from .operators import AeroOperators


def solve_static(sa: StaticAeroelastic) -> tuple[CoupledResult, dict]:
    """The coupled wing's result at the exact coupled solution, and the loop check."""
    model, flight = sa.model, sa.flight
    t0 = time.perf_counter()
    ops = AeroOperators(model, sa.planform, flight, lattice=sa.lattice)
    div = ops.divergence(model.Kr)
    sol = ops.solve_cases(model.Kr, [ops.flight_case()], flight.weight_lb, elastic=True, check_divergence=False)
    q = model.constraints.expand(sol["q"][:, 0])
    elastic = aero_solve(sa.lattice, flight, sa.normalwash(q))
    t_exact = time.perf_counter() - t0
    loop = sa.iterate()
    w_exact, w_loop = sa.tip(q)["w_mid"], sa.tip(loop.q)["w_mid"]
    check = {"iterations": len(loop.history), "converged": loop.converged,
             "tip_deflection": w_loop,
             "difference": abs(w_loop - w_exact) / max(abs(w_exact), 1e-300),
             "alpha_deg": float(loop.elastic.trim["alpha_deg"] if loop.elastic.trim else loop.elastic.alpha_deg),
             "seconds": loop.seconds,
             "units": {"tip_deflection": "in", "difference": "relative to the exact tip deflection"}}
    exact = replace(loop, q=q, elastic=elastic, seconds=t_exact)
    check["alpha_exact_deg"] = math.degrees(float(sol["alpha"][0]))
    check["divergence"] = div
    return exact, check


def static_results(sa: StaticAeroelastic) -> tuple[dict, np.ndarray]:
    """The JSON blocks `aero`, `aero_rigid` and `aeroelastic` (with `solution` and
    `loop_check`), and the exact deflection q (full Ritz coordinates)."""
    c, check = solve_static(sa)
    out = coupled_results(c, sa)
    ae = out["aeroelastic"]
    ae["solution"] = "exact coupled operators (K - A) q = B a, closed-form trim"
    ae["divergence"] = check.pop("divergence")
    ae["loop_check"] = check
    warn = divergence_warning(ae["divergence"], sa.flight.q_psi)
    ae["warnings"] = [warn] if warn else []
    # the loop's own record, as before: how the iteration got there
    ae["iterations"], ae["converged"] = check["iterations"], check["converged"]
    return out, c.q
