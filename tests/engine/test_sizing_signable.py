"""Sized designs a reviewer can sign: an independent re-check of what the optimiser says.

Our own version of the reviewer's check: re-size Table 6-3 cases 2b and 6b, and 6b with
panel buckling on three spars (business jet, order 8, rigid trimmed loads at +2.5 g and
-1 g), then, outside the optimiser and its parametrisation:

* rebuild the wing from the sized design *file*, load it with the lattice loads of the
  analysis path (`aero_solve` of the lattice trimmed to n W / 2, panel forces through
  `StaticAeroelastic.loads`: not the sizing's closed-form operators), and evaluate the
  strain of every layer of both skins on a 61 x 81 grid per segment (twice as dense as
  the optimiser's own verification): no strain above +0.5 % of the allowable;
* for the buckling case, solve every panel whose factor is below 1.5 again as a single
  panel at Ritz order 14 (converged to < 0.1 % in tests/engine/test_panels.py): no
  factor below 0.99;
* `feasible` must be what that check says, and the result must carry the verification
  (strain worst point, gauge, buckling order and its convergence);
* the mode labels of the sized swept wing: the twist share of each mode, measured
  independently of the labelling (the slope of w normal to the structural box axis
  times the half chord, against w, at 30 stations along the axis), is high for every
  mode labelled torsion and low for the bending ones.
"""
import functools
from dataclasses import replace

import numpy as np
import pytest

from engine import design as D
from engine.aeroelastic.loads import aero_solve
from engine.aeroelastic.loop import StaticAeroelastic
from engine.design.flight import flight_condition
from engine.design.matrix import load_matrix
from engine.geometry.substructure import Ribs, Spars
from engine.sizing import optimize
from engine.sizing.trade import _design, _options
from engine.structures.allowables import strain_constraints
from engine.structures.from_design import build_model, planform_of
from engine.structures.panels import PanelSet, panel_geometries, panel_states

STRAIN_LIMIT = 0.005           # g = strain / allowable - 1
BUCKLING_LIMIT = 0.99
pytestmark = pytest.mark.slow


@functools.lru_cache(maxsize=None)
def _sized(matrix: str, case: str):
    m = load_matrix(matrix)
    c = next(c for c in m["cases"] if c["case"] == case)
    opts = _options(m, c)
    return optimize(_design(m), opts), opts


def _independent_displacements(sized: dict, load_factors):
    """Full Ritz displacements of the rebuilt wing under the rigid lattice loads trimmed at
    each load factor, through the analysis path."""
    w = D.from_dict(sized)
    model, pf = build_model(w), planform_of(w)
    Q = []
    for n in load_factors:
        fl = flight_condition(dict(w.flight, trim={"load_factor": n, "weight_lb": w.flight["trim"]["weight_lb"]}))
        sa = StaticAeroelastic(model, pf, fl)
        Q.append(model.solve(sa.loads(aero_solve(sa.lattice, fl))))
    return model, pf, w, np.column_stack(Q)


def _dense_strain_max(model, Q, allow, n=(61, 81)) -> float:
    worst = -np.inf
    for sp in model.spaces:
        XI, ETA = np.meshgrid(np.linspace(-1, 1, n[0]), np.linspace(-1, 1, n[1]), indexing="ij")
        qf = sp.points(XI.ravel(), ETA.ravel())
        for c in range(Q.shape[1]):
            for ly in model.layer_strains(Q[:, c], qf.x, qf.y):
                worst = max(worst, float(strain_constraints(ly["material"], allow).max()))
    return worst


@pytest.mark.parametrize("matrix, case", [("henson-table-6-3", "2b"), ("henson-table-6-3", "6b")])
def test_strain_sized_designs_hold_everywhere(matrix, case):
    res, opts = _sized(matrix, case)
    model, _, _, Q = _independent_displacements(res.design, opts.load_factors)
    worst = _dense_strain_max(model, Q, opts.allowables)
    v = res.verification
    assert res.feasible and v["passed"]
    assert worst <= STRAIN_LIMIT, f"{case}: strain {100 * worst:+.2f} % of the allowable between the check points"
    # the optimiser's own verification climbs to the field's local maxima from its 31 x 41
    # grid: what it reports bounds every sample of the 61 x 81 grid
    assert v["strain"]["max_g"] >= worst - 1e-9
    assert v["strain"]["max_g"] <= opts.verify_tol
    assert res.constraints["max"]["strain"] == v["strain"]["max_g"]
    assert v["gauge"]["min_g"] <= opts.verify_tol and v["gauge"]["max_g"] <= opts.verify_tol


