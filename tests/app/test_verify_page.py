"""The verify page: Ritz against CalculiX for the design the user chose (the Design page's
current design, the Optimise page's last sized design or a wing preset), through the
app's background callback, in headless Chromium.

Physics the page must not distort: for the Henson trapezoidal plate (a flat plate, which
the Ritz equivalent plate represents exactly up to the FE discretisation) the first 4
frequencies agree with the S8R shell model within 3 % even at a coarse 12 in mesh
(the engine's own comparison gives < 0.1 %).

The current and sized designs reach this page through the tab's sessionStorage (the
Design and Optimise pages keep them in memory stores of their own layouts; the page
mirrors them, see :mod:`app.pages.verify`): the browser tests go to the Design page,
change the design's name there, navigate here by the nav link and verify it, and put a
sized design into the Optimise page's store (``dash_clientside.set_props``, as the
optimiser's result would) before verifying it.  The whole-wing buckling test runs only
when ``engine.fem.wing_buckling`` exists.
"""
from __future__ import annotations

import importlib
import json
import os
import re
import shutil
import time

import pytest

from .ui import assert_no_console_errors, click_radio, screenshot, select_option, set_input

CCX_MISSING = shutil.which("ccx") is None
SCREENSHOT = os.environ.get("STEERWING_VERIFY_SCREENSHOT", "/tmp/steerwing-verify.png")
BUCKLING_SCREENSHOT = SCREENSHOT.replace(".png", "-buckling.png")
PLATE = "henson-trapezoidal-plate"
#: a built-up wing (skin panels need two or more spars) at a coarse mesh: one *BUCKLE run, ~15 s
BUCKLING_PRESET, BUCKLING_CASE, BUCKLING_ELEMENT_SIZE = "henson-tow-steered-wing", "tip torque", 24


def _buckling_missing() -> bool:
    """No ``engine.fem.wing_buckling.compare_buckling`` (the page disables the option)."""
    try:
        module = importlib.import_module("engine.fem.wing_buckling")
    except ImportError:
        return True
    return not callable(getattr(module, "compare_buckling", None))


# ------------------------------------------------------------------ no browser

def test_inputs_are_checked(dash_app):
    import app.pages.verify as verify

    assert verify.DEFAULT_PRESET in verify.wing_presets()
    assert verify.check_inputs(PLATE, 12, 4) == (PLATE, 12.0, 4)
    for args, message in [(("nope", 6, 4), "wing preset"), ((PLATE, 1, 4), "between"),
                          ((PLATE, None, 4), "empty"),
                          ((PLATE, 6, 2.5), "whole number")]:
        with pytest.raises(verify.FormError, match=message):
            verify.check_inputs(*args)


