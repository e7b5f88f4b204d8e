"""Laminate stiffness of straight or steered stacks at arbitrary points (vectorised).

Classical lamination theory with first-order shear deformation::

    {N}   [A B 0 ] {eps0 }      A, B, D = sum_k Qbar_k(x, y) (z_k - z_k-1,
    {M} = [B D 0 ] {kappa}                  (z_k^2 - z_k-1^2)/2, (z_k^3 - z_k-1^3)/3)
    {Q}   [0 0 kS] {gamma}      S = sum_k Qbar_s,k (z_k - z_k-1),  k = 5/6

with eps0 = (ex, ey, gxy) of the reference plane, kappa = (kx, ky, kxy),
gamma = (g_yz, g_xz).  Units: A, S in lbf/in, B in lbf, D in lbf*in.  Mass per unit
area (I0, I1, I2) = sum rho_k (dz, dz^2/2, dz^3/3), rho mass density (lbf s^2/in^4).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..design import Material
from .materials import mass_density, qbar, qbar_shear, strain_to_material

SHEAR_CORRECTION = 5.0 / 6.0

AngleField = Callable[[np.ndarray, np.ndarray], np.ndarray]


def constant_angle(angle_deg: float) -> AngleField:
    """A straight ply: the same angle everywhere."""
    return lambda x, y: np.full(np.shape(x), float(angle_deg))


@dataclass(frozen=True)
class LayerDef:
    """One ply: thickness (in), material, fibre angle field theta(x, y) in degrees."""
    thickness: float
    material: Material
    angle: AngleField


class Laminate:
    """A stack of plies listed bottom to top about a reference plane at z = z_ref.

    By default the reference plane is the mid-plane (z from -h/2 to h/2).
    """

    def __init__(self, layers: Sequence[LayerDef], z_bottom: float | None = None):
        if not layers:
            raise ValueError("a laminate needs at least one ply")
        self.layers = tuple(layers)
        t = np.array([ly.thickness for ly in self.layers], float)
        self.thickness = float(t.sum())
        z0 = -0.5 * self.thickness if z_bottom is None else float(z_bottom)
        self.z = z0 + np.concatenate([[0.0], np.cumsum(t)])  # ply interfaces, len n+1

    @property
    def n_plies(self) -> int:
        return len(self.layers)

    def angles(self, x, y) -> np.ndarray:
        """Fibre angles (deg) of every ply at the points, shape (n_plies, npts)."""
        x = np.atleast_1d(np.asarray(x, float))
        y = np.atleast_1d(np.asarray(y, float))
        return np.stack([np.broadcast_to(ly.angle(x, y), x.shape) for ly in self.layers])

    def _ply_qbar(self, x, y):
        th = self.angles(x, y)
        Q = np.stack([qbar(ly.material, th[k]) for k, ly in enumerate(self.layers)])
        Qs = np.stack([qbar_shear(ly.material, th[k]) for k, ly in enumerate(self.layers)])
        return Q, Qs  # (n, npts, 3, 3), (n, npts, 2, 2)

    def abd(self, x, y):
        """A, B, D (npts, 3, 3) and transverse shear S (npts, 2, 2) without correction."""
        Q, Qs = self._ply_qbar(x, y)
        z = self.z
        h1, h2, h3 = np.diff(z), np.diff(z ** 2) / 2.0, np.diff(z ** 3) / 3.0
        A = np.einsum("k,kpij->pij", h1, Q)
        B = np.einsum("k,kpij->pij", h2, Q)
        D = np.einsum("k,kpij->pij", h3, Q)
        S = np.einsum("k,kpij->pij", h1, Qs)
        return A, B, D, S

    def constitutive(self, x, y, shear_correction: float = SHEAR_CORRECTION) -> np.ndarray:
        """The 8x8 plate constitutive matrix at each point, shape (npts, 8, 8).

        Generalised strain order: (ex, ey, gxy, kx, ky, kxy, g_yz, g_xz).
        """
        A, B, D, S = self.abd(x, y)
        C = np.zeros(A.shape[:1] + (8, 8))
        C[:, :3, :3] = A
        C[:, :3, 3:6] = B
        C[:, 3:6, :3] = B
        C[:, 3:6, 3:6] = D
        C[:, 6:, 6:] = shear_correction * S
        return C

    def inertia(self, x=None, y=None) -> np.ndarray:
        """Mass moments per unit area (I0, I1, I2) in lbf s^2/in^3 (and *in, *in^2)."""
        rho = np.array([mass_density(ly.material) for ly in self.layers])
        z = self.z
        return np.array([np.sum(rho * np.diff(z)), np.sum(rho * np.diff(z ** 2) / 2.0),
                         np.sum(rho * np.diff(z ** 3) / 3.0)])

    def weight_per_area(self) -> float:
        """Weight per unit area (lb/in^2)."""
        return float(sum(ly.material.density * ly.thickness for ly in self.layers))

    def ply_strains(self, x, y, eps0, kappa):
        """Strains at the mid-surface of every ply.

        eps0, kappa: (npts, 3).  Returns (laminate axes, material axes), each of shape
        (n_plies, npts, 3) with components (ex, ey, gxy) and (e11, e22, g12).
        """
        zm = 0.5 * (self.z[:-1] + self.z[1:])
        e_xy = eps0[None, :, :] + zm[:, None, None] * kappa[None, :, :]
        th = self.angles(x, y)
        return e_xy, strain_to_material(e_xy, th)
