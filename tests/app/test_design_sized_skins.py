"""Sized skins on the Design page: the Optimise page's sized designs (skins with
Legendre-coefficient layer thicknesses, ``engine.sizing.problem.SizingProblem.sized_design``)
and other skins the root/tip + ply-percentage inputs cannot show are kept verbatim.

Unit tests (no browser) of the form model (:mod:`app.designs`): sized design -> page
state (values, template) -> design is the sized design exactly, through the JSON
stores, the shared link and a saved file; the other inputs rebuild the design around
the kept skins; "Replace with editable skins" gives root/tip thicknesses equal to the
engine's evaluation of each layer's series at mid-chord of the root and the tip.

Reference for that evaluation: ``engine.structures.wing.legendre_field(c, xi, eta)`` (the same
function the engine's stiffness assembly uses for skin thickness), at xi = 0 (mid-chord:
xi = 2 f - 1 at chord fraction f) and eta = -1 (root) / +1 (tip); for the optimiser's
(2, 2) coefficients also by hand: P0 = 1, P1(0) = 0, P1(+-1) = +-1, so
t(0, -1) = c00 - c01 and t(0, 1) = c00 + c01.

The browser test opens ``/design?d=<token of a sized design>`` (what the Optimise page's
"Apply to Design page" links to) and checks the badge, the skin weight against
``engine.run`` (0.1 %), a planform slider changing the figures with the badge staying,
and "Replace with editable skins".
"""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import engine
import engine.design
from app.designs import builder, fields, files, form_values, kept_skins, presets
from engine.structures.wing import legendre_field


def _size(**kw):
    from engine.design.presets import load_design
    from engine.sizing import SizingOptions, optimize

    d = load_design("business-jet")
    d["order"] = 5
    opts = dict(family="VAT", n_layers=4, nt=(2, 2), check_points=(3, 4), load_factors=(2.5, -1.0),
                use_design_loads=False, maxiter=15)
    opts.update(kw)
    return optimize(d, SizingOptions(**opts)).design


@pytest.fixture(scope="module")
def sized():
    """Four independent layers (0/45/-45/90), upper and lower linked (~2 s)."""
    return _size()


@pytest.fixture(scope="module")
def sized_one_layer():
    """One layer of fixed ply shares 50/40/10, upper and lower skins sized apart."""
    return _size(n_layers=1, ply_percent=(50.0, 40.0, 10.0), link_skins=False, maxiter=10)


def _skins(design):
    return design["structure"]["skins"]


def _through_store(v):
    """What a dcc.Store gives back (JSON)."""
    return json.loads(json.dumps(v))


def _end_thickness(layer, eta):
    """The engine's evaluation of a layer's thickness at mid-chord (xi = 0)."""
    c = np.array(layer["thickness"]["coefficients"][0], float)
    return float(legendre_field(c, 0.0, eta))


# ------------------------------------------------------------------ the form model

def test_the_sized_design_is_not_representable_by_the_inputs(sized):
    layers = _skins(sized)["upper"]["layers"]
    assert all("coefficients" in ly["thickness"] for ly in layers)
    with pytest.raises(fields.DesignFileError, match="Legendre"):
        form_values._skin_values(engine.design.to_dict(engine.design.from_dict(sized))["structure"]["skins"]["upper"],
                       "structure.skins.upper")