def test_the_design_sources_are_resolved_and_checked(dash_app, monkeypatch):
    import app.pages.verify as verify
    import engine.design
    import engine.design.presets
    from app.designs.files import MAX_JSON_BYTES

    monkeypatch.setattr(verify, "ccx_path", lambda: "/usr/bin/ccx")
    monkeypatch.setattr(verify, "buckling_function", lambda: lambda *_a, **_k: None)  # the module may be missing
    plate = engine.design.presets.load_design(PLATE)
    mine = dict(plate, name="my plate")
    design, label, h, n, case = verify.check_run("current", "ignored", 12, 3, {"design": mine, "hash": "x"})
    assert design == mine and (h, n, case) == (12.0, 3, None)
    assert label["name"] == "my plate" and label["source"] == "current"
    assert label["hash"] == engine.design.design_hash(mine)[:8]
    _, label, *_ = verify.check_run("sized", None, 12, 3, None, {"design": plate})
    assert label["source_label"] == "last sized design (Optimise page)"
    _, label, *_ = verify.check_run("preset", PLATE, 12, 3)
    assert label["source_label"] == f"preset {PLATE}"

    big = dict(plate, planform=dict(plate["planform"], semispan=600, root_chord=200, tip_chord=150))
    refusals = [
        (dict(source="current", sized={"design": plate}), "no current design"),
        (dict(source="sized", current={"design": plate}), "no sized design"),
        (dict(source="current", current={"design": "x"}), "cannot be read"),
        (dict(source="current", current={"design": {"kind": "plate"}}), "cannot be read"),
        (dict(source="current", current={"design": dict(plate, pad="x" * MAX_JSON_BYTES)}), "larger than"),
        (dict(source="somewhere"), "design to verify"),
        (dict(preset="../etc/passwd"), "wing preset"),
        (dict(element_size=30), "between"),
        (dict(source="current", current={"design": big}, element_size=2), "at least"),
        (dict(buckling=["on"], buckling_case="tip torque"), "no skin panels"),
        (dict(preset=BUCKLING_PRESET, buckling=["on"], buckling_case="not a case"), "buckling load case"),
        (dict(buckling="on"), "buckling"),
    ]
    for kw, message in refusals:
        args = dict(dict(preset=PLATE, element_size=12, n_modes=3, source="preset"), **kw)
        out = verify._check_before_job(1, **args)
        assert out is not None and out["error_hidden"] is False, kw.keys()
        assert message in str(out["error"]), (kw.keys(), out["error"])
    # an invalid wing: the engine's message, as "Invalid design"
    broken = json.loads(json.dumps(plate))
    broken["planform"]["semispan"] = -5
    out = verify._check_before_job(1, PLATE, 12, 3, source="current", current={"design": broken})
    assert "Invalid design" in str(out["error"]) and "semispan" in str(out["error"])
    assert verify._check_before_job(1, PLATE, 12, 3, source="sized", sized={"design": plate}) is None


def test_the_source_note_and_buckling_cases_follow_the_choice(dash_app):
    import app.pages.verify as verify
    import engine.design.presets

    wing = BUCKLING_PRESET
    disabled, note, options, value = verify._source_view("preset", wing, None, None, None)
    cases = [c["name"] for c in engine.design.presets.load_design(wing)["load_cases"]]
    assert disabled is False and "Henson tow-steered wing" in note
    assert [o["value"] for o in options][:len(cases)] == cases and value == cases[0]
    assert verify._source_view("preset", wing, None, None, cases[1])[3] == cases[1]
    # a plate has no skin panels: nothing to buckle
    disabled, note, options, value = verify._source_view("preset", PLATE, None, None, None)
    assert options == [] and value is None and "Henson trapezoidal plate" in note
    disabled, note, options, value = verify._source_view("sized", PLATE, None, None, cases[1])
    assert disabled is True and "no sized design" in note and options == [] and value is None
    for junk in ("x", {}, [1], {"design": {"kind": "wing"}}, 1e308, {"design": None}):
        out = verify._source_view("current", junk, junk, junk, junk)
        assert out[2] == [] and isinstance(out[1], str)


def test_without_ccx_the_page_says_so_and_run_is_disabled(dash_app, monkeypatch):
    import app.pages.verify as verify

    monkeypatch.setattr(verify, "ccx_path", lambda: None)
    found = _ids(verify.layout())
    assert found["verify-run"].disabled is True
    assert "CalculiX is needed" in str(found["verify-no-ccx"].children)
    assert verify.CCX_HINT in str(found["verify-no-ccx"].children)
    assert found["verify-source"].value == "preset"
    assert found["verify-current-design"].storage_type == "session"


def test_without_the_buckling_module_the_option_is_disabled(dash_app, monkeypatch):
    import app.pages.verify as verify

    monkeypatch.setattr(verify, "buckling_function", lambda: None)
    found = _ids(verify.layout())
    assert found["verify-buckling"].options[0]["disabled"] is True
    assert found["verify-buckling-case"].disabled is True
    assert verify.BUCKLING_MODULE in str(found["verify-buckling-note"].children)
    monkeypatch.setattr(verify, "ccx_path", lambda: "/usr/bin/ccx")
    out = verify._check_before_job(1, PLATE, 12, 3, source="preset", buckling=["on"],
                                   buckling_case="tip torque")
    assert "not available" in str(out["error"])


