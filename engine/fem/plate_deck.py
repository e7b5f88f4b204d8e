"""The CalculiX input deck of a single quadrilateral laminated (VAT) panel: its S8R
mesh and the ``.inp`` writer (:func:`write_plate_inp`).

Mesh (:class:`PlateMesh`): nx * ny S8R shells on the bilinear map of the four corners
(in, counter-clockwise); each element has its own composite section, one layer per
ply at the fibre angle (deg) of the ply's tow path at the element's area centroid
(:func:`tow_path`, :func:`ply_angle`).  In-plane edge conditions
(:func:`resolve_inplane`) and the consistent nodal forces (lbf) of the edge tractions
N n (lbf/in) (:func:`edge_forces`); materials as engineering constants (psi) with mass
density = weight density (lb/in^3) / :data:`G_INCH` (386.088 in/s^2).

The boundary conditions, analyses and the buckling load scaling are described in
:mod:`engine.fem.calculix_plate`, which runs the deck (:func:`engine.fem.ccx.run_ccx`).

Units: inch, lbf, psi, seconds.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.structures.fiberpath import LinearTowPath

G_INCH = 386.088          # in/s^2: mass density = weight density / G_INCH
ELEMENT_TYPE = "S8R"

ANALYSIS_ALIASES = {"buckle": "buckle", "buckling": "buckle",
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
    back; see :mod:`engine.fem.calculix_plate` for why the scale matters).

    ``analysis``: "buckle" | "frequency" (aliases "buckling", "modes").  ``n_eig``
    eigenvalues are requested (default 10 frequencies, 6 buckling factors).  ``transverse`` see ``_mat_lines``.  ``simply_supported="soft"`` (the
    design-file S: w = 0, rotations free); ``"hard"`` also fixes the rotation about
    the edge normal (twist) on S edges -- a diagnostic, axis-aligned edges only.
    Returns a summary dict (n_nodes, n_elements, n_sections, inplane,
    point_constraints, ...).
    """
    kind = ANALYSIS_ALIASES.get(str(analysis).lower())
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
