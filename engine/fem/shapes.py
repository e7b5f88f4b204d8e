"""Isoparametric shape functions of the CalculiX element families used by the wing mesh.

Natural coordinates in [-1, 1]; node order as CalculiX (corners first, then mid-sides /
mid-edges); each function returns the (npts, nn) matrix N with N[p, a] the shape
function of node a at point p (sum over a = 1):

* quad, 4 nodes (S4):  N_a = (1 + xi xi_a)(1 + eta eta_a)/4;
  8 nodes (S8R, serendipity): corners (1 + xi xi_a)(1 + eta eta_a)(xi xi_a + eta eta_a - 1)/4,
  mid-sides (1 - xi^2)(1 + eta eta_a)/2 and (1 + xi xi_a)(1 - eta^2)/2;
* line, 2 nodes (B31): (1 - t)/2, (1 + t)/2; 3 nodes (B32R): t (t - 1)/2, 1 - t^2, t (t + 1)/2;
* brick, 8 nodes (C3D8I): (1 + x x_a)(1 + y y_a)(1 + z z_a)/8; 20 nodes (C3D20R):
  corners (1 + x x_a)(1 + y y_a)(1 + z z_a)(x x_a + y y_a + z z_a - 2)/8, mid-edges
  the product of (1 - u^2) along the edge and (1 + v v_a) across it, /4.
"""
from __future__ import annotations

import numpy as np

__all__ = ["shape_quad", "shape_line", "shape_hex"]


def shape_quad(nn: int, xi, eta):
    """Shape functions (npts, nn) of the 4-node bilinear or 8-node serendipity quad
    (CalculiX order: corners counter-clockwise, then mid-sides 1-2, 2-3, 3-4, 4-1)."""
    xi = np.atleast_1d(np.asarray(xi, float))
    eta = np.atleast_1d(np.asarray(eta, float))
    cx = np.array([-1, 1, 1, -1.0])
    cy = np.array([-1, -1, 1, 1.0])
    if nn == 4:
        return 0.25 * (1 + xi[:, None] * cx) * (1 + eta[:, None] * cy)
    N = np.zeros((len(xi), 8))
    for a in range(4):
        N[:, a] = 0.25 * (1 + xi * cx[a]) * (1 + eta * cy[a]) * (xi * cx[a] + eta * cy[a] - 1)
    N[:, 4] = 0.5 * (1 - xi ** 2) * (1 - eta)
    N[:, 5] = 0.5 * (1 + xi) * (1 - eta ** 2)
    N[:, 6] = 0.5 * (1 - xi ** 2) * (1 + eta)
    N[:, 7] = 0.5 * (1 - xi) * (1 - eta ** 2)
    return N


def shape_line(nn: int, t):
    t = np.atleast_1d(np.asarray(t, float))
    if nn == 2:
        return np.stack([0.5 * (1 - t), 0.5 * (1 + t)], axis=1)
    return np.stack([0.5 * t * (t - 1), 1 - t * t, 0.5 * t * (t + 1)], axis=1)


_HEX_CORNERS = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                         [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)
_HEX_MID = np.array([[0, -1, -1], [1, 0, -1], [0, 1, -1], [-1, 0, -1],
                     [0, -1, 1], [1, 0, 1], [0, 1, 1], [-1, 0, 1],
                     [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)


def shape_hex(nn: int, p):
    """Shape functions (npts, nn) of the 8-node or 20-node brick (CalculiX order)."""
    p = np.atleast_2d(np.asarray(p, float))
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    c = _HEX_CORNERS
    if nn == 8:
        return 0.125 * (1 + x[:, None] * c[:, 0]) * (1 + y[:, None] * c[:, 1]) * (1 + z[:, None] * c[:, 2])
    N = np.zeros((len(x), 20))
    for a in range(8):
        a0, a1, a2 = c[a]
        N[:, a] = 0.125 * (1 + x * a0) * (1 + y * a1) * (1 + z * a2) * (x * a0 + y * a1 + z * a2 - 2)
    for k, (a0, a1, a2) in enumerate(_HEX_MID):
        fx = (1 - x * x) if a0 == 0 else (1 + x * a0)
        fy = (1 - y * y) if a1 == 0 else (1 + y * a1)
        fz = (1 - z * z) if a2 == 0 else (1 + z * a2)
        N[:, 8 + k] = 0.25 * fx * fy * fz
    return N
