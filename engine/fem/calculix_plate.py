"""CalculiX model of a single quadrilateral laminated (VAT) panel.

The panel is given as a design dict (the design-file form, ``"kind": "plate"``)::

    {"name": ..., "corners": [[x1, y1], ..., [x4, y4]],          # in, counter-clockwise
     "material": {"E1", "E2", "G12", "nu12", "G13", "G23", "density"},  # psi, lb/in^3
     "plies": [{"angle", "thickness"} | {"phi", "T0", "T1", "thickness", "d"?}, ...],
     "bc": "SSSS", "inplane": None | "TTTT" | ..., "loads": {"Nx", "Ny", "Nxy", ...}}

Mesh and input deck (:mod:`engine.fem.plate_deck`; run and read back by
:mod:`engine.fem.ccx`): nx * ny S8R shells on the bilinear map of the four corners (xi
along edge 1, eta along edge 4 -> 1 reversed, i.e. the usual isoparametric square).  Each element
has its own composite section: one layer per ply, bottom to top, at the fibre angle
of the ply's tow path evaluated at the element's area centroid
(``engine.structures.fiberpath.LinearTowPath`` about the panel's area centroid; default
characteristic distance d = half the extent of the corners projected on x').

Boundary conditions (design-file sense, edge k = corner k -> corner k+1):

* transverse: S -> w = 0 (DOF 3); C -> w and the rotations 0 (DOF 3..6; CalculiX
  turns rotational constraints on expanded shell nodes into knots); F -> free.
* in-plane: by default every edge carries the traction t = N n of the uniform
  membrane state N = [[Nx, Nxy], [Nxy, Ny]] (lbf/in) as consistent nodal forces of
  the quadratic edge (1/6, 4/6, 1/6 of t L_e), and in-plane rigid-body motion is
  removed by three point constraints: corner 1 u = v = 0, corner 2 v = 0 when edge 1
  runs mostly along x (else u = 0).  Exception: a panel with both a free and a
  clamped edge (a cantilever such as CFFF) has its clamped edges fixed in-plane
  (DOF 1, 2) and they carry no traction; no point constraints then.  An explicit
  ``inplane`` string, one letter per edge (T traction, X fixed), overrides.

Analyses: ``"buckle"`` (alias ``"buckling"``) -> *BUCKLE with the edge loads as *CLOAD
in the step (CalculiX's factors multiply the applied loads); ``"frequency"`` (alias
``"modes"``) -> *FREQUENCY without loads, frequencies in Hz (cycles per second:
mass density = weight density / 386.088 lbf s^2/in^4).

Buckling load scaling (important).  CalculiX 2.20 solves K x = lambda (-K_sigma) x with
ARPACK in buckling mode (mode 4, which = "LM") about a FIXED shift sigma = 1: it returns
the n_eig eigenvalues with the largest |nu| = |lambda / (lambda - 1)| (the old re-shift
loop of arpackbu.c is commented out).  Every factor lambda < 1/2 has |nu| < 1 and ranks
below every factor > 1, so it is never found; factors in (1/2, 1) come out in a
scrambled order; negative factors (0 < nu < 1) never appear.  A panel loaded beyond its
critical load (lambda_1 < 1) therefore gets wrong buckling factors -- e.g. the QI
[0/45/-45/90]s SSSS square at Nx = -100 lbf/in gave 0.8485 (the true lambda_1 is
0.22).  So the *CLOAD loads are the design loads times ``load_scale``, chosen so that
the scaled factors are well above 1 (load_scale = buckling_load_estimate / 30, which
puts the scaled lambda_1 at ~10-400 for plates; re-run if it falls outside [3, 3000];
see ``solve_plate``); all reported factors multiply the design loads.  Accuracy is unaffected for scaled factors between ~1.05 and ~1e4
(isotropic check: the same seven digits throughout).

Units: inch, lbf, psi, seconds.
"""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np

from engine.fem.ccx import run_ccx
from engine.fem.plate_deck import ANALYSIS_ALIASES, ply_angle, polygon_centroid, write_plate_inp

# *BUCKLE load scaling (CalculiX's fixed shift sigma = 1, see the module docstring):
BUCKLE_TARGET = 30.0                 # load_scale = estimate / BUCKLE_TARGET (re-run: lambda_1 / it)
BUCKLE_ACCEPT = (3.0, 3000.0)        # accept a run whose scaled lambda_1 is in this range
BUCKLE_MAX_PASSES = 4


