"""In-process timings of the engine after warm-up.  Prints a table and JSON.

Targets (issue #2): a steered square panel at order 10 (500 DOF): pre-buckling plus
buckling < 0.1 s, first ten vibration modes < 0.05 s.  Each number is the median
of `repeat` runs after one warm-up run; "assembly" is building K for the design
(laminate at the quadrature points, stiffness, constraints).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np


def _timeit(fn, repeat):
    fn()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), min(ts)


def bench_plate(repeat: int):
    from engine import design as spec
    from engine.structures.plate import Plate
    mat = {"E1": 22.15e6, "E2": 1.38e6, "G12": 0.86e6, "nu12": 0.321, "G13": 0.86e6,
           "G23": 0.49e6, "density": 0.058}
    rows = []
    for order in (8, 10, 12):
        d = spec.from_dict({"kind": "plate", "name": "VAT1 SSSS", "corners": [[-5, -5], [5, -5], [5, 5], [-5, 5]],
                            "material": mat, "laminate": {"preset": "VAT1"}, "bc": "SSSS",
                            "loads": {"Nx": -100}, "order": order})
        p = Plate(d)
        asm = _timeit(lambda: Plate(d), repeat)
        buck = _timeit(lambda: p.buckling(), repeat)
        modes = _timeit(lambda: p.modes(10), repeat)

        def both():
            q = Plate(d)
            q.buckling()
        total = _timeit(both, repeat)
        rows.append({"case": f"plate VAT1 SSSS order {order}", "dof": p.dof,
                     "assembly_s": asm[0], "prebuckling+buckling_s": buck[0], "modes10_s": modes[0],
                     "assembly+buckling_s": total[0]})
    return rows


def bench_wing(repeat: int):
    """Tow-steered built-up wing (5 spars, 10 ribs, 4 steered layers per skin):
    assembly + static (2 load cases) + 10 modes, and the strain and panel-buckling
    margins of the static cases, in-process, per order (total = all of it)."""
    from engine import design as spec
    from engine.analysis.wing import analyze
    from engine.design.presets import load_design
    rows = []
    base = load_design("henson-tow-steered-wing")
    for order in (4, 6, 8, 10, 11, 12, 14):
        d = dict(base, order=order)
        w = spec.from_dict(d)
        med, _ = _timeit(lambda: analyze(w), repeat if order <= 11 else max(2, repeat // 2))
        r = analyze(w)
        rows.append({"case": f"tow-steered wing order {order}", "dof": r["dof"], "total_s": med,
                     "assembly_s": r["timings_s"]["assembly"], "modes_s": r["timings_s"]["modes"],
                     "static_s": r["timings_s"]["static"], "margins_s": r["timings_s"].get("margins", 0.0)})
    return rows


def bench_aero(repeat: int):
    """Vortex lattice (business jet, 40 x 10 panels) and the full trimmed aeroelastic
    solution of the business jet at order 8 (build Ritz model + lattice + coupled loop)."""
    from bench.vlm_bench import bench_vlm
    from engine import design as spec
    from engine.analysis.wing import analyze
    from engine.design.presets import load_design
    rows = bench_vlm(repeat)
    d = load_design("business-jet")
    d.update(order=8, analyses=["aeroelastic"])
    w = spec.from_dict(d)
    med, _ = _timeit(lambda: analyze(w), repeat)
    r = analyze(w)
    rows.append({"case": "business jet trimmed aeroelastic, order 8", "dof": r["dof"], "total_s": med,
                 "iterations": r["aeroelastic"]["iterations"]})
    return rows


def bench_flutter(repeat: int):
    """Issue 14's speed targets: the doublet-lattice AICs of 10 x 40 boxes at 8 reduced
    frequencies from a cold cache (target <= 3 s), and a p-k sweep of 10 modes x 40 speeds
    once the generalised forces exist (target <= 0.3 s), on the business jet at order 8."""
    from engine import design as spec
    from engine.aero import dlm as D
    from engine.aeroelastic.flutter_pk import pk_sweep
    from engine.aeroelastic.modal_aero import ritz_modal_problem
    from engine.design.presets import load_design
    from engine.structures.from_design import build_model, planform_of
    d = load_design("business-jet")
    d["order"] = 8
    w = spec.from_dict(d)
    model, pf = build_model(w), planform_of(w)
    ks = (0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 2.0)

    def cold():
        D.clear_cache()
        D.DoubletLattice(pf, n_chord=10, n_span=40, mach=0.8).precompute(ks)
    aic = _timeit(cold, max(1, repeat // 2))
    dl = D.DoubletLattice(pf, n_chord=10, n_span=40, mach=0.8)
    prob = ritz_modal_problem(model, dl, ks, n_modes=10)
    rho = 0.0023769 / 20736.0                                # slug/ft^3 -> lbf s^2 / in^4
    V = np.linspace(100.0, 1500.0, 40) * 12.0                # in/s
    sweep = _timeit(lambda: pk_sweep(prob["M"], prob["K"], prob["Q"], prob["b_ref"], rho, V), repeat)
    return [{"case": "DLM AICs 10 x 40 boxes, 8 k, cold", "total_s": aic[0]},
            {"case": "p-k sweep 10 modes x 40 speeds", "total_s": sweep[0]}]


def bench_optimize():
    """Sizings of the business jet at order 8, 2.5 g and -1 g trimmed, each with the
    whole-skin strain treatment (dense verification and active-set refinement) and the
    four starts of the angle variables: the dissertation's case 6c (VAT, 4 layers, 27 + 2
    variables, strain + flutter + ply %) on rigid and on elastic lattice loads, case 6b
    with converged panel buckling on the preset's eight spars and on three, case 2b, case 6b
    with the frequency-separation surrogate and with the p-k flutter speed V_f >= 1.15 V_D in
    its place (the added cost of the flutter-speed constraint), and the 18-case Table 6-3
    matrix on two processes."""
    from engine.design.matrix import load_matrix
    from engine.design.presets import load_design
    from engine.sizing import SizingOptions, optimize
    from engine.sizing.trade import run_matrix
    rows = []
    for label, kw, spars in (("sizing 6c (VAT, 4 layers, strain+flutter+ply%), rigid loads",
                              dict(ply_percent_bounds=(0.1, 0.6)), None),
                             ("sizing 6c, elastic loads", dict(ply_percent_bounds=(0.1, 0.6), aero_loads="elastic"), None),
                             ("sizing 6b + converged panel buckling, 8 spars, rigid loads", dict(buckling=True), None),
                             ("sizing 6b + converged panel buckling, 3 spars, rigid loads", dict(buckling=True), 3),
                             ("sizing 2b (UDrot, 1 layer, strain+flutter), rigid loads",
                              dict(family="UDrot", n_layers=1), None),
                             ("sizing 6b (VAT, 4 layers, strain+flutter surrogate), rigid loads", {}, None),
                             ("sizing 6b with the flutter speed V_f >= 1.15 V_D in place of the surrogate",
                              dict(flutter=False, flutter_speed=True), None)):
        d = load_design("business-jet")
        d["order"] = 8
        if spars:
            d["structure"]["spars"] = dict(d["structure"]["spars"], count=spars)
            d["structure"]["spars"].pop("positions", None)
        o = SizingOptions(**{**dict(family="VAT", n_layers=4, nt=(3, 3), flutter=True, load_factors=(2.5, -1.0),
                                    use_design_loads=False, maxiter=200), **kw})
        t = time.perf_counter()
        r = optimize(d, o)
        row = {"case": label, "total_s": time.perf_counter() - t, "iterations": r.iterations,
               "weight_lb": r.weight, "feasible": r.feasible, "converged": r.converged,
               "refinement_rounds": len(r.refinement), "panel_order": r.panel_order,
               "verified_max_strain_g": r.verification["strain"]["max_g"]}
        fs, fv = r.constraints.get("flutter_speed"), r.constraints.get("flutter_speed_verified")
        if fs:
            row.update(flutter_setup_s=fs["setup_s"], flutter_evaluations=fs["evaluations"],
                       flutter_evaluation_s=fs["seconds"], flutter_verify_s=fv["seconds"] if fv else None,
                       flutter_speed_ft_s=fv["speed_ft_s"] if fv else fs["speed_ft_s"])
        rows.append(row)
    t = time.perf_counter()
    table = run_matrix(load_matrix("henson-table-6-3"), processes=2)
    rows.append({"case": "Table 6-3 matrix, 18 cases, 2 processes", "total_s": time.perf_counter() - t,
                 "all_feasible": all(r.get("feasible") for r in table)})
    return rows


def bench_fe():
    """Ritz against CalculiX on the tow-steered wing: each side's run time and the first
    six frequencies (CalculiX at 6 in elements; its converged 3 in mesh takes longer)."""
    import shutil
    if shutil.which("ccx") is None:
        return [{"case": "fe", "skipped": "ccx not installed"}]
    from engine.design.presets import load_design
    from engine.fem.compare import compare
    d = load_design("henson-tow-steered-wing")
    out = compare(d, 6.0, n_modes=6)
    t = out.get("timings_s", out.get("timings", {}))
    return [{"case": "tow-steered wing: Ritz (order 8) vs CalculiX S8R 6 in", "timings": t,
             "max_abs_diff_pct_first5": max(abs(m["diff_pct"]) for m in out["modes"][:5])}]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--threads", type=int, default=None,
                    help="BLAS threads (default STEERWING_BLAS_THREADS or 1)")
    ap.add_argument("--optimize", action="store_true", help="also time one sizing optimisation (seconds)")
    ap.add_argument("--fe", action="store_true", help="also time Ritz against CalculiX on the tow-steered wing (a minute)")
    ap.add_argument("--json", metavar="FILE", help="also write the results to FILE")
    ap.add_argument("--workers", action="store_true",
                    help="only the scale-out benchmark: the Table 6-3 matrix on one and on two Celery workers "
                         "and the per-task overhead (starts redis-server and the workers; bench/workers_bench.py)")
    ap.add_argument("--broker", metavar="URL", default=None,
                    help="with --workers: use this Redis instead of starting one")
    a = ap.parse_args(argv)
    if a.workers:
        return _workers_main(a)
    from engine.threads import limited
    with limited(a.threads):
        try:
            from threadpoolctl import threadpool_info
            blas = [(i.get("internal_api"), i.get("num_threads")) for i in threadpool_info()]
        except Exception:  # pragma: no cover
            blas = []
        rows = bench_plate(a.repeat)
        wing = bench_wing(a.repeat)
        aero = bench_aero(a.repeat) + bench_flutter(a.repeat)
        opt = bench_optimize() if a.optimize else []
        opt += bench_fe() if a.fe else []
    print(f"{'case':34s} {'DOF':>5s} {'assembly':>9s} {'buckling':>9s} {'10 modes':>9s} {'asm+buck':>9s}  (s, median)")
    for r in rows:
        print(f"{r['case']:34s} {r['dof']:5d} {r['assembly_s']:9.4f} {r['prebuckling+buckling_s']:9.4f} "
              f"{r['modes10_s']:9.4f} {r['assembly+buckling_s']:9.4f}")
    print()
    print(f"{'case':34s} {'DOF':>5s} {'total':>9s} {'assembly':>9s} {'10 modes':>9s} {'static':>9s} {'margins':>9s}  (s)")
    for r in wing:
        print(f"{r['case']:34s} {r['dof']:5d} {r['total_s']:9.4f} {r['assembly_s']:9.4f} "
              f"{r['modes_s']:9.4f} {r['static_s']:9.4f} {r['margins_s']:9.4f}")
    print()
    for r in aero + opt:
        print("  " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()))
    rows = rows + wing + aero + opt
    out = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "numpy": np.__version__,
                       "blas": blas}, "results": rows}
    print(json.dumps(out, indent=1))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


def _workers_main(a) -> int:
    from bench.workers_bench import bench_workers
    rows = bench_workers(a.broker)
    for r in rows:
        print("  " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()))
    out = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "numpy": np.__version__,
                       "load_average_1min": os.getloadavg()[0]}, "results": rows}
    print(json.dumps(out, indent=1))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
