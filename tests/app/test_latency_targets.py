"""Latency in the browser (issue 16: "a cached change <= 150 ms until the numbers update and
<= 500 ms until every figure is drawn; first page load <= 1.5 s; measured in browser tests and
written in the README").

How it is measured (headless Chromium on this machine, the app's own server in a thread):

* a *cached change* is a design the server has solved before (the engine result and the
  figures come from the cache).  The clock starts in the page (``performance.now()``) when the
  Enter key that hands the change on goes down in the semispan's typed entry, and stops when
  ``#design-weight-total`` shows the new number ("numbers"), and at the last
  ``plotly_afterplot`` of the page's figures within 3 s ("figures");
* the *first page load* is ``performance.timing`` navigation start to the moment the Design
  page shows its numbers and every figure, for a browser that has not seen the app (a new
  session), with the server's cache warm (another user solved the default design before).

Measured on this 2-core machine (2026-12-21, README "Speed in the browser"): a cached change
shows its numbers in 0.12-0.14 s (median; 0.09-0.10 s once the page has run a few changes)
and every figure in 0.43-0.45 s (median, quiet; 0.56 s beside other work), the Design page's
first load draws every figure in 1.2-1.5 s on a quiet machine (1.9 s beside other work), the
other pages open in 0.3-1.0 s.  The targets are met by the medians on a quiet machine; the
spread is the machine's (a shared VM: one run can be a third slower than the next).  What
made the difference: the solve is asked for at once (the slider sync no longer outputs the
typed entry, which made Dash wait for it), the solve and the views send only what changed, a
cached design opens with its figures in the layout, and the component libraries (plotly.js
too) load with the page.  So these tests assert regression
bounds, about three times the medians (the suite runs them beside other work), and print
what they measured (``-s`` shows it); ``test_a_cached_design_opens_drawn_without_asking_for_its_views``
and ``test_a_change_draws_its_figures_from_one_response`` hold the structure the numbers rest on.
"""
from __future__ import annotations

import statistics
import time

import pytest

#: the issue's targets (ms)
NUMBERS_MS, FIGURES_MS, FIRST_LOAD_MS = 150.0, 500.0, 1500.0
#: regression bounds (ms): about three times the medians measured on a quiet machine
NUMBERS_BOUND_MS, FIGURES_BOUND_MS, DESIGN_FIRST_LOAD_BOUND_MS = 400.0, 1500.0, 4500.0
#: the other pages' first load meets FIRST_LOAD_MS on a quiet machine (0.3-1.1 s) but not under
#: a parallel test run: their regression bound (ms)
PAGE_FIRST_LOAD_BOUND_MS = 3000.0

_WATCH = """
const before = (document.getElementById('design-weight-total') || {}).textContent;
const lat = window._lat = {t0: performance.now(), num: null, figs: {}, before: before};
// the clock starts when the key that hands the change on (Enter) goes down in the page, not
// when the test asks the webdriver to press it (the webdriver's own 30-60 ms are not the app's)
document.addEventListener('keydown', e => { if (e.key === 'Enter' && window._lat) window._lat.t0 = performance.now(); },
                          {capture: true, once: true});
for (const gd of document.querySelectorAll('.design-graph .js-plotly-plot')) {
  if (!gd._swHooked && gd.on) {
    gd.on('plotly_afterplot', () => { if (window._lat) window._lat.figs[gd.parentElement.id || 'g'] = performance.now(); });
    gd._swHooked = true;
  }
}
(function poll() {
  const el = document.getElementById('design-weight-total');
  if (el && el.textContent !== lat.before) { lat.num = performance.now(); return; }
  if (performance.now() - lat.t0 < 30000) requestAnimationFrame(poll);
})();
"""


_ALL_DRAWN = """
const gs = [...document.querySelectorAll('.design-graph .js-plotly-plot')];
return gs.length >= 10 && gs.every(g => g._fullLayout && g.layout &&
    !(g.layout.annotations || []).some(a => a.text === 'Solving…'));
"""

