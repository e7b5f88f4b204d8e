"""The trades page: a user sweep (2 cases) through the app's background callback, in
headless Chromium, to completion, then "Export CSV" read back from the download folder.

Physics the page must not distort: on the Henson tow-steered wing at its static load
cases, one-layer UD and VAT skins are both strain-feasible at minimum gauge, so both
cases converge to the same (minimum-gauge) weight, split equally between linked skins.
"""
from __future__ import annotations

import csv
import io
import json
import os
import re
import time
from pathlib import Path

import dash
import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

from .ui import scroll as _scroll
from .ui import select_option as _select
from .ui import set_input as _set

SCREENSHOT = os.environ.get("STEERWING_TRADES_SCREENSHOT", "/tmp/steerwing-trades.png")


def test_matrices_are_built_from_the_inputs(dash_app):
    import app.pages.trades as tr

    [m] = tr.build_matrices("henson-table-6-3", 6, None, None, None, None, None, None, None, 2)
    assert m["order"] == 6 and len(m["cases"]) == 18
    ms = tr.build_matrices(tr.SWEEP, 5, "business-jet", ["UD", "VAT"], [1, 4], "2, 3",
                           ["strain", "ply_percent"], "2.5, -1", 3, 1)
    assert [m["spars"] for m in ms] == [{"count": 2}, {"count": 3}]
    assert [c["case"] for c in ms[1]["cases"]] == ["UD-1L-3sp", "UD-4L-3sp", "VAT-1L-3sp", "VAT-4L-3sp"]
    assert ms[0]["cases"][0]["constraints"] == ["strain"]            # no ply % for one layer
    assert ms[0]["cases"][1]["constraints"] == ["strain", "ply_percent"]
    assert ms[0]["load_factors"] == [2.5, -1.0] and ms[0]["use_design_loads"] is False
    [m] = tr.build_matrices(tr.SWEEP, 5, "henson-tow-steered-wing", ["UD"], [1], "", ["strain"], "", 2, 1)
    assert m["use_design_loads"] is True and m["nt"] == [2, 2] and "spars" not in m
    for args, message in [
        ((tr.SWEEP, 5, "henson-tow-steered-wing", ["UD"], [1], "", ["strain"], "2.5", 2, 1), "no flight"),
        ((tr.SWEEP, 5, "business-jet", [], [1], "", ["strain"], "2.5", 2, 1), "at least one"),
        ((tr.SWEEP, 5, "business-jet", ["UD"], [1], "x", ["strain"], "2.5", 2, 1), "spar count"),
        ((tr.SWEEP, 2, "business-jet", ["UD"], [1], "", ["strain"], "2.5", 2, 1), "Ritz order"),
    ]:
        with pytest.raises(tr.FormError, match=message):
            tr.build_matrices(*args)


def test_sweeps_choose_rigid_or_elastic_aero_loads(dash_app):
    import app.pages.trades as tr

    args = (tr.SWEEP, 5, "business-jet", ["UD"], [4], "", ["strain"], "2.5, -1", 2, 1)
    [m] = tr.build_matrices(*args, "elastic")
    assert m["aero_loads"] == "elastic" and m["load_factors"] == [2.5, -1.0]
    [m] = tr.build_matrices(*args)                                  # default: rigid
    assert m["aero_loads"] == "rigid"
    [m] = tr.build_matrices(*args[:7], "", 2, 1, "rigid")           # design load cases only
    assert "aero_loads" not in m and m["use_design_loads"] is True
    with pytest.raises(tr.FormError, match="elastic aero loads apply to the load factors"):
        tr.build_matrices(*args[:7], "", 2, 1, "elastic")
    with pytest.raises(tr.FormError, match="rigid or elastic"):
        tr.build_matrices(*args, "flexible")
    [m] = tr.build_matrices("henson-table-6-3", 6, None, None, None, None, None, None, None, 2,
                            "elastic")
    assert "aero_loads" not in m                                    # a preset keeps its own
    # what the engine makes of it: elastic trimmed cases
    import engine.sizing.trade as T
    [m] = tr.build_matrices(*args, "elastic")
    assert T._options(m, m["cases"][0]).aero_loads == "elastic"


