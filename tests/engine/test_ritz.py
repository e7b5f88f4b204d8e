"""The Ritz core: basis, quadrature, bilinear map, assembly, null-space constraints.

Properties checked (no tolerance tuning: exact identities up to round-off):
basis derivatives against central differences; Gauss rule exact to degree 2n-1;
the bilinear map and its inverse; K annihilates rigid-body motion and is symmetric
positive semi-definite; M reproduces the panel mass; linear in-plane fields are
reproduced exactly on a general quadrilateral (the patch test); null spaces
satisfy their constraints.
"""
import numpy as np
import pytest

from engine.design import Material
from engine.structures.laminate import Laminate, LayerDef, constant_angle
from engine.structures.ritz.assembly import PX, PY, RitzSpace, U, V, W
from engine.structures.ritz.basis import legendre_1d
from engine.structures.ritz.boundary import edge_rows, plate_constraints
from engine.structures.ritz.mapping import BilinearMap
from engine.structures.ritz.quadrature import gauss_1d, gauss_2d

QUAD = [[-5.0, -5.0], [6.0, -4.0], [4.0, 5.0], [-5.0, 4.0]]
MAT = Material(E1=22.15e6, E2=1.38e6, G12=0.86e6, nu12=0.321, G13=0.86e6, G23=0.49e6, density=0.058)


