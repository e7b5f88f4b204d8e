"""Issue 17's "Done when", in headless Chromium: size a steered and a straight design on the
Optimise page, save both to the library, restart the app, open the library, compare the
two, export the review report, and open the report from disk without a network.

The sizing (fast settings): the Henson wing at its static load cases, one layer, a 2 x 2
thickness order, Ritz order 5, at most 30 iterations, with a strain knockdown of 0.1 so
strain is active: UD keeps straight fibres (θ0 = θ1 = 0), VAT (fibre angles bounded to
-60 .. -5 deg, so the straight 0° start is out) steers them (θ0 ≠ θ1) and is lighter.  What is checked: both saves land as versions 1 of their names; after the
restart (a new server and a new Library on the same SQLite file) the Library lists both;
ticking them opens /compare with both library refs; the table says same planform, the
steered tip angle against 0 and a lower (green) total weight for the steered design;
the downloaded report has both designs' sizing histories and the comparison; opened from
disk with the network emulated offline and http(s) blocked, all its figures render and
the console has no errors.
"""
from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

from .test_review_report import _Links
from .ui import click_radio, select_option, set_input


@pytest.fixture
def library(tmp_path, dash_app):
    """The app's default library on a fresh SQLite file (the settings' URL again afterwards)."""
    from app.library import store

    url = f"sqlite:///{tmp_path / 'library.sqlite'}"
    lib = store.configure(url)
    yield lib
    store.configure(None)


def _size(dash_duo, family: str, previous_status: str | None) -> str:
    from dash.testing.wait import until

    click_radio(dash_duo, "#opt-family", family)
    dash_duo.find_element("#opt-run").click()
    until(lambda: dash_duo.find_elements("#opt-verdict")
          and dash_duo.find_element("#opt-status").text.startswith("Done")
          and dash_duo.find_element("#opt-status").text != previous_status, timeout=120,
          msg=f"no {family} result: {dash_duo.find_element('#opt-status').text}")
    # the status says "Done" (a progress update) before the result's outputs land: wait for the
    # result panel of this run (its label names the family) before saving its sized design
    until(lambda: f": {family}, 1 layer" in dash_duo.find_element("#opt-result-label").text, timeout=30,
          msg=f"the {family} result panel did not appear")
    assert dash_duo.find_element("#opt-verdict").text.startswith("Converged")
    time.sleep(0.5)                                       # the save block takes up the new sized design
    return dash_duo.find_element("#opt-status").text


def _save(dash_duo, name: str) -> None:
    from dash.testing.wait import until

    until(lambda: dash_duo.find_element("#lib-save-optimise-button").is_enabled(), timeout=20,
          msg="the Save button stayed disabled")
    set_input(dash_duo, "#lib-save-optimise-name", name)
    set_input(dash_duo, "#lib-save-optimise-tags", "review")
    dash_duo.find_element("#lib-save-optimise-button").click()
    until(lambda: f"Saved '{name}' as version 1." in dash_duo.find_element("#lib-save-optimise-status").text,
          timeout=30, msg=f"not saved: {dash_duo.find_element('#lib-save-optimise-status').text!r}")


def _rows(dash_duo) -> list:
    """The data rows of the library table (read again while the table is being redrawn)."""
    from selenium.common.exceptions import StaleElementReferenceException

    for _ in range(50):
        try:
            return [r for r in dash_duo.find_elements("#lib-table tbody tr") if r.find_elements("css selector", "td")]
        except StaleElementReferenceException:
            time.sleep(0.1)
    raise AssertionError("the library table never settled")


def _tick(dash_duo, name: str) -> None:
    """Tick the selection box of the library row of ``name``."""
    row = next(r for r in _rows(dash_duo) if name in r.text)
    dash_duo.driver.execute_script("arguments[0].click();", row.find_element("css selector", "input[type=checkbox]"))
    time.sleep(0.3)                                       # the table redraws with the selection


