"""Linear tow paths phi<T0|T1> (Gurdal & Olmedo 1993; Appendix B eq. 3-4)."""
import numpy as np
import pytest

from engine.structures.fiberpath import LinearTowPath


def test_angle_law_and_symmetry():
    p = LinearTowPath(phi=0, T0=-45, T1=45, d=5.0)
    assert p.angle(0.0, 3.0) == pytest.approx(-45.0)
    assert p.angle(5.0, -2.0) == pytest.approx(45.0)
    assert p.angle(-2.5, 0.0) == pytest.approx(0.0)
    # rotated axis of variation: phi = 90 varies along y and adds phi
    q = LinearTowPath(phi=90, T0=0, T1=45, d=5.0)
    assert q.angle(4.0, 0.0) == pytest.approx(90.0)
    assert q.angle(0.0, -5.0) == pytest.approx(135.0)


def test_curvature_matches_traced_fibre():
    """Trace a fibre dy'/dx' = tan(theta - phi) numerically and differentiate its
    heading along the arc: kappa = dT/d cos(theta - phi) (the analytic law)."""
    p = LinearTowPath(phi=0, T0=10, T1=70, d=10.0)
    x = np.linspace(0.5, 9.5, 2001)
    alpha = np.radians(p.angle(x, 0.0))
    ds = np.diff(x) / np.cos(0.5 * (alpha[1:] + alpha[:-1]))
    kappa_num = np.diff(alpha) / ds
    xm = 0.5 * (x[1:] + x[:-1])
    np.testing.assert_allclose(kappa_num, p.curvature(xm, 0.0), rtol=1e-4)


def test_min_radius():
    p = LinearTowPath(phi=0, T0=0, T1=45, d=10.0)
    # cos is largest at T0 = 0: kappa_max = (pi/4)/10
    assert p.min_radius() == pytest.approx(10.0 / (np.pi / 4))
    # a path that crosses theta - phi = 0 inside the interval peaks there
    q = LinearTowPath(phi=0, T0=-30, T1=30, d=10.0)
    assert q.min_radius() == pytest.approx(10.0 / np.radians(60))
    assert LinearTowPath(0, 20, 20, 5.0).min_radius() == np.inf
    with pytest.raises(ValueError):
        LinearTowPath(0, 0, 45, 0.0)