# ----------------------------------------------------------------------------- laminate
def _qbar(m: dict, angle_deg: float) -> np.ndarray:
    """Plane-stress reduced stiffness Q-bar (3 x 3, psi) of a lamina at ``angle_deg``."""
    E1, E2, G12, nu12 = (float(m[k]) for k in ("E1", "E2", "G12", "nu12"))
    nu21 = nu12 * E2 / E1
    den = 1.0 - nu12 * nu21
    Q = np.array([[E1 / den, nu12 * E2 / den, 0.0], [nu12 * E2 / den, E2 / den, 0.0], [0.0, 0.0, G12]])
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    T = np.array([[c * c, s * s, 2 * c * s], [s * s, c * c, -2 * c * s], [-c * s, c * s, c * c - s * s]])
    R = np.diag([1.0, 1.0, 2.0])
    Tinv = np.linalg.inv(T)
    return Tinv @ Q @ R @ T @ np.linalg.inv(R)


def laminate_abd(case: dict, x: float | None = None, y: float | None = None):
    """CLPT A and D matrices (lbf/in, lbf in) of the laminate at (x, y) (default: the
    panel's area centroid); plies bottom to top, fibre angles from the tow paths."""
    corners = np.asarray(case["corners"], float)
    if x is None or y is None:
        _, x, y = polygon_centroid(corners)
    plies = list(case["plies"])
    h = sum(float(p["thickness"]) for p in plies)
    z = -0.5 * h
    A, D = np.zeros((3, 3)), np.zeros((3, 3))
    for p in plies:
        t = float(p["thickness"])
        Q = _qbar(p.get("material") or case["material"], float(ply_angle(p, corners, x, y)))
        A += Q * t
        D += Q * ((z + t) ** 3 - z ** 3) / 3.0
        z += t
    return A, D


def buckling_load_estimate(case: dict) -> float:
    """Order-of-magnitude buckling factor of the design loads, used only to scale the
    *BUCKLE loads: lambda_ref = pi^2 Dbar / (L^2 |N|), Dbar = (D11 + 2 (D12 + 2 D66) +
    D22) / 4 at the centroid (= D when isotropic), L the longest side, |N| the largest
    principal magnitude of [[Nx, Nxy], [Nxy, Ny]].  The true lambda_1 is ~0.25 (long
    cantilever) to ~15 (clamped, shear) times this for square-ish panels."""
    loads = case.get("loads") or {}
    Nx, Ny, Nxy = (float(loads.get(k) or 0.0) for k in ("Nx", "Ny", "Nxy"))
    nmag = float(np.max(np.abs(np.linalg.eigvalsh(np.array([[Nx, Nxy], [Nxy, Ny]])))))
    if nmag <= 0.0:
        raise ValueError("buckling analysis with no in-plane load")
    _, D = laminate_abd(case)
    dbar = 0.25 * (D[0, 0] + 2.0 * (D[0, 1] + 2.0 * D[2, 2]) + D[1, 1])
    c = np.asarray(case["corners"], float)
    L = float(np.max(np.linalg.norm(np.roll(c, -1, axis=0) - c, axis=1)))
    return float(np.pi ** 2 * dbar / (L ** 2 * nmag))


