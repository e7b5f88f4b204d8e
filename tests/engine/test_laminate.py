"""Laminate A, B, D, shear stiffness and inertia at arbitrary points.

References: Jones, Mechanics of Composite Materials, sec. 4.3 (symmetric laminates
have B = 0; a quasi-isotropic laminate has isotropic A with A66 = (A11 - A12)/2);
the antisymmetric cross-ply [0/90] has B11 = -B22 = (Q11 - Q22) t^2 / 8 for two
plies of thickness t/2 (Jones eq. 4.86 with N = 2).
"""
import numpy as np
import pytest

from engine.design import Material
from engine.structures.fiberpath import LinearTowPath
from engine.structures.laminate import Laminate, LayerDef, constant_angle
from engine.structures.materials import reduced_stiffness

MAT = Material(E1=22.15e6, E2=1.38e6, G12=0.86e6, nu12=0.321, G13=0.86e6, G23=0.49e6, density=0.058)
T = 0.0053


def stack(angles):
    return Laminate([LayerDef(T, MAT, constant_angle(a)) for a in angles])


def test_quasi_isotropic_A_and_zero_B():
    lam = stack([0, 45, -45, 90, 90, -45, 45, 0])
    A, B, D, S = lam.abd(np.zeros(3), np.zeros(3))
    a = A[0]
    assert a[0, 0] == pytest.approx(a[1, 1], rel=1e-12)
    assert a[2, 2] == pytest.approx(0.5 * (a[0, 0] - a[0, 1]), rel=1e-12)
    assert abs(a[0, 2]) < 1e-6 * a[0, 0]
    assert np.abs(B).max() < 1e-8 * a[0, 0]
    assert D.shape == (3, 3, 3) and S.shape == (3, 2, 2)


def test_antisymmetric_cross_ply_coupling():
    lam = Laminate([LayerDef(0.5, MAT, constant_angle(0)), LayerDef(0.5, MAT, constant_angle(90))])
    B = lam.abd(np.zeros(1), np.zeros(1))[1][0]
    Q = reduced_stiffness(MAT)
    assert B[0, 0] == pytest.approx(-(Q[0, 0] - Q[1, 1]) / 8, rel=1e-12)
    assert B[1, 1] == pytest.approx(+(Q[0, 0] - Q[1, 1]) / 8, rel=1e-12)


def test_steered_laminate_varies_and_constitutive_blocks():
    path = LinearTowPath(0, 0, 90, 5.0)
    lam = Laminate([LayerDef(T, MAT, path.angle)])
    x = np.array([0.0, 5.0])
    A = lam.abd(x, np.zeros(2))[0]
    Q = reduced_stiffness(MAT)
    assert A[0, 0, 0] == pytest.approx(Q[0, 0] * T)       # 0 deg at the centre
    assert A[1, 0, 0] == pytest.approx(Q[1, 1] * T)       # 90 deg at x = d
    C = lam.constitutive(x, np.zeros(2))
    assert C.shape == (2, 8, 8)
    np.testing.assert_allclose(C[:, 6:, 6:], 5 / 6 * lam.abd(x, np.zeros(2))[3])


def test_inertia_and_weight():
    lam = stack([0, 90, 90, 0])
    I0, I1, I2 = lam.inertia()
    rho = 0.058 / 386.088
    h = 4 * T
    assert I0 == pytest.approx(rho * h)
    assert I1 == pytest.approx(0.0, abs=1e-20)
    assert I2 == pytest.approx(rho * h ** 3 / 12)
    assert lam.weight_per_area() == pytest.approx(0.058 * h)
