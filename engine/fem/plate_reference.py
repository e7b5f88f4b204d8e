"""Converged CalculiX reference values for single laminated (VAT) panels.

    python -m engine.fem.plate_reference            # full run -> tests/data/plate_fe_reference.json
    python -m engine.fem.plate_reference --quick    # tiny meshes, sanity only, writes to a temp file
    python -m engine.fem.plate_reference --only QI-square-CCCC-Nx,iso-SSSS-Nx --out /tmp/x.json
    python -m engine.fem.plate_reference --analysis buckling  # re-run the buckling cases only;
                                                              # the other records are kept from the file

Every case is a complete design dict (``"kind": "plate"``, design-file form) and is
run at two S8R meshes (coarse, fine).  The reference is the fine mesh; the relative
change between the meshes is recorded, and a case whose change exceeds 0.5 % in any
stored value is re-run on a third, finer mesh (the reference is then the finest
mesh, and a Richardson estimate with the observed order is stored alongside).

Conventions of the FE model (see engine/fem/calculix_plate.py):

* S: w = 0, rotations free ("soft" simple support); C: w = 0 and rotations 0; F free.
* In-plane: edge tractions t = N n on every edge and three point constraints
  (corner 1 u = v = 0, corner 2 v = 0); cantilevers (a C and an F edge, e.g. CFFF)
  have their clamped edges fixed in-plane and unloaded, no point constraints.
* Frequencies are the first ten *bending* modes (probe w^2 share > 0.5): all
  laminates here are symmetric, so bending and membrane modes are uncoupled, and
  the membrane modes of a panel held by point constraints are mesh dependent.
* Buckling factors are the lowest positive ones; CalculiX returns positive factors
  only, so the shear case is run for both signs of Nxy.
* Buckling load scaling: CalculiX 2.20's *BUCKLE uses a fixed ARPACK shift sigma = 1
  and never finds factors below ~1/2 of the applied load, so the applied loads are the
  design loads times a scale from a CLPT estimate (scaled lambda_1 accepted in [3, 3000],
  else re-run; 10..400 in this file); see calculix_plate.  Every factor stored here multiplies the
  design loads.  (Buckling references generated before this fix -- composite panels
  at Nx = -100 lbf/in, true lambda_1 ~ 0.02-0.6 -- were higher modes, e.g. QI SSSS
  0.8485 = mode 3 of 0.2187, 0.4907, 0.8486.)
* Closed-form checks stored with the cases: isotropic k values and frequencies, and the
  specially orthotropic UD [0]8 SSSS plate, N_cr = pi^2/b^2 min_m [D11 (m b/a)^2 +
  2 (D12 + 2 D66) + D22 (a/(m b))^2].
* Lamina model in the expanded C3D20R bricks: E3 = E2, G13 and G23 as given,
  nu13 = nu23 = 0 (the plane-stress Q and transverse shear -- everything plate
  theory uses -- are unchanged; see plate_deck._mat_lines for why).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import copy
import datetime as _dt
import json
import math
import sys
import tempfile
import time
from pathlib import Path

from engine.fem.calculix_plate import BUCKLE_ACCEPT, BUCKLE_TARGET, laminate_abd, solve_plate
from engine.fem.ccx import ccx_version
from engine.fem.plate_deck import ELEMENT_TYPE, G_INCH, _is_isotropic, polygon_centroid, resolve_inplane, tow_path

REPO = Path(__file__).resolve().parents[2]
DEFAULT_OUT = REPO / "tests" / "data" / "plate_fe_reference.json"

MESHES = (24, 48)          # S8R elements per side: coarse, fine
REFINE_MESH = 72           # third mesh for cases not converged to 0.5 %
QUICK_MESHES = (6, 12)
CONVERGED_PCT = 0.5
N_BUCKLING = 5
N_MODES = 10

# ----------------------------------------------------------------------------- inputs
ISO_E, ISO_NU, ISO_T, ISO_A = 10.0e6, 0.3, 0.1, 10.0
ISO_MATERIAL = {"name": "isotropic E=10e6 psi nu=0.3", "E1": ISO_E, "E2": ISO_E, "G12": ISO_E / 2.6,
                "nu12": ISO_NU, "G13": ISO_E / 2.6, "G23": ISO_E / 2.6, "density": 0.1}
# Appendix B, Table 3 (psi, lb/in^3)
T3_MATERIAL = {"name": "Appendix B Table 3", "E1": 22.15e6, "E2": 1.38e6, "G12": 0.86e6, "nu12": 0.321,
               "G13": 0.86e6, "G23": 0.49e6, "density": 0.058}
PLY_T = 0.0053             # in

SQUARE = [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]
QUAD = [[-5.0, -5.0], [6.0, -4.0], [4.0, 5.0], [-5.0, 4.0]]


def _straight(angles):
    return [{"angle": float(a), "thickness": PLY_T} for a in angles]


def _steered(seq):
    return [{"phi": float(p), "T0": float(a), "T1": float(b), "thickness": PLY_T} for p, a, b in seq]


_A1, _B1 = (0.0, -45.0, 45.0), (0.0, 45.0, -45.0)
_A3, _B3 = (90.0, 0.0, 45.0), (90.0, 0.0, -45.0)
LAMINATES = {
    "UD": ("[0]8", _straight([0] * 8)),
    "QI": ("[0/45/-45/90]s", _straight([0, 45, -45, 90, 90, -45, 45, 0])),
    "VAT1": ("[<-45|45>, <45|-45>]2s", _steered([_A1, _B1, _A1, _B1, _B1, _A1, _B1, _A1])),
    "VAT3": ("[90<0|45>, 90<0|-45>]2s", _steered([_A3, _B3, _A3, _B3, _B3, _A3, _B3, _A3])),
}


def _design(name, corners, material, plies, bc, loads, analysis):
    L = {"Nx": 0.0, "Ny": 0.0, "Nxy": 0.0, "pressure": 0.0}
    L.update({k: float(v) for k, v in loads.items()})
    return {"kind": "plate", "name": name, "corners": copy.deepcopy(corners), "material": dict(material),
            "plies": copy.deepcopy(plies), "bc": bc, "inplane": None, "loads": L,
            "analyses": ["buckling" if analysis == "buckle" else "modes"],
            "n_modes": N_MODES, "n_buckling": N_BUCKLING}


def _iso_closed_forms():
    D = ISO_E * ISO_T ** 3 / (12 * (1 - ISO_NU ** 2))
    rho_h = ISO_MATERIAL["density"] / G_INCH * ISO_T
    a = ISO_A
    ncr = lambda k: k * math.pi ** 2 * D / a ** 2                            # noqa: E731
    root = math.sqrt(D / rho_h)
    mn = sorted(m * m + n * n for m in range(1, 6) for n in range(1, 6))[:N_MODES]
    f_ssss = [math.pi / 2 * s / a ** 2 * root for s in mn]
    leissa = [3.492, 8.525, 21.43, 27.33, 31.11]
    f_cfff = [lam / (2 * math.pi * a ** 2) * root for lam in leissa]
    note_ss = ("classical plate theory; the FE S edges are soft (rotations free) so the 3D/FSDT "
               "twisting boundary layer lowers the FE value by about t/a ~ 1 % here")
    return {
        "iso-SSSS-Nx": {"values": [ncr(4.0)], "formula": "N_cr = k pi^2 D / b^2, k = 4 (Nx = -1 lbf/in)",
                        "note": note_ss},
        "iso-CCCC-Nx": {"values": [ncr(10.07)], "formula": "N_cr = k pi^2 D / b^2, k = 10.07 (Levy)",
                        "note": "classical plate theory"},
        "iso-SSSS-Nxy": {"values": [ncr(9.34)], "formula": "N_xy,cr = k pi^2 D / b^2, k = 9.34",
                         "note": note_ss},
        "iso-SSSS-freq": {"values": f_ssss, "formula": "f_mn = (pi/2) (m^2 + n^2)/a^2 sqrt(D/(rho h)) Hz",
                          "note": note_ss.replace("1 %", "0.5 % in frequency")},
        "iso-CFFF-freq": {"values": f_cfff,
                          "formula": "f = lambda/(2 pi a^2) sqrt(D/(rho h)), Leissa lambda = 3.492, 8.525, "
                                     "21.43, 27.33, 31.11 (nu = 0.3)",
                          "note": "Leissa's cantilever values are Ritz upper bounds"},
    }


def _orthotropic_closed_forms():
    """Specially orthotropic UD [0]8 SSSS square under Nx: N_cr = pi^2/b^2 min_m [...]."""
    design = _design("UD", SQUARE, T3_MATERIAL, LAMINATES["UD"][1], "SSSS", {"Nx": -100.0}, "buckle")
    _, D = laminate_abd(design)
    a = b = ISO_A
    terms = sorted(math.pi ** 2 / b ** 2 * (D[0, 0] * (m * b / a) ** 2 + 2 * (D[0, 1] + 2 * D[2, 2])
                                            + D[1, 1] * (a / (m * b)) ** 2) for m in range(1, 8))
    return {"UD-square-SSSS-Nx": {
        "values": [terms[0] / 100.0],
        "formula": "N_cr = pi^2/b^2 min_m [D11 (m b/a)^2 + 2 (D12 + 2 D66) + D22 (a/(m b))^2] (CLPT, "
                   "specially orthotropic, m = 1 here); factor = N_cr / 100 lbf/in",
        "D_lbf_in": {"D11": D[0, 0], "D12": D[0, 1], "D22": D[1, 1], "D66": D[2, 2]},
        "note": "classical plate theory; the FE (shear-deformable, soft S edges) is expected a few "
                "tenths of a percent lower"}}


def build_cases() -> list[dict]:
    """All reference cases: {"id", "analysis": "buckle"|"frequency", "design"}."""
    out = []
    iso_plies = [{"angle": 0.0, "thickness": ISO_T}]
    for cid, bc, loads, an in (("iso-SSSS-Nx", "SSSS", {"Nx": -1.0}, "buckle"),
                               ("iso-CCCC-Nx", "CCCC", {"Nx": -1.0}, "buckle"),
                               ("iso-SSSS-Nxy", "SSSS", {"Nxy": 1.0}, "buckle"),
                               ("iso-SSSS-freq", "SSSS", {}, "frequency"),
                               ("iso-CFFF-freq", "CFFF", {}, "frequency")):
        out.append({"id": cid, "analysis": an,
                    "design": _design(cid, SQUARE, ISO_MATERIAL, iso_plies, bc, loads, an)})
    cid = "UD-square-SSSS-Nx"
    out.append({"id": cid, "analysis": "buckle",
                "design": _design(cid, SQUARE, T3_MATERIAL, LAMINATES["UD"][1], "SSSS", {"Nx": -100.0}, "buckle")})
    for lam in ("QI", "VAT1", "VAT3"):
        plies = LAMINATES[lam][1]
        for bc in ("SSSS", "CCCC", "CFFF"):
            cid = f"{lam}-square-{bc}-Nx"
            out.append({"id": cid, "analysis": "buckle",
                        "design": _design(cid, SQUARE, T3_MATERIAL, plies, bc, {"Nx": -100.0}, "buckle")})
        for bc in ("SSSS", "CCCC", "CFFF"):
            cid = f"{lam}-square-{bc}-freq"
            out.append({"id": cid, "analysis": "frequency",
                        "design": _design(cid, SQUARE, T3_MATERIAL, plies, bc, {}, "frequency")})
    for lam in ("VAT1", "QI"):
        plies = LAMINATES[lam][1]
        for bc in ("SSSS", "CCCC"):
            cid = f"{lam}-quad-{bc}-NxNy"
            out.append({"id": cid, "analysis": "buckle",
                        "design": _design(cid, QUAD, T3_MATERIAL, plies, bc, {"Nx": -100.0, "Ny": -10.0},
                                          "buckle")})
        for bc in ("SSSS", "CFFF"):
            cid = f"{lam}-quad-{bc}-freq"
            out.append({"id": cid, "analysis": "frequency",
                        "design": _design(cid, QUAD, T3_MATERIAL, plies, bc, {}, "frequency")})
    for sign, tag in ((1.0, "+"), (-1.0, "-")):
        cid = f"VAT1-square-SSSS-Nxy{tag}"
        out.append({"id": cid, "analysis": "buckle",
                    "design": _design(cid, SQUARE, T3_MATERIAL, LAMINATES["VAT1"][1], "SSSS",
                                      {"Nxy": 100.0 * sign}, "buckle")})
    return out


# Diagnostics (fine mesh only): how the reference depends on FE modelling choices.
DIAGNOSTICS = [
    ("iso-SSSS-Nx", {"simply_supported": "hard"}, "hard simple support (twist about the edge normal fixed)"),
    ("QI-square-SSSS-Nx", {"simply_supported": "hard"}, "hard simple support"),
    ("VAT1-square-SSSS-Nx", {"simply_supported": "hard"}, "hard simple support"),
    ("iso-CCCC-Nx", {"transverse": "solid"}, "lamina nu13 = nu12, nu23 = E2/(2 G23) - 1 (O(h) clamp artefact)"),
    ("QI-square-CCCC-Nx", {"transverse": "solid"}, "lamina nu13 = nu12, nu23 = E2/(2 G23) - 1"),
    ("UD-square-SSSS-Nx", {"simply_supported": "hard"}, "hard simple support"),
    ("QI-square-SSSS-Nx", {"load_scale": 1.0},
     "UNSCALED design loads (the old, wrong model): CalculiX's fixed shift sigma = 1 misses every factor "
     "below ~1/2, so these are higher modes"),
]


BUCKLING_VERIFICATION = (
    "S8R composite buckling with scaled *BUCKLE loads checked against closed forms: UD [0]8 SSSS specially "
    "orthotropic CLPT (UD-square-SSSS-Nx, -0.18 %), an isotropic plate as an 8-layer COMPOSITE section = the "
    "plain section to 1e-6 and k = 4 within 0.5 % at lambda_1 ~ 0.27, composite and homogeneous orthotropic "
    "sections identical, factors independent of the load scale (scaled lambda_1 from 1.2 to 5000) to < 1e-5, "
    "and the pre-buckling layer stresses equal to CLPT (sum = design N); tests/engine/test_fem_plate.py")


def buckling_verified(rec: dict) -> bool:
    """A buckling record counts as verified when every run used the scaled *BUCKLE
    loads with the scaled lambda_1 inside BUCKLE_ACCEPT (the formulation checked in
    BUCKLING_VERIFICATION) and the record converged."""
    if rec["analysis"] != "buckling":
        return False
    return bool(rec.get("converged")) and all(
        r.get("load_scale") and BUCKLE_ACCEPT[0] <= r.get("lambda1_scaled", 0.0) <= BUCKLE_ACCEPT[1]
        for r in rec["results"])


def formulation(case: dict) -> str:
    """Which element / section / analysis produced a case's numbers."""
    d = case["design"]
    mats = [p.get("material") or d["material"] for p in d["plies"]]
    iso = all(m == mats[0] for m in mats) and _is_isotropic(mats[0])
    sec = ("homogeneous isotropic *SHELL SECTION" if iso else
           "*SHELL SECTION, COMPOSITE (one layer per ply, per-element *ORIENTATION at the element centroid)")
    base = f"{ELEMENT_TYPE} shell (CalculiX expands it into C3D20R bricks), {sec}"
    if case["analysis"] == "buckle":
        return (base + "; *BUCKLE with the design loads x load_scale as *CLOAD, load_scale = lambda_ref / "
                f"{BUCKLE_TARGET:g} (lambda_ref = pi^2 Dbar / (L^2 |N|), calculix_plate.buckling_load_estimate), "
                f"re-run with lambda_1 / {BUCKLE_TARGET:g} if the scaled lambda_1 falls outside "
                f"[{BUCKLE_ACCEPT[0]:g}, {BUCKLE_ACCEPT[1]:g}]; factors multiply the design loads")
    return base + "; *FREQUENCY"


