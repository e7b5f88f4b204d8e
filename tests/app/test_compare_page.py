"""The Compare page in headless Chromium: two presets from the query string, the
differences table, the overlaid figures, the report download.

What is checked: /compare?baseline=preset:henson-tow-steered-wing&candidate=preset:business-jet
shows the differences table whose total-weight row is the engine's numbers with the
signed difference and % (and red: the jet is heavier), the side-by-side key numbers, the
three overlaid figures rendered; the report button downloads
``<baseline>_vs_<candidate>_<date>.html`` containing both names and the comparison; a
candidate of "none" gives a one-design view; a bad ref in the query string says what is
wrong; no console errors.  The page's pure functions (refs, names) are checked without
the browser.
"""
from __future__ import annotations

import datetime as dt
import os
import re
import time
from pathlib import Path

import pytest

import engine.design.presets
from app.review import report

from .ui import assert_no_console_errors, click_radio, screenshot

BASE, CAND = "henson-tow-steered-wing", "business-jet"
SCREENSHOT = os.environ.get("STEERWING_COMPARE_SCREENSHOT", "/tmp/steerwing-compare.png")


def test_refs_are_checked(dash_app):
    from app.pages import compare as page

    assert page.parse_ref(f"preset:{BASE}") == ("preset", (BASE,))
    assert page.parse_ref("library:12:3") == ("library", (12, 3))
    assert page.parse_ref("sized") == ("sized", ()) and page.parse_ref("current") == ("current", ())
    for bad, message in (("preset:nope", "no wing preset"), ("library:12", "library:<id>:<version>"),
                         ("library:1:x", "library:<id>:<version>"), ("file:/etc/passwd", "unknown design reference"),
                         (None, "a design reference"), ("", "a design reference")):
        with pytest.raises(page.RefError, match=message):
            page.parse_ref(bad)
    with pytest.raises(page.RefError, match="no sized result"):
        page.resolve("sized", None)
    with pytest.raises(page.RefError, match="no sized result"):
        page.resolve("sized", {"res": {"design": None}})
    with pytest.raises(page.RefError, match="not a valid design"):
        page.resolve("sized", {"res": {"design": {"kind": "wing"}}})
    with pytest.raises(page.RefError, match="no working design"):
        page.resolve("current", None, session_id="0" * 32)
    assert page.ref_of("preset", f"preset:{BASE}") == f"preset:{BASE}"
    assert page.ref_of("none", None) is None and page.ref_of("sized", None) == "sized"
    with pytest.raises(page.FormError, match="choose a preset"):
        page.ref_of("preset", "library:1:1")
    assert page.compare_href("library:1:2", f"preset:{BASE}") == f"/compare?baseline=library:1:2&candidate=preset:{BASE}"