_COUNT_REQUESTS = """
if (!window._swFetchHooked) {
  window._swFetchHooked = true;
  const of = window.fetch;
  window.fetch = function(url, opts) {
    if (String(url).includes('_dash-update-component') && window._swRequests) {
      let out = '';
      try { out = JSON.parse(opts.body).output; } catch (e) {}
      window._swRequests.push(out);
    }
    return of.apply(this, arguments);
  };
}
window._swRequests = [];
"""


def _measure(dash_duo, act) -> tuple[float, float]:
    """(numbers ms, figures ms) of one change made by ``act()``: the figures' time is the last
    ``plotly_afterplot``, once none has come for 1.5 s."""
    from dash.testing.wait import until

    dash_duo.driver.execute_script(_WATCH)
    act()
    until(lambda: dash_duo.driver.execute_script("return window._lat.num;") is not None, timeout=30,
          msg="the numbers did not change")
    last = -1.0
    while True:
        time.sleep(1.5)
        lat = dash_duo.driver.execute_script("return window._lat;")
        newest = max(lat["figs"].values(), default=0.0)
        if newest == last:
            break
        last = newest
    figs = [t - lat["t0"] for t in lat["figs"].values()]
    return lat["num"] - lat["t0"], max(figs) if figs else 0.0


def _typed(dash_duo, selector, value):
    from selenium.webdriver.common.keys import Keys

    el = dash_duo.find_element(selector)
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(str(value))

    def act():
        el.send_keys(Keys.ENTER)
    return act


def _settle(dash_duo, text_before):
    from dash.testing.wait import until

    until(lambda: dash_duo.find_element("#design-weight-total").text != text_before, timeout=60)
    time.sleep(1.5)


def _design_page_with_two_cached(dash_duo, dash_app, step: float) -> tuple[str, str]:
    """The Design page at 1600 x 1000 with the semispan's preset value and that value + ``step``
    both solved once (the server's cache holds them): (preset value, other value), the page
    showing the preset value."""
    dash_duo.driver.set_window_size(1600, 1000)
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    dash_duo.wait_for_element("#design-weight-total", timeout=60)
    time.sleep(2.0)
    base = dash_duo.find_element("#design-semispan-input").get_attribute("value")
    other = str(float(base) + step)
    for value in (other, base):
        before = dash_duo.find_element("#design-weight-total").text
        _typed(dash_duo, "#design-semispan-input", value)()
        _settle(dash_duo, before)
    return base, other


@pytest.mark.browser
def test_a_cached_change_updates_numbers_and_figures_in_time(dash_duo, dash_app):
    # solve both designs once (the cache), then measure the changes between them
    base, other = _design_page_with_two_cached(dash_duo, dash_app, 12)
    numbers, figures = [], []
    for value in (other, base, other, base):
        n, f = _measure(dash_duo, _typed(dash_duo, "#design-semispan-input", value))
        numbers.append(n)
        figures.append(f)
    print(f"\ncached change: numbers {[round(x) for x in numbers]} ms (median "
          f"{statistics.median(numbers):.0f}), figures {[round(x) for x in figures]} ms (median "
          f"{statistics.median(figures):.0f})")
    print(f"targets: numbers {NUMBERS_MS:.0f} ms {'met' if statistics.median(numbers) <= NUMBERS_MS else 'NOT met'}"
          f", figures {FIGURES_MS:.0f} ms {'met' if statistics.median(figures) <= FIGURES_MS else 'NOT met'}"
          " (medians, this run)")
    assert max(numbers) <= NUMBERS_BOUND_MS, numbers
    assert max(figures) <= FIGURES_BOUND_MS, figures


