"""Skin panels cut by the spar and rib lines, their loads and their batched buckling.

References: isotropic square plate buckling SSSS k = 4, CCCC k = 10.07, shear k = 9.34
(Timoshenko & Gere) through the batched solver; the panel areas sum to the skin area
between the front and rear spars (geometry identity); the panel loads reproduce the
skin's running load across a chordwise cut (statics: the panels' average resultants
times their widths against the integral of the skin resultant along the cut).
"""
import numpy as np
import pytest

from engine import design as spec
from engine.design.presets import load_design
from engine.geometry.substructure import Ribs, Spars
from engine.structures.from_design import build_model, load_vector, planform_of
from engine.structures.panels import PanelGeometry, PanelSet, panel_geometries, panel_states, skin_resultants

E, NU, T = 10e6, 0.3, 0.02
D0 = E * T ** 3 / (12 * (1 - NU ** 2))
DM = D0 * np.array([[1, NU, 0], [NU, 1, 0], [0, 0, (1 - NU) / 2]])
SM = 5 / 6 * E / 2.6 * T * np.eye(2)
SQ = np.array([[-5, -5], [5, -5], [5, 5], [-5, 5]], float)


@pytest.mark.parametrize("bc, N, k_ref, tol", [
    ("SSSS", [-1.0, 0, 0], 4.0, 0.002), ("SSSS", [0, 0, 1.0], 9.34, 0.005),
    ("SSSS", [-1.0, -1.0, 0], 2.0, 0.002), ("CCCC", [-1.0, 0, 0], 10.07, 0.005)])
def test_batched_panel_buckling_closed_forms(bc, N, k_ref, tol):
    ps = PanelSet([PanelGeometry("upper", SQ, 0, 0, 100.0, np.zeros(2))] * 2, order=10, bc=bc)
    lam = ps.buckling(np.array([DM, DM]), np.array([SM, SM]), np.array([N, N], float))
    assert lam[0, 0] * 100 / (np.pi ** 2 * D0) == pytest.approx(k_ref, rel=tol)
    assert lam[1, 0] == lam[0, 0]


def test_tension_cannot_buckle():
    ps = PanelSet([PanelGeometry("upper", SQ, 0, 0, 100.0, np.zeros(2))], order=6)
    assert np.isinf(ps.buckling(np.array([DM]), np.array([SM]), np.array([[10.0, 5.0, 0.0]]))[0, 0])


def wing(order=6):
    d = load_design("henson-tow-steered-wing")
    d["order"] = order
    w = spec.from_dict(d)
    return w, build_model(w), planform_of(w)


def test_panels_conserve_area_and_carry_the_running_load():
    w, model, pf = wing()
    st = w.structure
    spars, ribs = Spars(st.spars.count), Ribs(st.ribs.count)
    geo = panel_geometries(pf, spars, ribs)
    fr = spars.fractions
    box_area = (fr.max() - fr.min()) * pf.area
    up = [g for g in geo if g.surface == "upper"]
    assert sum(g.area for g in up) == pytest.approx(box_area, rel=1e-9)
    pset = PanelSet(geo, order=6)
    q = model.solve(load_vector(model, pf, w.load_cases[0]))
    D, S, N, h = panel_states(model, pset, q[:, None])
    # a chordwise cut through the middle of rib bay j = 2 of the upper skin
    bay = [k for k, g in enumerate(pset.panels) if g.surface == "upper" and g.j == 2]
    y0 = float(np.mean([pset.panels[k].centroid[1] for k in bay]))
    total_panels = 0.0
    for k in bay:
        c = pset.panels[k].corners
        x_front = np.interp(y0, [c[0, 1], c[3, 1]], [c[0, 0], c[3, 0]])
        x_aft = np.interp(y0, [c[1, 1], c[2, 1]], [c[1, 0], c[2, 0]])
        width = x_aft - x_front
        total_panels += N[0, k, 1] * width
    xle, c = float(pf.x_le(np.array([y0]))[0]), float(pf.chord(np.array([y0]))[0])
    xs = np.linspace(xle + fr.min() * c, xle + fr.max() * c, 401)
    ny = skin_resultants(model, q, "upper", xs, np.full_like(xs, y0))[:, 1]
    assert total_panels == pytest.approx(np.trapezoid(ny, xs), rel=0.03)
    # -0.5 psi pushes the wing down: the upper skin is in tension, the lower in compression
    lo = [k for k, g in enumerate(pset.panels) if g.surface == "lower" and g.j == 0]
    assert np.all(N[0, lo, 1] < 0) and np.all(N[0, bay, 1] > 0)
    lam = pset.buckling(D, S, N[0])
    assert np.all(np.isfinite(lam[lo, 0])) and np.all(lam[lo, 0] > 0)


