"""The layout at 1600 × 1000 (issue 16: "Run buttons and the key results visible without
scrolling at 1600 × 1000; the Design page's figures stay in view while the form is edited").

The window is set to 1600 × 1000 (Chromium's viewport is then 1600 wide and about 860 high:
the rest is the window's frame).  "Visible" is the element's box inside the viewport."""
from __future__ import annotations

import time

import pytest

_IN_VIEW = """
const r = arguments[0].getBoundingClientRect();
return r.width > 0 && r.height > 0 && r.top >= 0 && r.left >= 0 &&
       r.bottom <= window.innerHeight + 0.5 && r.right <= window.innerWidth + 0.5;
"""

#: page -> (the ready marker, the elements that must be in view: Run and the job's status and
#: progress, and where the key result appears)
PAGES = {
    "/optimise": ("#opt-run", ["#opt-run", "#opt-cancel", "#opt-progress", "#opt-status", "#opt-result"]),
    "/trades": ("#trade-run", ["#trade-run", "#trade-cancel", "#trade-progress", "#trade-status", "#trade-fig"]),
    "/verify": ("#verify-run", ["#verify-run", "#verify-cancel", "#verify-status", "#verify-header"]),
    "/panel": ("#panel-run", ["#panel-run", "#panel-summary"]),
    "/design": ("#design-weight-total", ["#design-weight-total", "#design-planform-fig"]),
}


def _in_view(dash_duo, selector) -> bool:
    return bool(dash_duo.driver.execute_script(_IN_VIEW, dash_duo.find_element(selector)))


@pytest.mark.browser
@pytest.mark.parametrize("path", list(PAGES))
def test_run_and_key_results_are_in_view(dash_duo, dash_app, path):
    ready, wanted = PAGES[path]
    dash_duo.driver.set_window_size(1600, 1000)
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}{path}", timeout=20)
    dash_duo.wait_for_element(ready, timeout=60)
    time.sleep(1.0)
    width = dash_duo.driver.execute_script("return window.innerWidth;")
    assert width == 1600, width
    hidden = [s for s in wanted if not _in_view(dash_duo, s)]
    assert not hidden, f"{path}: not in view at 1600 × 1000 without scrolling: {hidden}"
    # the form scrolled to its end: Run and the status are still there
    side = dash_duo.find_element("aside")
    dash_duo.driver.execute_script("arguments[0].scrollTop = arguments[0].scrollHeight;", side)
    time.sleep(0.3)
    run = [s for s in wanted if s.endswith("-run") or s.endswith("-status") or s.endswith("-progress")]
    hidden = [s for s in run if not _in_view(dash_duo, s)]
    assert not hidden, f"{path}: hidden once the form is scrolled: {hidden}"


@pytest.mark.browser
def test_the_design_figures_stay_in_view_while_the_form_is_edited(dash_duo, dash_app):
    from dash.testing.wait import until
    from selenium.webdriver.common.keys import Keys

    dash_duo.driver.set_window_size(1600, 1000)
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    dash_duo.wait_for_element("#design-weight-total", timeout=60)
    time.sleep(1.0)
    # an input far down the form: the form scrolls on its own, the page (and the figures) do not
    field = dash_duo.find_element("#design-t-tip-input")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", field)
    time.sleep(0.3)
    assert _in_view(dash_duo, "#design-weight-total")
    assert _in_view(dash_duo, "#design-planform-fig")
    before = dash_duo.find_element("#design-weight-total").text
    value = float(field.get_attribute("value"))
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys(f"{value + 0.01:.3f}")
    field.send_keys(Keys.ENTER)
    until(lambda: dash_duo.find_element("#design-weight-total").text != before, timeout=60,
          msg="the edit did not change the numbers")
    assert _in_view(dash_duo, "#design-weight-total"), "the numbers scrolled away while editing"
    assert _in_view(dash_duo, "#design-planform-fig"), "the planform scrolled away while editing"