@pytest.mark.parametrize("which", ["sized", "sized_one_layer"])
def test_sized_design_round_trips_through_the_page_state_exactly(which, request, dash_app):
    import app.pages.design as page

    sized = request.getfixturevalue(which)
    built, values, template = files.check_design(sized)
    assert _skins(built) == _skins(sized)                     # verbatim, every coefficient
    assert engine.design.design_hash(built) == engine.design.design_hash(sized)
    kept = kept_skins.sized_skins(template)
    assert kept is not None and "Legendre" in kept["reason"]
    assert set(kept_skins.locked_keys(template)) == set(fields.SKIN_THICKNESS_KEYS)   # angles stay editable
    # through the stores (JSON), as the page holds them
    again = builder.build_design(_through_store(values), _through_store(template))
    assert _skins(again) == _skins(sized)
    # the shared link
    token = files.encode_design(again)
    linked, _v, t_link = files.check_design(files.decode_design(token))
    assert _skins(linked) == _skins(sized) and kept_skins.sized_skins(t_link) is not None
    # save (the page's download) -> upload
    res = page.run_design(values=values, template=template)
    assert res["error_hidden"] and _skins(res["current"]["design"]) == _skins(sized)
    assert files.decode_design(res["share"].split("?d=")[1]) == res["current"]["design"]
    saved = page.save_design(1, res["current"])["content"]
    import base64

    upload = "data:application/json;base64," + base64.b64encode(saved.encode()).decode()
    reloaded, _v, _t = files.check_design(files.read_design_file(upload, "sized.json"))
    assert _skins(reloaded) == _skins(sized)
    assert engine.design.design_hash(reloaded) == engine.design.design_hash(sized)


def test_other_inputs_rebuild_the_design_around_the_kept_skins(sized):
    _built, values, template = files.check_design(sized)
    # planform, spars, order: the skins stay as they are
    d = builder.build_design(dict(values, semispan=260, nspars=6, order=6, sweep=25,
                                **{"spar-positions": ""}), template)
    assert _skins(d) == _skins(sized)
    assert d["planform"]["semispan"] == 260 and d["structure"]["spars"]["count"] == 6
    engine.design.from_dict(d)
    # the thickness inputs are unused (even a bad value)
    d = builder.build_design(dict(values, **{"t-root": "oops", "p0": 300}), template)
    assert _skins(d) == _skins(sized)
    # an angle input changes that skin's path, not its layers
    d = builder.build_design(dict(values, **{"upper-theta0": -10}), template)
    up, lo = _skins(d)["upper"], _skins(d)["lower"]
    assert (up["theta0"], up["theta1"]) == (-10, values["upper-theta1"])
    assert up["layers"] == _skins(sized)["upper"]["layers"]
    assert lo == _skins(sized)["lower"]
    engine.design.from_dict(d)
    # a bad angle is reported as for any input
    with pytest.raises(fields.FormError, match=r"Upper θ0 \(root\) \(deg\): 95 is outside"):
        builder.build_design(dict(values, **{"upper-theta0": 95}), template)
    # the planform figure's paths are the kept skins'
    g = builder.geometry_of(builder.build_design(values, template))
    assert g["upper"] == [_skins(sized)["upper"]["theta0"], _skins(sized)["upper"]["theta1"]]


