"""Bilinear mapping of a quadrilateral onto the natural square (Appendix B, eqs. 1-2).

x(xi, eta) = sum_i N_i(xi, eta) x_i with N_i = (1 + xi xi_i)(1 + eta eta_i)/4 and the
corners at (xi_i, eta_i) = (-1,-1), (1,-1), (1,1), (-1,1) in counter-clockwise order.
Jacobian J = [[x_xi, y_xi], [x_eta, y_eta]]; physical derivatives
[f_x, f_y]^T = J^-1 [f_xi, f_eta]^T.
"""
from __future__ import annotations

import numpy as np

_XI_C = np.array([-1.0, 1.0, 1.0, -1.0])
_ETA_C = np.array([-1.0, -1.0, 1.0, 1.0])

# Edge k runs from corner k to corner k+1: (fixed coordinate, its value, direction of travel)
EDGES = (("eta", -1.0, +1.0), ("xi", 1.0, +1.0), ("eta", 1.0, -1.0), ("xi", -1.0, -1.0))


INSIDE_TOL = 1e-5      # natural coordinates


class BilinearMap:
    """The map of one convex quadrilateral, corners (4, 2) in inches, counter-clockwise."""

    def __init__(self, corners):
        c = np.asarray(corners, float)
        if c.shape != (4, 2):
            raise ValueError(f"corners must be 4 (x, y) pairs, got shape {c.shape}")
        self.corners = c
        d = self.det(*np.meshgrid(np.linspace(-1, 1, 5), np.linspace(-1, 1, 5)))
        if np.any(d <= 0):
            raise ValueError("the bilinear map of these corners is not invertible "
                             "(corners must be counter-clockwise and the quadrilateral convex)")

    @staticmethod
    def shape(xi, eta):
        xi, eta = np.asarray(xi, float), np.asarray(eta, float)
        return 0.25 * (1 + xi[..., None] * _XI_C) * (1 + eta[..., None] * _ETA_C)

    def xy(self, xi, eta):
        """Physical coordinates, shape xi.shape + (2,)."""
        return self.shape(xi, eta) @ self.corners

    def jacobian(self, xi, eta):
        """J (shape xi.shape + (2, 2)) = [[x_xi, y_xi], [x_eta, y_eta]]."""
        xi, eta = np.asarray(xi, float), np.asarray(eta, float)
        dxi = 0.25 * _XI_C * (1 + eta[..., None] * _ETA_C)
        deta = 0.25 * _ETA_C * (1 + xi[..., None] * _XI_C)
        J = np.empty(xi.shape + (2, 2))
        J[..., 0, :] = dxi @ self.corners
        J[..., 1, :] = deta @ self.corners
        return J

    def det(self, xi, eta):
        J = self.jacobian(xi, eta)
        return J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]

    def inverse_jacobian(self, xi, eta):
        J = self.jacobian(xi, eta)
        d = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
        Ji = np.empty_like(J)
        Ji[..., 0, 0] = J[..., 1, 1] / d
        Ji[..., 0, 1] = -J[..., 0, 1] / d
        Ji[..., 1, 0] = -J[..., 1, 0] / d
        Ji[..., 1, 1] = J[..., 0, 0] / d
        return Ji, d

    def physical_derivatives(self, B_xi, B_eta, xi, eta):
        """(B_x, B_y) from natural-coordinate derivatives (npts, nb) at the points."""
        Ji, _ = self.inverse_jacobian(xi, eta)
        Bx = Ji[:, 0, 0, None] * B_xi + Ji[:, 0, 1, None] * B_eta
        By = Ji[:, 1, 0, None] * B_xi + Ji[:, 1, 1, None] * B_eta
        return Bx, By

    def inverse(self, x, y, tol: float = 1e-12, max_iter: int = 30):
        """Natural coordinates of physical points by Newton's method (vectorised).

        Raises ValueError naming the first point outside the quadrilateral; points within
        INSIDE_TOL of it in natural coordinates (the design readers accept points up to
        1e-6 of the panel size outside an edge) are taken on the edge.
        """
        p = np.stack([np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))], -1)
        xi, eta = self.inverse_unchecked(p[:, 0], p[:, 1], tol, max_iter)
        bad = ~((np.abs(xi) <= 1 + INSIDE_TOL) & (np.abs(eta) <= 1 + INSIDE_TOL))
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ValueError(f"point ({p[i, 0]:g}, {p[i, 1]:g}) in is outside the panel")
        return np.clip(xi, -1, 1), np.clip(eta, -1, 1)

    def inverse_unchecked(self, x, y, tol: float = 1e-12, max_iter: int = 30):
        """Newton iterates for (xi, eta) of any points (outside ones give |xi| or |eta| > 1)."""
        p = np.stack([np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))], -1)
        xi = np.zeros(len(p))
        eta = np.zeros(len(p))
        scale = np.ptp(self.corners, axis=0).max()
        with np.errstate(all="ignore"):  # far-outside points may diverge: they stay outside
            for _ in range(max_iter):
                r = self.xy(xi, eta) - p
                Ji, _ = self.inverse_jacobian(xi, eta)
                # [dxi, deta] solves J^T [dxi, deta] = r  (x_xi dxi + x_eta deta = rx, ...)
                dxi = Ji[:, 0, 0] * r[:, 0] + Ji[:, 1, 0] * r[:, 1]
                deta = Ji[:, 0, 1] * r[:, 0] + Ji[:, 1, 1] * r[:, 1]
                xi = np.clip(xi - dxi, -3.0, 3.0)
                eta = np.clip(eta - deta, -3.0, 3.0)
                if np.all(np.abs(r) <= tol * scale):
                    break
        return xi, eta

    def area(self) -> float:
        c = self.corners
        x, y = c[:, 0], c[:, 1]
        return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    def centroid(self) -> np.ndarray:
        """Area centroid (in) of the quadrilateral."""
        c = self.corners
        x, y = c[:, 0], c[:, 1]
        cr = x * np.roll(y, -1) - np.roll(x, -1) * y
        a = 0.5 * cr.sum()
        return np.array([np.sum((x + np.roll(x, -1)) * cr), np.sum((y + np.roll(y, -1)) * cr)]) / (6 * a)

    def edge_points(self, k: int, s):
        """Natural coordinates of parameter s in [-1, 1] along edge k (0-based), corner k -> k+1."""
        fixed, val, sign = EDGES[k]
        s = np.asarray(s, float) * sign
        if fixed == "eta":
            return s, np.full_like(s, val)
        return np.full_like(s, val), s

    def edge_tangent(self, k: int, s):
        """d(x, y)/ds along edge k (shape (len(s), 2)); |.| is the line-length factor."""
        xi, eta = self.edge_points(k, s)
        J = self.jacobian(xi, eta)
        fixed, _, sign = EDGES[k]
        row = 0 if fixed == "eta" else 1  # varying coordinate: xi on eta-edges, eta on xi-edges
        return sign * J[:, row, :]
