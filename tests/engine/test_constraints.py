"""Design constraints against hand-computed values (DESIGN.md formulas, g <= 0 feasible)."""
import numpy as np
import pytest

from engine.sizing import constraints as C
from engine.sizing.constraints import (
    buckling_constraints,
    curvature_constraint,
    frequency_separation,
    gauge_rows,
    ks,
    ks_gradient,
    ply_drop_rows,
    tow_curvature,
)
from engine.structures.allowables import Allowables, strain_constraint_gradients, strain_constraints


def test_strain_tension_compression_shear_by_hand():
    a = Allowables(e1t=0.002, e1c=0.001, e2t=0.004, e2c=0.003, g12=0.005, knockdown=0.8)
    g = strain_constraints(np.array([[0.0016, -0.0012, -0.002], [-0.0008, 0.0032, 0.006]]), a)
    # e11 = 0.0016 in tension: 0.0016 / (0.8 * 0.002) - 1 = 0;  e22 compression: 0.0012/(0.8*0.003)-1 = -0.5
    np.testing.assert_allclose(g[0], [0.0, -0.5, 0.002 / 0.004 - 1])
    np.testing.assert_allclose(g[1], [0.0008 / 0.0008 - 1, 0.0032 / 0.0032 - 1, 0.006 / 0.004 - 1])


def test_strain_gradient_matches_differences():
    a = Allowables()
    rng = np.random.default_rng(1)
    e = rng.normal(0, 1e-3, (5, 3))
    de = rng.normal(0, 1e-3, (5, 3, 2))
    dx = 1e-6
    num = (strain_constraints(e + de[..., 0] * dx, a) - strain_constraints(e - de[..., 0] * dx, a)) / (2 * dx)
    np.testing.assert_allclose(strain_constraint_gradients(e, de, a)[..., 0], num, rtol=1e-6)


def test_buckling_and_flutter_by_hand():
    np.testing.assert_allclose(buckling_constraints([0.5, 2.0, np.inf]), [0.5, -1.0, -np.inf])
    fs = frequency_separation([2.0, 5.0, 6.0], ["1st bending", "1st in-plane", "1st torsion"], r=8.0)
    assert fs["ratio"] == pytest.approx(9.0) and fs["g"] == pytest.approx(1 - 9 / 8)
    ff = frequency_separation([2.0, 6.0], ["1st bending", "1st torsion"], r=2.0, on="frequencies")
    assert ff["g"] == pytest.approx(1 - 3 / 2)
    with pytest.raises(ValueError, match="torsion"):
        frequency_separation([1.0, 2.0], ["1st bending", "2nd bending"])


def test_gauge_and_ply_drop_rows_are_the_thickness_law():
    c = np.array([[0.2, -0.05, 0.01], [0.03, 0.0, 0.0]])  # [i (xi), j (eta)]
    xi, eta = np.array([-1.0, 0.3]), np.array([0.5, -0.7])
    t = np.polynomial.legendre.legval2d(xi, eta, c)
    np.testing.assert_allclose(gauge_rows(c.shape, xi, eta) @ c.ravel(), t)
    h = 1e-6
    dt = (np.polynomial.legendre.legval2d(xi, eta + h, c) - np.polynomial.legendre.legval2d(xi, eta - h, c)) / (2 * h)
    np.testing.assert_allclose(ply_drop_rows(c.shape, xi, eta, 0.01) @ c.ravel(), dt * 0.01, rtol=1e-7)


def test_tow_curvature_by_hand():
    # 0 -> -30 deg over 192 in: kappa_max = (pi/6)/192 at theta = 0 (cos = 1)
    assert tow_curvature(0, -30, 192.0).max() == pytest.approx(np.pi / 6 / 192.0)
    assert curvature_constraint(0, -30, 192.0) == pytest.approx(np.pi / 6 / 192.0 * 25 - 1)


def test_ks_bounds_the_maximum_and_its_gradient():
    g = np.array([-0.3, 0.1, 0.099, -2.0])
    assert g.max() <= ks(g, 50) <= g.max() + np.log(len(g)) / 50
    dg = np.eye(4)
    h = 1e-7
    num = [(ks(g + h * dg[i]) - ks(g - h * dg[i])) / (2 * h) for i in range(4)]
    np.testing.assert_allclose(ks_gradient(g, dg), num, rtol=1e-5, atol=1e-8)


def test_lift_requirement_by_hand():
    """Half wing of W = 45,000 lb at n = 2.5 needs 56,250 lbf: 50,000 lbf gives
    g = 1 - 50000/56250 = 0.1111 (violated), 60,000 gives -0.0667."""
    g, dg = C.lift_constraints([50000.0, 60000.0], 56250.0, [[1.0, 2.0], [0.0, -3.0]])
    assert g == pytest.approx([1 / 9, -1 / 15])
    assert dg == pytest.approx(np.array([[-1.0, -2.0], [0.0, 3.0]]) / 56250.0)
    with pytest.raises(ValueError, match="> 0 lbf"):
        C.lift_constraints([1.0], 0.0)