def test_a_failing_run_is_reported_in_the_alert(dash_app, monkeypatch):
    import app.pages.verify as verify
    from engine.design import SpecError

    def boom(*_a, **_k):
        raise SpecError("structure.spars.count", -1, "must be >= 0")

    monkeypatch.setattr(verify, "run_comparison", boom)
    monkeypatch.setattr(verify, "ccx_path", lambda: "/usr/bin/ccx")
    func = getattr(verify._run, "__wrapped__", verify._run)
    out = func(lambda _p: None, 1, PLATE, 6, 4)
    assert out["error_hidden"] is False and "Invalid design" in str(out["error"])
    out = func(lambda _p: None, 1, PLATE, 30, 4)
    assert out["error_hidden"] is False and "between" in str(out["error"])
    out = func(lambda _p: None, 1, PLATE, 6, 4, source="sized")
    assert out["error_hidden"] is False and "no sized design" in str(out["error"])


def test_a_failing_buckling_run_keeps_the_modal_results(dash_app, monkeypatch):
    import app.pages.verify as verify

    fake = {"modes": [{"mode": 1, "fe_hz": 10.0, "ritz_hz": 10.1, "ritz_mode": 1, "label": "1B",
                       "mac": 0.99, "diff_pct": 1.0}], "static": [],
            "mass": {"ritz_lb": 5.0, "fe_lb": 5.1, "diff_pct": -2.0},
            "timings_s": {"ritz": {"run": 0.1, "build_and_modes": 0.1}, "fe_wall": 1.0},
            "element_size": 12.0, "counts": {}}

    def no_buckle(*_a, **_k):
        raise RuntimeError("ccx *BUCKLE did not converge")

    monkeypatch.setattr(verify, "ccx_path", lambda: "/usr/bin/ccx")
    monkeypatch.setattr(verify, "buckling_function", lambda: no_buckle)
    monkeypatch.setattr(verify, "run_comparison", lambda *_a, **_k: fake)
    func = getattr(verify._run, "__wrapped__", verify._run)
    out = func(lambda _p: None, 1, BUCKLING_PRESET, 12, 1, source="preset", buckling=["on"],
               buckling_case="tip torque")
    assert out["error_hidden"] is True and "verify-table" in str(out["table"])
    assert out["buckling_hidden"] is False and "did not converge" in str(out["buckling"])
    assert "Henson tow-steered wing" in str(out["header"]) and "preset" in str(out["header"])


def test_the_buckling_views_show_both_sides(dash_app):
    import engine.design.presets
    from app.verify_views import buckling_figure, buckling_table, buckling_view

    result = {"case": "tip torque", "element_size_in": 12.0,
              "fe": {"factors": [3.0, 2.0], "modes": [
                  {"factor": 3.0, "x_in": 40.0, "y_in": 100.0, "surface": "upper", "panel": None,
                   "region": "TE bay"},
                  {"factor": 2.0, "x_in": 30.0, "y_in": 20.0, "surface": "lower", "panel": 38,
                   "region": "spar box"}],
                  "load_scales": [1.0], "runs": 1, "time_s": 2.0, "ccx_version": "2.20",
                  "min_detectable_factor": 0.5},
              "ritz": {"panels": [{"factor": 2.2, "surface": "lower", "panel": 38, "i": 2, "j": 0,
                                   "x_in": 31.0, "y_in": 22.0}], "order": 8},
              "comparison": {"lowest_fe": 2.0, "lowest_ritz": 2.2, "ratio_ritz_over_fe": 1.1,
                             "same_panel": True}, "notes": ["a note"]}
    table = buckling_table(result)
    rows = table.children[1].children
    assert len(rows) == 2
    first = [c.children for c in rows[0].children]
    assert first[1] == "2" and first[2] == "lower skin, panel 38" and first[4] == "2.2"
    assert first[5] == "lower skin, panel 38 (bay 3, rib bay 1)"
    assert rows[1].children[2].children == "upper skin, TE bay"
    assert "a note" in str(buckling_view(result))
    fig = buckling_figure(result, engine.design.presets.load_design(PLATE))
    points = {t.name: t for t in fig.data if t.mode == "markers+text"}
    assert list(points["CalculiX critical points"].x) == [100.0, 20.0]
    assert list(points["Ritz critical panels (centroid)"].y) == [31.0]


