"""CalculiX model of a single quadrilateral laminated (VAT) panel.

The panel is given as a design dict (the design-file form, ``"kind": "plate"``)::

    {"name": ..., "corners": [[x1, y1], ..., [x4, y4]],          # in, counter-clockwise
     "material": {"E1", "E2", "G12", "nu12", "G13", "G23", "density"},  # psi, lb/in^3
     "plies": [{"angle", "thickness"} | {"phi", "T0", "T1", "thickness", "d"?}, ...],
     "bc": "SSSS", "inplane": None | "TTTT" | ..., "loads": {"Nx", "Ny", "Nxy", ...}}

Mesh: nx * ny S8R shells on the bilinear map of the four corners (xi along edge 1,
eta along edge 4 -> 1 reversed, i.e. the usual isoparametric square).  Each element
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

import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from engine.structures.fiberpath import LinearTowPath

G_INCH = 386.088          # in/s^2: mass density = weight density / G_INCH
ELEMENT_TYPE = "S8R"
# *BUCKLE load scaling (CalculiX's fixed shift sigma = 1, see the module docstring):
BUCKLE_TARGET = 30.0                 # load_scale = estimate / BUCKLE_TARGET (re-run: lambda_1 / it)
BUCKLE_ACCEPT = (3.0, 3000.0)        # accept a run whose scaled lambda_1 is in this range
BUCKLE_MAX_PASSES = 4

_ANALYSIS_ALIASES = {"buckle": "buckle", "buckling": "buckle",
                     "frequency": "frequency", "modes": "frequency", "modal": "frequency"}


# ----------------------------------------------------------------------------- geometry
def polygon_centroid(corners) -> tuple[float, float, float]:
    """Area (in^2) and area centroid (xc, yc) of a simple polygon (counter-clockwise)."""
    p = np.asarray(corners, float)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    area = 0.5 * cr.sum()
    xc = ((x + xn) * cr).sum() / (6.0 * area)
    yc = ((y + yn) * cr).sum() / (6.0 * area)
    return float(area), float(xc), float(yc)


def tow_path(ply: dict, corners) -> LinearTowPath | None:
    """The ply's LinearTowPath about the panel's area centroid (None for a straight ply).

    Default d = half the extent of the corners projected on the x' axis.
    """
    if ply.get("angle") is not None:
        return None
    _, xc, yc = polygon_centroid(corners)
    phi = float(ply.get("phi") or 0.0)
    d = ply.get("d")
    if d is None:
        p = np.asarray(corners, float)
        xp = (p[:, 0] - xc) * np.cos(np.radians(phi)) + (p[:, 1] - yc) * np.sin(np.radians(phi))
        d = 0.5 * (xp.max() - xp.min())
    return LinearTowPath(phi=phi, T0=float(ply["T0"]), T1=float(ply["T1"]), d=float(d), xc=xc, yc=yc)


def ply_angle(ply: dict, corners, x, y):
    """Fibre angle (deg, from +x) of a ply at points (x, y)."""
    path = tow_path(ply, corners)
    if path is None:
        return np.full(np.shape(x), float(ply["angle"]))
    return path.angle(x, y)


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


class PlateMesh:
    """Structured S8R mesh of the bilinear map of a quadrilateral.

    Attributes: ``xy`` (n_nodes, 2) node coordinates; ``elements`` (n_el, 8) 0-based
    node indices in S8R order (4 corners counter-clockwise, then mid-sides 1-2, 2-3,
    3-4, 4-1); ``edges`` list of 4 arrays of node indices running corner k -> k+1;
    ``corner_nodes`` the 4 corner node indices; ``centroids`` (n_el, 2) element area
    centroids.
    """

    def __init__(self, corners, nx: int, ny: int):
        c = np.asarray(corners, float)
        if c.shape != (4, 2):
            raise ValueError(f"corners must be 4 (x, y) pairs, got shape {c.shape}")
        area, _, _ = polygon_centroid(c)
        if area <= 0:
            raise ValueError("corners must be counter-clockwise (positive area)")
        self.corners, self.nx, self.ny = c, int(nx), int(ny)
        gi, gj = 2 * self.nx + 1, 2 * self.ny + 1
        ii, jj = np.meshgrid(np.arange(gi), np.arange(gj), indexing="ij")
        keep = ~((ii % 2 == 1) & (jj % 2 == 1))
        index = -np.ones((gi, gj), int)
        index[keep] = np.arange(keep.sum())
        xi = -1.0 + ii[keep] / self.nx
        eta = -1.0 + jj[keep] / self.ny
        N = 0.25 * np.stack([(1 - xi) * (1 - eta), (1 + xi) * (1 - eta),
                             (1 + xi) * (1 + eta), (1 - xi) * (1 + eta)], axis=1)
        self.xy = N @ c
        el = []
        for ej in range(self.ny):
            for ei in range(self.nx):
                i0, j0 = 2 * ei, 2 * ej
                el.append([index[i0, j0], index[i0 + 2, j0], index[i0 + 2, j0 + 2], index[i0, j0 + 2],
                           index[i0 + 1, j0], index[i0 + 2, j0 + 1], index[i0 + 1, j0 + 2], index[i0, j0 + 1]])
        self.elements = np.asarray(el, int)
        self.edges = [index[:, 0], index[-1, :], index[::-1, -1], index[0, ::-1]]
        self.corner_nodes = [index[0, 0], index[-1, 0], index[-1, -1], index[0, -1]]
        q = self.xy[self.elements[:, :4]]                      # element corner polygons
        x, y = q[..., 0], q[..., 1]
        xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
        cr = x * yn - xn * y
        a = 0.5 * cr.sum(axis=1)
        self.centroids = np.stack([((x + xn) * cr).sum(1) / (6 * a), ((y + yn) * cr).sum(1) / (6 * a)], axis=1)
        self.element_areas = a

    @property
    def n_nodes(self) -> int:
        return len(self.xy)

    @property
    def n_elements(self) -> int:
        return len(self.elements)


def resolve_inplane(bc: str, inplane: str | None) -> str:
    """In-plane condition per edge: T (edge traction) or X (u = v = 0, no traction)."""
    bc = bc.upper()
    if inplane:
        s = inplane.upper()
        if len(s) != 4 or set(s) - set("TX"):
            raise ValueError(f"inplane must be 4 letters of T/X, got {inplane!r}")
        return s
    if "F" in bc and "C" in bc:
        return "".join("X" if b == "C" else "T" for b in bc)
    return "TTTT"


def edge_forces(mesh: PlateMesh, N: np.ndarray, inplane: str) -> np.ndarray:
    """Consistent nodal forces (n_nodes, 2) lbf of the traction t = N n on T edges."""
    F = np.zeros((mesh.n_nodes, 2))
    for k, nodes in enumerate(mesh.edges):
        if inplane[k] != "T":
            continue
        a, b = mesh.corners[k], mesh.corners[(k + 1) % 4]
        s = (b - a) / np.linalg.norm(b - a)
        n = np.array([s[1], -s[0]])                          # outward for counter-clockwise
        t = N @ n                                             # lbf/in
        for m in range(0, len(nodes) - 2, 2):
            n0, n1, n2 = nodes[m], nodes[m + 1], nodes[m + 2]
            L = np.linalg.norm(mesh.xy[n2] - mesh.xy[n0])
            F[n0] += t * L / 6.0
            F[n1] += t * L * 4.0 / 6.0
            F[n2] += t * L / 6.0
    return F


# ----------------------------------------------------------------------------- writer
def _is_isotropic(m: dict, rtol=1e-9) -> bool:
    E, nu = m["E1"], m["nu12"]
    G = E / (2 * (1 + nu))
    return (abs(m["E2"] - E) <= rtol * E and all(abs(m[k] - G) <= rtol * G for k in ("G12", "G13", "G23")))


def _mat_lines(name: str, m: dict, transverse: str = "plate") -> list[str]:
    """*MATERIAL block: engineering constants with E3 = E2, G13, G23 from the inputs.

    ``transverse="plate"`` (default): nu13 = nu23 = 0.  The S8R shell is expanded by
    CalculiX into C3D20R bricks, so the through-thickness Poisson ratios couple the
    thickness strain to the membrane strains; at clamped (knot) nodes the expanded
    nodes form a rigid body that forbids that thickness change and stiffens a strip
    one element wide, which makes clamped results converge only as O(h) (CCCC
    isotropic k: 10.44, 10.19, 10.12 at 8, 16, 32 elements against 10.05).  Zeroing
    nu13, nu23 leaves the plane-stress stiffnesses Q (E1, E2, nu12, G12) and the
    transverse shear moduli (G13, G23) -- all that plate theory uses -- unchanged and
    removes the artefact.  ``transverse="solid"``: nu13 = nu12 and
    nu23 = E2 / (2 G23) - 1 (transversely isotropic lamina).
    """
    rho = float(m["density"]) / G_INCH
    E1, E2, G12, nu12, G13, G23 = (float(m[k]) for k in ("E1", "E2", "G12", "nu12", "G13", "G23"))
    E3 = E2
    if transverse == "plate":
        nu13 = nu23 = 0.0
    elif transverse == "solid":
        nu13, nu23 = nu12, E2 / (2.0 * G23) - 1.0
    else:
        raise ValueError(f"transverse must be 'plate' or 'solid', got {transverse!r}")
    return [f"*MATERIAL, NAME={name}",
            "*ELASTIC, TYPE=ENGINEERING CONSTANTS",
            f"{E1:.10g}, {E2:.10g}, {E3:.10g}, {nu12:.10g}, {nu13:.10g}, {nu23:.10g}, {G12:.10g}, {G13:.10g}",
            f"{G23:.10g}",
            "*DENSITY", f"{rho:.10g}"]


def _fmt_ids(ids, per_line=16) -> list[str]:
    ids = [str(int(i) + 1) for i in ids]
    return [", ".join(ids[i:i + per_line]) for i in range(0, len(ids), per_line)]


def _probe_nodes(mesh: PlateMesh, n=9) -> np.ndarray:
    """A ~ n x n sample of the corner-grid nodes for mode-shape classification."""
    gi = np.unique(np.linspace(0, mesh.nx, min(n, mesh.nx + 1)).round().astype(int))
    gj = np.unique(np.linspace(0, mesh.ny, min(n, mesh.ny + 1)).round().astype(int))
    # corner-grid node (2i, 2j) is corner 1 of element (i, j) or corner 2/3/4 at the borders
    ids = []
    for j in gj:
        for i in gi:
            e = min(j, mesh.ny - 1) * mesh.nx + min(i, mesh.nx - 1)
            local = (0 if i < mesh.nx else 1) if j < mesh.ny else (3 if i < mesh.nx else 2)
            ids.append(mesh.elements[e, local])
    return np.unique(ids)


def write_plate_inp(case: dict, nx: int, ny: int, analysis: str, path, n_eig: int | None = None,
                    force_composite: bool = False, transverse: str = "plate",
                    simply_supported: str = "soft", load_scale: float = 1.0) -> dict:
    """Write the CalculiX input for the panel ``case`` (design dict) to ``path``.

    ``load_scale`` (buckling): the *CLOAD loads are the design loads times this, so
    CalculiX's factors multiply ``load_scale`` x design loads (``solve_plate`` converts
    back; see the module docstring for why the scale matters).

    ``analysis``: "buckle" | "frequency" (aliases "buckling", "modes").  ``n_eig``
    eigenvalues are requested (default 10 frequencies, 6 buckling factors).  ``transverse`` see ``_mat_lines``.  ``simply_supported="soft"`` (the
    design-file S: w = 0, rotations free); ``"hard"`` also fixes the rotation about
    the edge normal (twist) on S edges -- a diagnostic, axis-aligned edges only.
    Returns a summary dict (n_nodes, n_elements, n_sections, inplane,
    point_constraints, ...).
    """
    kind = _ANALYSIS_ALIASES.get(str(analysis).lower())
    if kind is None:
        raise ValueError(f"analysis must be 'buckle' or 'frequency', got {analysis!r}")
    corners = np.asarray(case["corners"], float)
    bc = str(case.get("bc", "SSSS")).upper()
    if len(bc) != 4 or set(bc) - set("SCF"):
        raise ValueError(f"bc must be 4 letters of S/C/F, got {bc!r}")
    inplane = resolve_inplane(bc, case.get("inplane"))
    loads = case.get("loads") or {}
    Nx, Ny, Nxy = (float(loads.get(k) or 0.0) for k in ("Nx", "Ny", "Nxy"))
    if n_eig is None:
        n_eig = 10 if kind == "frequency" else 6
    mesh = PlateMesh(corners, nx, ny)
    plies = list(case["plies"])
    base_mat = case["material"]

    # materials
    mats, mat_names = [], []
    for p in plies:
        m = p.get("material") or base_mat
        for k, mm in enumerate(mats):
            if mm == m:
                mat_names.append(f"MAT{k + 1}")
                break
        else:
            mats.append(m)
            mat_names.append(f"MAT{len(mats)}")
    single_iso = (len(mats) == 1 and _is_isotropic(mats[0]) and not force_composite)

    L = ["*HEADING", f"steerwing plate {case.get('name', '')} {kind} {nx}x{ny} {ELEMENT_TYPE}",
         "** units: in, lbf, s; mass density = weight density / 386.088",
         "*NODE, NSET=NALL"]
    L += [f"{i + 1}, {x:.12g}, {y:.12g}, 0" for i, (x, y) in enumerate(mesh.xy)]
    L += [f"*ELEMENT, TYPE={ELEMENT_TYPE}, ELSET=EALL"]
    L += [f"{e + 1}, " + ", ".join(str(n + 1) for n in conn) for e, conn in enumerate(mesh.elements)]
    for k, m in enumerate(mats):
        L += _mat_lines(f"MAT{k + 1}", m, transverse=transverse)

    n_sections = 0
    n_orient = 0
    if single_iso:
        t = sum(float(p["thickness"]) for p in plies)
        L += ["*SHELL SECTION, ELSET=EALL, MATERIAL=MAT1", f"{t:.12g}"]
        n_sections = 1
    else:
        cx, cy = mesh.centroids[:, 0], mesh.centroids[:, 1]
        ang = np.stack([ply_angle(p, corners, cx, cy) for p in plies], axis=1)   # (n_el, n_ply)
        ang_r = np.round(ang, 9)
        uniq_ang, ang_id = np.unique(ang_r.ravel(), return_inverse=True)
        ang_id = ang_id.reshape(ang_r.shape)
        for k, a in enumerate(uniq_ang):
            c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
            L += [f"*ORIENTATION, NAME=OR{k + 1}, SYSTEM=RECTANGULAR",
                  f"{c:.15g}, {s:.15g}, 0, {-s:.15g}, {c:.15g}, 0"]
        n_orient = len(uniq_ang)
        groups, gid = np.unique(ang_id, axis=0, return_inverse=True)
        gid = np.asarray(gid).ravel()
        for g, row in enumerate(groups):
            els = np.nonzero(gid == g)[0]
            L += [f"*ELSET, ELSET=SEC{g + 1}"] + _fmt_ids(els)
            L += [f"*SHELL SECTION, ELSET=SEC{g + 1}, COMPOSITE"]
            L += [f"{float(p['thickness']):.12g}, , {mat_names[i]}, OR{row[i] + 1}" for i, p in enumerate(plies)]
        n_sections = len(groups)

    # boundary conditions
    bset = {}
    for k in range(4):
        nodes = mesh.edges[k]
        dofs = set()
        if bc[k] == "S":
            dofs |= {3}
            if simply_supported == "hard":
                e = corners[(k + 1) % 4] - corners[k]
                if abs(e[1]) < 1e-12 * abs(e[0]):
                    dofs |= {5}                              # edge along x: rotation about y
                elif abs(e[0]) < 1e-12 * abs(e[1]):
                    dofs |= {4}                              # edge along y: rotation about x
                else:
                    raise ValueError("hard simple support needs axis-aligned edges")
            elif simply_supported != "soft":
                raise ValueError(f"simply_supported must be 'soft' or 'hard', got {simply_supported!r}")
        elif bc[k] == "C":
            dofs |= {3, 4, 5, 6}
        if inplane[k] == "X":
            dofs |= {1, 2}
        for n in nodes:
            bset.setdefault(int(n), set()).update(dofs)
    point = []
    if "X" not in inplane:
        c1, c2 = mesh.corner_nodes[0], mesh.corner_nodes[1]
        e1 = corners[1] - corners[0]
        d2 = 2 if abs(e1[0]) >= abs(e1[1]) else 1
        bset.setdefault(int(c1), set()).update({1, 2})
        bset.setdefault(int(c2), set()).add(d2)
        point = [(1, 1), (1, 2), (2, d2)]
    L += ["*BOUNDARY"]
    for n in sorted(bset):
        for d in sorted(bset[n]):
            L.append(f"{n + 1}, {d}, {d}")

    probes = _probe_nodes(mesh)
    L += ["*NSET, NSET=PROBE"] + _fmt_ids(probes)

    L += ["*STEP"]
    if kind == "buckle":
        L += ["*BUCKLE", f"{int(n_eig)}, 1e-7"]
        if not (np.isfinite(load_scale) and load_scale > 0):
            raise ValueError(f"load_scale must be positive, got {load_scale!r}")
        L[1] += f" load scale {load_scale:.6g}"
        F = float(load_scale) * edge_forces(mesh, np.array([[Nx, Nxy], [Nxy, Ny]]), inplane)
        cl = []
        for n in range(mesh.n_nodes):
            for d in (0, 1):
                if F[n, d] != 0.0 and (d + 1) not in bset.get(n, ()):
                    cl.append(f"{n + 1}, {d + 1}, {F[n, d]:.15g}")
        if not cl:
            raise ValueError("buckling analysis with no in-plane load")
        L += ["*CLOAD"] + cl
    else:
        L += ["*FREQUENCY", f"{int(n_eig)}"]
    L += ["*NODE PRINT, NSET=PROBE", "U", "*END STEP", ""]
    Path(path).write_text("\n".join(L))
    return {"n_nodes": mesh.n_nodes, "n_elements": mesh.n_elements, "n_sections": n_sections,
            "n_orientations": n_orient, "inplane": inplane, "point_constraints": point,
            "analysis": kind, "n_eig": int(n_eig), "element": ELEMENT_TYPE, "nx": nx, "ny": ny,
            "transverse": transverse, "simply_supported": simply_supported,
            "load_scale": float(load_scale) if kind == "buckle" else None}


# ----------------------------------------------------------------------------- runner
def ccx_version(exe: str = "ccx") -> str:
    """The CalculiX version string (e.g. '2.20'), or '' when ccx is not available."""
    if shutil.which(exe) is None:
        return ""
    try:
        out = subprocess.run([exe, "-v"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return ""
    m = re.search(r"Version\s+(\S+)", out)
    return m.group(1) if m else out.strip()


def parse_dat(text: str) -> dict:
    """Eigenvalues from a CalculiX .dat file.

    Returns {"buckling_factors": [...]} and/or {"eigenvalues": [...] (rad^2/s^2),
    "frequencies_hz": [...]}, plus "probe_u": list of (n_probe, 3) arrays, one per mode.
    """
    res: dict = {}
    lines = text.splitlines()
    i = 0
    probe_blocks = []
    while i < len(lines):
        s = lines[i]
        if "B U C K L I N G" in s:
            vals = []
            i += 1
            while i < len(lines):
                t = lines[i].split()
                if len(t) == 2 and t[0].isdigit():
                    vals.append(float(t[1].replace("D", "E")))
                elif vals and not lines[i].strip():
                    break
                i += 1
            res["buckling_factors"] = vals
            continue
        if "E I G E N V A L U E   O U T P U T" in s:
            ev, fr = [], []
            i += 1
            while i < len(lines):
                t = lines[i].split()
                if len(t) >= 4 and t[0].isdigit():
                    ev.append(float(t[1]))
                    fr.append(float(t[3]))
                elif ev and not lines[i].strip():
                    break
                i += 1
            res["eigenvalues"] = ev
            res["frequencies_hz"] = fr
            continue
        if s.strip().startswith("displacements (vx,vy,vz)"):
            blk = []
            i += 1
            while i < len(lines):
                t = lines[i].split()
                if len(t) == 4 and t[0].isdigit():
                    blk.append([float(v) for v in t[1:]])
                elif blk and not lines[i].strip():
                    break
                elif t and not t[0].isdigit() and blk:
                    break
                i += 1
            probe_blocks.append(np.asarray(blk))
            continue
        i += 1
    res["probe_u"] = probe_blocks
    return res


def run_ccx(inp_path, threads: int = 2, timeout: float = 1800.0, exe: str = "ccx") -> dict:
    """Run ``ccx -i job`` in the input's directory; return the parsed eigen results.

    Keys: buckling_factors or eigenvalues + frequencies_hz, out_of_plane (per mode:
    fraction of w^2 in the probe displacements; 1 = pure bending mode), time_s,
    ccx_version, stdout_tail.  Raises RuntimeError when ccx fails.
    """
    inp = Path(inp_path)
    if shutil.which(exe) is None:
        raise RuntimeError("CalculiX (ccx) is not on PATH")
    job = inp.with_suffix("").name
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads))
    t0 = time.perf_counter()
    proc = subprocess.run([exe, "-i", job], cwd=inp.parent, env=env, capture_output=True,
                          text=True, timeout=timeout)
    dt = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    dat = inp.with_suffix(".dat")
    if proc.returncode != 0 or "*ERROR" in out or not dat.exists():
        raise RuntimeError(f"ccx failed (rc {proc.returncode}) for {inp}:\n{out[-3000:]}")
    res = parse_dat(dat.read_text(errors="replace"))
    if not res.get("buckling_factors") and not res.get("frequencies_hz"):
        raise RuntimeError(f"no eigenvalues in {dat}:\n{out[-3000:]}")
    blocks = res.pop("probe_u")
    nb = len(res.get("buckling_factors") or ())
    if nb and len(blocks) == nb + 1:
        blocks = blocks[1:]                                  # *BUCKLE prints the static pre-buckling state first
    oop = []
    for blk in blocks:
        tot = float((blk ** 2).sum()) if blk.size else 0.0
        oop.append(float((blk[:, 2] ** 2).sum() / tot) if tot > 0 else float("nan"))
    res["out_of_plane"] = oop
    res["time_s"] = dt
    res["ccx_version"] = ccx_version(exe)
    res["stdout_tail"] = out[-1500:]
    return res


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
    kind = _ANALYSIS_ALIASES.get(str(analysis).lower())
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
