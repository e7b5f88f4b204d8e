"""app.review.compare: a steered against a straight design of the same planform, and two
different planforms, through the engine (app.cache.cached_run).

What is checked: every numeric row's difference is candidate − baseline and its % is
100 · difference / |baseline| (None for a zero baseline); the weights are the results'
weights; a self-comparison has all differences 0; the steered and straight designs share
the planform rows (0 difference) and differ in the tip path angle θ1; modes are matched by
the engine's labels (also when the order changes between two planforms); the governing
margin is the result's; better / worse follow the sense of the quantity.
"""
from __future__ import annotations

import copy
import math

import pytest

import engine.design.presets
from app.review.compare import DASH, Row, compare, difference, fmt_difference, fmt_percent


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Designs and results: the steered Henson wing, the same with straight fibres (θ1 = θ0 = 0),
    and the business jet (another planform, with aero)."""
    import app.cache

    app.cache.configure(tmp_path_factory.mktemp("review-cache"))
    steered = engine.design.presets.load_design("henson-tow-steered-wing")
    straight = copy.deepcopy(steered)
    straight["name"] = "Henson wing, straight fibres"
    straight["structure"]["skins"]["upper"]["theta1"] = 0.0
    jet = engine.design.presets.load_design("business-jet")
    return {k: (d, app.cache.cached_run(d)) for k, d in
            (("steered", steered), ("straight", straight), ("jet", jet))}


def _check_arithmetic(comp):
    numeric = [r for r in comp.rows if isinstance(r.baseline, float) and isinstance(r.candidate, float)]
    assert numeric, "no numeric rows"
    for r in numeric:
        assert r.difference == pytest.approx(r.candidate - r.baseline, rel=0, abs=1e-12), r.quantity
        if r.baseline == 0:
            assert r.difference_pct is None, r.quantity
        else:
            assert r.difference_pct == pytest.approx(100 * (r.candidate - r.baseline) / abs(r.baseline)), r.quantity
    for r in comp.rows:
        if r.baseline is None or r.candidate is None or isinstance(r.baseline, str):
            assert r.difference is None and r.difference_pct is None, r.quantity


def test_difference_is_signed_and_percent_of_the_baseline_magnitude():
    assert difference(10.0, 12.5) == (2.5, 25.0)
    assert difference(-0.5, -0.25) == (0.25, 50.0)     # a negative baseline: % of |baseline|
    assert difference(0.0, 1.0) == (1.0, None)         # % undefined at a zero baseline
    assert difference(None, 1.0) == (None, None) and difference(1.0, "x") == (None, None)
    assert difference(float("nan"), 1.0) == (None, None)
    assert fmt_difference(-0.5) == "−0.5" and fmt_difference(2.0) == "+2" and fmt_difference(None) == DASH
    assert fmt_percent(None) == DASH and fmt_percent(12.345) == "+12.3 %"
    assert Row("Weight", "w", "lb", 2.0, 1.0, -1.0, -50.0, "lower").verdict == "better"
    assert Row("Margins", "m", "–", 0.2, 0.1, -0.1, -50.0, "higher").verdict == "worse"
    assert Row("Modes", "f", "Hz", 2.0, 1.0, -1.0, -50.0, None).verdict is None


def test_steered_against_straight_of_the_same_planform(runs):
    (sd, sr), (td, tr) = runs["steered"], runs["straight"]
    comp = compare(td, tr, sd, sr)       # baseline straight, candidate steered
    _check_arithmetic(comp)
    assert comp.same_planform and "Same planform" in comp.notes[0]
    for q in ("semispan", "root chord", "tip chord", "area (half wing)"):
        assert comp.row(q).difference == 0
    theta1 = comp.row("upper skin path θ1 (tip)")
    assert (theta1.baseline, theta1.candidate, theta1.difference) == (0.0, -30.0, -30.0)
    # weights straight from the results
    for key in ("skins", "spars", "ribs", "total"):
        r = comp.row(f"weight: {key}")
        assert (r.baseline, r.candidate) == (tr["weight"][key], sr["weight"][key])
        assert r.unit == "lb" and r.better == "lower"
    # the steering changes the stiffness, not the mass: frequencies move, weights do not
    modes = comp.section("Modes")
    assert len(modes) == 6 and comp.modes_by_label == 6
    assert all("matched by label" in r.note for r in modes)
    assert any(abs(r.difference) > 1e-6 for r in modes)
    assert modes[0].baseline == tr["modes"]["frequencies_hz"][0]
    gov = comp.row("governing margin")
    assert (gov.baseline, gov.candidate) == (tr["margins"]["governing"]["margin"], sr["margins"]["governing"]["margin"])
    assert gov.better == "higher" and gov.verdict == ("better" if gov.difference > 0 else "worse")
    assert comp.row("governing kind").candidate == sr["margins"]["governing"]["kind"]
    tip = comp.row("tip deflection, pressure -0.5 psi")
    case = sr["static"]["cases"][0]["tip"]
    assert tip.candidate == pytest.approx(0.5 * (case["w_le"] + case["w_te"])) and tip.unit == "in"
    assert comp.section("Lift") == [] and comp.section("Flutter") == []     # no aero in these presets


def test_two_planforms(runs):
    (sd, sr), (jd, jr) = runs["steered"], runs["jet"]
    comp = compare(sd, sr, jd, jr)
    _check_arithmetic(comp)
    assert not comp.same_planform and "normalised span" in comp.notes[0]
    semi = comp.row("semispan")
    assert (semi.baseline, semi.candidate, semi.difference) == (192.0, 240.0, 48.0)
    assert semi.difference_pct == pytest.approx(25.0)
    total = comp.row("weight: total")
    assert total.difference == pytest.approx(jr["weight"]["total"] - sr["weight"]["total"])
    assert total.verdict == "worse"                     # the bigger wing is heavier
    # labels: each row compares the candidate mode of the same label, wherever it sits
    jl, jf = jr["modes"]["labels"], jr["modes"]["frequencies_hz"]
    for r in comp.section("Modes"):
        label = r.quantity.split(": ", 1)[1]
        if "matched by label" in r.note:
            j = int(r.note.split()[2].rstrip(",")) - 1
            assert jl[j] == label and r.candidate == jf[j]
    # only the jet has aero: its lift rows have a baseline of None and no difference
    cl = comp.row("CL (elastic)")
    assert cl.baseline is None and cl.candidate == jr["aero"]["CL"] and cl.difference is None
    assert any("baseline has no aero" in n for n in comp.notes)
    # a load case only one design has
    torque = comp.row("tip deflection, tip torque")
    assert torque.candidate is None and "no load case" in torque.note


def test_self_comparison_is_all_zeros(runs):
    jd, jr = runs["jet"]
    comp = compare(jd, jr, jd, jr)
    numeric = [r for r in comp.rows if isinstance(r.baseline, float)]
    assert len(numeric) > 20
    assert all(r.difference == 0 for r in numeric)
    assert all(r.difference_pct in (0.0, None) for r in numeric)
    assert all(r.verdict in (None, "same") for r in comp.rows)
    assert all(r.baseline == r.candidate for r in comp.rows)
    assert comp.modes_by_label == comp.modes_compared


def test_bad_input_is_refused(runs):
    sd, sr = runs["steered"]
    with pytest.raises(ValueError, match="no weight"):
        compare(sd, {"modes": {}}, sd, sr)
    with pytest.raises(ValueError, match="n_modes"):
        compare(sd, sr, sd, sr, n_modes=0)
    with pytest.raises(TypeError, match="design and its engine result"):
        compare(sd, None, sd, sr)


def test_round_trip_through_dict(runs):
    from app.review.compare import Comparison

    (sd, sr), (td, tr) = runs["steered"], runs["straight"]
    comp = compare(sd, sr, td, tr)
    back = Comparison.from_dict(comp.to_dict())
    assert back.rows == comp.rows and back.notes == comp.notes
    assert all(not (isinstance(r.difference, float) and math.isnan(r.difference)) for r in back.rows)


def test_a_lower_skin_given_as_upper(runs):
    """The Design page writes ``"lower": "upper"`` for a lower skin equal to the upper one:
    the lower skin's path angles are the upper's."""
    import app.cache

    sd, (td, tr) = runs["steered"][0], runs["straight"]
    same = copy.deepcopy(sd)
    same["structure"]["skins"]["lower"] = "upper"
    comp = compare(td, tr, same, app.cache.cached_run(same))
    _check_arithmetic(comp)
    lower = comp.row("lower skin path θ1 (tip)")
    assert (lower.baseline, lower.candidate) == (0.0, -30.0)


def _with_flutter(design: dict, steer: float = 0.0) -> dict:
    """``design`` with a short flutter sweep (11 speeds, 4 modes; the Design page's defaults
    otherwise) and its skins' tip path angle θ1 = ``steer`` (deg)."""
    from app.designs.flutter import build_flutter, default_values

    d = copy.deepcopy(design)
    d["analyses"] = list(d["analyses"]) + ["flutter"]
    values = default_values(d.get("flight"))
    values.update({"flutter-n": 11, "flutter-nmodes": 4})
    d["flutter"] = build_flutter(values)
    d["structure"]["skins"]["upper"]["theta1"] = steer
    return d


def test_flutter_rows(runs):
    """The business jet with a flutter sweep, straight against steered skins (θ1 = −20°): the
    flutter speed (ft/s, higher is better), EAS (kt) and frequency (Hz) are the results'."""
    import app.cache

    jd, jr = runs["jet"]
    straight, steered = _with_flutter(jd), _with_flutter(jd, -20.0)
    sr, tr = app.cache.cached_run(straight), app.cache.cached_run(steered)
    comp = compare(straight, sr, steered, tr)
    _check_arithmetic(comp)
    speed = comp.row("flutter speed", "Flutter")
    assert (speed.baseline, speed.candidate) == (sr["flutter"]["speed_ft_s"], tr["flutter"]["speed_ft_s"])
    assert speed.unit == "ft/s" and speed.better == "higher"
    assert speed.verdict == ("better" if speed.difference > 0 else "worse" if speed.difference < 0 else "same")
    assert comp.row("flutter frequency").candidate == tr["flutter"]["frequency_hz"]
    assert comp.row("flutter speed (EAS)").unit == "kt"
    # without a sweep on one side: its flutter rows are empty, no difference
    comp = compare(jd, jr, steered, tr)
    assert comp.row("flutter speed").baseline is None and comp.row("flutter speed").difference is None
