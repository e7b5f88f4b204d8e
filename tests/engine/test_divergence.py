"""Static divergence and the linear-range warnings.

References:
* strip theory for a uniform, straight, clamped wing: q_D = (pi / 2L)^2 GJ / (e c a)
  (Bisplinghoff, Ashley & Halfman, *Aeroelasticity*, sec. 8-2), GJ = G c t^3 / 3 for a
  thin solid plate, e = c/4 (aerodynamic centre at the quarter chord, shear centre at
  mid-chord), a the lift-curve slope.  The lattice's span loading falls off towards the
  tip, where the twist is largest, so its q_D lies *above* strip theory with the 3-D
  slope a = 2 pi AR / (AR + 2): bounds 1.0 .. 1.3 x (0.20 psi here);
* independently of the eigen-solution: near divergence the lift of a linear wing
  grows as 1 / (1 - q / q_D), so 1 / L(q) extrapolated linearly from 0.95 and 0.99 q_D
  to zero must land on q_D (to 0.5 %);
* det(K - A) changes sign at q_D (the LU test used to refuse indefinite solves);
* sweep: forward sweep lowers q_D, aft sweep raises it (bending-torsion coupling).
"""
import json
import math

import pytest
from scipy.linalg import lu_factor

import engine
from engine import cli
from engine import design as D
from engine.aeroelastic.divergence import DivergenceError, beyond_divergence
from engine.aeroelastic.operators import AeroOperators
from engine.design.flight import flight_condition
from engine.design.presets import load_design
from engine.sizing import SizingOptions, SizingProblem
from engine.structures.from_design import build_model, planform_of

E, NU, T, C, L = 10e6, 0.3, 0.25, 12.0, 120.0


def plate(sweep=0.0, order=8, q=0.5, **extra):
    d = {"kind": "wing", "name": "strip plate", "order": order, "analyses": ["aeroelastic"],
         "planform": {"semispan": L, "root_chord": C, "tip_chord": C, "sweep_le_deg": sweep,
                      "airfoils": {"root": {"box": 0.02}, "tip": {"box": 0.02}}},
         "structure": {"kind": "solid", "solid": {"material": {"E": E, "nu": NU, "density": 0.1},
                                                  "thickness": T}},
         "flight": {"mach": 0.0, "density_slug_ft3": 0.0023769, "q_psi": q, "alpha_deg": 1.0,
                    "vlm": {"n_chord": 6, "n_span": 40}}}
    d.update(extra)
    return d


def operators(d):
    w = D.from_dict(d)
    m = build_model(w)
    return m, planform_of(w), AeroOperators(m, planform_of(w), flight_condition(w.flight))


def q_div(d) -> float:
    m, _, ops = operators(d)
    return ops.divergence(m.Kr)["q_psi"]


def test_straight_plate_against_strip_theory_and_order():
    G = E / (2 * (1 + NU))
    GJ = G * C * T ** 3 / 3
    AR = 2 * L / C
    a3d = 2 * math.pi * AR / (AR + 2)
    q_strip = (math.pi / (2 * L)) ** 2 * GJ / (C / 4 * C * a3d)
    qs = [q_div(plate(order=p)) for p in (6, 8, 10)]
    assert q_strip < qs[-1] < 1.3 * q_strip
    # converges from above with the order: 6 -> 8 -> 10 changes 4.3 %, then 1.4 %
    assert qs[0] > qs[1] > qs[2] and abs(qs[2] / qs[1] - 1) < 0.02