# ----------------------------------------------------------------------------- running
def _n_values(case):
    return N_BUCKLING if case["analysis"] == "buckle" else N_MODES


def _run_one(case, n, threads, **kw):
    vals, info = solve_plate(case["design"], n, n, case["analysis"], n_values=_n_values(case),
                             threads=threads, details=True, **kw)
    extra = {}
    if case["analysis"] == "buckle":
        extra = {"load_scale": info["load_scale"], "lambda1_scaled": round(info["lambda1_scaled"], 4),
                 "passes": len(info["passes"])}
    return {"mesh": [n, n], "n_nodes": info["n_nodes"], "n_elements": info["n_elements"], **extra,
            "n_sections": info["n_sections"], "values": [float(v) for v in vals],
            "out_of_plane": [round(float(v), 6) for v in info["out_of_plane"]],
            "inplane_modes_hz": [float(v) for v in info.get("inplane_hz", [])],
            "time_s": round(float(info["time_s"]), 3), "options": kw}


def _change_pct(coarse, fine):
    m = min(len(coarse), len(fine))
    return [100.0 * (coarse[i] - fine[i]) / fine[i] for i in range(m)]


def _richardson(h, v):
    """Three meshes (element sizes h, values v per mode): extrapolated value and order."""
    out, orders = [], []
    (h1, h2, h3) = h
    for a, b, c in zip(*v):
        d1, d2 = a - b, b - c
        if d1 == 0 or d2 == 0 or d1 * d2 < 0:
            out.append(None)
            orders.append(None)
            continue
        # solve (h1^p - h2^p)/(h2^p - h3^p) = d1/d2 for p by bisection
        f = lambda p: (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - d1 / d2   # noqa: E731
        lo, hi = 0.2, 8.0
        if f(lo) * f(hi) > 0:
            out.append(None)
            orders.append(None)
            continue
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if f(lo) * f(mid) <= 0:
                hi = mid
            else:
                lo = mid
        p = 0.5 * (lo + hi)
        C = d2 / (h2 ** p - h3 ** p)
        out.append(c - C * h3 ** p)
        orders.append(p)
    return out, orders


def _tow_info(design):
    info = []
    _, xc, yc = polygon_centroid(design["corners"])
    for i, p in enumerate(design["plies"]):
        path = tow_path(p, design["corners"])
        if path is not None:
            info.append({"ply": i, "phi": path.phi, "T0": path.T0, "T1": path.T1, "d": path.d,
                         "xc": path.xc, "yc": path.yc})
    return {"xc": xc, "yc": yc, "steered_plies": info}


def run(quick=False, out=None, jobs=2, only=None, diagnostics=True, log=print, analysis=None,
        keep_from=None) -> dict:
    """Run the cases (``only``: ids; ``analysis``: "buckling" | "modes") and write the JSON.

    ``keep_from``: an existing reference file whose records are copied for the cases
    not run here (so one analysis can be regenerated alone)."""
    meshes = QUICK_MESHES if quick else MESHES
    refine = None if quick else REFINE_MESH
    all_cases = build_cases()
    cases = all_cases
    if only:
        keep = set(only)
        cases = [c for c in cases if c["id"] in keep]
    if analysis:
        want = {"buckling": "buckle", "buckle": "buckle", "modes": "frequency", "frequency": "frequency"}[analysis]
        cases = [c for c in cases if c["analysis"] == want]
    closed = dict(_iso_closed_forms(), **_orthotropic_closed_forms())
    threads = 1 if jobs > 1 else 2
    t_start = time.perf_counter()

    tasks = [(ci, n, {}) for n in sorted(meshes, reverse=True) for ci in range(len(cases))]
    results = {ci: {} for ci in range(len(cases))}

    def execute(task_list):
        with cf.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
            futs = {ex.submit(_run_one, cases[ci], n, threads, **kw): (ci, n, tuple(sorted(kw.items())))
                    for ci, n, kw in task_list}
            for fu in cf.as_completed(futs):
                ci, n, kw = futs[fu]
                r = fu.result()
                results[ci][(n, kw)] = r
                log(f"  {cases[ci]['id']:<26s} {n:>3d}x{n:<3d} {dict(kw) or ''} "
                    f"{', '.join(f'{v:.5g}' for v in r['values'][:5])}  ({r['time_s']:.1f} s)")

    log(f"CalculiX reference: {len(cases)} cases, meshes {meshes}, jobs {jobs}")
    execute(tasks)

    # refine where the two meshes differ by more than CONVERGED_PCT
    if refine:
        again = []
        for ci in range(len(cases)):
            ch = _change_pct(results[ci][(meshes[0], ())]["values"], results[ci][(meshes[1], ())]["values"])
            if max(abs(c) for c in ch) > CONVERGED_PCT:
                again.append((ci, refine, {}))
        if again:
            log(f"refining {len(again)} cases to {refine}x{refine}")
            execute(again)

    diag_tasks = []
    if diagnostics and not quick:
        ids = {c["id"]: i for i, c in enumerate(cases)}
        for cid, kw, _ in DIAGNOSTICS:
            if cid in ids:
                diag_tasks.append((ids[cid], meshes[-1], kw))
        if diag_tasks:
            log(f"diagnostics: {len(diag_tasks)} runs")
            execute(diag_tasks)

    version = ccx_version()
    records = []
    for ci, case in enumerate(cases):
        runs = results[ci]
        base = sorted([r for (n, kw), r in runs.items() if not kw], key=lambda r: r["mesh"][0])
        coarse, fine, finest = base[0], base[1], base[-1]
        change = _change_pct(coarse["values"], fine["values"])
        rec = {
            "id": case["id"],
            "analysis": "buckling" if case["analysis"] == "buckle" else "modes",
            "quantity": "buckling factor (multiplies design loads), lowest positive"
                        if case["analysis"] == "buckle" else "natural frequency of bending modes, Hz",
            "design": case["design"],
            "inplane_resolved": resolve_inplane(case["design"]["bc"], case["design"]["inplane"]),
            "tow_paths": _tow_info(case["design"]),
            "results": [{k: v for k, v in r.items() if k != "options"} for r in base],
            "reference": finest["values"],
            "reference_mesh": finest["mesh"],
            "change_pct": [round(c, 4) for c in change],
            "max_abs_change_pct": round(max(abs(c) for c in change), 4),
            "formulation": formulation(case),
        }
        rec["point_constraints"] = ("none (clamped edges fixed in-plane)" if "X" in rec["inplane_resolved"]
                                    else "corner 1: u = v = 0; corner 2: "
                                         + ("v = 0" if abs(case["design"]["corners"][1][0]
                                                            - case["design"]["corners"][0][0])
                                            >= abs(case["design"]["corners"][1][1]
                                                   - case["design"]["corners"][0][1]) else "u = 0"))
        if len(base) >= 3:
            h = [1.0 / r["mesh"][0] for r in base[-3:]]
            ext, p = _richardson(h, [r["values"] for r in base[-3:]])
            rec["change_pct_last"] = [round(c, 4) for c in _change_pct(base[-2]["values"], base[-1]["values"])]
            rec["richardson"] = {"values": ext, "observed_order": p,
                                 "meshes": [r["mesh"][0] for r in base[-3:]]}
        rec["converged"] = max(abs(c) for c in rec.get("change_pct_last", change)) <= CONVERGED_PCT
        if case["analysis"] == "buckle":
            rec["buckling_verified"] = buckling_verified(rec)
        if case["id"] in closed:
            cfv = closed[case["id"]]
            m = min(len(cfv["values"]), len(rec["reference"]))
            rec["closed_form"] = dict(cfv, error_pct=[round(100 * (rec["reference"][i] - cfv["values"][i])
                                                            / cfv["values"][i], 4) for i in range(m)])
        diags = []
        for (n, kw), r in runs.items():
            if kw:
                desc = next(d for cid, k, d in DIAGNOSTICS if cid == case["id"] and tuple(sorted(k.items())) == kw)
                diags.append({"options": dict(kw), "description": desc, "mesh": r["mesh"], "values": r["values"],
                              "vs_reference_pct": [round(c, 4) for c in _change_pct(r["values"],
                                                                                   rec["reference"])]})
        if diags:
            rec["diagnostics"] = diags
        records.append(rec)

    total = time.perf_counter() - t_start
    doc = {
        "description": "CalculiX reference buckling factors and bending frequencies of single quadrilateral "
                       "laminated (straight and tow-steered) panels, for checking the Ritz plate solver "
                       "(targets: buckling 3 %, frequencies 2 %).",
        "generated_by": "python -m engine.fem.plate_reference" + (" --quick" if quick else "")
                        + (f" --analysis {analysis}" if analysis else ""),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "ccx_version": version,
        "element": f"{ELEMENT_TYPE} (8-node quadratic shell, expanded by CalculiX into C3D20R bricks); laminates "
                   "as *SHELL SECTION, COMPOSITE; see each case's formulation",
        "meshes": list(meshes), "refine_mesh": refine, "converged_criterion_pct": CONVERGED_PCT,
        "quick": bool(quick),
        "units": {"length": "in", "force": "lbf", "stress": "psi", "density": "lb/in^3 (weight)",
                  "mass": "lbf s^2/in (weight density / 386.088)", "frequency": "Hz",
                  "loads": "lbf/in"},
        "model": {
            "mesh": "structured nx x ny S8R on the bilinear map of the four corners",
            "fibre_angle": "per element at its area centroid from the tow path theta(x') = phi + T0 + "
                           "(T1 - T0)|x'|/d about the panel area centroid; default d = half the extent of "
                           "the corners projected on x'",
            "lamina_3d": "E3 = E2, G13 and G23 as input, nu13 = nu23 = 0 (plane-stress Q and transverse "
                         "shear unchanged; removes the O(h) thickness-locking artefact at clamped knots)",
            "bc_S": "w = 0, rotations free (soft simple support)",
            "bc_C": "w = 0 and rotations 0 (CalculiX knots)",
            "bc_F": "free",
            "inplane": "T edge: consistent nodal forces of t = N n (1/6, 4/6, 1/6 q L_e); X edge: u = v = 0 "
                       "and no traction. Default TTTT + point constraints; panels with both C and F edges "
                       "have X on the clamped edges and no point constraints",
            "buckling": "*BUCKLE; the *CLOAD loads are the design loads x load_scale (per run in the "
                        "results, with the scaled lambda_1 it gave), chosen so that the scaled lambda_1 is well "
                        "above 1 (3..3000, here 10..400): CalculiX 2.20 uses a fixed ARPACK "
                        "buckling-mode shift sigma = 1 (largest |lambda/(lambda - 1)| first), so factors below "
                        "~1/2 of the applied load are never found and negative ones never appear; factors "
                        "stored multiply the design loads",
            "frequency": "*FREQUENCY; bending modes only (probe w^2 share > 0.5); in-plane modes listed "
                         "separately per mesh (they depend on the point constraints and the mesh)",
        },
        "total_time_s": round(total, 1),
        "buckling_verification": BUCKLING_VERIFICATION,
        "cases": records,
    }
    if keep_from is not None and Path(keep_from).exists():
        old = json.loads(Path(keep_from).read_text())
        old_recs = {r["id"]: r for r in old.get("cases", [])}
        new_recs = {r["id"]: r for r in records}
        merged, kept = [], []
        for c in all_cases:
            if c["id"] in new_recs:
                merged.append(new_recs[c["id"]])
            elif c["id"] in old_recs:
                r = old_recs[c["id"]]
                r.setdefault("formulation", formulation(c))
                merged.append(r)
                kept.append(c["id"])
        doc["cases"] = merged
        doc["runs"] = list(old.get("runs", [{"date": old.get("date"), "generated_by": old.get("generated_by"),
                                             "cases": "all", "total_time_s": old.get("total_time_s")}]))
        doc["runs"].append({"date": doc["date"], "generated_by": doc["generated_by"],
                            "cases": sorted(new_recs), "total_time_s": doc["total_time_s"]})
        doc["kept_from_previous_run"] = kept
        log(f"kept {len(kept)} records from {keep_from}")
    if out is None:
        out = Path(tempfile.gettempdir()) / "plate_fe_reference_quick.json" if quick else DEFAULT_OUT
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1) + "\n")
    log(f"wrote {out} ({total:.0f} s)")
    return doc