@pytest.mark.browser
def test_the_first_page_load_is_quick(dash_duo, dash_app):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)   # warms the server cache
    dash_duo.wait_for_element("#design-weight-total", timeout=60)
    time.sleep(2.0)
    loads = []
    for path in ("/design", "/", "/optimise", "/trades", "/verify", "/panel"):
        dash_duo.driver.delete_all_cookies()                   # a new browser session
        dash_duo.driver.execute_script("window.sessionStorage.clear();")
        dash_duo.driver.get(f"{dash_duo.server_url}{path}")
        ready = {"/design": "#design-weight-total", "/": ".page.home", "/optimise": "#opt-run",
                 "/trades": "#trade-run", "/verify": "#verify-run", "/panel": "#panel-freq-table tbody tr"}[path]
        dash_duo.wait_for_element(ready, timeout=30)
        if path == "/design":     # every figure drawn from the result (none still "Solving…")
            until(lambda: dash_duo.driver.execute_script(_ALL_DRAWN), timeout=30)
        ms = dash_duo.driver.execute_script("return performance.now();")
        loads.append((path, ms))
    print("\nfirst page load (navigation start to content): "
          + ", ".join(f"{p} {ms:.0f} ms" for p, ms in loads))
    met = max(ms for p, ms in loads if p != "/design") <= FIRST_LOAD_MS
    print(f"the other pages {'meet' if met else 'do not meet'} the {FIRST_LOAD_MS:.0f} ms target on this run")
    assert max(ms for p, ms in loads if p != "/design") <= PAGE_FIRST_LOAD_BOUND_MS, loads
    print(f"the Design page {'meets' if dict(loads)['/design'] <= FIRST_LOAD_MS else 'does not meet'} it")
    assert dict(loads)["/design"] <= DESIGN_FIRST_LOAD_BOUND_MS, loads


@pytest.mark.browser
def test_a_change_draws_its_figures_from_one_response(dash_duo, dash_app):
    """The structure the numbers above rest on: a cached design change costs the page four
    server callbacks -- the solve (numbers, tables, menus), the geometry, the planform, and one
    that carries every other figure -- not one callback per figure in two waves (ten before
    this round of work, which the browser handled one after another)."""
    _base, other = _design_page_with_two_cached(dash_duo, dash_app, 6)
    dash_duo.driver.execute_script(_COUNT_REQUESTS)
    before = dash_duo.find_element("#design-weight-total").text
    _typed(dash_duo, "#design-semispan-input", other)()      # cached now
    _settle(dash_duo, before)
    requests = dash_duo.driver.execute_script("return window._swRequests;")
    print("\nrequests of a cached change:", requests)
    views = [r for r in requests if "design-mode-fig.figure" in r]
    assert len(views) == 1, requests
    for fig in ("design-weight-fig", "design-static-fig", "design-skins-fig", "design-margin-fig",
                "design-buckling-fig", "design-lift-fig"):
        assert f"{fig}.figure" in views[0], (fig, views[0])
    assert len(requests) <= 4, requests
    assert dash_duo.driver.execute_script(_ALL_DRAWN)


@pytest.mark.browser
def test_a_cached_design_opens_drawn_without_asking_for_its_views(dash_duo, dash_app):
    """A first load of a design the server has solved (a new browser session): the layout
    carries its numbers and figures, so the page asks for no figure -- only the solve's and the
    geometry's first calls go, and they find nothing to send but their digests (before: the
    views and the planform were asked for after the solve, two more round trips and redraws)."""
    from dash.testing.wait import until

    dash_duo.driver.set_window_size(1600, 1000)
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)   # solves it
    dash_duo.wait_for_element("#design-weight-total", timeout=60)
    until(lambda: dash_duo.driver.execute_script(_ALL_DRAWN), timeout=30)
    dash_duo.driver.delete_all_cookies()
    dash_duo.driver.execute_script("window.sessionStorage.clear();")
    hook = dash_duo.driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument",
                                           {"source": _COUNT_REQUESTS})
    try:
        dash_duo.driver.get(f"{dash_duo.server_url}/design")
        dash_duo.wait_for_element("#design-weight-total", timeout=30)
        until(lambda: dash_duo.driver.execute_script(_ALL_DRAWN), timeout=30)
        time.sleep(2.0)
        requests = dash_duo.driver.execute_script("return window._swRequests;")
    finally:
        dash_duo.driver.execute_cdp_cmd("Page.removeScriptToEvaluateOnNewDocument",
                                        {"identifier": hook["identifier"]})
    print("\nrequests of a first load:", requests)
    assert not [r for r in requests if "figure" in r], requests
    assert len(requests) <= 3, requests          # the page's content, the solve, the geometry