def test_lift_grows_as_one_over_one_minus_q_over_q_div():
    d = plate()
    m, pf, ops = operators(d)
    qd = ops.divergence(m.Kr)["q_psi"]
    pts = []
    for f in (0.95, 0.99):
        fl = flight_condition(dict(d["flight"], q_psi=f * qd))
        o = AeroOperators(m, pf, fl)
        pts.append((f * qd, 1.0 / o.solve_cases(m.Kr, [o.flight_case()], None)["lift"][0]))
    (q1, y1), (q2, y2) = pts
    assert q1 - y1 * (q2 - q1) / (y2 - y1) == pytest.approx(qd, rel=5e-3)
    for f, beyond in ((0.999, False), (1.001, True)):
        o = AeroOperators(m, pf, flight_condition(dict(d["flight"], q_psi=f * qd)))
        assert beyond_divergence(lu_factor(m.Kr - o.A)) is beyond
        if beyond:
            with pytest.raises(DivergenceError, match="beyond static divergence"):
                o.solve_cases(m.Kr, [o.flight_case()], None)


def test_sweep_moves_divergence():
    fwd, straight, aft = (q_div(plate(sweep=s)) for s in (-20.0, 0.0, 20.0))
    assert fwd < 0.5 * straight and aft > 10 * straight


def test_analysis_reports_divergence_and_warns_beyond_it():
    qd = q_div(plate(sweep=-20.0))
    below = engine.run(plate(sweep=-20.0, q=0.5 * qd))
    div = below["aeroelastic"]["divergence"]
    assert div["q_psi"] == pytest.approx(qd, rel=1e-9) and div["ratio"] == pytest.approx(2.0, rel=1e-9)
    assert div["speed_ft_s"] == pytest.approx(math.sqrt(2 * qd * 144 / 0.0023769), rel=1e-9)
    assert not any("divergence" in w for w in below["warnings"])
    beyond = engine.run(plate(sweep=-20.0, q=1.2 * qd))
    assert any("beyond static divergence" in w for w in beyond["warnings"])
    assert beyond["aeroelastic"]["divergence"]["ratio"] == pytest.approx(1 / 1.2, rel=1e-9)


def test_elastic_sizing_refuses_a_diverged_wing():
    d = load_design("henson-tow-steered-wing-aeroelastic")
    d["order"] = 5
    d["planform"]["sweep_le_deg"] = -30.0
    d["flight"] = dict(d["flight"], vlm={"n_chord": 4, "n_span": 16})
    w = D.from_dict(d)
    m = build_model(w)
    qd = AeroOperators(m, planform_of(w), flight_condition(w.flight)).divergence(m.Kr)["q_psi"]
    d["flight"] = dict(d["flight"], q_psi=3.0 * qd)
    d["flight"].pop("speed_ft_s", None)
    opts = SizingOptions(family="UD", n_layers=1, nt=(2, 2), check_points=(3, 4), alpha_cases=(5.0,),
                         aero_loads="elastic", use_design_loads=False)
    with pytest.raises(DivergenceError, match="beyond static divergence"):
        SizingProblem(d, opts).initial_x()          # the first evaluation of the start


def test_linearity_warnings_name_the_quantity_and_the_limit(tmp_path, capsys):
    d = load_design("henson-trapezoidal-plate")          # -0.05 psi: a 1777 in tip deflection
    r = engine.run(d)
    assert any("tip deflection" in w and "of the semispan 192 in (limit 10 %)" in w for w in r["warnings"])
    d["limits"] = {"tip_deflection_fraction": 1e3, "tip_twist_deg": 90.0}
    assert not engine.run(d)["warnings"]
    assert D.to_dict(D.from_dict(d))["limits"] == {"tip_deflection_fraction": 1e3, "tip_twist_deg": 90.0}
    d.pop("limits")
    assert "limits" not in D.to_dict(D.from_dict(d))     # older files keep their hash
    with pytest.raises(D.SpecError, match="limits.tip_twist_deg"):
        D.from_dict(dict(d, limits={"tip_twist_deg": -1}))
    f = tmp_path / "plate.json"
    f.write_text(json.dumps(load_design("henson-trapezoidal-plate")))
    assert cli.main(["run", str(f), "--out", str(tmp_path / "r.json")]) == 0
    err = capsys.readouterr().err
    assert err.startswith("warning: static case") and "beyond the range of linear theory" in err
