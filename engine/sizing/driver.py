"""The sizing driver: minimum skin weight with scipy's SLSQP on a `SizingProblem`, with
exact gradients, live history, cancellation, restarts after a failed subproblem, and
the result's feasibility, active constraints and weight breakdown (lb).
"""
from __future__ import annotations

import time

import numpy as np
from scipy.optimize import minimize

from .options import Cancelled, SizingOptions, SizingResult
from .problem import SizingProblem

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
    breakdown = {surf: sum(prob.mix[il] @ (prob.thickness_coeffs(xopt).reshape(len(prob.groups), -1) @ prob.w_unit)
                           for il, (s, _) in enumerate(prob.layers) if s == surf) for surf in ("upper", "lower")}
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