def test_every_column_has_a_header_with_its_unit(dash_app):
    import app.pages.trades as tr
    import engine.sizing.trade as T

    rows = [{"case": "a", "aero_loads": "elastic", T.alpha_column(2.5): 7.349, T.alpha_column(-1.0): -4.891,
             "min_buckling_factor": 2.25, "max_lift": None, "converged": True}]
    cols = tr.columns(rows)
    assert [c["id"] for c in cols] == ["open"] + T.columns(rows)
    assert T.columns(rows) == T.COLUMNS[:T.COLUMNS.index("min_buckling_factor") + 1] + [
        "alpha_at_p2_5g_deg", "alpha_at_m1g_deg"] + T.COLUMNS[T.COLUMNS.index("min_buckling_factor") + 1:]
    names = {c["id"]: c["name"] for c in cols}
    assert set(T.COLUMNS) <= set(T.LABELS)                        # no raw ids as headers
    for c in T.columns(rows):
        assert names[c] == T.header(c) == tr.label(c)             # the CSV's headers
        unit = T.unit(c)
        if unit:
            assert names[c].endswith(f"({unit})") and names[c].count("(") == 1, names[c]
    assert names["weight_total_lb"] == "Skin weight (lb)" and names["weight_structure_lb"] == "Structural weight (lb)"
    assert names["n_spars"] == "Spars" and names["n_ribs"] == "Ribs" and names["time_s"] == "Time (s)"
    assert names["alpha_at_p2_5g_deg"] == "α at +2.5 g (deg)" and names["alpha_at_m1g_deg"] == "α at \u22121 g (deg)"
    assert names["max_buckling"] == "max g buckling" and names["max_lift"] == "max g lift"
    assert names["min_buckling_factor"] == "Min buckling factor" and names["open"] == "Sized design"
    types = {c["id"]: c["type"] for c in cols}
    assert types["min_buckling_factor"] == types["max_lift"] == types["alpha_at_m1g_deg"] == "numeric"
    assert types["n_spars"] == types["weight_structure_lb"] == "numeric"
    assert types["aero_loads"] == "text" and {c["id"]: c.get("presentation") for c in cols}["open"] == "markdown"
    shown = tr.table_rows(rows)
    assert shown[0]["aero_loads"] == "elastic" and shown[0]["min_buckling_factor"] == 2.25
    assert shown[0]["converged"] == "yes" and shown[0]["alpha_at_m1g_deg"] == -4.891      # a number
    assert shown[0]["open"] == ""                                                         # no sized design
    # the multi-start and the converged panel order of each sizing
    assert names["starts"] == "Starts (θ0: weight lb, angles deg)" and names["panel_order"] == "Panel order"
    assert types["starts"] == "text" and types["panel_order"] == "numeric"


def test_one_minus_sign_on_screen(dash_app):
    """Bug: minus signs on screen mixed "−" (the table's number format) and "-" (text
    cells).  Convention: "−" (U+2212) on screen, in text cells too; labels keep hyphens."""
    import app.pages.trades as tr

    starts = "-45: 23.8 lb (-35.6/-44.6) *; +0: 24.1 lb (0.0/0.0); -.5: 1 lb (x)"
    [row] = tr.table_rows([{"case": "UD-1L-3sp", "starts": starts, "message": "max g = -0.5; ply-drop",
                            "constraints": "strain+ply_percent"}])
    assert row["starts"] == "\u221245: 23.8 lb (\u221235.6/\u221244.6) *; +0: 24.1 lb (0.0/0.0); \u2212.5: 1 lb (x)"
    assert row["message"] == "max g = \u22120.5; ply-drop" and row["case"] == "UD-1L-3sp"
    assert "-" not in row["starts"]