@pytest.mark.browser
@pytest.mark.slow
def test_size_save_restart_compare_and_export_offline(dash_duo, dash_app, library):
    from dash.testing.wait import until

    from app.library import store

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/optimise", timeout=20)
    dash_duo.wait_for_element("#opt-run", timeout=20)
    dash_duo.wait_for_element("#opt-preset", timeout=20)
    select_option(dash_duo, "#opt-preset", "henson-tow-steered-wing")
    click_radio(dash_duo, "#opt-layers", "1")
    click_radio(dash_duo, "#opt-nt", "2")
    set_input(dash_duo, "#opt-load-factors", "")
    set_input(dash_duo, "#opt-order", 5)
    set_input(dash_duo, "#opt-maxiter", 30)
    set_input(dash_duo, "#opt-knockdown", 0.1)
    status = _size(dash_duo, "UD", None)
    _save(dash_duo, "Straight UD")
    click_radio(dash_duo, "#opt-family", "VAT")
    dash_duo.wait_for_element("#opt-theta-high", timeout=10)
    set_input(dash_duo, "#opt-theta-high", -5)     # fibre angles in -60 .. -5 deg: straight 0° is out
    _size(dash_duo, "VAT", status)
    _save(dash_duo, "Steered VAT")

    # restart: a new server, and a new Library (new connections) on the same database file
    dash_duo.server.stop()
    store.configure(library.url)
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/library", timeout=20)
    deadline = time.time() + 30
    while len(_rows(dash_duo)) != 2 and time.time() < deadline:
        time.sleep(0.25)
    assert len(_rows(dash_duo)) == 2, (
        "the saved designs are not in the library after the restart: "
        f"{dash_duo.find_element('.page').text[:600]!r}; {[e.name for e in store.default_library().list()]}")
    texts = [r.text for r in _rows(dash_duo)]
    assert all("sized" in t for t in texts) and {"Straight UD", "Steered VAT"} == {
        n for n in ("Straight UD", "Steered VAT") for t in texts if n in t}
    for name in ("Straight UD", "Steered VAT"):           # the first ticked is the baseline
        _tick(dash_duo, name)
    straight, steered = (store.default_library().get(store.default_library().list(n)[0].id, 1)
                         for n in ("Straight UD", "Steered VAT"))
    want = f"/compare?baseline=library:{straight.id}:1&candidate=library:{steered.id}:1"
    until(lambda: dash_duo.find_element("#lib-compare-link").get_attribute("href").endswith(want), timeout=10,
          msg="no compare link for the two ticked designs")
    dash_duo.find_element("#lib-compare-link").click()

    # the comparison
    dash_duo.wait_for_element("#cmp-table", timeout=60)
    assert "Same planform" in dash_duo.find_element("#cmp-notes").text
    table = {r.get_attribute("data-quantity"): r for r in dash_duo.find_elements("#cmp-table tbody tr")}
    def cells(q):
        return [td.text for td in table[q].find_elements("css selector", "td")]

    def number(text):
        return float(text.replace("−", "-"))
    root, tip = cells("upper skin path θ0 (root)"), cells("upper skin path θ1 (tip)")
    assert number(root[3]) == number(tip[3]), (root, tip)          # the baseline's fibres are straight
    assert number(root[4]) != number(tip[4]), (root, tip)          # the candidate's are steered
    sk = steered.design["structure"]["skins"]["upper"]
    assert number(tip[4]) == pytest.approx(sk["theta1"], abs=1e-3 * max(1.0, abs(sk["theta1"])))
    weight = table["weight: total"]
    assert weight.get_attribute("data-verdict") == "better"                  # steering saves weight
    assert re.fullmatch(r"−[\d.]+ %", [td.text for td in weight.find_elements("css selector", "td")][6])
    sized_steer = steered.sizing["result"]["weight_lb"]
    sized_straight = straight.sizing["result"]["weight_lb"]
    assert sized_steer < sized_straight

    # export the report, then open it from disk with the network off
    dash_duo.find_element("#cmp-report-button").click()
    folder = Path(dash_duo.download_path)
    until(lambda: list(folder.glob("*.html")), timeout=60, msg="no report downloaded")
    path = next(folder.glob("*.html"))
    assert path.name.startswith("straight-ud-v1_vs_steered-vat-v1_")
    text = path.read_text(encoding="utf-8")
    assert text.count('data-section="sizing"') == 2 and 'data-section="comparison"' in text
    links = _Links()
    links.feed(text)
    assert links.attrs and all(v.startswith("#") for _, _, v in links.attrs), links.attrs[:5]
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]   # the app so far
    assert severe == [], severe[:3]
    driver = dash_duo.driver
    driver.execute_cdp_cmd("Network.enable", {})
    driver.execute_cdp_cmd("Network.emulateNetworkConditions", {
        "offline": True, "latency": 0, "downloadThroughput": 0, "uploadThroughput": 0})
    driver.execute_cdp_cmd("Network.setBlockedURLs", {"urls": ["http://*", "https://*"]})
    try:
        driver.get(path.as_uri())
        n = len(driver.find_elements("css selector", "div.figure"))
        assert n >= 10
        deadline = time.time() + 40
        rendered = 0
        while time.time() < deadline:
            rendered = driver.execute_script(
                "return Array.from(document.querySelectorAll('div.figure')).filter("
                "f => f.querySelector('.js-plotly-plot svg.main-svg')).length")
            if rendered == n:
                break
            time.sleep(0.5)
        assert rendered == n, f"{rendered} of {n} figures rendered offline"
        assert driver.execute_script("return navigator.onLine") is False
        assert "Review report: Straight UD v1 vs Steered VAT v1" in driver.title
        severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
        assert severe == [], severe[:3]
    finally:
        driver.execute_cdp_cmd("Network.emulateNetworkConditions", {
            "offline": False, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1})
        driver.execute_cdp_cmd("Network.setBlockedURLs", {"urls": []})
