"""Panel bending stiffness from a stacking sequence (issue 12, item 3).

References: classical lamination theory, D = sum_k Qbar_k (z_k^3 - z_k-1^3) / 3
(Jones, *Mechanics of Composite Materials*, ch. 4), through the plate code's own
`Laminate` (an independent implementation) for the symmetric stack [0/45/-45/90]_s; the
weights of any stacking sum to h^3 / 12; a finely repeated stack tends to the smeared
D = A h^2 / 12; and the exact buckling derivatives with a stacking sequence against
central differences (thickness 1e-4, angles 1e-3 relative)."""
import numpy as np
import pytest

from engine.design import Material
from engine.design.presets import load_design
from engine.sizing import SizingOptions, SizingProblem
from engine.structures.laminate import Laminate, LayerDef, constant_angle
from engine.structures.materials import qbar
from engine.structures.stacking import bending_weights, repeats

MAT = Material(E1=22.15e6, E2=1.38e6, G12=0.86e6, nu12=0.321, G13=0.86e6, G23=0.49e6, density=0.058)
ANGLES = (0.0, 45.0, -45.0, 90.0)
T = np.array([0.12, 0.05, 0.05, 0.03])


def stacked_D(stacking):
    W, _ = bending_weights(T, stacking)
    return sum(qbar(MAT, a) * w for a, w in zip(ANGLES, W))


def test_one_repeat_is_classical_lamination_theory():
    # the outer plies are the first layers (0 deg), the mid-plane ones the last (90 deg):
    # bottom to top 0 / 45 / -45 / 90 | 90 / -45 / 45 / 0, each ply t_k / 2
    plies = [LayerDef(t / 2, MAT, constant_angle(a)) for a, t in zip(ANGLES, T)]
    stack = plies + plies[::-1]
    lam = Laminate(stack)
    A, B, D, _ = lam.abd(np.array([0.0]), np.array([0.0]))
    np.testing.assert_allclose(stacked_D("repeat-1"), D[0], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(B[0], 0.0, atol=1e-6)


def test_weights_sum_and_limit():
    h = T.sum()
    for s in ("smeared", "repeat-1", "repeat-3", "repeat-50"):
        W, dW = bending_weights(T, s)
        assert W.sum() == pytest.approx(h ** 3 / 12, rel=1e-12)
        e = 1e-7
        num = np.array([(bending_weights(T + e * np.eye(4)[j], s)[0]
                         - bending_weights(T - e * np.eye(4)[j], s)[0]) / (2 * e) for j in range(4)]).T
        np.testing.assert_allclose(dW, num, rtol=1e-6, atol=1e-12)
    smeared = stacked_D("smeared")
    assert np.abs(stacked_D("repeat-50") - smeared).max() < 0.02 * np.abs(smeared).max()
    assert np.abs(stacked_D("repeat-1") - smeared).max() > 0.2 * np.abs(smeared).max()   # the choice matters
    with pytest.raises(ValueError, match="repeat-N"):
        repeats("stacked")


def test_a_stacking_sequence_changes_the_sized_problems_buckling():
    """(Its exact derivatives are checked against central differences in
    tests/engine/test_optimize.py::test_panel_buckling_sensitivities_match_differences.)"""
    d = load_design("business-jet")
    d["order"] = 5
    kw = dict(family="VAT", n_layers=4, nt=(2, 2), buckling=True, strain=False, curvature=False,
              load_factors=(2.5,), use_design_loads=False, panel_order=5, starts=None)
    stacked = SizingProblem(d, SizingOptions(stacking="repeat-1", **kw))
    smeared = SizingProblem(d, SizingOptions(**kw))
    x = smeared.initial_x()
    assert smeared.evaluate(x)["buckling_min_factor"] != pytest.approx(stacked.evaluate(x)["buckling_min_factor"],
                                                                       rel=1e-3)


def test_design_file_panels_option_and_results_say_which():
    import engine
    from engine import design as D
    d = load_design("business-jet")
    d.update(analyses=["static"], order=5)
    base = engine.run(d)["margins"]
    assert "smeared stacking" in base["notes"] and base["panels"] == {"stacking": "smeared", "order": 7}
    assert "panels" not in D.to_dict(D.from_dict(d))                  # older files keep their hash
    d["panels"] = {"stacking": "repeat-1", "order": 9}
    m = engine.run(d)["margins"]
    assert "repeat-1 stacking" in m["notes"] and "Ritz order 9" in m["notes"]
    # the choice changes answers (at order 6: min margin +0.49 smeared, -0.05 as [0/45/-45/90]_s)
    assert base["cases"][0]["buckling"]["min_margin"] != pytest.approx(m["cases"][0]["buckling"]["min_margin"],
                                                                       rel=0.05)
    with pytest.raises(D.SpecError, match="panels.stacking"):
        D.from_dict(dict(d, panels={"stacking": "layered"}))


def test_screened_buckling_at_a_raised_order_keeps_exact_derivatives():
    """Above the starting panel order only the panels near critical are solved again
    (engine.sizing.panels.PANEL_SCREEN); their factors equal a full solve at that order,
    the others keep the starting-order value, and the derivatives stay exact."""
    from engine.sizing.panels import PANEL_SCREEN
    d = load_design("business-jet")
    d["order"] = 5
    p = SizingProblem(d, SizingOptions(family="VAT", n_layers=4, nt=(2, 2), buckling=True, strain=False,
                                       curvature=False, load_factors=(2.5,), use_design_loads=False,
                                       panel_order=5, starts=None))
    x = p.initial_x()
    lam5 = p.evaluate(x, grad=False)["buckling_min_factor"]
    p.set_panel_order(9)
    r = p.evaluate(x)
    assert r["buckling_min_factor"] <= lam5                    # nested bases: the factor falls
    Qr = p.cons.reduce_vector(r["q"])
    full = p.pset                                              # every panel at order 9, unscreened
    lam_s = p.panel_buckling(x, Qr)[0]
    p.pset_base = p.pset = full                                # (no screening: a full solve)
    lam_f = p.panel_buckling(x, Qr)[0]
    near = lam_f < 2.0
    np.testing.assert_allclose(lam_s[near], lam_f[near], rtol=1e-12)
    assert np.all(lam_s >= lam_f - 1e-9) and np.all(lam_s[lam_s >= PANEL_SCREEN] >= PANEL_SCREEN)
    p.set_panel_order(9)
    p.pset_base = SizingProblem(d, p.opts).pset_base          # screening on again
    r = p.evaluate(x)
    k = int(np.argmax(r["g"]))
    for j in (0, 3, p.n_t, p.nx - 1):
        h = 2e-5 if j < p.n_t else 1e-3
        e = np.zeros(p.nx)
        e[j] = h
        num = (p.evaluate(x + e, grad=False)["g"][k] - p.evaluate(x - e, grad=False)["g"][k]) / (2 * h)
        assert r["dg"][k, j] == pytest.approx(num, rel=1e-4 if j < p.n_t else 1e-3, abs=1e-7), j