def test_the_chart_follows_the_rows_the_table_shows(dash_app):
    """Bug: the chart ignored the table's filters.  It is drawn from the table's shown rows
    (derived_virtual_data: filtered and sorted), skins stacked under the spars and ribs."""
    import app.pages.trades as tr

    shown = [{"case": "VAT-1L-3sp", "laminate": "VAT", "weight_total_lb": 500.0, "weight_structure_lb": 640.0,
              "weight_spars_lb": 103.0, "weight_ribs_lb": 37.0, "n_spars": 3, "converged": "yes", "feasible": "yes"},
             {"case": "UD-1L-3sp", "laminate": "UD", "weight_total_lb": 541.0, "weight_structure_lb": 681.0,
              "converged": "no", "feasible": "yes"}]
    fig = tr._figure(shown, '{laminate} icontains "1l"').to_plotly_json()
    bars = [(t["name"], list(t["x"]), list(t["y"])) for t in fig["data"]]
    assert bars == [("UD skins", ["UD-1L-3sp"], [541.0]), ("VAT skins", ["VAT-1L-3sp"], [500.0]),
                    ("spars, ribs, core", ["VAT-1L-3sp", "UD-1L-3sp"], [140.0, 140.0])]
    assert fig["layout"]["barmode"] == "stack" and "filter: 2 cases" in fig["layout"]["title"]["text"]
    assert list(fig["layout"]["xaxis"]["categoryarray"]) == ["VAT-1L-3sp", "UD-1L-3sp"]     # the table's order
    assert list(fig["data"][0]["marker"]["pattern"]["shape"]) == ["/"]                      # not converged
    fig = tr._figure(shown[:1], "{laminate} icontains vat").to_plotly_json()
    assert [t["name"] for t in fig["data"]] == ["VAT skins", "spars, ribs, core"]
    assert "No case matches" in str(tr._figure([], "{case} icontains zzz").to_plotly_json()["layout"])
    assert "Run a matrix" in str(tr._figure([], None).to_plotly_json()["layout"])
    with pytest.raises(dash.exceptions.PreventUpdate):
        tr._figure("forged", None)


def test_an_identical_matrix_comes_from_the_cache(dash_app):
    """Bug: rerunning the same matrix recomputed it (29.6 s, then 18.9 s).  The second run of
    an identical matrix (same canonical matrix, same engine tag) is a cache read; another
    worker count is the same matrix; a changed matrix is computed."""
    import app.trades_views as V

    m = {"name": "user sweep", "design": "henson-tow-steered-wing", "order": 4, "nt": [2, 2],
         "use_design_loads": True, "load_factors": [], "processes": 1,
         "cases": [{"case": "UD-1L", "family": "UD", "n_layers": 1, "ply_percent": [60, 30, 10],
                    "constraints": ["strain"]}]}
    t = time.perf_counter()
    first, info = V.run_cached(m, 1)
    t_first = time.perf_counter() - t
    assert not info["from_cache"] and first[0]["converged"]
    t = time.perf_counter()
    again, info = V.run_cached(dict(m, processes=2), 2)
    t_again = time.perf_counter() - t
    assert info["from_cache"] and again == first and t_again < 1.0, t_again
    assert info["seconds"] == pytest.approx(t_first, rel=0.5)       # what the computation took
    t = time.perf_counter()
    other, info = V.run_cached(dict(m, order=5), 1)
    assert not info["from_cache"] and other[0]["design"]["order"] == 5 and first[0]["design"]["order"] == 4
    print(f"\ncache: first run {t_first:.2f} s, identical matrix {t_again * 1e3:.0f} ms, "
          f"changed matrix {time.perf_counter() - t:.2f} s")
    # a matrix with a failed case is not stored
    bad = dict(m, cases=[dict(m["cases"][0], constraints=["nonsense"])])
    assert not V.run_cached(bad, 1)[1]["from_cache"] and not V.run_cached(bad, 1)[1]["from_cache"]


def test_a_run_of_cached_matrices_is_answered_before_a_job_starts(dash_app):
    """Every matrix of a Run in the cache: the request's pre-job check answers with the
    finished outputs (no background job, no wait for a worker process); otherwise None."""
    import app.pages.trades as tr
    import app.trades_views as V

    inputs = dict(preset=tr.SWEEP, order=4, processes=1, design="henson-tow-steered-wing", families=["UD"],
                  layers=[1], spars="2, 3", constraints=["strain"], load_factors="", nt=2, aero_loads="rigid")
    assert tr._check_before_job(1, **inputs) is None                       # not computed yet: start a job
    _n, matrices = tr._matrices(**inputs)
    V.run_cached(matrices[0], 1)
    assert tr._check_before_job(1, **inputs) is None                       # one of two: still a job
    V.run_cached(matrices[1], 1)
    t = time.perf_counter()
    out = tr._check_before_job(1, **dict(inputs, processes=2))
    took = time.perf_counter() - t
    assert took < 1.0 and out["status"].startswith("Done: 2 cases in 0.0 s (from the cache"), (took, out["status"])
    assert [r["case"] for r in out["table"]] == ["UD-1L-2sp", "UD-1L-3sp"]
    assert [r["n_spars"] for r in out["store"]] == [2, 3] and out["progress_value"] == out["progress_max"] == "2"
    assert out["meta"]["spars"] == "2, 3" and out["meta"]["matrix"] == "user-sweep"
    assert out["table"][0]["open"].startswith("[Open in Design](/design?d=")
    print(f"\npre-job cache answer: {took * 1e3:.0f} ms")