def summary_table(doc) -> str:
    rows = [f"{'case':<26s} {'quantity':<10s} {'coarse':>11s} {'fine':>11s} {'change %':>9s}"]
    for rec in doc["cases"]:
        res = rec["results"]
        q = "lambda" if rec["analysis"] == "buckling" else "f Hz"
        for i, v in enumerate(rec["reference"]):
            rows.append(f"{rec['id'] if i == 0 else '':<26s} {q + str(i + 1):<10s} "
                        f"{res[0]['values'][i]:>11.5g} {res[1]['values'][i]:>11.5g} {rec['change_pct'][i]:>9.3f}"
                        + (f"   finest {v:.5g}" if len(res) > 2 else ""))
    return "\n".join(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help=f"meshes {QUICK_MESHES}, sanity only (temp output)")
    ap.add_argument("--out", type=Path, default=None, help=f"output JSON (default {DEFAULT_OUT})")
    ap.add_argument("--jobs", type=int, default=2, help="parallel ccx runs (each single-threaded when > 1)")
    ap.add_argument("--only", default=None, help="comma-separated case ids")
    ap.add_argument("--analysis", choices=("buckling", "modes"), default=None,
                    help="run only these cases; the other records are kept from --keep-from")
    ap.add_argument("--keep-from", type=Path, default=None,
                    help="reference file to copy the records of cases not run from (default with --analysis: "
                         "the output file)")
    ap.add_argument("--no-diagnostics", action="store_true")
    ap.add_argument("--table", action="store_true", help="print the summary table")
    a = ap.parse_args(argv)
    keep_from = a.keep_from
    if keep_from is None and a.analysis and not a.quick:
        keep_from = a.out or DEFAULT_OUT
    doc = run(quick=a.quick, out=a.out, jobs=a.jobs, only=a.only.split(",") if a.only else None,
              diagnostics=not a.no_diagnostics, analysis=a.analysis, keep_from=keep_from)
    if a.table:
        print(summary_table(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
