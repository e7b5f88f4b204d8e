"""Lamina constitutive relations: reduced stiffness Q, invariants U1..U5, Qbar(theta).

Plane stress, material axes 1 (fibre), 2 (transverse), engineering shear strain
gamma12.  Stress = Q strain with (Jones, *Mechanics of Composite Materials*, 2.61)::

    Q11 = E1/(1 - nu12 nu21)   Q22 = E2/(1 - nu12 nu21)   Q12 = nu12 E2/(1 - nu12 nu21)
    Q66 = G12                  nu21 = nu12 E2/E1

Invariants (Tsai & Pagano)::

    U1 = (3Q11 + 3Q22 + 2Q12 + 4Q66)/8   U2 = (Q11 - Q22)/2
    U3 = (Q11 + Q22 - 2Q12 - 4Q66)/8     U4 = (Q11 + Q22 + 6Q12 - 4Q66)/8
    U5 = (Q11 + Q22 - 2Q12 + 4Q66)/8

and the rotated stiffness for a ply at angle theta (from +x, counter-clockwise)::

    Qb11 = U1 + U2 c2 + U3 c4        Qb22 = U1 - U2 c2 + U3 c4
    Qb12 = U4 - U3 c4                Qb66 = U5 - U3 c4
    Qb16 = U2 s2 / 2 + U3 s4         Qb26 = U2 s2 / 2 - U3 s4

with c2 = cos 2theta, s4 = sin 4theta, ...  (Appendix B's eq. 12-13 print U2 with a
plus sign and the 16/26 terms with cosines; those are typos.)  Transverse shear
(gamma_yz, gamma_xz) stiffness rotates as a second-order tensor::

    Qb44 = G23 c^2 + G13 s^2,  Qb55 = G13 c^2 + G23 s^2,  Qb45 = (G13 - G23) c s
"""
from __future__ import annotations

import numpy as np

from ..design import Material

G_IN_PER_S2 = 386.088  # standard gravity, in/s^2: mass density = weight density / g


def mass_density(mat: Material) -> float:
    """Mass density in lbf s^2/in^4 from the weight density (lb/in^3)."""
    return mat.density / G_IN_PER_S2


def reduced_stiffness(mat: Material) -> np.ndarray:
    """Q (3x3, psi) in material axes, strain order (e11, e22, g12)."""
    nu21 = mat.nu12 * mat.E2 / mat.E1
    den = 1.0 - mat.nu12 * nu21
    return np.array([[mat.E1 / den, mat.nu12 * mat.E2 / den, 0.0],
                     [mat.nu12 * mat.E2 / den, mat.E2 / den, 0.0],
                     [0.0, 0.0, mat.G12]])


def invariants(mat: Material) -> np.ndarray:
    """The stiffness invariants U1..U5 (psi) as an array of 5."""
    Q = reduced_stiffness(mat)
    q11, q22, q12, q66 = Q[0, 0], Q[1, 1], Q[0, 1], Q[2, 2]
    return np.array([(3 * q11 + 3 * q22 + 2 * q12 + 4 * q66) / 8,
                     (q11 - q22) / 2,
                     (q11 + q22 - 2 * q12 - 4 * q66) / 8,
                     (q11 + q22 + 6 * q12 - 4 * q66) / 8,
                     (q11 + q22 - 2 * q12 + 4 * q66) / 8])


def qbar(mat: Material, theta_deg) -> np.ndarray:
    """Rotated in-plane stiffness Qbar(theta), shape theta.shape + (3, 3), psi.

    Strain order (ex, ey, gxy) in laminate axes.
    """
    U1, U2, U3, U4, U5 = invariants(mat)
    t = np.radians(np.asarray(theta_deg, float))
    c2, c4, s2, s4 = np.cos(2 * t), np.cos(4 * t), np.sin(2 * t), np.sin(4 * t)
    out = np.empty(t.shape + (3, 3))
    out[..., 0, 0] = U1 + U2 * c2 + U3 * c4
    out[..., 1, 1] = U1 - U2 * c2 + U3 * c4
    out[..., 0, 1] = out[..., 1, 0] = U4 - U3 * c4
    out[..., 2, 2] = U5 - U3 * c4
    out[..., 0, 2] = out[..., 2, 0] = 0.5 * U2 * s2 + U3 * s4
    out[..., 1, 2] = out[..., 2, 1] = 0.5 * U2 * s2 - U3 * s4
    return out


def qbar_shear(mat: Material, theta_deg) -> np.ndarray:
    """Rotated transverse shear stiffness, shape theta.shape + (2, 2), order (g_yz, g_xz)."""
    t = np.radians(np.asarray(theta_deg, float))
    c, s = np.cos(t), np.sin(t)
    out = np.empty(t.shape + (2, 2))
    out[..., 0, 0] = mat.G23 * c * c + mat.G13 * s * s
    out[..., 1, 1] = mat.G13 * c * c + mat.G23 * s * s
    out[..., 0, 1] = out[..., 1, 0] = (mat.G13 - mat.G23) * c * s
    return out


def strain_to_material(strain_xy, theta_deg) -> np.ndarray:
    """Rotate engineering strains (ex, ey, gxy) [..., 3] into material axes (e11, e22, g12)."""
    e = np.asarray(strain_xy, float)
    t = np.radians(np.asarray(theta_deg, float))
    c, s = np.cos(t), np.sin(t)
    ex, ey, g = e[..., 0], e[..., 1], e[..., 2]
    e11 = ex * c * c + ey * s * s + g * s * c
    e22 = ex * s * s + ey * c * c - g * s * c
    g12 = 2.0 * (ey - ex) * s * c + g * (c * c - s * s)
    return np.stack([e11, e22, g12], axis=-1)