def _traces(dash_duo):
    """The weight chart's bar traces: [name, cases]."""
    return dash_duo.driver.execute_script(
        "const g = document.querySelector('#trade-fig .js-plotly-plot');"
        "return g && g.data ? g.data.map(t => [t.name, Array.from(t.x)]) : null;")


def _check(dash_duo, container, wanted):
    """Make the checklist/radio `container` hold exactly `wanted` (values as strings)."""
    for inp in dash_duo.find_elements(f"{container} input"):
        on = inp.is_selected()
        if (inp.get_attribute("value") in wanted) != on:
            dash_duo.driver.execute_script("arguments[0].click();", inp)


def _user_sweep(dash_duo, order: int):
    """The small user sweep of the browser tests: UD and VAT, one layer, strain only, no load
    factors, the Henson tow-steered wing at Ritz order `order`, one process."""
    _select(dash_duo, "#trade-preset", "User sweep (below)")
    dash_duo.wait_for_element("#trade-sweep-block.sweep-on", timeout=5)
    _select(dash_duo, "#trade-design", "henson-tow-steered-wing")
    _check(dash_duo, "#trade-families", {"UD", "VAT"})
    _check(dash_duo, "#trade-layers", {"1"})
    _check(dash_duo, "#trade-constraints", {"strain"})
    _check(dash_duo, "#trade-nt", {"2"})
    _set(dash_duo, "#trade-load-factors", "")
    _set(dash_duo, "#trade-order", order)
    _set(dash_duo, "#trade-processes", 1)