def test_buckling_factor_derivatives_match_differences():
    """d lambda / d(D, S, N) from the buckling mode against central differences, on a
    skewed anisotropic panel under combined compression and shear; and the identity
    sum_c N_c d lambda / d N_c = -lambda (lambda is homogeneous of degree -1 in N)."""
    quad = np.array([[-5, -4], [6, -5], [5, 6], [-4, 5]], float)
    ps = PanelSet([PanelGeometry("upper", quad, 0, 0, 110.0, np.zeros(2))], order=7)
    D = (DM + D0 * np.array([[0.8, 0.1, 0.15], [0.1, 0.2, 0.05], [0.15, 0.05, 0.1]]))[None]
    S = (SM + np.array([[0.0, 0.1], [0.1, 0.3]]) * SM[0, 0])[None]
    N = np.array([[-1.0, -0.3, 0.4]])
    lam, dk, dn = ps.buckling_sensitivity(D, S, N)
    assert lam[0] == pytest.approx(ps.buckling(D, S, N)[0, 0], rel=1e-12)
    assert float(N[0] @ dn[0]) == pytest.approx(-lam[0], rel=1e-8)
    comps = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]
    for c in range(9):
        Dp, Dm, Sp, Sm = D.copy(), D.copy(), S.copy(), S.copy()
        if c < 6:
            i, j = comps[c]
            h = 1e-5 * D0
            for M, s in ((Dp, h), (Dm, -h)):
                M[0, i, j] += s
                if i != j:
                    M[0, j, i] += s
        else:
            i, j = [(0, 0), (0, 1), (1, 1)][c - 6]
            h = 1e-5 * SM[0, 0]
            for M, s in ((Sp, h), (Sm, -h)):
                M[0, i, j] += s
                if i != j:
                    M[0, j, i] += s
        num = (ps.buckling(Dp, Sp, N)[0, 0] - ps.buckling(Dm, Sm, N)[0, 0]) / (2 * h)
        assert dk[0, c] == pytest.approx(num, rel=1e-5, abs=1e-9 * abs(lam[0]) / h), c
    for c in range(3):
        e = np.zeros((1, 3))
        e[0, c] = 1e-6
        num = (ps.buckling(D, S, N + e)[0, 0] - ps.buckling(D, S, N - e)[0, 0]) / 2e-6
        assert dn[0, c] == pytest.approx(num, rel=1e-5), c


def test_batched_unit_matrices_equal_the_generic_assembly():
    """The batched unit matrices of `PanelSet` against the generic Ritz assembly of each
    panel (RitzSpace.stiffness / geometric with a unit constitutive entry, reduced by
    the panel's own null space, bending DOF kept): identical to round-off (1e-12),
    for simply supported and clamped edges on skewed quadrilaterals."""
    from engine.structures.ritz.assembly import RitzSpace
    from engine.structures.ritz.boundary import EDGE_FIELDS, RowBuilder, edge_rows
    quads = [np.array([[-5, -4], [6, -5], [5, 6], [-4, 5]], float), SQ * [1.3, 0.7],
             np.array([[0, 0], [9, 1], [8, 4], [1, 3.5]], float)]
    for bc in ("SSSS", "CCCC", "SCSF"):
        order = 6
        ps = PanelSet([PanelGeometry("upper", q, 0, k, 1.0, np.zeros(2)) for k, q in enumerate(quads)],
                      order=order, bc=bc)
        comps = [(3, 3), (3, 4), (4, 4), (3, 5), (4, 5), (5, 5), (6, 6), (6, 7), (7, 7)]
        K_units, G_units = ps.units.unit_matrices()
        for k, q in enumerate(quads):
            sp = RitzSpace(q, order, quad_order=order + 4)
            rb = RowBuilder(sp)
            for e, b in enumerate(bc):
                for f in EDGE_FIELDS[b]:
                    rb.add(f, edge_rows(sp, e))
            cons = rb.build()
            keep = np.concatenate([np.arange(cons.free_offsets[g], cons.free_offsets[g + 1]) for g in (1, 2, 3)])
            for c, (r, s) in enumerate(comps):
                C = np.zeros((sp.quad.npts, 8, 8))
                C[:, r, s] = C[:, s, r] = 1.0
                ref = cons.reduce(sp.stiffness(C))[np.ix_(keep, keep)]
                assert np.allclose(K_units[k, c], ref, rtol=0, atol=1e-12 * np.abs(ref).max()), (bc, k, c)
            for c in range(3):
                N = np.zeros((sp.quad.npts, 3))
                N[:, c] = 1.0
                ref = cons.reduce(sp.geometric(N))[np.ix_(keep, keep)]
                assert np.allclose(G_units[k, c], ref, rtol=0, atol=1e-12 * np.abs(ref).max()), (bc, k, c)
