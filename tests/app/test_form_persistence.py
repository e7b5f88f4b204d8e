"""Every page's form comes back as it was left (issue 16: "State is lost on every page change
... every page's inputs and results persist across navigation and reload within a browser
session").  The Design page keeps its working design on the server (test_design_state.py);
these are the other pages' forms, kept in the tab's session storage."""
from __future__ import annotations

import pytest

from .ui import click_radio, select_option, set_input

#: page, the element that says it is ready, and the edits: (kind, selector, value, how to read it back)
EDITS = {
    "/optimise": ("#opt-run", [("text", "#opt-maxiter", "17"), ("text", "#opt-load-factors", "3, -1.5"),
                               ("radio", "#opt-family", "UDrot"), ("dropdown", "#opt-preset", "henson-tow-steered-wing")]),
    "/trades": ("#trade-run", [("text", "#trade-order", "7"), ("text", "#trade-processes", "1"),
                               ("dropdown", "#trade-preset", "henson-table-6-3 (18 cases)")]),
    "/verify": ("#verify-run", [("text", "#verify-element-size", "9"), ("text", "#verify-modes", "3")]),
    "/panel": ("#panel-run", [("text", "#panel-name", "Panel kept"), ("text", "#panel-ply-thickness", "0.0071")]),
}


def _read(dash_duo, kind, selector):
    if kind == "text":
        return dash_duo.find_element(selector).get_attribute("value")
    if kind == "radio":
        return next(i.get_attribute("value") for i in dash_duo.find_elements(f"{selector} input")
                    if i.is_selected())
    return dash_duo.find_element(selector).text.strip()


def _edit(dash_duo, kind, selector, value):
    if kind == "text":
        set_input(dash_duo, selector, value)
    elif kind == "radio":
        click_radio(dash_duo, selector, value)
    else:
        select_option(dash_duo, selector, value)


@pytest.mark.browser
@pytest.mark.parametrize("path", list(EDITS))
def test_the_form_is_kept_across_navigation_and_reload(dash_duo, dash_app, path):
    from dash.testing.wait import until

    ready, edits = EDITS[path]
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}{path}", timeout=20)
    dash_duo.wait_for_element(ready, timeout=20)
    for kind, selector, _value, in [(k, s, v) for k, s, v in edits]:
        dash_duo.wait_for_element(selector, timeout=20)
    before = {s: _read(dash_duo, k, s) for k, s, _ in edits}
    for kind, selector, value in edits:
        _edit(dash_duo, kind, selector, value)
    wanted = {s: _read(dash_duo, k, s) for k, s, _ in edits}
    assert wanted != before                                  # the edits took
    for leave in ("nav", "reload"):
        if leave == "nav":
            dash_duo.find_element("a.nav-link[href='/']").click()
            dash_duo.wait_for_element(".page.home", timeout=20)
            dash_duo.find_element(f"a.nav-link[href='{path}']").click()
        else:
            dash_duo.driver.refresh()
        dash_duo.wait_for_element(ready, timeout=20)
        for kind, selector, _ in edits:
            dash_duo.wait_for_element(selector, timeout=20)
            until(lambda k=kind, s=selector: _read(dash_duo, k, s) == wanted[s], timeout=10,
                  msg=f"{path} {selector} not kept after {leave}: {_read(dash_duo, kind, selector)!r} "
                      f"instead of {wanted[selector]!r}")
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
