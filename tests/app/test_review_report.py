"""app.review.report: the self-contained HTML review report, from disk.

What is checked: the report of a sized (UD, minimum-gauge) Henson wing against the
business jet (two planforms, one with aero) has every section (design file, planform,
weights, modes, margins, deflection, lift, flutter (the jet has a short sweep), sizing
history, verification, comparison),
units and the design names in the title, the generation time and the engine version;
plotly's JS is in it exactly once; no ``src`` / ``href`` points at http(s); opened from
disk in headless Chromium with the network switched off (CDP offline emulation and
blocked http(s) URLs) every figure renders (a ``.js-plotly-plot`` with an svg) with no
console error; the PDF of it is written and starts with %PDF; without Chromium the PDF
says it needs Chromium.
"""
from __future__ import annotations

import datetime as dt
import html
import json
import re
import time
from html.parser import HTMLParser

import pytest

import engine.design.presets
from app.review import report
from app.review.compare import compare

SECTIONS_EACH = ("design-file", "planform", "weights", "modes", "margins", "deflection", "lift")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The report file of a sized Henson wing (baseline) against the business jet."""
    import app.cache
    from engine.sizing import SizingOptions, optimize

    tmp = tmp_path_factory.mktemp("review-report")
    app.cache.configure(tmp / "cache")
    d = engine.design.presets.load_design("henson-tow-steered-wing")
    d["order"] = 5
    opts = SizingOptions(family="UD", n_layers=1, ply_percent=(60.0, 30.0, 10.0), nt=(2, 2), strain=True,
                         use_design_loads=True, maxiter=30)
    res = optimize(d, opts).to_dict()
    sized = res["design"]
    sizing = {"label": "UD, 1 layer, strain", "options": {"family": "UD", "n_layers": 1, "maxiter": 30},
              **{k: v for k, v in res.items() if k != "design"}}
    from .test_review_compare import _with_flutter

    jet = _with_flutter(engine.design.presets.load_design("business-jet"))
    sr, jr = app.cache.cached_run(sized), app.cache.cached_run(jet)
    comp = compare(sized, sr, jet, jr, baseline_name="Henson sized UD", candidate_name="Business jet")
    when = dt.datetime(2026, 1, 2, 3, 4, 5, tzinfo=dt.timezone.utc)
    path = report.write_report(
        tmp / "report.html",
        [report.Subject("Henson sized UD", sized, sr, "sized result", sizing),
         report.Subject("Business jet", jet, jr, "preset business-jet")],
        comparison=comp, verification={"Henson sized UD: dense re-check": res["verification"]}, generated=when)
    return {"path": path, "res": res, "sr": sr, "jr": jr, "comp": comp}


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.attrs: list[tuple[str, str, str]] = []
        self.sections: list[dict] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for name in ("src", "href", "action", "data", "poster"):
            if a.get(name):
                self.attrs.append((tag, name, a[name]))
        if tag == "section":
            self.sections.append(a)


def test_report_is_self_contained_with_every_section(written):
    text = written["path"].read_text(encoding="utf-8")
    parser = _Links()
    parser.feed(text)
    remote = [a for a in parser.attrs if re.match(r"\s*(https?:)?//", a[2], re.I)]
    assert remote == [], f"network references: {remote[:5]}"
    assert all(v.startswith("#") for _, _, v in parser.attrs), parser.attrs[:5]   # only in-page links
    assert "<link" not in text.split("<body", 1)[0]                                 # no stylesheet links
    # plotly's JS exactly once (its banner), every figure calls it
    assert len(re.findall(r"/\*\*\s*\n?\s*\* plotly\.js v", text)) == 1
    assert text.count("Plotly.newPlot(") >= 10
    got = {(s.get("data-section"), s.get("data-subject")) for s in parser.sections}
    for i in ("0", "1"):
        for key in SECTIONS_EACH:
            assert (key, i) in got, (key, i)
    assert ("sizing", "0") in got and ("sizing", "1") not in got   # only the sized design has sizing info
    assert ("flutter", "1") in got and ("flutter", "0") not in got  # only the jet has a flutter sweep
    assert f"{written['jr']['flutter']['speed_ft_s']:.5g}" in text and 'data-figure="flutter-vg"' in text
    assert ("verification", None) in got and ("comparison", None) in got
    assert "<title>Review report: Henson sized UD vs Business jet</title>" in text
    assert "Generated 2026-01-02 03:04:05 UTC" in text
    import app.cache
    assert f"engine {app.cache.engine_tag()}" in text
    # units and numbers of the results
    sr = written["sr"]
    for unit in ("(lb)", "(Hz)", "(in)", "(deg)", "ft/s" if sr.get("flutter") else "lbf"):
        assert unit in text, unit
    assert f"{sr['weight']['total']:.5g}" in text
    assert "gauge/ply" in text                           # the sized result's active constraint
    assert f"{written['res']['weight']:.5g}" in text       # its sized weight (lb)
    # the design file, pretty-printed and escaped
    assert html.escape(json.dumps({"name": written["res"]["design"]["name"]}, ensure_ascii=False)[1:-1]) in text
    assert html.escape('"kind": "wing"') in text
    # figure downloads are named after the design
    assert '"filename": "henson-sized-ud-planform"' in text
    assert '"filename": "henson-sized-ud-vs-business-jet-weights"' in text


def test_single_design_report_and_its_errors(written):
    sr = written["sr"]
    text = report.build_report([report.Subject("solo", written["res"]["design"], sr)])
    assert "<title>Review report: solo</title>" in text and 'data-section="comparison"' not in text
    assert text.count("plotly.js v") == 1
    assert "No lift distribution" in text                # the Henson preset has no aero
    with pytest.raises(ValueError, match="one design or two"):
        report.build_report([])
    with pytest.raises(ValueError, match="comparison needs"):
        report.build_report([report.Subject("solo", written["res"]["design"], sr)], comparison=written["comp"])
    assert report.report_filename("Henson wing (4.4)", "Business jet", dt.date(2026, 5, 6)) == \
        "henson-wing-4-4_vs_business-jet_2026-05-06.html"
    assert report.report_filename("Ä b", None, dt.date(2026, 5, 6), "pdf") == "a-b_2026-05-06.pdf"


@pytest.mark.browser
def test_report_renders_offline_in_chromium(written):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    from tests.app.conftest import CHROMEDRIVER, pytest_setup_options

    options = pytest_setup_options()
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        driver.execute_cdp_cmd("Network.enable", {})
        driver.execute_cdp_cmd("Network.emulateNetworkConditions", {
            "offline": True, "latency": 0, "downloadThroughput": 0, "uploadThroughput": 0})
        driver.execute_cdp_cmd("Network.setBlockedURLs", {"urls": ["http://*", "https://*"]})
        driver.get(written["path"].as_uri())
        n_figures = len(driver.find_elements("css selector", "div.figure"))
        assert n_figures >= 10
        deadline = time.time() + 30
        while time.time() < deadline:
            rendered = driver.execute_script(
                "return Array.from(document.querySelectorAll('div.figure')).filter("
                "f => f.querySelector('.js-plotly-plot svg.main-svg')).length")
            if rendered == n_figures:
                break
            time.sleep(0.5)
        assert rendered == n_figures, f"{rendered} of {n_figures} figures rendered"
        assert driver.execute_script("return navigator.onLine") is False
        severe = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
        assert severe == [], severe[:3]
    finally:
        driver.quit()


@pytest.mark.browser
@pytest.mark.slow
def test_pdf_is_written(written, tmp_path):
    if report.chromium_path() is None:
        pytest.skip("no Chromium")
    out = report.write_pdf(written["path"], tmp_path / "report.pdf")
    data = out.read_bytes()
    assert data.startswith(b"%PDF") and len(data) > 50_000


def test_pdf_without_chromium_says_so(written, tmp_path, monkeypatch):
    monkeypatch.setenv("STEERWING_CHROMIUM", str(tmp_path / "no-such-chromium"))
    assert report.chromium_path() is None
    with pytest.raises(report.PdfUnavailable, match="PDF needs Chromium"):
        report.write_pdf(written["path"], tmp_path / "x.pdf")
