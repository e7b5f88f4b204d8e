"""The wing design page: inputs -> design file (app.designs), the shareable link, the
figures, and the real app in headless Chromium against the real engine.  (Designs with
skins the inputs cannot show — the Optimise page's sized designs — are tested in
tests/app/test_design_sized_skins.py.)

Physics the page must not distort, checked in the browser: the first frequency the
page shows for a preset is the engine's own (to the 5 significant digits printed), and
it changes when the sweep or the spar count changes (a swept-back wing's bending
frequency drops with sweep: the structural span grows as 1/cos(sweep)).

The browser test measures the round trip of a slider change, cold (a design never
solved) and cached (back to one solved before), from the key press on the slider to
(a) the status showing the new result and (b) every callback finished (figures drawn);
it prints them (run with -s) and writes them to /tmp/steerwing-design-timings.json.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

import engine
import engine.design
import engine.design.presets
from app.designs import builder, fields, files, form_values, kept_skins, presets

from . import ui

# ------------------------------------------------------------------ helpers


def _default_values():
    values, template = form_values.values_from_design(presets.default_design())
    return values, template


def _layers(design, which="upper"):
    return design["structure"]["skins"][which]["layers"]


# ------------------------------------------------------------ design builder

def test_the_preset_menu_lists_every_wing_preset():
    options = dict(presets.preset_options())
    assert set(options) == set(presets.wing_presets()) and "henson-tow-steered-wing" in options
    for name in (presets.DEFAULT_PRESET, "business-jet", "henson-core-filled-wing", "henson-trapezoidal-plate"):
        assert options[name] is None, f"{name}: {options[name]}"


@pytest.mark.parametrize("name", [n for n, reason in presets.preset_options() if reason is None])
def test_every_wing_preset_round_trips_through_the_inputs(name):
    """Preset -> inputs -> design is the preset itself (same hash, so the cache and the
    CLI agree with the page)."""
    preset = engine.design.presets.load_design(name)
    built, values, template = files.check_design(preset)
    assert engine.design.design_hash(built) == engine.design.design_hash(preset)
    again = builder.build_design(*form_values.values_from_design(built))
    assert engine.design.design_hash(again) == engine.design.design_hash(built)


def test_ply_percentages_always_sum_to_100_percent():
    values, template = _default_values()
    for p0, p45 in [(60, 30), (33.3333, 50), (0, 100), (100, 0), (25, 25), (12.5, 37.5)]:
        values.update({"p0": p0, "p45": p45, "t-root": 0.2, "t-tip": 0.08})
        design = builder.build_design(values, template)
        layers = _layers(design)
        assert {ly["phi"] for ly in layers} <= {0, 45, -45, 90}
        for end, total in (("root", 0.2), ("tip", 0.08)):
            t = {ly["phi"]: ly["thickness"][end] for ly in layers}
            assert sum(t.values()) == pytest.approx(total, abs=4e-6)  # layers to 1e-6 in
            assert 100 * t.get(0, 0) / total == pytest.approx(p0, abs=1e-3)
            assert t.get(45, 0) == t.get(-45, 0)  # ±45 split equally
            assert 100 * t.get(90, 0) / total == pytest.approx(100 - p0 - p45, abs=1e-3)
        assert all(ly["thickness"]["root"] > 0 for ly in layers)  # 0 % layers left out
        engine.design.from_dict(design)
    assert fields.ply_percentages(60, 30) == {0.0: 60, 45.0: 15, -45.0: 15, 90.0: 10}
    values.update({"p0": 70, "p45": 40})
    with pytest.raises(fields.FormError, match="exceed 100 %"):
        builder.build_design(values, template)


def test_lower_equals_upper_toggle():
    values, template = _default_values()
    values.update({"lower-same": ["same"], "lower-theta0": 10, "lower-theta1": 20})
    same = builder.build_design(values, template)
    assert same["structure"]["skins"]["lower"] == "upper"

    values["lower-same"] = []
    own = builder.build_design(values, template)
    lower = own["structure"]["skins"]["lower"]
    assert (lower["theta0"], lower["theta1"]) == (10, 20)
    assert lower["layers"] == _layers(own)  # the skins share the layers
    assert engine.design.design_hash(own) != engine.design.design_hash(same)
    engine.design.from_dict(own)
    # a design with its own lower skin comes back with the toggle off
    back, _ = form_values.values_from_design(own)
    assert back["lower-same"] == [] and (back["lower-theta0"], back["lower-theta1"]) == (10, 20)


def test_member_positions_default_to_even_spacing_or_follow_the_list():
    from engine.geometry.substructure import Ribs, Spars

    values, template = _default_values()
    values.update({"nspars": 4, "spar-positions": "", "nribs": 6, "rib-positions": " "})
    design = builder.build_design(values, template)
    st = design["structure"]
    assert "positions" not in st["spars"] and "positions" not in st["ribs"]
    canon = engine.design.to_dict(engine.design.from_dict(design))["structure"]
    assert canon["spars"]["count"] == 4 and canon["ribs"]["count"] == 6
    np.testing.assert_allclose(Spars(4).fractions, [0.2, 0.4, 0.6, 0.8])  # k/(n + 1)
    np.testing.assert_allclose(Ribs(6).fractions, np.linspace(0, 1, 6))  # root to tip

    values.update({"spar-positions": "0.15, 0.4 0.6;0.75", "rib-positions": "0,0.2,0.4,0.6,0.8,1"})
    design = builder.build_design(values, template)
    assert design["structure"]["spars"]["positions"] == [0.15, 0.4, 0.6, 0.75]
    assert design["structure"]["ribs"]["positions"] == [0, 0.2, 0.4, 0.6, 0.8, 1]
    engine.design.from_dict(design)

    for text, message in [("0.2, 0.4, 0.6", r"3 value\(s\) for 4"), ("0.2, 0.1, 0.6, 0.8", "increase"),
                          ("0.2, 0.4, 0.6, 1.2", "fraction from 0 to 1"),
                          ("0.2, x, 0.6, 0.8", "not a number")]:
        values["spar-positions"] = text
        with pytest.raises(fields.FormError, match=message):
            builder.build_design(values, template)


def test_inputs_outside_their_bounds_name_the_input_and_unit():
    values, template = _default_values()
    for key, bad, message in [("sweep", 60, r"Leading-edge sweep \(deg\): 60 is outside -10 to 50"),
                              ("semispan", None, r"Semispan \(in\): enter a number from 60 to 600"),
                              ("nspars", 2.5, "whole number"), ("order", 15, "outside 4 to 14"),
                              ("taper", "abc", "not a number")]:
        v = dict(values, **{key: bad})
        with pytest.raises(fields.FormError, match=message):
            builder.build_design(v, template)
    v = dict(values, **{"airfoil-root": "24x2"})
    with pytest.raises(fields.FormError, match="not a NACA 4-digit code"):
        builder.build_design(v, template)


def test_sections_are_naca_codes_scaled_to_the_thickness_inputs():
    values, template = _default_values()
    values.update({"airfoil-root": "2412", "tc-root": 0.12, "airfoil-tip": "naca 2412", "tc-tip": 0.09})
    af = builder.build_design(values, template)["planform"]["airfoils"]
    assert af["root"] == "NACA2412"                      # the code's own t/c: no scaling
    assert af["tip"] == {"naca": "2412", "tc": 0.09}     # camber of 2412, t/c 0.09
    values.update({"airfoil-root": "box", "tc-root": 0.08})
    design = builder.build_design(values, template)
    assert design["planform"]["airfoils"]["root"] == {"box": 0.08}
    from engine.geometry.planform import Planform

    pf = Planform.from_dict(design["planform"])
    assert pf.tc([0.0, pf.semispan]) == pytest.approx([0.08, 0.09])


# ------------------------------------------------------------ files and links

def test_shared_link_round_trip_restores_the_design():
    values, template = _default_values()
    values.update({"sweep": 22.5, "nspars": 7, "lower-same": [], "lower-theta0": -5,
                   "lower-theta1": 15, "name": "link test ± unicode"})
    design = builder.build_design(values, template)
    token = files.encode_design(design)
    assert set(token) <= set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_")
    assert len(token) < 2500  # a design file fits a link comfortably
    assert files.decode_design(token) == design
    restored, back, _ = files.check_design(files.decode_design(token))
    assert engine.design.design_hash(restored) == engine.design.design_hash(design)
    assert back["sweep"] == 22.5 and back["nspars"] == 7 and back["lower-same"] == []
    assert files.encode_design(design) == token  # deterministic (key-sorted canonical JSON)


@pytest.mark.parametrize("token, message", [
    ("", "no design"), ("not base64 !!", "URL-safe base64"), ("AAAA", "compressed"),
    (None, "no design"),
])
def test_damaged_links_are_rejected_with_a_message(token, message):
    with pytest.raises(fields.DesignFileError, match=message):
        files.decode_design(token)


def test_truncated_and_foreign_links_are_rejected():
    design = presets.default_design()
    token = files.encode_design(design)
    with pytest.raises(fields.DesignFileError):
        files.decode_design(token[: len(token) // 2])
    import base64
    import zlib

    plate = base64.urlsafe_b64encode(zlib.compress(b'{"kind": "plate"}')).decode().rstrip("=")
    with pytest.raises(fields.DesignFileError, match="not a wing"):
        files.check_design(files.decode_design(plate))


def test_uploaded_files_bad_json_spec_errors_and_unsupported_features():
    import base64

    with pytest.raises(fields.DesignFileError, match=r"not valid JSON: .* line 1, column 2"):
        files.read_design_file("data:application/json;base64," + base64.b64encode(b"{oops").decode(), "bad.json")
    good = json.dumps(presets.default_design()).encode()
    assert files.read_design_file("data:application/json;base64," + base64.b64encode(good).decode()) \
        == presets.default_design()
    bad = presets.default_design()
    bad["planform"]["semispan"] = -5
    with pytest.raises(fields.DesignFileError, match="invalid design"):
        files.check_design(bad)
    # skins the inputs cannot show are kept as they are (tests/app/test_design_sized_skins.py)
    steered = presets.default_design()
    steered["structure"]["skins"]["upper"]["layers"][0].update({"theta0": 0, "theta1": 10})
    kept, _values, template = files.check_design(steered)
    assert kept["structure"]["skins"]["upper"] == steered["structure"]["skins"]["upper"]
    assert "its own path" in kept_skins.sized_skins(template)["reason"]
    afile = presets.default_design()
    afile["planform"]["airfoils"]["root"] = {"file": "/etc/passwd"}
    with pytest.raises(fields.DesignFileError, match="no airfoil files"):
        files.check_design(afile)  # screened before anything reads the file
    far = presets.default_design()
    far["planform"]["sweep_le_deg"] = 60
    with pytest.raises(fields.DesignFileError, match="outside the page's ranges"):
        files.check_design(far)
    assert files.design_filename({"name": "Henson wing (Tables 4-1/4-3)"}) == "Henson-wing-Tables-4-1-4-3.json"


# ------------------------------------------------------------------ figures

def test_tow_paths_follow_the_path_law_and_stay_on_the_planform():
    from app.wing_figures import planform
    from engine.geometry.planform import Planform

    pf = Planform.from_dict({"semispan": 192, "root_chord": 72, "tip_chord": 35, "sweep_le_deg": 30})
    curves = planform.tow_path_curves(pf, 0.0, -30.0)
    assert len(curves) >= 8
    for c in curves:
        x, y, th = c["x"], c["y"], c["theta"]
        assert np.all(x >= pf.x_le(y) - 1e-6) and np.all(x <= pf.x_te(y) + 1e-6)
        np.testing.assert_allclose(th, -30.0 * y / 192, atol=1e-9)
        # dx/dy = -tan(theta): central differences of the drawn path (interior samples)
        if len(y) > 4:
            dxdy = np.diff(x[1:-1]) / np.diff(y[1:-1])
            mid = 0.5 * (th[1:-2] + th[2:-1])
            np.testing.assert_allclose(dxdy, -np.tan(np.radians(mid)), atol=2e-3)
    # straight fibres along +y: the paths are lines of constant x
    for c in planform.tow_path_curves(pf, 0.0, 0.0):
        np.testing.assert_allclose(c["x"], c["x"][0], atol=1e-9)


def test_result_figures_carry_units_and_the_engine_numbers():
    from app.wing_figures import modes, planform, static, weight

    design = presets.default_design()
    design["order"] = 5  # quick
    result = engine.run(design)
    fig = planform.planform_figure(design)
    names = [t.name or "" for t in fig.data]
    assert "spars (5)" in names and "ribs (10)" in names
    assert any("tow paths" in n for n in names)
    assert fig.layout.xaxis.title.text == "y, spanwise (in)" and fig.layout.yaxis.scaleanchor == "x"

    fig = modes.mode_figure(result, 1, "3d")
    assert fig.data[0].type == "surface"
    assert modes.mode_figure(result, 1).data[0].type == "heatmap"    # the plan view, by default
    f2 = result["modes"]["frequencies_hz"][1]
    assert f"{f2:.4g} Hz" in fig.layout.title.text and result["modes"]["labels"][1] in fig.layout.title.text

    fig = weight.weight_figure(result)
    total = result["weight"]["total"]
    assert sum(fig.data[0].y) == pytest.approx(total, rel=1e-9)
    assert f"{total:.1f} lb" in fig.layout.title.text and fig.layout.yaxis.title.text == "weight (lb)"

    fig = static.static_figure(result, 0)
    assert fig.data[0].type == "heatmap" and fig.data[0].colorbar.title.text == "w (in)"
    assert fig.data[0].zmin == -fig.data[0].zmax and fig.data[0].colorscale  # diverging, 0 centred
    z = np.array(fig.data[0].z, dtype=float)
    w_tip = result["static"]["cases"][0]["tip"]
    assert np.nanmin(z) == pytest.approx(min(w_tip["w_le"], w_tip["w_te"]), rel=0.05)
    assert "twist" in fig.layout.title.text


def test_run_callback_keeps_the_last_good_design_on_an_error(dash_app):
    import dash

    import app.pages.design as page

    values, template = _default_values()
    ok = page.run_design(values=values, template=template)
    assert ok["error_hidden"] and ok["current"]["design"]["name"] == values["name"]
    assert "?d=" in ok["share"]
    bad = page.run_design(values=dict(values, sweep=75), template=template)
    assert not bad["error_hidden"] and bad["current"] is dash.no_update
    assert bad["status"] is dash.no_update and bad["table"] is dash.no_update
    saved = page.save_design(1, ok["current"])
    assert json.loads(saved["content"]) == ok["current"]["design"]
    assert saved["filename"].endswith(".json")


def test_flight_inputs_build_the_flight_dict():
    jet = engine.design.presets.load_design("business-jet")
    values, template = form_values.values_from_design(jet)
    assert values["aeroelastic"] == ["on"] and values["mach"] == 0.8
    assert (values["atmosphere"], values["density"]) == ("density", 0.002377)
    assert (values["flight-mode"], values["load-factor"], values["weight"]) == ("trim", 2.5, 45000)
    design = builder.build_design(values, template)
    assert design["flight"] == jet["flight"] and "aeroelastic" in design["analyses"]
    # altitude and a fixed alpha; the lattice settings stay
    values.update({"atmosphere": "altitude", "altitude": 35000, "flight-mode": "alpha", "alpha": 3})
    fl = builder.build_design(values, template)["flight"]
    assert fl == {"mach": 0.8, "altitude_ft": 35000, "alpha_deg": 3, "vlm": jet["flight"]["vlm"]}
    engine.design.from_dict(builder.build_design(values, template))
    # off: no flight analysis
    values["aeroelastic"] = []
    assert "aeroelastic" not in builder.build_design(values, template)["analyses"]
    with pytest.raises(fields.FormError, match=r"Mach number: 0.97 is outside 0 to 0.95"):
        builder.build_design(dict(values, aeroelastic=["on"], mach=0.97), template)
    # the tow-steered wing has none: the box is off, the defaults sensible, no flight dict
    values, template = _default_values()
    assert values["aeroelastic"] == [] and 0 <= values["mach"] <= 0.95
    design = builder.build_design(values, template)
    assert "flight" not in design and "aeroelastic" not in design["analyses"]
    design = builder.build_design(dict(values, aeroelastic=["on"]), template)
    assert design["flight"]["altitude_ft"] == values["altitude"] and "aeroelastic" in design["analyses"]
    engine.design.from_dict(design)


def test_elliptic_reference_carries_the_same_lift_and_margin_colours():
    from app.wing_figures import lift, margins

    s = 200.0
    y = s * 0.5 * (1 - np.cos(np.pi * (np.arange(40) + 0.5) / 40))  # strip centres
    ccl = 0.3 * (1 - y / s) + 0.1
    ell = lift.elliptic_reference(y, ccl, s)
    assert lift.span_integral(y, ell, s) == pytest.approx(lift.span_integral(y, ccl, s), rel=1e-2)
    assert np.all(np.diff(ell) <= 1e-12)  # falls towards the tip
    exact = 0.5 * np.sqrt(1 - (y / s) ** 2)
    np.testing.assert_allclose(lift.elliptic_reference(y, exact, s), exact, rtol=2e-3)
    assert margins.margin_colour(None) == margins.NO_BUCKLING
    assert margins.margin_colour(-5) == margins.margin_colour(-1) == "#7f0000"   # clamped
    assert margins.margin_colour(9) == margins.margin_colour(2) == "#1d5f8a"
    r, g, b = (int(margins.margin_colour(-0.2)[k:k + 2], 16) for k in (1, 3, 5))
    assert r > g + 40 and r > b + 40                                   # negative: red
    r, g, b = (int(margins.margin_colour(0.5)[k:k + 2], 16) for k in (1, 3, 5))
    assert g > r                                                       # positive: not red


def test_lift_and_margin_figures_show_the_engine_numbers():
    from app import design_views
    from app.wing_figures import lift, margins

    r = engine.run(engine.design.presets.load_design("business-jet"))
    fig = lift.lift_figure(r)
    names = [t.name for t in fig.data]
    assert {"c·cl/c_ref, rigid", "c·cl/c_ref, elastic", "cl, rigid", "cl, elastic",
            "elliptic, same lift"} <= set(names)
    dashes = {t.name: t.line.dash for t in fig.data}
    assert dashes["cl, rigid"] == "dash" and dashes["cl, elastic"] == "solid"
    assert fig.layout.xaxis2.title.text == "y, spanwise (in)"
    caption = str(design_views.lift_caption(r))
    # the trim warning is the caution box's (r["warnings"]), not repeated under the lift figure
    assert any("linear-range" in w for w in r["warnings"]) and "linear-range" not in caption
    i = margins.critical_case(r)
    case = r["margins"]["cases"][i]
    assert case["name"] == "elastic aero loads"
    k = margins.critical_layer(case)
    fig = margins.strain_margin_figure(r, i, k)
    assert f"min {case['strain']['layers'][k]['min_margin']:+.3f}" in fig.layout.title.text
    assert (fig.data[0].zmin, fig.data[0].zmax) == margins.MARGIN_RANGE
    fig = margins.buckling_figure(r, i, "upper")
    up = [p["margin"] for p in case["buckling"]["panels"]
          if p["surface"] == "upper" and p["margin"] is not None]
    assert f"min {min(up):+.3f}" in fig.layout.title.text
    opts = design_views.margin_case_options(r)
    assert [o["name"] for o in opts] == [c["name"] for c in r["margins"]["cases"]]


def test_the_engine_warnings_and_divergence_are_shown_as_the_engine_returns_them():
    """Every line of ``results["warnings"]`` in the caution box (none without warnings),
    and the divergence q (psi) and speed (ft/s) of the aeroelastic block in the caption."""
    from app import design_views

    plate = engine.run(engine.design.presets.load_design("henson-trapezoidal-plate"))
    assert plate["warnings"]                       # the engine flags the plate's tip deflection
    box = design_views.warnings_box(plate)
    assert box.id == "design-warnings" and "warning-badge" in box.className
    text = str(box)
    for line in plate["warnings"]:
        assert line in text
    assert "1 engine warning: check this result" in text
    assert design_views.warnings_box({"warnings": []}) is None
    assert design_views.warnings_box({}) is None
    assert design_views.divergence_text(plate) is None         # no aeroelastic result

    two = {"warnings": ["a: beyond the range of linear theory", "b: close to static divergence"]}
    text = str(design_views.warnings_box(two))
    assert "2 engine warnings" in text and text.count("Li(") == 2

    res = {"aeroelastic": {"divergence": {"q_psi": 1.2345, "ratio": 1.1, "speed_ft_s": 812.34,
                                          "eas_ft_s": 700.0, "margin": 0.1}}}
    assert design_views.divergence_text(res) == (
        "Divergence: q_D = 1.234 psi (1.1 × flight q), V_D = 812.3 ft/s (700 ft/s EAS)")
    none = {"aeroelastic": {"divergence": {"q_psi": None, "ratio": None, "speed_ft_s": None,
                                           "eas_ft_s": None, "margin": None}}}
    assert "no static divergence root" in design_views.divergence_text(none)
    jet = engine.run(engine.design.presets.load_design("business-jet"))
    div = jet["aeroelastic"]["divergence"]
    caption = str(design_views.lift_caption(jet))
    assert "design-divergence" in caption
    assert f"q_D = {design_views.fmt(div['q_psi'])} psi" in caption
    assert f"V_D = {design_views.fmt(div['speed_ft_s'])} ft/s" in caption
    assert f"({design_views.fmt(div['ratio'])} × flight q)" in caption


# ------------------------------------------------------------------ browser

TIMINGS_FILE = Path("/tmp/steerwing-design-timings.json")


def _text(dash_duo, selector):
    els = dash_duo.find_elements(selector)
    return els[0].text if els else ""


def _f1(dash_duo):
    try:
        return float(_text(dash_duo, "#design-modes-table td.freq"))
    except ValueError:
        return None


def _type(dash_duo, selector, value):
    from selenium.webdriver.common.keys import Keys

    el = dash_duo.find_element(selector)
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", el)
    el.click()
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(Keys.DELETE)
    el.send_keys(str(value))
    el.send_keys(Keys.ENTER)


def _value(dash_duo, selector):
    return dash_duo.find_element(selector).get_attribute("value")


def _plot(dash_duo, graph_id, script):
    return dash_duo.driver.execute_script(
        "const g = document.querySelector(arguments[0] + ' .js-plotly-plot');"
        "if (!g || !g._fullData) return null;" + script, f"#{graph_id}")


def _tip_le_x(dash_duo):
    """x (in) of the tip LE in the drawn planform outline (the trace named 'outline')."""
    return _plot(dash_duo, "design-planform-fig",
                 "const t = g._fullData.find(t => t.name === 'outline');"
                 "if (!t) return null; const i = Array.from(t.customdata).indexOf('tip LE');"
                 "return i < 0 ? null : t.y[i];")


def _idle_js():
    return ("const s = window.store && window.store.getState().callbacks;"
            "return !!s && ['requested','prioritized','blocked','executing','watched','executed']"
            ".every(k => !s[k] || s[k].length === 0);")


def _wait_idle(dash_duo, timeout=40):
    from dash.testing.wait import until

    until(lambda: dash_duo.driver.execute_script(_idle_js()), timeout=timeout,
          msg="callbacks did not finish")


def _slider_round_trip(dash_duo, key):
    """ms from a key press on the sweep slider to the new status and to all callbacks done."""
    before = _text(dash_duo, "#design-status")
    dash_duo.driver.execute_script(
        "window.__swT0 = null; document.addEventListener('keydown', () => {"
        " if (window.__swT0 === null) window.__swT0 = performance.now(); }, {capture: true, once: true});")
    dash_duo.find_element("#design-sweep [role=slider]").send_keys(key)
    return dash_duo.driver.execute_async_script(
        """
        const before = arguments[0], done = arguments[arguments.length - 1];
        const idle = () => { %s };
        let tStatus = null;
        const t = () => document.querySelector('#design-status').innerText;
        (function poll() {
            const now = performance.now();
            if (window.__swT0 !== null && tStatus === null && t() !== before) tStatus = now;
            if (tStatus !== null && idle()) {
                done({status_ms: tStatus - window.__swT0, idle_ms: now - window.__swT0}); return;
            }
            if (window.__swT0 !== null && now - window.__swT0 > 30000) { done(null); return; }
            setTimeout(poll, 4);
        })();
        """ % _idle_js(), before)


@pytest.mark.browser
def test_design_page_sliders_sweep_spars_and_timing(dash_duo, dash_app):
    from dash.testing.wait import until
    from selenium.webdriver.common.keys import Keys

    dash_duo.driver.set_script_timeout(40)
    t_start = time.perf_counter()
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    dash_duo.wait_for_element("#design-modes-table", timeout=40)
    until(lambda: _f1(dash_duo) is not None and _tip_le_x(dash_duo) is not None, timeout=40,
          msg="no frequencies or planform")
    _wait_idle(dash_duo)
    t_first = time.perf_counter() - t_start

    preset = engine.run(engine.design.presets.load_design(presets.DEFAULT_PRESET))
    f1 = _f1(dash_duo)
    assert f1 == pytest.approx(preset["modes"]["frequencies_hz"][0], rel=1e-4)
    assert _text(dash_duo, "#design-dof") == str(preset["dof"])
    assert _text(dash_duo, "#design-time").endswith(" s")
    assert not dash_duo.find_element("#design-error").is_displayed()
    assert _tip_le_x(dash_duo) == pytest.approx(192 * math.tan(math.radians(30)), abs=0.05)
    assert (_plot(dash_duo, "design-mode-fig", "return g._fullData[0].type;") == "heatmap")  # plan view
    assert "Hz" in _plot(dash_duo, "design-mode-fig", "return g.layout.title.text;")
    assert _plot(dash_duo, "design-static-fig", "return g._fullData[0].type;") == "heatmap"
    assert "lb" in _plot(dash_duo, "design-weight-fig", "return g.layout.title.text;")
    assert "Aeroelastic" in (_plot(dash_duo, "design-lift-fig",
                                   "return g.layout.annotations[0].text;") or "")
    assert dash_duo.find_element("#design-aeroelastic input").is_selected() is False

    # slider round trips: cold (new sweep), cached (back), cached, cold
    timings = {"first_load_s": round(t_first, 2)}
    steps = [("cold", Keys.ARROW_RIGHT), ("cached", Keys.ARROW_LEFT), ("cached", Keys.ARROW_RIGHT),
             ("cold", Keys.ARROW_RIGHT)]
    for kind, key in steps:
        rt = _slider_round_trip(dash_duo, key)
        assert rt is not None, "the slider change did not come back"
        timings.setdefault(kind, []).append({k: round(v) for k, v in rt.items()})
    assert _value(dash_duo, "#design-sweep-input") == "31"
    # the same with the aeroelastic solution (trimmed lattice loads, coupled loop) on
    dash_duo.driver.execute_script("arguments[0].click();",
                                   dash_duo.find_element("#design-aeroelastic input"))
    until(lambda: (_plot(dash_duo, "design-lift-fig", "return g._fullData.length;") or 0) > 1,
          timeout=40, msg="no lift distribution with the aeroelastic solution on")
    _wait_idle(dash_duo)
    for kind, key in steps:
        rt = _slider_round_trip(dash_duo, key)
        assert rt is not None, "the slider change did not come back (aeroelastic)"
        timings.setdefault(f"aeroelastic_{kind}", []).append({k: round(v) for k, v in rt.items()})
    assert _value(dash_duo, "#design-sweep-input") == "32"
    dash_duo.driver.execute_script("arguments[0].click();",
                                   dash_duo.find_element("#design-aeroelastic input"))
    _wait_idle(dash_duo)
    print("\nslider round trip (ms):", json.dumps(timings))
    TIMINGS_FILE.write_text(json.dumps(timings, indent=1) + "\n")

    # typed sweep: the planform and the first frequency change
    f_before, x_before = _f1(dash_duo), _tip_le_x(dash_duo)
    _type(dash_duo, "#design-sweep-input", 40)
    until(lambda: _f1(dash_duo) not in (None, f_before), timeout=30,
          msg="the first frequency did not change with the sweep")
    until(lambda: _tip_le_x(dash_duo) != x_before, timeout=30, msg="the planform was not redrawn")
    assert _tip_le_x(dash_duo) == pytest.approx(192 * math.tan(math.radians(40)), abs=0.05)
    assert _f1(dash_duo) < f_before  # more sweep, longer structural span, lower bending frequency
    until(lambda: dash_duo.find_element("#design-sweep [role=slider]").get_attribute("aria-valuenow")
          == "40", timeout=10, msg="the slider did not follow the typed value")

    # number of spars: the frequency changes, the planform shows the spars
    f_before = _f1(dash_duo)
    _type(dash_duo, "#design-nspars-input", 3)
    until(lambda: _f1(dash_duo) not in (None, f_before), timeout=30,
          msg="the first frequency did not change with the spar count")
    until(lambda: _plot(dash_duo, "design-planform-fig",
                        "return g._fullData.map(t => t.name).includes('spars (3)');"), timeout=20)

    # an out-of-range value: the error names the input, the last good figures stay
    f_good = _f1(dash_duo)
    _type(dash_duo, "#design-order-input", 30)
    until(lambda: dash_duo.find_element("#design-error").is_displayed(), timeout=20,
          msg="no error for order 30")
    assert "Ritz order" in _text(dash_duo, "#design-error")
    assert _f1(dash_duo) == f_good
    _type(dash_duo, "#design-order-input", 8)
    until(lambda: not dash_duo.find_element("#design-error").is_displayed(), timeout=20)

    # the mode selector redraws the 3D figure only
    dash_duo.find_element("#design-mode-select label:nth-child(2)").click()
    until(lambda: (_plot(dash_duo, "design-mode-fig", "return g.layout.title.text;") or "")
          .startswith("Mode 2:"), timeout=20, msg="mode 2 not drawn")
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
    assert severe == [], "browser console errors"


@pytest.mark.browser
def test_design_page_presets_links_files(dash_duo, dash_app, tmp_path):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    until(lambda: _f1(dash_duo) is not None, timeout=40, msg="no frequencies")
    _wait_idle(dash_duo)
    f_default = _f1(dash_duo)

    # a malformed upload: the message, and the design stays
    upload = dash_duo.find_element("#design-upload input[type=file]")
    bad = tmp_path / "broken.json"
    bad.write_text('{"kind": "wing", "name": ')
    upload.send_keys(str(bad))
    until(lambda: dash_duo.find_element("#design-load-message").is_displayed(), timeout=20,
          msg="no message for a malformed file")
    msg = _text(dash_duo, "#design-load-message")
    assert "broken.json" in msg and "not valid JSON" in msg and "unchanged" in msg
    invalid = tmp_path / "invalid.json"
    d = presets.default_design()
    d["structure"]["spars"]["cap"]["width"] = -2
    invalid.write_text(json.dumps(d))
    dash_duo.find_element("#design-upload input[type=file]").send_keys(str(invalid))
    until(lambda: "invalid.json" in _text(dash_duo, "#design-load-message"), timeout=20)
    assert "invalid design" in _text(dash_duo, "#design-load-message")
    assert "cap" in _text(dash_duo, "#design-load-message")
    _wait_idle(dash_duo)
    assert _f1(dash_duo) == f_default and _value(dash_duo, "#design-semispan-input") == "192"

    # a preset: the inputs and the result are the preset's
    dash_duo.find_element("#design-preset").click()
    until(lambda: [o for o in dash_duo.find_elements(".dash-dropdown-option")
                   if o.text == "business-jet"], timeout=10)
    [o for o in dash_duo.find_elements(".dash-dropdown-option") if o.text == "business-jet"][0].click()
    jet = engine.run(engine.design.presets.load_design("business-jet"))
    until(lambda: _f1(dash_duo) == pytest.approx(jet["modes"]["frequencies_hz"][0], rel=1e-4),
          timeout=40, msg="the business jet's first frequency did not appear")
    assert _value(dash_duo, "#design-semispan-input") == "240"
    assert _value(dash_duo, "#design-nspars-input") == "8"
    assert "0.11" in _value(dash_duo, "#design-spar-positions")
    until(lambda: dash_duo.find_element("#design-nspars [role=slider]").get_attribute("aria-valuenow") == "8",
          timeout=10)
    _wait_idle(dash_duo)

    # save: the downloaded file is the current design
    dash_duo.find_element("#design-save").click()
    download = Path(dash_duo.download_path)
    until(lambda: [p for p in download.glob("*.json")], timeout=20, msg="no file downloaded")
    saved = json.loads(next(download.glob("*.json")).read_text())
    jet_design = engine.design.presets.load_design("business-jet")
    assert engine.design.design_hash(saved) == engine.design.design_hash(jet_design)

    # the shared link restores the design in a fresh page
    url = _value(dash_duo, "#design-share-url")
    assert url.startswith(dash_duo.server_url) and "/design?d=" in url
    dash_duo.driver.get(dash_duo.server_url + "/")
    dash_duo.wait_for_element("#home-link-design", timeout=20)
    dash_duo.driver.get(url)
    until(lambda: _value(dash_duo, "#design-semispan-input") == "240", timeout=30,
          msg="the link did not restore the semispan")
    until(lambda: _f1(dash_duo) == pytest.approx(jet["modes"]["frequencies_hz"][0], rel=1e-4),
          timeout=40)
    assert _value(dash_duo, "#design-nspars-input") == "8"
    assert not dash_duo.find_element("#design-load-message").is_displayed()

    # another spar count drops the listed positions (back to even spacing), no error
    f_jet = _f1(dash_duo)
    _type(dash_duo, "#design-nspars-input", 5)
    until(lambda: _value(dash_duo, "#design-spar-positions") == "", timeout=20,
          msg="the 8 spar positions were not cleared for 5 spars")
    until(lambda: _f1(dash_duo) not in (None, f_jet), timeout=30)
    assert not dash_duo.find_element("#design-error").is_displayed()

    # a garbled link: the message and the default design
    dash_duo.driver.get(url[: url.index("?d=") + 3] + "garbled" + url[-40:-10])
    until(lambda: dash_duo.find_elements("#design-load-message")
          and dash_duo.find_element("#design-load-message").is_displayed(), timeout=30)
    assert "could not be opened" in _text(dash_duo, "#design-load-message")
    until(lambda: _f1(dash_duo) == pytest.approx(f_default, rel=1e-9), timeout=40)
    assert _value(dash_duo, "#design-semispan-input") == "192"
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
    assert severe == [], "browser console errors"


@pytest.mark.browser
def test_design_page_flight_lift_and_margins(dash_duo, dash_app):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design?preset=business-jet", timeout=20)
    until(lambda: _value(dash_duo, "#design-mach") == "0.8", timeout=20, msg="no Mach")
    assert dash_duo.find_element("#design-aeroelastic input").is_selected()
    assert _value(dash_duo, "#design-density") == "0.002377"
    assert _value(dash_duo, "#design-load-factor") == "2.5" and _value(dash_duo, "#design-weight") == "45000"
    until(lambda: {"c·cl/c_ref, rigid", "c·cl/c_ref, elastic"} <= set(_plot(
        dash_duo, "design-lift-fig", "return g._fullData.map(t => t.name);") or []),
        timeout=60, msg="no rigid and elastic lift")
    until(lambda: "linear-range" in _text(dash_duo, "#design-warnings"), timeout=20)
    assert "linear-range" not in _text(dash_duo, "#design-lift-caption")          # listed once
    assert "7" in _text(dash_duo, "#design-lift-iterations")
    from app import design_views

    jet = engine.run(engine.design.presets.load_design("business-jet"))
    assert _text(dash_duo, "#design-divergence") == design_views.divergence_text(jet)
    assert _text(dash_duo, "#design-divergence").startswith("Divergence: q_D = ")
    for line in jet["warnings"]:
        assert line in _text(dash_duo, "#design-warnings")
    import re

    num = re.compile(r"min [+-]\d+\.\d{3}")
    until(lambda: num.search(_plot(dash_duo, "design-margin-fig", "return g.layout.title.text;") or ""),
          timeout=30, msg="no strain min margin")
    until(lambda: num.search(_plot(dash_duo, "design-buckling-fig", "return g.layout.title.text;") or ""),
          timeout=30, msg="no buckling min margin")
    assert _plot(dash_duo, "design-margin-fig", "return g._fullData[0].type;") == "heatmap"
    _wait_idle(dash_duo)
    lower_before = _plot(dash_duo, "design-buckling-fig", "return g.layout.title.text;")
    dash_duo.find_element("#design-buckling-skin label:nth-child(2)").click()
    until(lambda: "lower skin" in (_plot(dash_duo, "design-buckling-fig",
                                         "return g.layout.title.text;") or ""), timeout=20)
    assert "upper skin" in lower_before
    _wait_idle(dash_duo)
    ui.screenshot(dash_duo, "#design-lift-fig", "/tmp/steerwing-design-lift.png")
    ui.screenshot(dash_duo, "#design-margin-fig", "/tmp/steerwing-design-margins.png", block="center")
    ui.assert_no_console_errors(dash_duo)


@pytest.mark.browser
def test_design_page_shows_the_engine_warnings(dash_duo, dash_app):
    """The trapezoidal plate's tip deflection is beyond the linear range: the page lists
    the engine's warning; a design without warnings shows no box."""
    from dash.testing.wait import until

    plate = engine.run(engine.design.presets.load_design("henson-trapezoidal-plate"))
    assert plate["warnings"]
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design?preset=henson-trapezoidal-plate", timeout=20)
    until(lambda: _text(dash_duo, "#design-warnings"), timeout=40, msg="no warnings box")
    box = dash_duo.find_element("#design-warnings")
    assert box.is_displayed() and "warning-box" in box.get_attribute("class")
    text = box.text
    for line in plate["warnings"]:
        assert line in text, (line, text)
    assert "beyond the range of linear theory" in text and "% of the semispan" in text
    items = dash_duo.find_elements("#design-warnings li")
    assert [li.text for li in items] == plate["warnings"]
    _wait_idle(dash_duo)
    dash_duo.driver.execute_script("window.scrollTo(0, 0);")
    time.sleep(0.3)
    dash_duo.driver.save_screenshot("/tmp/steerwing-design-warnings.png")

    # the default wing is within the linear range: no box
    assert engine.run(presets.default_design())["warnings"] == []
    dash_duo.driver.get(f"{dash_duo.server_url}/design?preset={presets.DEFAULT_PRESET}")
    f_default = engine.run(presets.default_design())["modes"]["frequencies_hz"][0]
    until(lambda: _f1(dash_duo) == pytest.approx(f_default, rel=1e-4), timeout=40,
          msg="the default design did not appear")
    _wait_idle(dash_duo)
    assert dash_duo.find_elements("#design-warnings") == []
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
    assert severe == [], "browser console errors"


def test_figures_are_built_once_per_design_and_arguments(dash_app, tmp_path, monkeypatch):
    """The figure cache: a second request for the same design hash, figure and
    arguments is a cache read (the builder does not run); other arguments or another
    design build again; a changed figure tag (new code) is never served old figures."""
    import plotly.graph_objects as go

    from app import cache
    previous = cache._directory
    cache.configure(tmp_path / "results")
    calls = []

    def build(tag):
        def f():
            calls.append(tag)
            return go.Figure(go.Scatter(x=[0, 1], y=[1, 2], name=tag))
        return f
    try:
        a = cache.cached_figure("lift", "h1", (), build("a"))
        b = cache.cached_figure("lift", "h1", (), build("b"))
        assert calls == ["a"] and a == b and a["data"][0]["name"] == "a"
        cache.cached_figure("lift", "h1", (1,), build("c"))
        cache.cached_figure("lift", "h2", (), build("d"))
        assert calls == ["a", "c", "d"]
        monkeypatch.setattr(cache, "figure_tag", lambda: "changed")
        cache.cached_figure("lift", "h1", (), build("e"))
        assert calls[-1] == "e"
    finally:
        cache.configure(previous)
