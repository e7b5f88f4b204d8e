"""A quadrilateral laminated panel with straight or tow-steered plies (Appendix B).

First-order shear deformation, Legendre Ritz basis, bilinear map, null-space
boundary conditions.  Analyses:

* static: transverse pressure, point forces and uniform in-plane edge tractions;
* free vibration: K phi = omega^2 M phi, frequencies in Hz;
* linear buckling: the in-plane pre-buckling Ritz problem under the applied edge
  tractions is solved first (a steered panel's membrane field N(x, y) is not
  uniform), then (K + lambda G[N]) phi = 0.  lambda multiplies the applied loads.

Units: in, lbf, psi; stacks bottom to top, z up, the reference plane at mid-thickness.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design import plate as S
from .fiberpath import LinearTowPath
from .laminate import Laminate, LayerDef, constant_angle
from .ritz import solvers
from .ritz.assembly import PX, PY, STRAIN_NAMES, RitzSpace, W
from .ritz.boundary import plate_constraints

GRID_N = 21  # points per side of the result grid (mode shapes, deflection maps)


def tow_path_for(ply: S.Ply, corners) -> LinearTowPath:
    """The panel's tow path of a steered ply: origin at the area centroid, d default
    half the extent of the corners along x'."""
    from .ritz.mapping import BilinearMap
    m = BilinearMap(corners)
    xc, yc = m.centroid()
    phi = ply.phi or 0.0
    d = ply.d
    if d is None:
        p = np.radians(phi)
        xp = (m.corners[:, 0] - xc) * np.cos(p) + (m.corners[:, 1] - yc) * np.sin(p)
        d = 0.5 * (xp.max() - xp.min())
    return LinearTowPath(phi=phi, T0=ply.T0, T1=ply.T1, d=d, xc=xc, yc=yc)


def plate_laminate(design: S.PlateDesign) -> Laminate:
    """The panel's laminate: each ply's angle field from its straight angle or tow path."""
    layers = []
    for ply in design.plies:
        mat = ply.material or design.material
        if ply.steered:
            ang = tow_path_for(ply, design.corners).angle
        else:
            ang = constant_angle(ply.angle)
        layers.append(LayerDef(ply.thickness, mat, ang))
    return Laminate(layers)


@dataclass
class BucklingResult:
    factors: np.ndarray
    negative_factors: np.ndarray
    q: np.ndarray           # mode coefficients (ndof, n)
    prebuckling_q: np.ndarray
    N: np.ndarray           # pre-buckling resultants at the quadrature points (npts, 3)


@dataclass
class ModesResult:
    eigenvalues: np.ndarray  # omega^2, (rad/s)^2
    q: np.ndarray            # (ndof, n), mass-normalised

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.eigenvalues, 0.0)) / (2 * np.pi)