def _ids(page) -> dict:
    found = {}

    def walk(node):
        if getattr(node, "id", None):
            found[node.id] = node
        kids = getattr(node, "children", None)
        for kid in kids if isinstance(kids, (list, tuple)) else [kids]:
            if kid is not None and not isinstance(kid, (str, int, float)):
                walk(kid)

    walk(page)
    return found


# ------------------------------------------------------------------- browser

def _run_and_wait(dash_duo, timeout=90):
    """Click Run; the frequency rows once the run is done; fails on the page's error."""
    from dash.testing.wait import until

    before = dash_duo.find_element("#verify-status").text
    dash_duo.find_element("#verify-run").click()
    until(lambda: dash_duo.find_element("#verify-status").text != before, timeout=20,
          msg="Run did not start")
    deadline = time.time() + timeout
    while time.time() < deadline:
        rows = dash_duo.find_elements("#verify-table tbody tr")
        if rows and dash_duo.find_element("#verify-status").text.startswith("Done"):
            return rows
        err = dash_duo.find_elements("#verify-error:not([hidden])")
        assert not err, f"the page reported an error: {err[0].text}"
        time.sleep(0.3)
    raise AssertionError(f"no result after {timeout} s; status: {dash_duo.find_element('#verify-status').text}")


def _wait_text(dash_duo, selector, pattern, timeout=20):
    from dash.testing.wait import until

    until(lambda: re.search(pattern, dash_duo.find_element(selector).text), timeout=timeout,
          msg=f"{selector} never matched {pattern!r}: {dash_duo.find_element(selector).text!r}")


def _session(dash_duo, key):
    raw = dash_duo.driver.execute_script(f"return window.sessionStorage.getItem('{key}');")
    return json.loads(raw) if raw else None


def _go_to_verify(dash_duo):
    """Navigate by the nav link (a client-side route change, as a user would)."""
    dash_duo.find_element("#nav-verify").click()
    dash_duo.wait_for_element("#verify-run:not([disabled])", timeout=20)


@pytest.mark.browser
@pytest.mark.ccx
@pytest.mark.slow
@pytest.mark.skipif(CCX_MISSING, reason="needs the CalculiX solver ccx (apt-get install calculix-ccx)")
def test_verify_page_trapezoidal_plate(dash_duo, dash_app):
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/verify", timeout=20)
    dash_duo.wait_for_element("#verify-run", timeout=20)
    assert dash_duo.find_element("#verify-run").is_enabled()

    select_option(dash_duo, "#verify-preset", PLATE)
    set_input(dash_duo, "#verify-element-size", 12)
    set_input(dash_duo, "#verify-modes", 4)
    rows = _run_and_wait(dash_duo)
    assert len(rows) == 4
    for row in rows:
        cells = [c.text for c in row.find_elements("css selector", "td")]
        assert len(cells) == 6, cells
        fe, ritz, diff = float(cells[1]), float(cells[2]), float(cells[5])
        assert fe > 0 and ritz > 0
        assert abs(diff) < 3.0, cells
        assert abs(100 * (ritz - fe) / fe - diff) < 0.05  # the column is what it says
    assert dash_duo.find_element("#verify-error").get_attribute("hidden") is not None
    assert dash_duo.find_element("#verify-header-name").text == "Henson trapezoidal plate (Tables 4-1, 4-2)"
    detail = dash_duo.find_element("#verify-header-detail").text
    assert f"preset {PLATE}" in detail and re.search(r"design [0-9a-f]{8}", detail)
    assert len(dash_duo.find_elements("#verify-static-table tbody tr")) >= 2
    assert re.search(r"\d", dash_duo.find_element("#verify-mass").text)
    n_bars = dash_duo.driver.execute_script(
        "const g = document.querySelector('#verify-freq-fig .js-plotly-plot');"
        "return g && g.data ? g.data.map(t => t.y.length) : null;")
    assert n_bars == [4, 4]
    assert dash_duo.find_element("#verify-buckling-card").get_attribute("hidden") is not None
    # the Run button comes back once the background job has finished
    dash_duo.wait_for_element("#verify-run:not([disabled])", timeout=10)
    dash_duo.driver.save_screenshot(SCREENSHOT)
    # away and back (issue 16: results were gone on every page change): the last comparison
    from dash.testing.wait import until

    dash_duo.find_element("a.nav-link[href='/']").click()
    dash_duo.wait_for_element(".page.home", timeout=20)
    dash_duo.find_element("a.nav-link[href='/verify']").click()
    until(lambda: dash_duo.find_elements("#verify-header-name"), timeout=30, msg="the comparison was lost")
    assert dash_duo.find_element("#verify-header-name").text == "Henson trapezoidal plate (Tables 4-1, 4-2)"
    assert len(dash_duo.find_elements("#verify-table tbody tr")) == 4
    assert "the last run, shown again" in dash_duo.find_element("#verify-status").text


