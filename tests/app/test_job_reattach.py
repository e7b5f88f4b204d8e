"""A running job survives leaving its page (issue 16: "even a running optimisation [is] gone
('Ready.')"; "a running Optimise / Trades / Verify job keeps running and re-attaches when the
user returns").

Each test starts a job, leaves (another page, or a reload), comes back while it runs and checks
that the page shows the job as running (Run disabled, Cancel enabled, the progress moving) and
then shows its result; or that Cancel of a re-attached job stops it.  The reference is the job's
own record (app.jobs) and what the page showed before leaving.
"""
from __future__ import annotations

import time

import pytest

from .ui import click_radio, select_option, set_input


def _start_optimisation(dash_duo, maxiter=18):
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/optimise", timeout=20)
    dash_duo.wait_for_element("#opt-preset", timeout=20)
    select_option(dash_duo, "#opt-preset", "business-jet")
    click_radio(dash_duo, "#opt-family", "VAT")
    click_radio(dash_duo, "#opt-layers", "4")
    set_input(dash_duo, "#opt-load-factors", "2.5, -1")
    set_input(dash_duo, "#opt-order", 8)
    box = dash_duo.find_element("#opt-constraints input[value='buckling']")   # a slower run
    dash_duo.driver.execute_script("arguments[0].click()", box)
    set_input(dash_duo, "#opt-maxiter", maxiter)
    dash_duo.find_element("#opt-run").click()


def _iteration(dash_duo) -> int:
    text = dash_duo.find_element("#opt-status").text
    if text.startswith("Iteration "):
        return int(text.split()[1])
    return -1


def _leave_and_return(dash_duo, how: str):
    if how == "nav":
        dash_duo.find_element("a.nav-link[href='/']").click()
        dash_duo.wait_for_element(".page.home", timeout=20)
        time.sleep(2.0)                        # the job goes on while nobody watches
        dash_duo.find_element("a.nav-link[href='/optimise']").click()
    else:
        dash_duo.driver.refresh()
    dash_duo.wait_for_element("#opt-run", timeout=20)


@pytest.mark.browser
@pytest.mark.parametrize("how", ["nav", "reload"])
def test_a_running_optimisation_reattaches(dash_duo, dash_app, how):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    _start_optimisation(dash_duo)
    until(lambda: _iteration(dash_duo) >= 1, timeout=60, msg="the run did not start")
    before = _iteration(dash_duo)
    _leave_and_return(dash_duo, how)
    # re-attached: the job's progress, not "Ready."; Run locked, Cancel offered
    until(lambda: _iteration(dash_duo) >= before, timeout=15,
          msg=f"no progress shown after coming back ({how}): {dash_duo.find_element('#opt-status').text!r}")
    assert dash_duo.find_element("#opt-run").get_attribute("disabled") == "true"
    assert dash_duo.find_element("#opt-cancel").get_attribute("disabled") is None
    # ... and it ends with the result on this page
    until(lambda: "Done" in dash_duo.find_element("#opt-status").text, timeout=240,
          msg=f"the re-attached run never showed its end: {dash_duo.find_element('#opt-status').text!r}")
    until(lambda: dash_duo.find_elements("#opt-verdict"), timeout=30, msg="no verdict after the run")
    assert dash_duo.find_element("#opt-run").get_attribute("disabled") is None
    assert len(dash_duo.find_elements("#opt-history-table tbody tr")) >= 2
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]


@pytest.mark.browser
def test_cancel_stops_a_reattached_optimisation(dash_duo, dash_app, app_cache_dir):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    _start_optimisation(dash_duo, maxiter=200)
    until(lambda: _iteration(dash_duo) >= 1, timeout=60, msg="the run did not start")
    _leave_and_return(dash_duo, "reload")
    until(lambda: dash_duo.find_element("#opt-cancel").get_attribute("disabled") is None, timeout=15,
          msg="Cancel is not offered for the re-attached run")
    dash_duo.find_element("#opt-cancel").click()
    until(lambda: "Cancelled" in dash_duo.find_element("#opt-status").text, timeout=15, msg="no Cancelled")
    until(lambda: dash_duo.find_element("#opt-run").get_attribute("disabled") is None, timeout=15,
          msg="Run is not offered again after Cancel")
    # the job itself stops: its record ends as cancelled within a few iterations
    import json
    # this browser session's record (the cache folder is shared by the tests of the session)
    sid = dash_duo.driver.get_cookie("steerwing_session")["value"]
    records = [app_cache_dir / "jobs" / sid / "optimise.json"]
    assert records[0].is_file()

    def state():
        return json.loads(records[0].read_text())["state"]
    until(lambda: state() == "cancelled", timeout=30, msg="the record does not say cancelled")
    # a live job touches its record at each iteration and every 5 s (heartbeat): a stopped one
    # does not.  The reload left no browser poll that could have ended its process, so the job
    # itself must see the cancel at its next iteration: within 90 s on a busy machine
    deadline = time.time() + 90
    stamp, still = None, False
    while time.time() < deadline and not still:
        time.sleep(7.0)
        rec = json.loads(records[0].read_text())
        still = rec["updated"] == stamp
        stamp = rec["updated"]
    assert still, "the cancelled job is still running"
    assert rec["state"] == "cancelled"
    # a reload after the cancel shows no running job
    dash_duo.driver.refresh()
    dash_duo.wait_for_element("#opt-run", timeout=20)
    time.sleep(1.5)
    assert dash_duo.find_element("#opt-run").get_attribute("disabled") is None