def test_buckling_sized_design_on_three_spars_holds_at_order_14():
    res, opts = _sized("table-6-3-buckling-3spars", "6b")
    model, pf, w, Q = _independent_displacements(res.design, opts.load_factors)
    assert _dense_strain_max(model, Q, opts.allowables) <= STRAIN_LIMIT
    st = w.structure
    geos = panel_geometries(pf, Spars(st.spars.count, st.spars.positions), Ribs(st.ribs.count, st.ribs.positions))
    pset = PanelSet(geos, order=res.panel_order)
    Dm, S, N, _ = panel_states(model, pset, Q)
    lam = np.array([pset.buckling(Dm, S, N[c])[:, 0] for c in range(Q.shape[1])])
    near = sorted({(c, k) for c, k in zip(*np.nonzero(lam < 1.5))})
    assert near, "a buckling-sized design has panels near their critical load"
    for c, k in near:
        single = PanelSet([geos[k]], order=14)
        lam14 = float(single.buckling(Dm[k:k + 1], S[k:k + 1], N[c][k:k + 1])[0, 0])
        assert lam14 >= BUCKLING_LIMIT, (f"panel {k} ({geos[k].surface}) case {c}: lambda = {lam14:.4f} at order 14 "
                                         f"(sizing order {res.panel_order}: {lam[c, k]:.4f})")
    b = res.verification["buckling"]
    assert res.feasible and b["max_change"] <= opts.panel_convergence
    assert b["check_order"] == res.panel_order + 2 and b["min_factor"] >= 1 - opts.verify_tol
    assert "smeared" in b["stacking"]


def test_an_unverified_design_is_not_feasible():
    """Without refinement and with a coarse check grid, the dense verification still
    decides: a design that exceeds the allowable between check points is infeasible."""
    m = load_matrix("henson-table-6-3")
    c = next(c for c in m["cases"] if c["case"] == "6b")
    opts = replace(_options(m, c), check_points=(3, 4), refine_rounds=0)
    res = optimize(_design(m), opts)
    v = res.verification
    assert v["strain"]["max_g"] > opts.verify_tol         # between the 12 check points
    assert not res.feasible and not v["passed"] and "dense verification" in res.message


def test_mode_labels_of_sized_swept_wings_follow_the_twist_about_the_box_axis():
    from engine.structures.modes import box_axes, mode_labels, mode_participation
    res, _ = _sized("henson-table-6-3", "6b")
    w = D.from_dict(dict(res.design, analyses=["modes"]))
    model, pf = build_model(w), planform_of(w)
    lam, Q = model.modes(10)
    labels = mode_labels([mode_participation(model, Q[:, j]) for j in range(10)])
    (root, tip), = box_axes(model)
    e = (tip - root) / np.linalg.norm(tip - root)
    n = np.array([e[1], -e[0]])
    P = root + np.linspace(0.05, 0.95, 30)[:, None] * (tip - root)
    half = pf.chord(P[:, 1]) / 2
    share = {}
    for j, lab in enumerate(labels):
        wv = model.fields_at(Q[:, j], P[:, 0], P[:, 1])["w"]
        wx, wy = model.slopes_at(Q[:, j], P[:, 0], P[:, 1])
        th = (wx * n[0] + wy * n[1]) * half
        share[lab] = float(np.sum(th ** 2) / (np.sum(th ** 2) + np.sum(wv ** 2)))
    bending = [v for k, v in share.items() if k.endswith("bending")]
    torsion = [v for k, v in share.items() if k.endswith("torsion")]
    assert "3rd bending" in share and "1st torsion" in share
    assert share["1st bending"] < 0.1 and share["2nd bending"] < 0.35 and share["1st torsion"] > 0.95
    assert min(torsion) > 0.6 and max(bending) < 0.5 and max(bending) < min(torsion)