@pytest.mark.browser
@pytest.mark.ccx
@pytest.mark.slow
@pytest.mark.skipif(CCX_MISSING, reason="needs the CalculiX solver ccx (apt-get install calculix-ccx)")
def test_verify_the_current_design_of_the_design_page(dash_duo, dash_app):
    """Edit the name on the Design page, go to Verify by the nav link: "Current design"
    verifies that design (the header names it); without a sized design "Last sized
    design" is refused with the message and no job starts."""
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design?preset={PLATE}", timeout=20)
    dash_duo.wait_for_element("#design-name", timeout=20)
    set_input(dash_duo, "#design-name", "Plate to verify")
    dash_duo.find_element("#design-name").send_keys("\n")            # debounce: commit
    from dash.testing.wait import until

    until(lambda: ((_session(dash_duo, "verify-current-design") or {}).get("design") or {}).get("name")
          == "Plate to verify", timeout=40, msg="the current design never reached sessionStorage")

    _go_to_verify(dash_duo)
    # the sized design: none in this tab yet
    click_radio(dash_duo, "#verify-source", "sized")
    _wait_text(dash_duo, "#verify-source-note", "no sized design")
    dash_duo.find_element("#verify-run").click()
    dash_duo.wait_for_element("#verify-error:not([hidden])", timeout=10)
    err = dash_duo.find_element("#verify-error").text
    assert "no sized design" in err and "Optimise page" in err
    assert dash_duo.find_element("#verify-status").text == "Not run."

    click_radio(dash_duo, "#verify-source", "current")
    _wait_text(dash_duo, "#verify-source-note", "Plate to verify")
    set_input(dash_duo, "#verify-element-size", 12)
    set_input(dash_duo, "#verify-modes", 2)
    rows = _run_and_wait(dash_duo)
    assert len(rows) == 2
    assert dash_duo.find_element("#verify-error").get_attribute("hidden") is not None
    assert dash_duo.find_element("#verify-header-name").text == "Plate to verify"
    assert "current design (Design page)" in dash_duo.find_element("#verify-header-detail").text
    assert "Plate to verify" in dash_duo.find_element("#verify-status").text
    assert_no_console_errors(dash_duo)