@pytest.mark.browser
@pytest.mark.slow
def test_trades_page_sweep_and_export(dash_duo, dash_app):
    import app.pages.trades as tr
    import engine.sizing.trade as T

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/trades", timeout=20)
    dash_duo.wait_for_element("#trade-run", timeout=20)
    assert "30 s" in dash_duo.find_element("#trade-order-hint").text

    _user_sweep(dash_duo, order=5)
    run = dash_duo.find_element("#trade-run")
    _scroll(dash_duo, run)
    run.click()

    deadline = time.time() + 60
    while time.time() < deadline:
        if dash_duo.find_element("#trade-status").text.startswith("Done"):
            break
        err = dash_duo.find_elements("#trade-error:not([hidden])")
        assert not err, f"the page reported an error: {err[0].text}"
        time.sleep(0.3)
    status = dash_duo.find_element("#trade-status").text
    assert status.startswith("Done: 2 cases"), status
    assert "all converged" in status
    prog = dash_duo.find_element("#trade-progress")
    assert prog.get_attribute("value") == "2" and prog.get_attribute("max") == "2"

    cases = [c.text for c in dash_duo.find_elements("#trade-table td[data-dash-column='case']")]
    assert cases == ["UD-1L", "VAT-1L"]
    assert [c.text for c in dash_duo.find_elements("#trade-table td[data-dash-column='n_layers']")] == ["1", "1"]
    headers = dash_duo.find_element("#trade-table").text
    assert "Skin weight (lb)" in headers and "Structural weight (lb)" in headers and "Time (s)" in headers
    assert "Min buckling factor" in headers and "Spars" in headers and "Ribs" in headers
    assert "(lb) (lb)" not in headers and "time_s" not in headers
    assert [c.text for c in dash_duo.find_elements("#trade-table td[data-dash-column='n_spars']")] == ["5", "5"]
    weights = [float(c.text) for c in
               dash_duo.find_elements("#trade-table td[data-dash-column='weight_total_lb']")]
    floor = 2 * 192 * (72 + 35) / 2 * 0.020 * 0.058      # both skins at the one-layer gauge, 0.020 in
    assert all(floor * 0.999 < w < 1000 for w in weights) and abs(weights[0] - weights[1]) < 0.01 * weights[0]
    structure = [float(c.text) for c in
                 dash_duo.find_elements("#trade-table td[data-dash-column='weight_structure_lb']")]
    assert all(s > w + 10 for s, w in zip(structure, weights))      # five spars and ten ribs on top
    traces = _traces(dash_duo)
    assert traces == [["UD skins", ["UD-1L"]], ["VAT skins", ["VAT-1L"]],
                      ["spars, ribs, core", ["UD-1L", "VAT-1L"]]]

    # filter the table natively, in lower case (bug: "vat" found nothing): only the VAT row
    # stays, in the table and in the chart (bug: the chart ignored the filters)
    filt = dash_duo.find_element("#trade-table th.dash-filter[data-dash-column='laminate'] input")
    _scroll(dash_duo, filt)
    filt.send_keys("vat" + Keys.ENTER)
    dash_duo.wait_for_text_to_equal("#trade-table td[data-dash-column='case']", "VAT-1L", timeout=5)
    assert len(dash_duo.find_elements("#trade-table td[data-dash-column='case']")) == 1
    until(lambda: _traces(dash_duo) == [["VAT skins", ["VAT-1L"]], ["spars, ribs, core", ["VAT-1L"]]],
          timeout=10, msg=f"the chart does not follow the filter: {_traces(dash_duo)}")
    title = dash_duo.driver.execute_script(
        "return document.querySelector('#trade-fig .js-plotly-plot').layout.title.text;")
    assert "filter: 1 case" in title
    filt.send_keys(Keys.CONTROL, "a")
    filt.send_keys(Keys.BACKSPACE, Keys.ENTER)
    until(lambda: len(_traces(dash_duo) or []) == 3, timeout=10, msg="the chart did not come back")
    # a numeric filter in another column: the chart follows it too
    filt = dash_duo.find_element("#trade-table th.dash-filter[data-dash-column='case'] input")
    _scroll(dash_duo, filt)
    filt.send_keys("ud" + Keys.ENTER)
    until(lambda: _traces(dash_duo) == [["UD skins", ["UD-1L"]], ["spars, ribs, core", ["UD-1L"]]],
          timeout=10, msg=f"the chart does not follow the case filter: {_traces(dash_duo)}")
    filt.send_keys(Keys.CONTROL, "a")
    filt.send_keys(Keys.BACKSPACE, Keys.ENTER)
    until(lambda: len(_traces(dash_duo) or []) == 3, timeout=10, msg="the chart did not come back")

    # export the CSV and read it back from the browser's download folder
    folder = Path(dash_duo.download_path)
    before = set(folder.glob("*.csv")) if folder.is_dir() else set()
    button = dash_duo.find_element("#trade-export")
    _scroll(dash_duo, button)
    button.click()
    deadline, path = time.time() + 15, None
    while time.time() < deadline and path is None:
        new = set(folder.glob("*.csv")) - before if folder.is_dir() else set()
        path = next(iter(new), None)
        time.sleep(0.3)
    assert path is not None, f"no CSV downloaded into {folder}"
    time.sleep(0.3)
    assert re.fullmatch(r"henson-tow-steered-wing_user-sweep_\d{4}-\d{2}-\d{2}_[0-9a-f]{8}\.csv", path.name), path.name
    raw = path.read_bytes()
    assert raw.startswith(b"\xef\xbb\xbf")                        # UTF-8 BOM for spreadsheets
    block, table = T.read_csv(raw.decode(T.CSV_ENCODING))
    assert block["Design"] == "henson-tow-steered-wing" and block["Ritz order"] == "5"
    assert block["Loads"] == "the design's load cases (pressure -0.5 psi, tip torque)"
    assert block["Engine"].startswith("steerwing ") and block["Spars"] == "5"
    assert list(table[0])[:3] == ["Case", "Laminate", "Layers"]
    assert list(table[0]) == [h.text for h in dash_duo.find_elements("#trade-table th.dash-header")
                              ][1:]                                # the screen's headers ("Sized design" aside)
    assert [r["Case"] for r in table] == ["UD-1L", "VAT-1L"]
    assert [abs(float(r["Skin weight (lb)"]) - w) < 1e-3 * w for r, w in zip(table, weights)] == [True, True]
    assert table[0]["Converged"] == "True" and table[0]["Spars"] == "5"
    assert len(T.columns()) == len(table[0])
    assert tr.T is T

    dash_duo.driver.execute_script("window.scrollTo(0, 0);")
    dash_duo.driver.set_window_size(1400, 1500)
    time.sleep(0.3)
    dash_duo.driver.save_screenshot(SCREENSHOT)

    # the 18-case preset in two processes, cancelled once the first cases are in
    import psutil
    fixtures = {p.pid for p in psutil.Process().children(recursive=True)}
    _select(dash_duo, "#trade-preset", "henson-table-6-3 (18 cases)")
    dash_duo.wait_for_element("#trade-sweep-block.sweep-off", timeout=5)
    _set(dash_duo, "#trade-order", 6)
    _set(dash_duo, "#trade-processes", 2)
    run = dash_duo.find_element("#trade-run")
    _scroll(dash_duo, run)
    run.click()
    deadline = time.time() + 40
    while time.time() < deadline and not dash_duo.find_element("#trade-status").text.startswith(
            "Running: "):
        time.sleep(0.2)
    status = dash_duo.find_element("#trade-status").text
    assert status.startswith("Running: ") and "/ 18 cases" in status, status
    assert dash_duo.find_element("#trade-progress").get_attribute("max") == "18"
    cancel = dash_duo.find_element("#trade-cancel")
    _scroll(dash_duo, cancel)
    cancel.click()
    dash_duo.wait_for_contains_text("#trade-status", "Cancelled", timeout=10)
    dash_duo.wait_for_element("#trade-run:not([disabled])", timeout=10)
    n = len(dash_duo.find_elements("#trade-table td[data-dash-column='case']"))
    assert 1 <= n < 18
    # the job and its worker processes are gone (processes of the session's fixtures, such as
    # the Celery workers of the scale-out tests, were there before the run and stay)
    deadline = time.time() + 10
    while time.time() < deadline:
        left = [p for p in psutil.Process().children(recursive=True)
                if p.pid not in fixtures and "python" in " ".join(p.cmdline()[:1]).lower()]
        if not left:
            break
        time.sleep(0.3)
    assert not left, [p.cmdline() for p in left]
    time.sleep(1.5)
    assert len(dash_duo.find_elements("#trade-table td[data-dash-column='case']")) == n


