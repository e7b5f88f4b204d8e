"""The optimise page: a skin sizing through the app's background callback, in headless
Chromium — a short run to convergence with a live history, and a long one cancelled.

Physics the page must not distort: the Henson tow-steered wing at its static load cases,
one UD layer and a 2 x 2 thickness order, is strain-feasible at minimum gauge, so the
optimum is the minimum-gauge skin (both skins equal) and the result is converged.
"""
from __future__ import annotations

import json
import os
import re
import time
from pathlib import Path

import pytest

from .ui import click_radio as _click_radio
from .ui import set_input as _set

SCREENSHOT = os.environ.get("STEERWING_OPTIMISE_SCREENSHOT", "/tmp/steerwing-optimise.png")


def test_inputs_are_checked(dash_app):
    import app.optimise_layout as opt_layout
    import app.pages.optimise as opt

    assert opt_layout.DEFAULT_PRESET in opt_layout.wing_presets()
    assert opt.parse_load_factors("2.5, -1") == (2.5, -1.0)
    assert opt.parse_load_factors("  ") == ()
    design, o = opt.check_inputs("henson-tow-steered-wing", "UD", 1, 60, 30, 10, ["strain"], "", [],
                                 2, 5, 20)
    assert design["order"] == 5 and o.nt == (2, 2) and o.n_layers == 1 and o.load_factors == ()
    assert o.use_design_loads and o.strain and not o.flutter
    _, o = opt.check_inputs("business-jet", "VAT", 4, None, None, None, ["strain", "ply_percent"],
                            "2.5, -1", [], 3, 6, 20)
    assert o.load_factors == (2.5, -1.0) and o.ply_percent_bounds == (0.1, 0.6)
    assert not o.use_design_loads and o.link_pm45 and o.link_skins
    _, o = opt.check_inputs("business-jet", "VAT", 4, None, None, None, ["strain"], "2.5", [], 3, 6, 20,
                            links=[])
    assert not o.link_pm45 and not o.link_skins
    bad = [
        (("nope", "UD", 1, 60, 30, 10, ["strain"], "", [], 2, 5, 20), "wing preset"),
        (("henson-tow-steered-wing", "UD", 1, 60, 30, 20, ["strain"], "", [], 2, 5, 20), "sum to 100"),
        (("henson-tow-steered-wing", "UD", 1, 60, 30, 10, ["strain"], "2.5", [], 2, 5, 20), "no flight"),
        (("business-jet", "UD", 4, 0, 0, 0, ["strain"], "2.5, x", [], 2, 5, 20), "not a number"),
        (("business-jet", "UD", 4, 0, 0, 0, [], "2.5", [], 2, 5, 20), "at least one constraint"),
        (("business-jet", "UD", 4, 0, 0, 0, ["strain"], "2.5", [], 2, 1, 20), "Ritz order"),
        (("business-jet", "UD", 4, 0, 0, 0, ["strain"], "2.5", [], 2, 6, 0), "max iterations"),
    ]
    for args, message in bad:
        with pytest.raises(opt.FormError, match=message):
            opt.check_inputs(*args)


def test_history_csv_and_apply_link(dash_app):
    import app.optimise_views as opt_views
    from app.designs import files

    rows = [opt_views.history_row({"iteration": 1, "weight": 10.0, "max_constraint": {"strain": -0.5},
                             "time_s": 0.1})]
    text = opt_views.history_csv(rows)
    assert text.splitlines()[0].startswith("Iteration,Weight (lb)")
    assert text.splitlines()[1].startswith("1,10.0,-0.5")
    design = {"kind": "wing", "name": "x"}
    href = opt_views.apply_href(design)
    assert href.startswith("/design?d=") and files.decode_design(href.split("d=", 1)[1]) == design


