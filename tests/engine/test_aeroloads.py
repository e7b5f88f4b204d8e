"""Linear aero-structural operators for sizing (`engine.aeroelastic.operators`) and the elastic
load cases of the optimiser.

References:
* the closed-form elastic solution at a fixed angle of attack equals the direct solve
  of the coupled system (K - A) q = F0 of `StaticAeroelastic.solve_direct` (exact
  linear algebra, 1e-8), and trimmed it equals the converged iterative loop of
  `StaticAeroelastic.iterate` (tol 1e-11: 1e-7 on the tip deflection and alpha);
* rigid loads: the half-wing lift equals the lattice's own Kutta-Joukowski lift at that
  alpha (1e-10), and a trimmed case carries n W / 2 exactly (1e-12);
* the lift requirement g = 1 - L / (n W / 2) by hand from the lattice lift;
* elastic sensitivities (strains through the trimmed and fixed-alpha displacements, the
  lift constraint through the elastic lift) match central differences: relative error
  < 1e-4 for thickness coefficients and < 1e-3 for angles (the issue's tolerances).
"""
import math

import numpy as np
import pytest

from engine import design as spec
from engine.aeroelastic.loop import StaticAeroelastic
from engine.aeroelastic.operators import AeroCase, AeroOperators
from engine.design.flight import flight_condition
from engine.design.presets import load_design
from engine.sizing import SizingOptions, SizingProblem
from engine.structures.from_design import build_model, planform_of


def coupled(name, order=5, **flight):
    d = load_design(name)
    d["order"] = order
    d["flight"] = dict(d["flight"], **flight)
    w = spec.from_dict(d)
    model, pf, fl = build_model(w), planform_of(w), flight_condition(w.flight)
    return model, StaticAeroelastic(model, pf, fl), AeroOperators(model, pf, fl)


def test_fixed_alpha_elastic_solution_equals_the_direct_coupled_solve():
    model, sa, ops = coupled("henson-tow-steered-wing-aeroelastic")
    assert not sa.flight.trimmed
    sol = ops.solve_cases(model.Kr, [AeroCase("a", alpha_deg=sa.flight.alpha_deg)], None)
    q = model.constraints.expand(sol["q"][:, 0])
    q_ref = sa.solve_direct()
    assert np.linalg.norm(q - q_ref) <= 1e-8 * np.linalg.norm(q_ref)


def test_trimmed_elastic_solution_equals_the_converged_loop():
    model, sa, ops = coupled("business-jet")
    W = sa.flight.weight_lb
    n = sa.flight.load_factor
    c = sa.iterate(tol=1e-11, max_iter=400)
    assert c.converged
    sol = ops.solve_cases(model.Kr, [AeroCase("trim", load_factor=n)], W)
    q = model.constraints.expand(sol["q"][:, 0])
    assert sa.tip(q)["w_mid"] == pytest.approx(sa.tip(c.q)["w_mid"], rel=1e-7)
    assert math.degrees(sol["alpha"][0]) == pytest.approx(c.elastic.trim["alpha_deg"], rel=1e-7)
    assert sol["lift"][0] == pytest.approx(0.5 * n * W, rel=1e-12)


def test_rigid_lift_is_the_lattice_lift_and_trim_is_exact():
    model, sa, ops = coupled("business-jet")
    lat, fl = sa.lattice, sa.flight
    sol = ops.solve_cases(model.Kr, [AeroCase("a3", alpha_deg=3.0), AeroCase("n1", load_factor=1.0)],
                          fl.weight_lb, elastic=False)
    ref = lat.solve(3.0, q_psi=fl.q_psi).lift_lbf
    assert sol["lift"][0] == pytest.approx(ref, rel=1e-10)
    assert sol["lift"][1] == pytest.approx(0.5 * fl.weight_lb, rel=1e-12)
    # rigid: the displacements are K^-1 of the lattice loads
    F = ops.B @ sol["a"]
    assert np.allclose(model.Kr @ sol["q"], F, rtol=0, atol=1e-9 * np.abs(F).max())


def test_unreachable_trim_is_a_clear_error():
    model, sa, ops = coupled("business-jet")
    with pytest.raises(ValueError, match="cannot be reached"):
        ops.solve_cases(model.Kr, [AeroCase("n", load_factor=1e6)], sa.flight.weight_lb)


def sizing(loads="elastic", **kw):
    d = load_design("business-jet")
    d["order"] = 5
    opts = dict(family="VAT", n_layers=4, nt=(2, 2), check_points=(3, 4), flutter=False, curvature=False,
                use_design_loads=False, aero_loads=loads)
    opts.update(kw)
    return SizingProblem(d, SizingOptions(**opts))


def test_lift_requirement_by_hand_from_the_lattice():
    p = sizing(loads="rigid", strain=False, alpha_cases=(4.0,), lift_factor=2.5)
    r = p.evaluate(p.initial_x())
    lat, fl = p.aero.lattice, p.aero.flight
    L = lat.solve(4.0, q_psi=fl.q_psi).lift_lbf
    need = 0.5 * 2.5 * 45000.0
    (k,) = [i for i, (nm, _) in enumerate(r["names"]) if nm == "lift"]
    assert r["g"][0] == pytest.approx(1.0 - L / need, rel=1e-10)
    assert r["lift"]["required"] == pytest.approx(need)
    assert r["aero"][0]["alpha_deg"] == pytest.approx(4.0)
    assert np.all(r["dg"][0] == 0.0)                      # rigid lift does not depend on the skins


def test_elastic_lift_is_below_the_rigid_lift_of_a_swept_wing():
    """Swept back: the elastic wing washes out and lifts less at the same alpha
    (Bisplinghoff, Ashley & Halfman ch. 8); the softer the skins, the less lift."""
    pr = sizing(loads="rigid", strain=False, alpha_cases=(4.0,), lift_factor=2.5)
    pe = sizing(loads="elastic", strain=False, alpha_cases=(4.0,), lift_factor=2.5)
    x = pe.initial_x()
    Lr = pr.evaluate(x)["lift"]["lift"][0]
    Le = pe.evaluate(x)["lift"]["lift"][0]
    Le_thin = pe.evaluate(0.7 * x)["lift"]["lift"][0]
    assert Le_thin < Le < Lr


@pytest.mark.parametrize("cases", [dict(load_factors=(2.5, -1.0)),
                                   dict(alpha_cases=(4.0,), lift_factor=2.5)])
def test_elastic_sensitivities_match_central_differences(cases):
    p = sizing(loads="elastic", **cases)
    x = p.initial_x()
    r = p.evaluate(x)
    checked = 0
    for j in range(p.nx):
        h = 2e-5 if j < p.n_t else 1e-3
        e = np.zeros(p.nx)
        e[j] = h
        num = (p.evaluate(x + e, grad=False)["g"] - p.evaluate(x - e, grad=False)["g"]) / (2 * h)
        rows = [int(np.argmax(np.abs(num)))]
        if "lift_factor" in cases:
            rows.append(0)                                   # the lift constraint comes first
        for k in rows:
            if abs(num[k]) < 1e-8:
                continue
            tol = 1e-4 if j < p.n_t else 1e-3
            assert r["dg"][k, j] == pytest.approx(num[k], rel=tol), (cases, j, k)
            checked += 1
    assert checked >= p.nx