def _run_and_wait(dash_duo, timeout=60):
    """Click Run and wait for "Done"; the seconds from the click to it."""
    before = dash_duo.find_element("#trade-status").text
    run = dash_duo.find_element("#trade-run")
    _scroll(dash_duo, run)
    t0 = time.perf_counter()
    run.click()
    deadline = time.time() + timeout
    while time.time() < deadline:
        text = dash_duo.find_element("#trade-status").text
        if text.startswith("Done") and text != before:
            return time.perf_counter() - t0, text
        err = dash_duo.find_elements("#trade-error:not([hidden])")
        assert not err, f"the page reported an error: {err[0].text}"
        time.sleep(0.05)
    raise AssertionError(f"no Done within {timeout} s: {dash_duo.find_element('#trade-status').text}")


@pytest.mark.browser
@pytest.mark.slow
def test_trades_rerun_comes_from_the_cache_and_a_row_opens_in_design(dash_duo, dash_app):
    """Bugs: rerunning the same matrix recomputed it; no way to look at a row's sized design.
    The second Run of the same sweep is a cache read; "Open in Design" on the VAT row opens
    that row's sized design on the Design page (its name, its kept skins and their weight)."""
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/trades", timeout=20)
    dash_duo.wait_for_element("#trade-run", timeout=20)
    dash_duo.wait_for_element("#trade-preset", timeout=20)
    _user_sweep(dash_duo, order=4)

    first, status = _run_and_wait(dash_duo)
    assert status.startswith("Done: 2 cases") and "from the cache" not in status, status
    weights = [float(c.text) for c in dash_duo.find_elements("#trade-table td[data-dash-column='weight_total_lb']")]
    second, status = _run_and_wait(dash_duo)
    assert status.startswith("Done: 2 cases") and "from the cache" in status, status
    assert float(status.split(" in ")[1].split(" s")[0]) < 1.0, status   # the job's own time
    assert second < 2.0, second                     # click to "Done": answered before a job starts
    assert [float(c.text) for c in
            dash_duo.find_elements("#trade-table td[data-dash-column='weight_total_lb']")] == weights
    print(f"\nrun {first:.1f} s, identical rerun {second:.2f} s (click to Done): {status}")

    # "Open in Design" on the VAT row (found with a lower-case filter)
    filt = dash_duo.find_element("#trade-table th.dash-filter[data-dash-column='laminate'] input")
    _scroll(dash_duo, filt)
    filt.send_keys("vat" + Keys.ENTER)
    dash_duo.wait_for_text_to_equal("#trade-table td[data-dash-column='case']", "VAT-1L", timeout=5)
    vat_weight = float(dash_duo.find_element("#trade-table td[data-dash-column='weight_total_lb']").text)
    link = dash_duo.find_element("#trade-table td[data-dash-column='open'] a")
    assert link.text == "Open in Design" and "/design?d=" in link.get_attribute("href")
    _scroll(dash_duo, link)
    link.click()
    until(lambda: dash_duo.find_elements("#design-name"), timeout=30, msg="the Design page did not open")
    name = "Henson tow-steered wing (Tables 4-1 to 4-3, section 4.4) · sized: user sweep, case VAT-1L"
    until(lambda: dash_duo.find_element("#design-name").get_attribute("value") == name, timeout=20,
          msg=f"not the row's design: {dash_duo.find_element('#design-name').get_attribute('value')!r}")
    until(lambda: dash_duo.find_elements("#design-sized-skins")
          and dash_duo.find_element("#design-sized-skins").is_displayed(), timeout=20,
          msg="the sized skins are not kept")
    until(lambda: dash_duo.find_element("#design-weight-skins").text.endswith(" lb"), timeout=40,
          msg="no skin weight")
    shown = float(dash_duo.find_element("#design-weight-skins").text.split()[0])
    assert shown == pytest.approx(vat_weight, rel=2e-3), (shown, vat_weight)
    assert "/design" in dash_duo.driver.current_url