@pytest.mark.browser
def test_compare_two_presets_and_download_the_report(dash_duo, dash_app):
    from dash.testing.wait import until

    import app.cache

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/compare?baseline=preset:{BASE}&candidate=preset:{CAND}",
                           timeout=20)
    dash_duo.wait_for_element("#cmp-table", timeout=60)
    rows = {r.get_attribute("data-quantity"): r for r in dash_duo.find_elements("#cmp-table tbody tr")}
    br = app.cache.cached_run(engine.design.presets.load_design(BASE))
    cr = app.cache.cached_run(engine.design.presets.load_design(CAND))
    total = [td.text for td in rows["weight: total"].find_elements("css selector", "td")]
    b, c = br["weight"]["total"], cr["weight"]["total"]
    assert total[:5] == ["Weight", "weight: total", "lb", f"{b:.5g}", f"{c:.5g}"]
    assert total[5] == f"{c - b:+.4g}" and total[6] == f"{100 * (c - b) / b:+.3g} %"
    assert rows["weight: total"].get_attribute("data-verdict") == "worse"     # heavier: red
    assert rows["mode 1: 1st bending"].find_elements("css selector", "td")[2].text == "Hz"
    assert "matched by label" in rows["mode 1: 1st bending"].text
    assert "Different planforms" in dash_duo.find_element("#cmp-notes").text
    assert dash_duo.find_element("#cmp-link").get_attribute("href").endswith(
        f"/compare?baseline=preset:{BASE}&candidate=preset:{CAND}")
    keys = dash_duo.find_elements("#cmp-keys .cmp-keys-col")
    assert len(keys) == 2 and f"{b:.5g} lb" in keys[0].text and f"{c:.5g} lb" in keys[1].text
    for fig in ("#cmp-weights-fig", "#cmp-lift-fig", "#cmp-freq-fig"):
        until(lambda fig=fig: dash_duo.find_elements(f"{fig} .js-plotly-plot svg.main-svg"), timeout=20,
              msg=f"{fig} not drawn")
    assert "normalised span" in dash_duo.find_element("#cmp-lift-fig").text
    dash_duo.driver.set_window_size(1400, 2400)
    screenshot(dash_duo, ".compare-page", SCREENSHOT)

    dash_duo.find_element("#cmp-report-button").click()
    folder = Path(dash_duo.download_path)
    until(lambda: list(folder.glob("*.html")), timeout=60, msg="no report downloaded")
    path = next(folder.glob("*.html"))
    day = dt.datetime.now(dt.timezone.utc).date().isoformat()
    assert re.fullmatch(rf"henson-tow-steered-wing-.*_vs_business-jet-.*_{day}\.html", path.name), path.name
    text = path.read_text(encoding="utf-8")
    assert 'data-section="comparison"' in text and text.count("plotly.js v") == 1
    until(lambda: "Report saved as" in dash_duo.find_element("#cmp-pdf-note").text, timeout=10)
    if report.chromium_path() is not None:        # the PDF of the same, printed by headless Chromium
        dash_duo.find_element("#cmp-pdf-button").click()
        until(lambda: "Printing the PDF" in dash_duo.find_element("#cmp-report-busy").text, timeout=10)
        assert not dash_duo.find_element("#cmp-pdf-button").is_enabled()
        deadline = time.time() + 120                      # report + Chromium (PDF_TIMEOUT_S = 60 s)
        while not list(folder.glob("*.pdf")) and time.time() < deadline:
            time.sleep(0.5)
        assert list(folder.glob("*.pdf")), f"no PDF downloaded: {dash_duo.find_element('#cmp-pdf-note').text!r}"
        pdf = next(folder.glob("*.pdf"))
        assert pdf.name == path.name.replace(".html", ".pdf")
        until(lambda: pdf.stat().st_size > 50_000, timeout=10)
        assert pdf.read_bytes().startswith(b"%PDF")
        until(lambda: "PDF saved as" in dash_duo.find_element("#cmp-pdf-note").text, timeout=10)

    # a one-design view: the candidate "none"
    click_radio(dash_duo, "#cmp-candidate-source", "none")
    until(lambda: "(one design)" in dash_duo.find_element("#cmp-header").text, timeout=30)
    assert len(dash_duo.find_elements("#cmp-keys .cmp-keys-col")) == 1
    assert not dash_duo.find_elements("#cmp-table")
    assert_no_console_errors(dash_duo)

    # the Design page's working design of this browser session against a preset
    dash_duo.driver.get(f"{dash_duo.server_url}/design")
    dash_duo.wait_for_element("#design-modes-table", timeout=60)
    until(lambda: dash_duo.driver.get_cookie(app.cache.SESSION_COOKIE), timeout=20, msg="no session cookie")
    dash_duo.driver.get(f"{dash_duo.server_url}/compare?baseline=current&candidate=preset:{CAND}")
    deadline = time.time() + 60
    while not dash_duo.find_elements("#cmp-table") and time.time() < deadline:
        time.sleep(0.5)
    assert dash_duo.find_elements("#cmp-table"), dash_duo.find_element(".compare-page").text[-900:]
    assert "(Design page)" in dash_duo.find_element("#cmp-header").text
    assert dash_duo.find_element("#cmp-baseline-which").get_attribute("class")  # the picker is there, unused

    # a bad ref says what is wrong
    dash_duo.driver.get(f"{dash_duo.server_url}/compare?baseline=preset:nope&candidate=sized")
    until(lambda: dash_duo.find_elements("#cmp-query-error") and dash_duo.find_element("#cmp-query-error").is_displayed(),
          timeout=20)
    assert "baseline: no wing preset 'nope'" in dash_duo.find_element("#cmp-query-error").text
    # ... and the candidate "sized" of a tab without a sizing says so
    until(lambda: dash_duo.find_element("#cmp-error").is_displayed(), timeout=30)
    assert "no sized result in this browser tab" in dash_duo.find_element("#cmp-error").text