def test_legendre_derivatives_against_differences():
    x = np.linspace(-0.9, 0.9, 7)
    h = 1e-6
    V, dV, d2V = legendre_1d(8, x, derivs=2)
    Vp, Vm = legendre_1d(8, x + h)[0], legendre_1d(8, x - h)[0]
    np.testing.assert_allclose(dV, (Vp - Vm) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(V[:, 2], 0.5 * (3 * x ** 2 - 1), atol=1e-14)
    np.testing.assert_allclose(d2V[:, 3], 15 * x, atol=1e-12)


def test_gauss_rules_exact():
    x, w = gauss_1d(5)
    assert np.sum(w * x ** 8) == pytest.approx(2 / 9, rel=1e-13)
    xi, eta, w2 = gauss_2d(4)
    assert np.sum(w2 * xi ** 6 * eta ** 4) == pytest.approx((2 / 7) * (2 / 5), rel=1e-13)


def test_map_inverse_area_centroid():
    m = BilinearMap(QUAD)
    xi = np.array([-1.0, 0.3, 0.9, -0.7])
    eta = np.array([-1.0, -0.2, 0.5, 0.99])
    xy = m.xy(xi, eta)
    xi2, eta2 = m.inverse(xy[:, 0], xy[:, 1])
    np.testing.assert_allclose(xi2, xi, atol=1e-12)
    np.testing.assert_allclose(eta2, eta, atol=1e-12)
    g, gw = gauss_2d(4)[:2], gauss_2d(4)[2]
    assert np.sum(gw * m.det(*g)) == pytest.approx(m.area(), rel=1e-13)
    with pytest.raises(ValueError, match="outside"):
        m.inverse([20.0], [0.0])
    with pytest.raises(ValueError, match="not invertible"):
        BilinearMap([[0, 0], [0, 1], [1, 1], [1, 0]])  # clockwise


def _space_and_K(order=6):
    sp = RitzSpace(QUAD, order)
    lam = Laminate([LayerDef(0.01, MAT, constant_angle(a)) for a in (0, 45, -45, 90, 30)])
    C = lam.constitutive(sp.quad.x, sp.quad.y)
    return sp, lam, C, sp.stiffness(C)


def test_stiffness_symmetric_psd_and_rigid_modes():
    sp, lam, C, K = _space_and_K()
    np.testing.assert_allclose(K, K.T, atol=1e-9 * np.abs(K).max())
    ev = np.linalg.eigvalsh(K)
    assert ev.min() > -1e-10 * ev.max()
    # rigid-body motions in the polynomial space: u = 1, v = 1, w = 1, in-plane rotation,
    # and rigid tilts w = a x + b y with phi = -grad w; all strain-free
    nb = sp.nb
    P = np.linalg.lstsq(sp.quad.G[0], np.column_stack([np.ones(sp.quad.npts), sp.quad.x, sp.quad.y]),
                        rcond=None)[0]  # coefficients of 1, x, y
    one, X, Y = P.T
    rigid = []
    for f in (U, V, W):
        q = np.zeros(sp.ndof)
        q[f * nb:(f + 1) * nb] = one
        rigid.append(q)
    q = np.zeros(sp.ndof)
    q[U * nb:(U + 1) * nb] = -Y
    q[V * nb:(V + 1) * nb] = X
    rigid.append(q)
    q = np.zeros(sp.ndof)
    q[W * nb:(W + 1) * nb] = X
    q[PX * nb:(PX + 1) * nb] = -one
    rigid.append(q)
    q = np.zeros(sp.ndof)
    q[W * nb:(W + 1) * nb] = Y
    q[PY * nb:(PY + 1) * nb] = -one
    rigid.append(q)
    for q in rigid:
        assert np.abs(K @ q).max() < 1e-6 * np.abs(K).max() * np.abs(q).max()


def test_mass_matrix_reproduces_mass():
    sp, lam, C, K = _space_and_K()
    M = sp.mass(lam.inertia())
    q = np.zeros(sp.ndof)
    q[W * sp.nb] = 1.0  # P0 P0 = 1: unit translation in z
    assert q @ M @ q == pytest.approx(lam.inertia()[0] * sp.map.area(), rel=1e-12)


def test_patch_test_uniform_strain_on_general_quadrilateral():
    """Uniform tractions N on a general quadrilateral: the Ritz solution must be the
    exact uniform strain eps = A^-1 N everywhere (linear u, v are in the space)."""
    from engine.structures.ritz import solvers
    sp, lam, C, K = _space_and_K(5)
    cons, ip = plate_constraints(sp, "FFFF")
    assert ip == "TTTT"
    Nt = np.array([[-120.0, 35.0], [35.0, 60.0]])
    F = sum(sp.edge_traction_load(k, Nt @ sp.edge_normal(k)) for k in range(4))
    # w is free (FFFF): remove it with w = phi = 0 to keep K definite; symmetric-free here
    from engine.structures.ritz.boundary import RowBuilder, rigid_inplane_rows
    rb = RowBuilder(sp)
    rb.add_inplane(*rigid_inplane_rows(sp))
    for f in (W, PX, PY):
        rb.add(f, np.eye(sp.nb))
    cons = rb.build()
    Kr = cons.reduce(K)
    q = cons.expand(solvers.static(solvers.factor(Kr), cons.reduce_vector(F)))
    eps = sp.generalized_strains(q, sp.quad)
    A = lam.abd(np.zeros(1), np.zeros(1))[0][0]
    Bm = lam.abd(np.zeros(1), np.zeros(1))[1][0]
    N = np.einsum("ij,pj->pi", A, eps[:, :3]) + np.einsum("ij,pj->pi", Bm, eps[:, 3:6])
    np.testing.assert_allclose(N, np.tile([-120.0, 60.0, 35.0], (sp.quad.npts, 1)), atol=1e-6 * 120)


def test_null_space_satisfies_edge_constraints():
    sp = RitzSpace(QUAD, 7)
    cons, ip = plate_constraints(sp, "CSFC")
    assert ip == "XTTX"  # cantilever rule: clamped edges also fixed in-plane
    T = cons.T
    for k, fields in ((0, (U, V, W, PX, PY)), (1, (W,)), (3, (U, V, W, PX, PY))):
        R = edge_rows(sp, k, 31)
        for f in fields:
            blk = T[f * sp.nb:(f + 1) * sp.nb]
            assert np.abs(R @ blk).max() < 1e-10
    R = edge_rows(sp, 2, 31)
    assert np.abs(R @ T[W * sp.nb:(W + 1) * sp.nb]).max() > 1e-3  # the free edge is free