# ----------------------------------------------------------------------------- solve
def solve_plate(case: dict, nx: int, ny: int, analysis: str, n_values: int | None = None,
                threads: int = 2, workdir=None, keep: bool = False, details: bool = False,
                force_composite: bool = False, transverse: str = "plate", bending_only: bool = True,
                simply_supported: str = "soft", load_scale="auto"):
    """Write, run and read one panel analysis.

    Buckling: the lowest positive buckling factors of the design loads, ascending
    (``n_values`` of them, default all that CalculiX returned; CalculiX returns positive
    factors only, so a load whose sign matters is run once per sign).  The loads given
    to CalculiX are the design loads times a scale s (``load_scale="auto"``, default):
    s = ``buckling_load_estimate`` / BUCKLE_TARGET first, and the run is repeated with
    s = lambda_1 / BUCKLE_TARGET until the scaled lowest factor lies in BUCKLE_ACCEPT
    (CalculiX's fixed shift sigma = 1 misses factors below ~1/2 of the applied loads;
    module docstring).  A number fixes s (``load_scale=1.0`` is the unscaled, unsafe
    behaviour, kept as a diagnostic).

    Frequency: the natural frequencies in Hz, ascending; with ``bending_only`` (default)
    only modes whose probe displacement is mostly transverse (w^2 share > 0.5) are
    kept -- the in-plane modes of a panel held by three point constraints are mesh
    dependent (point-support singularity) and are reported in ``info["inplane_hz"]``
    instead.  ``n_values`` defaults to 10 frequencies; more eigenvalues are requested
    until that many bending modes are found.

    With ``details=True`` returns (values, info): the writer summary, raw
    eigenvalues (buckling: factors of the design loads, all CalculiX returned),
    out_of_plane fractions of the kept modes, time_s, ccx_version; buckling also
    ``load_scale`` (of the accepted run), ``lambda1_scaled`` and ``passes``.
    """
    kind = ANALYSIS_ALIASES.get(str(analysis).lower())
    if kind is None:
        raise ValueError(f"analysis must be 'buckle' or 'frequency', got {analysis!r}")
    want = n_values if n_values is not None else (10 if kind == "frequency" else None)
    n_eig = None if kind == "buckle" else want + 4
    if kind == "buckle" and want is not None:
        n_eig = max(want, 6)
    auto = isinstance(load_scale, str)
    if auto and load_scale != "auto":
        raise ValueError(f"load_scale must be 'auto' or a positive number, got {load_scale!r}")
    scale = 1.0
    if kind == "buckle":
        scale = buckling_load_estimate(case) / BUCKLE_TARGET if auto else float(load_scale)
    passes = []
    total_time = 0.0
    for _attempt in range(BUCKLE_MAX_PASSES if kind == "buckle" else 4):
        tmp = Path(tempfile.mkdtemp(prefix="ccxplate_", dir=workdir))
        try:
            inp = tmp / "plate.inp"
            summary = write_plate_inp(case, nx, ny, kind, inp, n_eig=n_eig, force_composite=force_composite,
                                      transverse=transverse, simply_supported=simply_supported,
                                      load_scale=scale)
            res = run_ccx(inp, threads=threads)
        finally:
            if not keep:
                shutil.rmtree(tmp, ignore_errors=True)
        total_time += res["time_s"]
        oop_all = res["out_of_plane"]
        if kind == "buckle":
            raw_s = [float(v) for v in res["buckling_factors"]]
            order = [i for i in np.argsort(raw_s) if raw_s[i] > 0]
            if not order:
                raise RuntimeError(f"no positive buckling factor (load scale {scale:.6g})")
            lam1_s = raw_s[order[0]]
            passes.append({"load_scale": scale, "lambda1_scaled": lam1_s, "time_s": res["time_s"]})
            raw = [v * scale for v in raw_s]
            vals = [raw[i] for i in order]
            oop = [oop_all[i] for i in order] if len(oop_all) == len(raw) else []
            inplane_hz = []
            if not auto or BUCKLE_ACCEPT[0] <= lam1_s <= BUCKLE_ACCEPT[1]:
                break
            scale = lam1_s * scale / BUCKLE_TARGET
            continue
        raw = res["eigenvalues"]
        fr = [float(v) for v in res["frequencies_hz"]]
        if len(oop_all) != len(fr):
            raise RuntimeError("mode-shape output missing for the frequency run")
        bend = [i for i in range(len(fr)) if not bending_only or oop_all[i] > 0.5]
        inplane_hz = [fr[i] for i in range(len(fr)) if i not in bend]
        vals = [fr[i] for i in bend]
        oop = [oop_all[i] for i in bend]
        if len(vals) >= want or len(fr) < n_eig:
            break
        n_eig = n_eig + (want - len(vals)) + 6
    else:
        if kind == "buckle" and auto:
            raise RuntimeError(f"buckling load scale did not settle: {passes}")
    if want is not None:
        vals, oop = vals[:want], oop[:want]
    if not details:
        return vals
    info = dict(summary, raw=raw, out_of_plane=oop, inplane_hz=inplane_hz, time_s=total_time,
                ccx_version=res["ccx_version"], workdir=str(tmp) if keep else None)
    if kind == "buckle":
        info.update(load_scale=passes[-1]["load_scale"], lambda1_scaled=passes[-1]["lambda1_scaled"],
                    passes=passes)
    return vals, info