def test_export_neutralises_formulas(dash_app):
    import app.pages.trades as tr

    func = getattr(tr._export, "__wrapped__", tr._export)
    out = func(1, [{"case": "=HYPERLINK(\"x\")", "laminate": "UD", "weight_total_lb": 1.5,
                    "message": "+cmd"}])
    rows = list(csv.reader(io.StringIO(out["content"].lstrip("\ufeff"))))
    assert rows[1][0] == "'=HYPERLINK(\"x\")" and rows[1][-1] == "'+cmd"
    assert out["filename"] == "trade-table.csv"                      # no metadata: a plain name


def test_exports_are_named_and_carry_the_run(dash_app):
    """Bug: the file was always trade-matrix.csv, with no preset / order / load information."""
    import app.pages.trades as tr
    import engine.sizing.trade as T

    [m] = tr.build_matrices(tr.SWEEP, 5, "business-jet", ["UD"], [1], "3", ["strain"], "2.5, -1", 2, 1)
    meta = tr.V.plain(tr.V.metadata([m], tr.SWEEP_LABEL, "2025-02-03T10:00:00Z"))
    design = {"kind": "wing", "name": "x · sized: user sweep, case UD-1L-3sp"}
    rows = [{"case": "UD-1L-3sp", "laminate": "UD", "n_spars": 3, "weight_total_lb": 541.0,
             "weight_structure_lb": 681.0, T.alpha_column(2.5): 5.2, T.alpha_column(-1.0): -4.2,
             "converged": True, "design": design}]
    out = getattr(tr._export, "__wrapped__", tr._export)(1, rows, meta)
    h = T.matrix_hash([m])[:8]
    assert out["filename"] == f"business-jet_user-sweep_2025-02-03_{h}.csv"
    assert out["content"].startswith("\ufeff# steerwing trade table,")
    block, table = T.read_csv(out["content"])
    assert block["Design"] == "business-jet" and block["Ritz order"] == "5" and block["Spars"] == "3"
    assert block["Loads"] == "trimmed at +2.5 g, -1 g (rigid vortex-lattice loads)"
    assert block["Engine"].startswith("steerwing ") and block["Engine tag"].startswith(block["Engine"].split()[1])
    assert float(table[0]["α at \u22121 g (deg)"]) == -4.2 and table[0]["Structural weight (lb)"] == "681"
    assert "sized:" not in out["content"]                             # the designs are in the JSON only
    out = getattr(tr._export_json, "__wrapped__", tr._export_json)(1, rows, meta)
    assert out["filename"] == f"business-jet_user-sweep_2025-02-03_{h}.json"
    data = json.loads(out["content"])
    assert data["meta"]["order"] == 5 and data["meta"]["load_factors"] == [2.5, -1.0]
    assert data["rows"][0]["design"] == design and data["headers"]["weight_total_lb"] == "Skin weight (lb)"
    # forged metadata: a plain name, never a path
    out = getattr(tr._export, "__wrapped__", tr._export)(1, rows, {"design": "../x", "matrix": 5})
    assert "/" not in out["filename"] and out["filename"].endswith(".csv")