def test_a_failed_result_says_so(dash_app):
    import app.optimise_views as opt_views

    res = {"converged": False, "feasible": False, "message": "infeasible: max g = 0.2; Iteration limit reached",
           "weight": 12.0, "weight_breakdown": {"upper": 6.0, "lower": 6.0},
           "constraints": {"max": {"strain": 0.2, "linear": None}}, "active": ["strain"],
           "variables": {"family": "VAT", "angles": {"upper": [10.0, -20.0], "lower": [10.0, -20.0]}},
           "seconds": 3.0, "iterations": 5}
    text = str(opt_views.result_panel(res))
    assert "Infeasible:" in text and "Iteration limit reached" in text and "not an optimum" in text
    assert "bad" in str(opt_views.result_panel(res)[0].className)
    res.update(feasible=True, message="Iteration limit reached")
    assert "NOT converged:" in str(opt_views.result_panel(res))
    assert "θ1 -20.0°" in str(opt_views.result_panel(res))
    res.update(converged=True, message="Optimization terminated successfully")
    assert str(opt_views.result_panel(res)[0].className) == "opt-verdict ok"




def _select(dash_duo, selector, value):
    el = dash_duo.find_element(selector)
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", el)
    dash_duo.select_dcc_dropdown(selector, value=value)




def _wait(dash_duo, cond, timeout, what):
    deadline = time.time() + timeout
    while time.time() < deadline:
        v = cond()
        if v:
            return v
        err = dash_duo.find_elements("#opt-error:not([hidden])")
        assert not err, f"the page reported an error: {err[0].text}"
        time.sleep(0.25)
    raise AssertionError(f"{what} after {timeout} s; status: {dash_duo.find_element('#opt-status').text}")


def _screenshot(dash_duo, path):
    dash_duo.driver.execute_script("window.scrollTo(0, 0);")
    dash_duo.driver.set_window_size(1400, 1500)
    time.sleep(0.3)
    dash_duo.driver.save_screenshot(path)


def _check(dash_duo, container, wanted):
    for inp in dash_duo.find_elements(f"{container} input"):
        if (inp.get_attribute("value") in wanted) != inp.is_selected():
            dash_duo.driver.execute_script("arguments[0].click();", inp)


def _history_rows(dash_duo):
    return dash_duo.find_elements("#opt-history-table tbody tr td[data-dash-column='iteration']")


