"""Lamina stiffness: reduced stiffness, invariants and rotation.

Reference: Jones, Mechanics of Composite Materials, 2nd ed., eqs. 2.61 (Q), 2.84
(Qbar by transformation matrices) and 2.93 (invariant form).  The invariant form in
the engine is checked against the independent transformation-matrix form.
"""
import numpy as np
import pytest

from engine.design import Material
from engine.structures.materials import (
    invariants,
    mass_density,
    qbar,
    qbar_shear,
    reduced_stiffness,
    strain_to_material,
)

MAT = Material(E1=22.15e6, E2=1.38e6, G12=0.86e6, nu12=0.321, G13=0.86e6, G23=0.49e6, density=0.058)


def qbar_by_transformation(mat, theta_deg):
    """Jones eq. 2.84: Qbar = T^-1 Q R T R^-1 with the Reuter matrix R."""
    t = np.radians(theta_deg)
    c, s = np.cos(t), np.sin(t)
    T = np.array([[c * c, s * s, 2 * s * c], [s * s, c * c, -2 * s * c], [-s * c, s * c, c * c - s * s]])
    R = np.diag([1.0, 1.0, 2.0])
    return np.linalg.inv(T) @ reduced_stiffness(mat) @ R @ T @ np.linalg.inv(R)


def test_reduced_stiffness_hand_values():
    nu21 = 0.321 * 1.38 / 22.15
    den = 1 - 0.321 * nu21
    Q = reduced_stiffness(MAT)
    assert Q[0, 0] == pytest.approx(22.15e6 / den, rel=1e-12)
    assert Q[1, 1] == pytest.approx(1.38e6 / den, rel=1e-12)
    assert Q[0, 1] == pytest.approx(0.321 * 1.38e6 / den, rel=1e-12)
    assert Q[2, 2] == 0.86e6


@pytest.mark.parametrize("theta", [0.0, 17.0, 30.0, 45.0, -45.0, 60.0, 90.0, 123.4])
def test_qbar_invariant_form_matches_transformation(theta):
    np.testing.assert_allclose(qbar(MAT, theta), qbar_by_transformation(MAT, theta), rtol=1e-12, atol=1e-3)


def test_qbar_vectorised_and_invariants_sum():
    th = np.linspace(-90, 90, 37)
    Qb = qbar(MAT, th)
    assert Qb.shape == (37, 3, 3)
    # Tsai-Pagano: Qb11 + Qb22 + 2 Qb12 is invariant (= 2 (U1 + U4))
    U = invariants(MAT)
    np.testing.assert_allclose(Qb[:, 0, 0] + Qb[:, 1, 1] + 2 * Qb[:, 0, 1], 2 * (U[0] + U[3]), rtol=1e-12)


def test_shear_rotation_and_strain_rotation_preserve_energy():
    th = 33.0
    Qs = qbar_shear(MAT, th)
    assert Qs[0, 0] + Qs[1, 1] == pytest.approx(MAT.G13 + MAT.G23)
    # energy sigma.eps is frame independent for an arbitrary strain state
    e_xy = np.array([1e-3, -4e-4, 7e-4])
    e_12 = strain_to_material(e_xy, th)
    w_xy = e_xy @ qbar(MAT, th) @ e_xy
    w_12 = e_12 @ reduced_stiffness(MAT) @ e_12
    assert w_xy == pytest.approx(w_12, rel=1e-12)


def test_mass_density_uses_standard_gravity():
    assert mass_density(MAT) == pytest.approx(0.058 / 386.088)