@pytest.mark.parametrize("which", ["sized", "sized_one_layer"])
def test_replace_with_editable_skins_matches_the_engine_evaluation(which, request):
    sized = request.getfixturevalue(which)
    _built, values, template = files.check_design(sized)
    new_values, new_template, notes = kept_skins.replace_sized_skins(template)
    assert kept_skins.sized_skins(new_template) is None and kept_skins.locked_keys(new_template) == ()
    skins = [_skins(sized)["upper"], _skins(sized)["lower"]]
    root = {p: np.mean([sum(_end_thickness(ly, -1.0) for ly in sk["layers"] if ly["phi"] == p)
                        for sk in skins]) for p in (0.0, 45.0, -45.0, 90.0)}
    tip = {p: np.mean([sum(_end_thickness(ly, 1.0) for ly in sk["layers"] if ly["phi"] == p)
                       for sk in skins]) for p in (0.0, 45.0, -45.0, 90.0)}
    # by hand for (2, 2) coefficients: t(0, -1) = c00 - c01, t(0, 1) = c00 + c01
    for sk in skins:
        for ly in sk["layers"]:
            (c00, c01), _ = ly["thickness"]["coefficients"][0]
            assert _end_thickness(ly, -1.0) == pytest.approx(c00 - c01, abs=1e-15)
            assert _end_thickness(ly, 1.0) == pytest.approx(c00 + c01, abs=1e-15)
    # the totals, clipped to the inputs' bounds (an unconverged sizing can end beyond them)
    def clipped(key, v):
        return min(max(v, fields.FIELD[key].lo), fields.FIELD[key].hi)
    assert new_values["t-root"] == pytest.approx(clipped("t-root", sum(root.values())), abs=1e-6)
    assert new_values["t-tip"] == pytest.approx(clipped("t-tip", sum(tip.values())), abs=1e-6)
    mean = sum(root.values()) + sum(tip.values())
    assert new_values["p0"] == pytest.approx(100 * (root[0.0] + tip[0.0]) / mean, abs=0.01)
    assert new_values["p45"] == pytest.approx(
        100 * (root[45.0] + tip[45.0] + root[-45.0] + tip[-45.0]) / mean, abs=0.01)
    for k in fields.ANGLE_KEYS:
        skin = _skins(sized)[k.split("-")[0]]
        assert new_values[k] == pytest.approx(skin[k.split("-")[1]], abs=1e-6)
    # the editable design: root / tip totals as evaluated, the skins share the layers
    d = builder.build_design(dict(values, **new_values), new_template)
    engine.design.from_dict(d)
    layers = _skins(d)["upper"]["layers"]
    assert all(set(ly["thickness"]) == {"root", "tip"} for ly in layers)
    assert sum(ly["thickness"]["root"] for ly in layers) == pytest.approx(new_values["t-root"], abs=5e-6)
    assert sum(ly["thickness"]["tip"] for ly in layers) == pytest.approx(new_values["t-tip"], abs=5e-6)
    if which == "sized_one_layer":   # fixed ply shares come back exactly
        assert (new_values["p0"], new_values["p45"]) == (50, 40)
        assert _skins(d)["lower"]["theta0"] == pytest.approx(_skins(sized)["lower"]["theta0"], abs=1e-6)
        assert "upper and lower layers averaged" in notes
    else:
        assert notes == []


def test_other_unrepresentable_skins_are_kept_too():
    base = presets.default_design()
    # +45 and -45 of different thickness
    pm = copy.deepcopy(base)
    layers = _skins(pm)["upper"]["layers"]
    plus = [ly for ly in layers if ly["phi"] == 45][0]
    plus["thickness"] = 2 * plus["thickness"]   # a constant thickness (in), doubled
    built, _values, template = files.check_design(pm)
    assert _skins(built)["upper"] == _skins(pm)["upper"] and "+45 and -45" in kept_skins.sized_skins(template)["reason"]
    assert kept_skins.sized_skins(template)["angles_editable"]
    v, _t, notes = kept_skins.replace_sized_skins(template)
    assert "+45 and -45 layers averaged" in notes
    # a layer with its own path: kept, and the angle inputs are disabled too
    steered = copy.deepcopy(base)
    _skins(steered)["upper"]["layers"][0].update({"theta0": 0, "theta1": 10})
    built, values, template = files.check_design(steered)
    assert _skins(built)["upper"] == _skins(steered)["upper"]
    assert set(kept_skins.locked_keys(template)) == set(fields.SKIN_THICKNESS_KEYS + fields.ANGLE_KEYS)
    assert "own fibre path" in kept_skins.sized_skins(template)["angles_note"]
    d = builder.build_design(dict(values, **{"upper-theta0": 33}), template)   # ignored: locked
    assert _skins(d)["upper"] == _skins(steered)["upper"]
    # a reference path outside the inputs' range: kept, angles disabled, no range error
    far = copy.deepcopy(pm)
    _skins(far)["upper"]["theta1"] = 85
    built, values, template = files.check_design(far)
    assert _skins(built)["upper"]["theta1"] == 85 and "outside" in kept_skins.sized_skins(template)["angles_note"]
    assert kept_skins.replace_sized_skins(template)[0]["upper-theta1"] == 80   # clipped on replace


