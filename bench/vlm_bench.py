"""Vortex-lattice timings (not tests): ``bench_vlm(repeat) -> list[dict]``.

Case: the business-jet half wing (Henson 2017, Table 6-1: semispan 240 in, chords
72/27 in, 30 deg LE sweep, NACA 2208 -> 1206) at M = 0.8 with 40 spanwise x 10
chordwise panels (400 unknowns), in process, after one warm-up run; each number is the
median of ``repeat`` runs (the minimum and the median process CPU time of build+solve
are also reported).

* ``build+solve_s``  - build the lattice (geometry, influence matrix with the mirror
  images, LU factorisation) and solve one angle of attack with full post-processing;
  target < 0.05 s;
* ``solve_s``        - one more angle on an existing lattice (back-substitution +
  post-processing);
* ``sweep5_s``       - five angles reusing the factorisation (one multi-column
  back-substitution + five post-processings);
* ``build+sweep5_s`` - build plus the five-angle sweep;
* ``trim_s``         - trim to CL = 0.5 on an existing lattice.

BLAS threads are whatever the caller set (``python -m bench`` limits them with
``engine.threads.limited``); run ``python -m bench.vlm_bench`` for a stand-alone table.
"""
from __future__ import annotations

import statistics
import time


def _timeit(fn, repeat):
    """(median wall, min wall, median CPU) seconds of ``repeat`` calls after a warm-up.
    The process CPU time is the better number on a shared, loaded machine (the lattice
    is single-threaded with BLAS limited to one thread)."""
    fn()
    ts, cs = [], []
    for _ in range(max(1, int(repeat))):
        c = time.process_time()
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
        cs.append(time.process_time() - c)
    return statistics.median(ts), min(ts), statistics.median(cs)


def bench_vlm(repeat: int = 7) -> list[dict]:
    """Timings of the vortex lattice (see the module docstring); one row per mesh."""
    from engine.aero.vlm import VortexLattice
    from engine.geometry.reference_planforms import business_jet

    pf = business_jet()
    alphas = [-2.0, 0.0, 2.0, 4.0, 6.0]
    rows = []
    for n_span, n_chord in ((40, 10), (80, 12)):
        def build_solve():
            return VortexLattice(pf, n_chord, n_span, mach=0.8).solve(2.0, q_psi=1.0)

        def build_sweep():
            return VortexLattice(pf, n_chord, n_span, mach=0.8).sweep(alphas)

        lat = VortexLattice(pf, n_chord, n_span, mach=0.8)
        bs = _timeit(build_solve, repeat)
        so = _timeit(lambda: lat.solve(3.0), repeat)
        sw = _timeit(lambda: lat.sweep(alphas), repeat)
        bsw = _timeit(build_sweep, repeat)
        tr = _timeit(lambda: lat.trim(CL_required=0.5), repeat)
        rows.append({"case": f"vlm bizjet M0.8 {n_span}x{n_chord}", "panels": lat.n_panels,
                     "build+solve_s": bs[0], "build+solve_min_s": bs[1], "build+solve_cpu_s": bs[2],
                     "solve_s": so[0],
                     "sweep5_s": sw[0], "build+sweep5_s": bsw[0], "trim_s": tr[0],
                     "target_build+solve_s": 0.05 if lat.n_panels == 400 else None})
    return rows


def main(argv=None) -> int:
    import argparse
    import json

    ap = argparse.ArgumentParser(prog="python -m bench.vlm_bench", description=__doc__)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--threads", type=int, default=None, help="BLAS threads (default STEERWING_BLAS_THREADS or 1)")
    a = ap.parse_args(argv)
    from engine.threads import limited
    with limited(a.threads):
        rows = bench_vlm(a.repeat)
    print(f"{'case':28s} {'panels':>6s} {'build+solve':>11s} {'(cpu)':>8s} {'solve':>8s} {'sweep5':>8s} "
          f"{'build+sweep5':>12s} {'trim':>8s}  (s, median)")
    for r in rows:
        print(f"{r['case']:28s} {r['panels']:6d} {r['build+solve_s']:11.4f} {r['build+solve_cpu_s']:8.4f} "
              f"{r['solve_s']:8.4f} {r['sweep5_s']:8.4f} {r['build+sweep5_s']:12.4f} {r['trim_s']:8.4f}")
    print(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
