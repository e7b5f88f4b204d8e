"""Static aeroelastic coupling (dissertation section 3.4 / Figure 3-4) and trim.

Checks with their references:
* the iterated fixed point equals the direct solution of the linear coupled system
  (K - A) q = F0 (exact linear algebra, to 1e-6), whatever the relaxation factor;
* the dissertation's condition (Table 4-12) converges in at most 8 iterations;
* trim puts n W / 2 on the half wing (to 1e-9 relative);
* a swept-back wing washes out: its elastic tip twist is nose down and the elastic
  lift at fixed alpha is lower than the rigid lift (classical static aeroelasticity,
  Bisplinghoff, Ashley & Halfman, ch. 8);
* the lattice pressure field exported as a structural load case reproduces the
  coupled solution's deflection when applied with the converged loads.
"""
import copy

import pytest

import engine
from engine import design as spec
from engine.aeroelastic.loads import aero_load_case
from engine.aeroelastic.loop import StaticAeroelastic
from engine.design.flight import flight_condition
from engine.design.presets import load_design
from engine.structures.from_design import build_model, planform_of


def setup(name="henson-tow-steered-wing-aeroelastic", order=6, **flight):
    d = load_design(name)
    d["order"] = order
    d["flight"] = dict(d["flight"], **flight)
    w = spec.from_dict(d)
    return d, w, StaticAeroelastic(build_model(w), planform_of(w), flight_condition(w.flight))


def test_iteration_converges_to_the_direct_solution_for_any_relaxation():
    d, w, sa = setup(vlm={"n_chord": 4, "n_span": 16})
    q_direct = sa.solve_direct()
    tip = sa.tip(q_direct)["w_mid"]
    for omega, aitken in ((1.0, True), (0.5, True), (0.6, False)):
        c = sa.iterate(relaxation=omega, tol=1e-9, max_iter=200) if aitken else \
            StaticAeroelastic(sa.model, sa.planform, flight_condition(dict(d["flight"], coupling={
                "relaxation": omega, "aitken": False}))).iterate(tol=1e-9, max_iter=200)
        assert c.converged
        assert sa.tip(c.q)["w_mid"] == pytest.approx(tip, rel=1e-6)


def test_dissertation_condition_converges_within_eight_iterations():
    r = engine.run(dict(load_design("henson-tow-steered-wing-aeroelastic"), analyses=["aeroelastic"]))
    a = r["aeroelastic"]
    assert a["converged"] and a["iterations"] <= 8
    for key in ("CL", "CDi", "alpha_deg", "lift", "root_bending"):
        assert key in r["aero"] and key in r["aero_rigid"]
    assert set(r["aero"]["span"]) >= {"y", "cl", "ccl_cref"}
    # swept back: wash-out — nose-down tip twist, less lift than rigid at the same alpha
    assert a["tip_twist_deg"] < 0
    assert r["aero"]["lift"] < r["aero_rigid"]["lift"]
    assert a["tip_deflection"] < a["tip_rigid_loads"]["w_mid"]


def test_trim_carries_half_the_load_factor_times_weight():
    d = load_design("business-jet")
    d.update(order=6, analyses=["aeroelastic"])
    r = engine.run(d)
    need = 0.5 * 2.5 * 45000.0
    assert r["aero"]["lift"] == pytest.approx(need, rel=1e-9)
    assert r["aero_rigid"]["lift"] == pytest.approx(need, rel=1e-9)
    # the elastic wing washes out, so it needs more alpha than the rigid one
    assert r["aeroelastic"]["alpha_deg"]["elastic"] > r["aeroelastic"]["alpha_deg"]["rigid"]


def test_exported_pressure_field_is_a_load_case():
    d, w, sa = setup(vlm={"n_chord": 4, "n_span": 16})
    c = sa.iterate(tol=1e-10, max_iter=100)
    case = aero_load_case(c.elastic, "elastic aero")
    d2 = copy.deepcopy(d)
    d2.update(analyses=["static"], load_cases=[case])
    d2.pop("flight")
    r = engine.run(d2)
    assert r["static"]["cases"][0]["tip"]["w_le"] == pytest.approx(sa.tip(c.q)["w_le"], rel=1e-6)


def test_flight_errors_are_clear():
    with pytest.raises(spec.SpecError, match="flight.mach"):
        flight_condition({"mach": 1.2, "alpha_deg": 2})
    with pytest.raises(spec.SpecError, match="trim"):
        flight_condition({"mach": 0.5})
    d = load_design("henson-tow-steered-wing")
    d["analyses"] = ["aero"]
    with pytest.raises(spec.SpecError, match="flight"):
        engine.run(d)


def test_analysis_solution_is_the_exact_coupled_solve_checked_by_the_loop():
    """engine.run's aeroelastic block comes from the exact coupled operators (one
    implementation with the sizing); reference: the independent column-by-column
    assembly of the loop's own fixed point (`StaticAeroelastic.solve_direct`) at a fixed
    alpha, to 1e-8; the loop's converged tip deflection agrees to 10x its tolerance."""
    d, w, sa = setup(vlm={"n_chord": 4, "n_span": 16})
    d2 = dict(d, analyses=["aeroelastic"])
    r = engine.run(d2)
    a = r["aeroelastic"]
    ref = sa.tip(sa.solve_direct())["w_mid"]
    assert a["tip_deflection"] == pytest.approx(ref, rel=1e-8)
    assert a["solution"].startswith("exact coupled operators")
    check = a["loop_check"]
    assert check["converged"] and check["difference"] < 10 * sa.flight.tol
    assert check["tip_deflection"] == pytest.approx(ref, rel=10 * sa.flight.tol)