def test_bad_files_with_coefficients_still_give_a_message(sized):
    bad = copy.deepcopy(sized)
    _skins(bad)["upper"]["layers"][0]["thickness"]["coefficients"][0][0][0] = -0.1
    with pytest.raises(fields.DesignFileError, match="invalid design.*mean thickness"):
        files.check_design(bad)
    both = copy.deepcopy(sized)
    _skins(both)["upper"]["layers"][0]["thickness"]["root"] = 0.1
    with pytest.raises(fields.DesignFileError, match="invalid design"):
        files.check_design(both)
    far = copy.deepcopy(sized)
    far["planform"]["sweep_le_deg"] = 70
    with pytest.raises(fields.DesignFileError, match="outside the page's ranges"):
        files.check_design(far)
    solid = presets.default_design()
    solid["structure"] = {"kind": "solid", "solid": {
        "material": {"E": 10e6, "nu": 0.3, "density": 0.1},
        "thickness": {"coefficients": [[[0.2, 0.0], [0.0, 0.0]]]}}}
    with pytest.raises(fields.DesignFileError, match="Legendre"):
        files.check_design(solid)


def test_page_callbacks_show_the_badge_and_disable_the_thickness_inputs(sized, dash_app):
    import dash

    import app.pages.design as page
    from app import design_layout

    values, template, _preset, message = page._initial(files.encode_design(sized), None)
    assert message is None and kept_skins.sized_skins(template) is not None
    text = str(page.layout(d=files.encode_design(sized)))
    assert design_layout.SIZED_TITLE in text and "Replace with editable skins" in text
    hidden, note, same_options, *flags = page.show_sized_skins(template)
    assert hidden is False and same_options[0]["disabled"] is True
    n = len(page.LOCKABLE_KEYS)
    slider_flags, input_flags = dict(zip(page.LOCKABLE_KEYS, flags[:n])), dict(zip(page.LOCKABLE_KEYS, flags[n:]))
    assert slider_flags == input_flags
    assert all(slider_flags[k] for k in fields.SKIN_THICKNESS_KEYS)
    assert not any(slider_flags[k] for k in fields.ANGLE_KEYS)
    assert "Legendre" in str(note)
    out = page.replace_sized_skins(1, template)
    new_template, message = out[0], out[-3]
    assert kept_skins.sized_skins(new_template) is None and "mid-chord" in str(message)
    hidden, *_ = page.show_sized_skins(new_template)
    assert hidden is True
    with pytest.raises(dash.exceptions.PreventUpdate):
        page.replace_sized_skins(1, new_template)
    # the status shows the engine's skin weight
    res = page.run_design(values=values, template=template)
    w = engine.run(sized)["weight"]["skins"]
    shown = [s for s in res["status"] if "design-weight-skins" in str(s)][0]
    assert float(str(shown.children[1].children).split()[0]) == pytest.approx(w, rel=1e-3)


# ------------------------------------------------------------------ browser