def _nav(dash_duo, href: str, ready: str):
    dash_duo.find_element(f"a.nav-link[href='{href}']").click()
    dash_duo.wait_for_element(ready, timeout=20)


@pytest.mark.browser
@pytest.mark.slow
def test_a_running_trade_matrix_reattaches_and_its_table_stays(dash_duo, dash_app):
    """The 18-case matrix: leave while it runs, come back to it running, see it end with all 18
    rows; leave again after it ended and the table (and its chart) are still there."""
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/trades", timeout=20)
    dash_duo.wait_for_element("#trade-run", timeout=20)
    dash_duo.wait_for_element("#trade-preset", timeout=20)
    select_option(dash_duo, "#trade-preset", "henson-table-6-3 (18 cases)")
    dash_duo.wait_for_element("#trade-sweep-block.sweep-off", timeout=5)
    set_input(dash_duo, "#trade-order", 5)
    set_input(dash_duo, "#trade-processes", 2)
    dash_duo.find_element("#trade-run").click()
    status = lambda: dash_duo.find_element("#trade-status").text  # noqa: E731
    until(lambda: status().startswith("Running: "), timeout=60, msg="the matrix did not start")
    _nav(dash_duo, "/", ".page.home")
    time.sleep(2.0)
    _nav(dash_duo, "/trades", "#trade-run")
    until(lambda: status().startswith("Running") or status().startswith("Done"), timeout=15,
          msg=f"the running matrix was not re-attached: {status()!r}")
    if status().startswith("Running"):
        assert dash_duo.find_element("#trade-run").get_attribute("disabled") == "true"
        assert dash_duo.find_element("#trade-progress").get_attribute("max") == "18"
    until(lambda: status().startswith("Done"), timeout=300, msg=f"the matrix never ended: {status()!r}")
    rows = lambda: len(dash_duo.find_elements("#trade-table td[data-dash-column='case']"))  # noqa: E731
    until(lambda: rows() == 18, timeout=20, msg="not all 18 cases in the table")
    # and the finished table survives another round trip, with its chart
    _nav(dash_duo, "/optimise", "#opt-run")
    _nav(dash_duo, "/trades", "#trade-run")
    until(lambda: rows() == 18, timeout=20, msg="the finished table was lost on navigation")
    assert status().startswith("Done") and "shown again" in status()
    until(lambda: dash_duo.find_elements("#trade-fig .js-plotly-plot .bars"), timeout=20,
          msg="no chart for the restored table")
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]


@pytest.mark.browser
@pytest.mark.ccx
@pytest.mark.slow
@pytest.mark.skipif(__import__("shutil").which("ccx") is None, reason="needs the CalculiX solver ccx")
def test_a_running_verification_reattaches(dash_duo, dash_app):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/verify", timeout=20)
    dash_duo.wait_for_element("#verify-run:not([disabled])", timeout=20)
    dash_duo.wait_for_element("#verify-preset", timeout=20)
    select_option(dash_duo, "#verify-preset", "henson-tow-steered-wing")
    set_input(dash_duo, "#verify-element-size", 8)
    set_input(dash_duo, "#verify-modes", 4)
    dash_duo.find_element("#verify-run").click()
    status = lambda: dash_duo.find_element("#verify-status").text  # noqa: E731
    until(lambda: status() not in ("", "Ready."), timeout=20, msg="the comparison did not start")
    first = status()
    dash_duo.driver.refresh()
    dash_duo.wait_for_element("#verify-run", timeout=20)
    until(lambda: dash_duo.find_element("#verify-run").get_attribute("disabled") == "true"
          or status().startswith("Done"), timeout=15, msg=f"not re-attached after a reload: {status()!r}")
    until(lambda: status().startswith("Done"), timeout=300, msg=f"the comparison never ended: {status()!r}")
    until(lambda: dash_duo.find_elements("#verify-table tbody tr"), timeout=20, msg="no comparison table")
    assert first != status()
    assert dash_duo.find_element("#verify-run").get_attribute("disabled") is None