@pytest.mark.browser
@pytest.mark.slow
def test_optimise_page_runs_and_cancels(dash_duo, dash_app):
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/optimise", timeout=20)
    dash_duo.wait_for_element("#opt-run", timeout=20)

    # 1. a short sizing to convergence
    _select(dash_duo, "#opt-preset", value="henson-tow-steered-wing")
    _click_radio(dash_duo, "#opt-family", "UD")
    _click_radio(dash_duo, "#opt-layers", "1")
    dash_duo.wait_for_element("#opt-p0", timeout=5)
    _click_radio(dash_duo, "#opt-nt", "2")
    _set(dash_duo, "#opt-load-factors", "")
    _set(dash_duo, "#opt-order", 5)
    _set(dash_duo, "#opt-maxiter", 30)
    dash_duo.find_element("#opt-run").click()

    _wait(dash_duo, lambda: "converged" in dash_duo.find_element("#opt-status").text.lower()
          and dash_duo.find_elements("#opt-verdict"), 60, "no result")
    verdict = dash_duo.find_element("#opt-verdict")
    assert verdict.text.startswith("Converged"), verdict.text
    assert "bad" not in verdict.get_attribute("class")
    rows = _history_rows(dash_duo)
    assert len(rows) >= 1 and rows[0].text == "1"
    _screenshot(dash_duo, SCREENSHOT.replace(".png", "-converged.png"))
    w = float(re.search(r"[\d.]+", dash_duo.find_element("#opt-weight").text).group())
    # no aero loads: the preset's pressure cases leave the skins at the one-layer laminate
    # gauge, 0.020 in (dissertation 6.2): both skins x 10,272 in^2 x 0.020 in x 0.058 lb/in^3
    floor = 2 * 192 * (72 + 35) / 2 * 0.020 * 0.058
    assert floor * 0.999 < w < 1000
    upper, lower = (float(v) for v in re.findall(
        r"(?:upper|lower) ([\d.]+)", dash_duo.find_element("#opt-weight + .stat-detail").text))
    assert abs(upper + lower - w) < 0.02 and abs(upper - lower) < 0.01  # linked skins
    href = dash_duo.find_element("#opt-apply").get_attribute("href")
    assert "/design?d=" in href
    from app.designs import files
    sized = files.decode_design(href.split("d=", 1)[1])
    assert sized["kind"] == "wing" and sized["order"] == 5
    assert len(sized["structure"]["skins"]["upper"]["layers"]) == 4  # 0/+45/-45/90 of one layer
    # the history and the sized design download into the browser's folder
    folder = Path(dash_duo.download_path)
    for button, pattern in (("#opt-download-button", "*.csv"), ("#opt-design-button", "*.json")):
        el = dash_duo.find_element(button)
        dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", el)
        el.click()
        deadline = time.time() + 10
        while time.time() < deadline and not list(folder.glob(pattern)):
            time.sleep(0.2)
        assert list(folder.glob(pattern)), f"no {pattern} downloaded into {folder}"
    time.sleep(0.3)
    text = next(folder.glob("*.csv")).read_text(encoding="utf-8").splitlines()
    assert text[0].startswith("Iteration,Weight (lb)") and len(text) == 1 + len(rows)
    assert json.loads(next(folder.glob("*.json")).read_text(encoding="utf-8")) == sized
    n_pts = dash_duo.driver.execute_script(
        "const g = document.querySelector('#opt-history-fig .js-plotly-plot');"
        "return g && g.data && g.data[0].x ? g.data[0].x.length : null;")
    assert n_pts == len(rows)
    dash_duo.wait_for_element("#opt-run:not([disabled])", timeout=10)
    assert dash_duo.find_element("#opt-cancel").get_attribute("disabled") is not None
    _wait(dash_duo, lambda: dash_duo.find_element("#opt-progress").get_attribute("value") == "1"
          and dash_duo.find_element("#opt-progress").get_attribute("max") == "1", 5,
          "the progress bar is not full at the end")
    assert dash_duo.find_element("#opt-status").text.startswith("Done")

    # 2. a long sizing, cancelled after the first iterations
    _select(dash_duo, "#opt-preset", value="business-jet")
    _click_radio(dash_duo, "#opt-family", "VAT")
    _click_radio(dash_duo, "#opt-layers", "4")
    _click_radio(dash_duo, "#opt-nt", "3")
    _check(dash_duo, "#opt-constraints", {"strain", "flutter", "ply_percent"})
    _check(dash_duo, "#opt-links", set())  # 4 x 2 thickness groups: ~40 iterations, ~15 s
    _set(dash_duo, "#opt-load-factors", "2.5, -1")
    _set(dash_duo, "#opt-order", 8)
    _set(dash_duo, "#opt-maxiter", 500)
    dash_duo.find_element("#opt-run").click()
    _wait(dash_duo, lambda: dash_duo.find_elements("#opt-cancel:not([disabled])"), 20,
          "Cancel never enabled")
    _wait(dash_duo, lambda: re.search(r"Iteration ([2-9]|\d\d+) \(max 500\)",
                                      dash_duo.find_element("#opt-status").text), 40,
          "no live progress")
    assert len(_history_rows(dash_duo)) >= 2 and _history_rows(dash_duo)[0].text == "1"
    prog = dash_duo.find_element("#opt-progress")
    status = dash_duo.find_element("#opt-status").text
    assert prog.get_attribute("max") == "500" and int(prog.get_attribute("value")) >= 2, status
    assert "Iteration" in dash_duo.find_element("#opt-status").text
    _screenshot(dash_duo, SCREENSHOT.replace(".png", "-running.png"))
    dash_duo.find_element("#opt-cancel").click()
    _wait(dash_duo, lambda: "cancelled" in dash_duo.find_element("#opt-status").text.lower(), 10,
          "not cancelled")
    assert "cancelled" in dash_duo.find_element("#opt-verdict").text.lower()
    dash_duo.wait_for_element("#opt-run:not([disabled])", timeout=10)
    n = len(_history_rows(dash_duo))
    time.sleep(2.0)  # the job is gone: the history stops growing
    assert len(_history_rows(dash_duo)) == n
    assert "cancelled" in dash_duo.find_element("#opt-status").text.lower()
    _screenshot(dash_duo, SCREENSHOT)