@pytest.mark.browser
@pytest.mark.ccx
@pytest.mark.slow
@pytest.mark.skipif(CCX_MISSING, reason="needs the CalculiX solver ccx (apt-get install calculix-ccx)")
def test_verify_the_last_sized_design_of_the_optimise_page(dash_duo, dash_app):
    """A sized design put into the Optimise page's store (as its result would) is the one
    "Last sized design" verifies."""
    import engine.design.presets

    sized = dict(engine.design.presets.load_design(PLATE), name="Sized plate")
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/optimise", timeout=20)
    dash_duo.wait_for_element("#opt-run", timeout=20)
    dash_duo.driver.execute_script(
        "window.dash_clientside.set_props('opt-design-store', {data: arguments[0]});", sized)
    from dash.testing.wait import until

    until(lambda: ((_session(dash_duo, "verify-sized-design") or {}).get("design") or {}).get("name")
          == "Sized plate", timeout=20, msg="the sized design never reached sessionStorage")
    _go_to_verify(dash_duo)
    click_radio(dash_duo, "#verify-source", "sized")
    _wait_text(dash_duo, "#verify-source-note", "Sized plate")
    set_input(dash_duo, "#verify-element-size", 24)
    set_input(dash_duo, "#verify-modes", 1)
    _run_and_wait(dash_duo)
    assert dash_duo.find_element("#verify-header-name").text == "Sized plate"
    detail = dash_duo.find_element("#verify-header-detail").text
    assert "last sized design (Optimise page)" in detail and re.search(r"weight [\d.]+ lb", detail)
    assert_no_console_errors(dash_duo)


@pytest.mark.browser
@pytest.mark.ccx
@pytest.mark.slow
@pytest.mark.skipif(CCX_MISSING, reason="needs the CalculiX solver ccx (apt-get install calculix-ccx)")
@pytest.mark.skipif(_buckling_missing(), reason="needs engine.fem.wing_buckling.compare_buckling")
def test_verify_whole_wing_buckling_table(dash_duo, dash_app):
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/verify", timeout=20)
    dash_duo.wait_for_element("#verify-run:not([disabled])", timeout=20)
    select_option(dash_duo, "#verify-preset", BUCKLING_PRESET)
    set_input(dash_duo, "#verify-element-size", BUCKLING_ELEMENT_SIZE)
    set_input(dash_duo, "#verify-modes", 1)
    click_radio(dash_duo, "#verify-buckling", "on")
    select_option(dash_duo, "#verify-buckling-case", BUCKLING_CASE)
    _run_and_wait(dash_duo, timeout=150)
    dash_duo.wait_for_element("#verify-buckling-table", timeout=10)
    rows = dash_duo.find_elements("#verify-buckling-table tbody tr")
    assert rows
    first = [c.text for c in rows[0].find_elements("css selector", "td")]
    assert float(first[1]) > 0 and float(first[4]) > 0, first
    assert BUCKLING_CASE in dash_duo.find_element("#verify-status").text
    n_points = dash_duo.driver.execute_script(
        "const g = document.querySelector('#verify-buckling-fig .js-plotly-plot');"
        "return g && g.data ? g.data.filter(t => t.mode === 'markers+text').map(t => t.x.length) : null;")
    assert n_points and len(n_points) == 2 and all(n > 0 for n in n_points)
    screenshot(dash_duo, "#verify-buckling-card", BUCKLING_SCREENSHOT)



def test_a_tiny_deflection_is_not_flagged_red_and_a_long_run_reports_its_time(dash_app):
    """Issue 16: red -105.9 % on a 7e-5 in deflection; no elapsed time during a 31 s
    CalculiX run."""
    import time as _time

    from app.pages import verify as page
    from app.verify_views import static_table

    case = {"name": "torque", "w_le": {"fe": 1.0, "ritz": 1.01, "diff_pct": 1.0},
            "w_te": {"fe": 7e-5, "ritz": -4e-6, "diff_pct": -105.9},
            "twist_deg": {"fe": 2.0, "ritz": 2.3, "diff_pct": 15.0}}
    html_text = str(static_table({"static": [case]}))
    assert html_text.count("diff-bad") == 1 and "diff-small" in html_text       # the twist, not w_te
    said = []
    old = page.TICK_S
    page.TICK_S = 0.05
    try:
        assert page.with_elapsed(lambda: (_time.sleep(0.3), 42)[1], said.append, "Running") == 42
    finally:
        page.TICK_S = old
    assert said[0] == "Running…" and len(said) >= 3 and said[-1].endswith(" s")