@pytest.mark.browser
def test_design_page_opens_a_sized_design_link(dash_duo, dash_app, sized):
    from dash.testing.wait import until

    from tests.app.test_design_page import _plot, _text, _tip_le_x, _value, _wait_idle

    w_skins = engine.run(sized)["weight"]["skins"]
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design?d={files.encode_design(sized)}", timeout=20)
    until(lambda: dash_duo.find_elements("#design-sized-skins")
          and dash_duo.find_element("#design-sized-skins").is_displayed(), timeout=20,
          msg="no sized-skins badge")
    assert "thickness controls disabled" in _text(dash_duo, "#design-sized-skins")
    assert "Legendre" in _text(dash_duo, "#design-sized-summary")
    until(lambda: _text(dash_duo, "#design-weight-skins").endswith(" lb"), timeout=40,
          msg="no skin weight")
    assert float(_text(dash_duo, "#design-weight-skins").split()[0]) == pytest.approx(w_skins, rel=1e-3)
    until(lambda: "skins" in (_plot(dash_duo, "design-weight-fig", "return g.layout.title.text;") or ""),
          timeout=20, msg="no weight figure")
    title = _plot(dash_duo, "design-weight-fig", "return g.layout.title.text;")
    assert f"skins {w_skins:.1f}" in title
    bars = _plot(dash_duo, "design-weight-fig",
                 "return Array.from(g._fullData[0].x).map((x, i) => [x, g._fullData[0].y[i]]);")
    assert sum(y for x, y in bars if x.startswith(("upper", "lower"))) == pytest.approx(w_skins, rel=1e-3)
    # the thickness inputs are disabled, the angles editable
    for sel in ("#design-t-root-input", "#design-p0-input", "#design-p45-input", "#design-t-tip-input"):
        assert not dash_duo.find_element(sel).is_enabled(), sel
    assert dash_duo.find_element("#design-upper-theta0-input").is_enabled()
    assert not dash_duo.find_element("#design-error").is_displayed()
    _wait_idle(dash_duo)
    url = _value(dash_duo, "#design-share-url")
    assert _skins(files.decode_design(url.split("?d=")[1])) == _skins(sized)
    card = dash_duo.find_element("#design-sized-skins")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'start'})", card)
    dash_duo.driver.save_screenshot("/tmp/steerwing-design-sized-skins.png")

    # a planform slider: the figures change, the badge and the kept skins stay
    x_before, w_before = _tip_le_x(dash_duo), _text(dash_duo, "#design-weight-skins")
    f_before = _text(dash_duo, "#design-f1")
    slider = dash_duo.find_element("#design-semispan [role=slider]")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", slider)
    from selenium.webdriver.common.keys import Keys

    slider.send_keys(Keys.ARROW_RIGHT)
    until(lambda: _value(dash_duo, "#design-semispan-input") == "241", timeout=20)
    until(lambda: _tip_le_x(dash_duo) not in (None, x_before), timeout=30, msg="planform not redrawn")
    until(lambda: _text(dash_duo, "#design-weight-skins") not in ("", w_before), timeout=40,
          msg="the skin weight did not change with the semispan")
    until(lambda: _text(dash_duo, "#design-f1") not in ("", f_before), timeout=40)
    assert dash_duo.find_element("#design-sized-skins").is_displayed()
    assert not dash_duo.find_element("#design-p0-input").is_enabled()
    _wait_idle(dash_duo)
    url = _value(dash_duo, "#design-share-url")
    shared = files.decode_design(url.split("?d=")[1])
    assert shared["planform"]["semispan"] == 241 and _skins(shared) == _skins(sized)

    # "Replace with editable skins": the badge goes, the inputs come back with the
    # engine's mid-chord root and tip thicknesses
    expected, _t, _n = kept_skins.replace_sized_skins(files.check_design(sized)[2])
    button = dash_duo.find_element("#design-sized-replace")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", button)
    button.click()
    until(lambda: not dash_duo.find_element("#design-sized-skins").is_displayed(), timeout=20,
          msg="the badge stayed after Replace")
    until(lambda: dash_duo.find_element("#design-t-root-input").is_enabled(), timeout=20)
    assert float(_value(dash_duo, "#design-t-root-input")) == pytest.approx(expected["t-root"], abs=1e-9)
    assert float(_value(dash_duo, "#design-t-tip-input")) == pytest.approx(expected["t-tip"], abs=1e-9)
    until(lambda: "root/tip" not in url and _value(dash_duo, "#design-share-url") != url, timeout=40)
    _wait_idle(dash_duo)
    editable = files.decode_design(_value(dash_duo, "#design-share-url").split("?d=")[1])
    assert all("root" in ly["thickness"] for ly in _skins(editable)["upper"]["layers"])
    assert editable["planform"]["semispan"] == 241
    assert not dash_duo.find_element("#design-error").is_displayed()
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
    assert severe == [], "browser console errors"
