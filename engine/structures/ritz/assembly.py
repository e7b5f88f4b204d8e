"""Assembly of Ritz stiffness, mass and geometric stiffness for FSDT plates.

Five fields, each expanded in the same Np^2 Legendre functions: u0, v0, w0, phi_x,
phi_y (DOF order [u | v | w | phi_x | phi_y], 5 Np^2 in all).  Generalised strains
(Mindlin, Appendix B eq. 8)::

    ex = u,x   ey = v,y   gxy = u,y + v,x          (membrane)
    kx = phi_x,x   ky = phi_y,y   kxy = phi_x,y + phi_y,x   (bending)
    g_yz = w,y + phi_y    g_xz = w,x + phi_x       (transverse shear)

Every energy is a quadratic form  sum_q w_q f(q)^T P_q f(q)  in "terms" f = a
derivative (value, d/dx or d/dy) of one field's basis, so all matrices are built
by one routine: for each pair of fields, K_fg = sum_{a in f, b in g}
G_a^T diag(P_ab w) G_b, one BLAS product per nonzero pair of terms, never a loop
over quadrature points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .basis import tensor_basis
from .mapping import BilinearMap
from .quadrature import gauss_2d

U, V, W, PX, PY = range(5)
FIELDS = ("u", "v", "w", "phi_x", "phi_y")
VAL, DX, DY = range(3)

# (strain row, field, derivative): the strain-displacement operator above.
STRAIN_TERMS = (
    (0, U, DX), (1, V, DY), (2, U, DY), (2, V, DX),
    (3, PX, DX), (4, PY, DY), (5, PX, DY), (5, PY, DX),
    (6, W, DY), (6, PY, VAL), (7, W, DX), (7, PX, VAL),
)
STRAIN_NAMES = ("ex", "ey", "gxy", "kx", "ky", "kxy", "g_yz", "g_xz")


@dataclass
class QuadratureField:
    """Basis data of a Ritz space at a set of points in one quadrilateral."""
    xi: np.ndarray
    eta: np.ndarray
    x: np.ndarray
    y: np.ndarray
    weight: np.ndarray  # quadrature weight * det J (in^2); ones for recovery points
    G: tuple            # (B, B_x, B_y), each (npts, nb)

    @property
    def npts(self) -> int:
        return len(self.xi)


class RitzSpace:
    """Np x Np Legendre basis for the five FSDT fields on one quadrilateral."""

    def __init__(self, corners, order: int, quad_order: int | None = None):
        self.map = BilinearMap(corners)
        self.order = int(order)
        self.nb = self.order ** 2
        self.ndof = 5 * self.nb
        self.quad_order = int(quad_order) if quad_order else max(20, self.order + 6)
        xi, eta, w = gauss_2d(self.quad_order)
        self.quad = self.points(xi, eta, weights=w)

    def offset(self, field: int) -> slice:
        return slice(field * self.nb, (field + 1) * self.nb)

    def points(self, xi, eta, weights=None) -> QuadratureField:
        """Basis values and physical derivatives at natural points (xi, eta)."""
        xi = np.atleast_1d(np.asarray(xi, float))
        eta = np.atleast_1d(np.asarray(eta, float))
        B, Bxi, Beta = tensor_basis(self.order, xi, eta)
        Bx, By = self.map.physical_derivatives(Bxi, Beta, xi, eta)
        xy = self.map.xy(xi, eta)
        wt = np.ones_like(xi) if weights is None else np.asarray(weights) * self.map.det(xi, eta)
        return QuadratureField(xi, eta, xy[:, 0], xy[:, 1], wt, (B, Bx, By))

    def points_xy(self, x, y) -> QuadratureField:
        xi, eta = self.map.inverse(x, y)
        return self.points(xi, eta)

    # ------------------------------------------------------------------ forms
    def quadratic_form(self, terms, P, qf: QuadratureField | None = None) -> np.ndarray:
        """Sum_q w_q f_q^T P_q f_q over the given terms.

        terms: sequence of (field, derivative) pairs; P: (npts, nt, nt) symmetric
        coefficient per point.  Returns the full (ndof, ndof) symmetric matrix.
        """
        qf = self.quad if qf is None else qf
        P = P * qf.weight[:, None, None]
        K = np.zeros((self.ndof, self.ndof))
        by_field: dict[int, list[int]] = {}
        for i, (f, _) in enumerate(terms):
            by_field.setdefault(f, []).append(i)
        fields = sorted(by_field)
        for ia, fa in enumerate(fields):
            for fb in fields[ia:]:
                block = None
                for a in by_field[fa]:
                    Y = None
                    for b in by_field[fb]:
                        c = P[:, a, b]
                        if not np.any(c):
                            continue
                        term = c[:, None] * qf.G[terms[b][1]]
                        Y = term if Y is None else Y + term
                    if Y is None:
                        continue
                    prod = qf.G[terms[a][1]].T @ Y
                    block = prod if block is None else block + prod
                if block is None:
                    continue
                K[self.offset(fa), self.offset(fb)] += block
                if fb != fa:
                    K[self.offset(fb), self.offset(fa)] += block.T
        return K

    def stiffness(self, C: np.ndarray, qf: QuadratureField | None = None) -> np.ndarray:
        """K from the 8x8 constitutive matrix per point (strain order STRAIN_NAMES)."""
        rows = np.array([r for r, _, _ in STRAIN_TERMS])
        P = C[:, rows[:, None], rows[None, :]]  # each term feeds exactly one strain row
        terms = [(f, d) for _, f, d in STRAIN_TERMS]
        return self.quadratic_form(terms, P, qf)

    def mass(self, inertia, qf: QuadratureField | None = None) -> np.ndarray:
        """M from (I0, I1, I2) per unit area, scalars or (npts,) arrays.

        Kinetic energy density (I0 (u'^2 + v'^2 + w'^2) + 2 I1 (u' phx' + v' phy')
        + I2 (phx'^2 + phy'^2)) / 2.
        """
        qf = self.quad if qf is None else qf
        I0, I1, I2 = (np.broadcast_to(np.asarray(i, float), (qf.npts,)) for i in inertia)
        terms = [(U, VAL), (V, VAL), (W, VAL), (PX, VAL), (PY, VAL)]
        P = np.zeros((qf.npts, 5, 5))
        P[:, 0, 0] = P[:, 1, 1] = P[:, 2, 2] = I0
        P[:, 3, 3] = P[:, 4, 4] = I2
        P[:, 0, 3] = P[:, 3, 0] = I1
        P[:, 1, 4] = P[:, 4, 1] = I1
        return self.quadratic_form(terms, P, qf)

    def geometric(self, N: np.ndarray, qf: QuadratureField | None = None) -> np.ndarray:
        """Geometric stiffness G = int [w,x w,y] Nt [w,x w,y]^T dA.

        N: (npts, 3) membrane resultants (Nx, Ny, Nxy) in lbf/in; Nt = [[Nx, Nxy], [Nxy, Ny]],
        which gives Nx w,x^2 + Ny w,y^2 + 2 Nxy w,x w,y (the 2 that Appendix B eq. 37 drops).
        """
        qf = self.quad if qf is None else qf
        P = np.empty((qf.npts, 2, 2))
        P[:, 0, 0], P[:, 1, 1] = N[:, 0], N[:, 1]
        P[:, 0, 1] = P[:, 1, 0] = N[:, 2]
        return self.quadratic_form([(W, DX), (W, DY)], P, qf)

    # ------------------------------------------------------------------ loads
    def pressure_load(self, p) -> np.ndarray:
        """Load vector of a transverse pressure p (psi, +z), scalar or per quadrature point."""
        F = np.zeros(self.ndof)
        qf = self.quad
        pw = np.broadcast_to(np.asarray(p, float), (qf.npts,)) * qf.weight
        F[self.offset(W)] = qf.G[VAL].T @ pw
        return F

    def point_load(self, x, y, fz) -> np.ndarray:
        """Load vector of transverse forces fz (lbf) at physical points (x, y)."""
        F = np.zeros(self.ndof)
        qf = self.points_xy(x, y)
        F[self.offset(W)] = qf.G[VAL].T @ np.atleast_1d(np.asarray(fz, float))
        return F

    def edge_traction_load(self, edge: int, traction, n_gauss: int | None = None) -> np.ndarray:
        """Load vector of a uniform traction (tx, ty) in lbf/in on edge `edge` (0-based)."""
        from .quadrature import gauss_1d
        s, ws = gauss_1d(n_gauss or self.quad_order)
        xi, eta = self.map.edge_points(edge, s)
        ds = np.linalg.norm(self.map.edge_tangent(edge, s), axis=1) * ws
        B = tensor_basis(self.order, xi, eta)[0]
        F = np.zeros(self.ndof)
        F[self.offset(U)] = B.T @ (traction[0] * ds)
        F[self.offset(V)] = B.T @ (traction[1] * ds)
        return F

    def edge_normal(self, edge: int) -> np.ndarray:
        """Outward unit normal of a straight edge (corners counter-clockwise)."""
        c = self.map.corners
        t = c[(edge + 1) % 4] - c[edge]
        n = np.array([t[1], -t[0]])
        return n / np.linalg.norm(n)

    # -------------------------------------------------------------- recovery
    def generalized_strains(self, q: np.ndarray, qf: QuadratureField) -> np.ndarray:
        """(npts, 8) strains (STRAIN_NAMES) of the displacement vector(s) q at the points."""
        eps = np.zeros((qf.npts, 8))
        for r, f, d in STRAIN_TERMS:
            eps[:, r] += qf.G[d] @ q[self.offset(f)]
        return eps

    def field(self, q: np.ndarray, f: int, qf: QuadratureField, deriv: int = VAL) -> np.ndarray:
        """Value (or derivative) of field f of q at the points; q (ndof,) or (ndof, k)."""
        return qf.G[deriv] @ q[self.offset(f)]