class Plate:
    """The assembled Ritz model of one panel design."""

    def __init__(self, design: S.PlateDesign):
        self.design = design
        self.space = RitzSpace(design.corners, design.order, design.quad_order)
        self.laminate = plate_laminate(design)
        qf = self.space.quad
        self.C = self.laminate.constitutive(qf.x, qf.y)
        self.K = self.space.stiffness(self.C)
        self.constraints, self.inplane = plate_constraints(self.space, design.bc, design.inplane)
        self.Kr = self.constraints.reduce(self.K)
        self._Kf = None
        self._Mr = None

    # ----------------------------------------------------------- building blocks
    @property
    def dof(self) -> int:
        return self.space.ndof

    @property
    def dof_free(self) -> int:
        return self.constraints.nfree

    @property
    def Kfactor(self):
        if self._Kf is None:
            self._Kf = solvers.factor(self.Kr)
        return self._Kf

    @property
    def Mr(self) -> np.ndarray:
        if self._Mr is None:
            M = self.space.mass(self.laminate.inertia())
            self._Mr = self.constraints.reduce(M)
        return self._Mr

    def traction_load(self, Nx: float, Ny: float, Nxy: float) -> np.ndarray:
        """Load vector of the uniform stress state N on the edges that carry traction."""
        Nt = np.array([[Nx, Nxy], [Nxy, Ny]], float)
        F = np.zeros(self.space.ndof)
        if not np.any(Nt):
            return F
        for k, letter in enumerate(self.inplane):
            if letter == "T":
                F += self.space.edge_traction_load(k, Nt @ self.space.edge_normal(k))
        return F

    def load_vector(self, loads: S.PlateLoads) -> np.ndarray:
        F = self.traction_load(loads.Nx, loads.Ny, loads.Nxy)
        if loads.pressure:
            F += self.space.pressure_load(loads.pressure)
        if loads.point_loads:
            pl = np.array([[p.x, p.y, p.fz] for p in loads.point_loads])
            F += self.space.point_load(pl[:, 0], pl[:, 1], pl[:, 2])
        return F

    def solve(self, F: np.ndarray) -> np.ndarray:
        """Full coefficient vector of the static solution under load vector(s) F."""
        qr = solvers.static(self.Kfactor, self.constraints.reduce_vector(F) if F.ndim == 1
                            else np.column_stack([self.constraints.reduce_vector(f) for f in F.T]))
        return self.constraints.expand(qr)

    # ----------------------------------------------------------------- analyses
    def static(self, loads: S.PlateLoads | None = None) -> np.ndarray:
        return self.solve(self.load_vector(loads or self.design.loads))

    def modes(self, n: int | None = None) -> ModesResult:
        lam, phi = solvers.modes(self.Kr, self.Mr, n or self.design.n_modes)
        return ModesResult(lam, self.constraints.expand(phi))

    def membrane_resultants(self, q: np.ndarray, qf=None) -> np.ndarray:
        """(Nx, Ny, Nxy) (lbf/in) of solution q at the quadrature (or given) points."""
        qf = self.space.quad if qf is None else qf
        eps = self.space.generalized_strains(q, qf)
        C = self.C if qf is self.space.quad else self.laminate.constitutive(qf.x, qf.y)
        return np.einsum("pij,pj->pi", C[:, :3, :6], eps[:, :6])

    def buckling(self, Nx: float | None = None, Ny: float | None = None, Nxy: float | None = None,
                 n: int | None = None) -> BucklingResult:
        ld = self.design.loads
        Nx = ld.Nx if Nx is None else Nx
        Ny = ld.Ny if Ny is None else Ny
        Nxy = ld.Nxy if Nxy is None else Nxy
        q0 = self.solve(self.traction_load(Nx, Ny, Nxy))
        N = self.membrane_resultants(q0)
        G = self.space.geometric(N)
        Gr = self.constraints.reduce(G)
        lp, ln, vec = solvers.buckling(self.Kr, Gr, self.constraints.free_slice(W),
                                       n or self.design.n_buckling)
        return BucklingResult(lp, ln, self.constraints.expand(vec), q0, N)

    # ----------------------------------------------------------------- recovery
    def grid(self, n: int = GRID_N):
        s = np.linspace(-1.0, 1.0, n)
        XI, ETA = np.meshgrid(s, s, indexing="xy")  # rows: eta, columns: xi
        qf = self.space.points(XI.ravel(), ETA.ravel())
        return qf, qf.x.reshape(n, n), qf.y.reshape(n, n)

    def w_on(self, q: np.ndarray, qf) -> np.ndarray:
        return self.space.field(q, W, qf)

    def probe(self, q: np.ndarray, x, y) -> list[dict]:
        """Deflection, rotations and strains (surfaces and plies, laminate and material axes).
        Every field is evaluated once for all points (linear in the number of probes)."""
        qf = self.space.points_xy(x, y)
        eps = self.space.generalized_strains(q, qf)
        e0, k = eps[:, :3], eps[:, 3:6]
        z = self.laminate.z
        e_top, e_bot = e0 + (z[-1]) * k, e0 + z[0] * k
        ply_xy, ply_mat = self.laminate.ply_strains(qf.x, qf.y, e0, k)
        th = self.laminate.angles(qf.x, qf.y)
        w, px, py = (self.space.field(q, f, qf) for f in (W, PX, PY))
        res = self.membrane_resultants(q, qf)
        zm = 0.5 * (z[:-1] + z[1:])
        out = []
        for i in range(qf.npts):
            out.append({
                "x": float(qf.x[i]), "y": float(qf.y[i]),
                "w": float(w[i]), "phi_x": float(px[i]), "phi_y": float(py[i]),
                "strain_top": dict(zip(("ex", "ey", "gxy"), map(float, e_top[i]))),
                "strain_bottom": dict(zip(("ex", "ey", "gxy"), map(float, e_bot[i]))),
                "midplane": dict(zip(STRAIN_NAMES, map(float, eps[i]))),
                "resultants": dict(zip(("Nx", "Ny", "Nxy"), map(float, res[i]))),
                "plies": [{"index": j, "z": float(zm[j]), "angle": float(th[j, i]),
                           "laminate": dict(zip(("ex", "ey", "gxy"), map(float, ply_xy[j, i]))),
                           "material": dict(zip(("e11", "e22", "g12"), map(float, ply_mat[j, i])))}
                          for j in range(self.laminate.n_plies)],
            })
        return out

    def max_deflection(self, q: np.ndarray, n: int = 81) -> dict:
        qf, X, Y = self.grid(n)
        w = self.w_on(q, qf)
        i = int(np.argmax(np.abs(w)))
        return {"value": float(w[i]), "x": float(qf.x[i]), "y": float(qf.y[i])}
