"""Every page's form comes back as it was left (issue 16: "State is lost on every page change
... every page's inputs and results persist across navigation and reload within a browser
session").  The Design page keeps its working design on the server (test_design_state.py);
these are the other pages' forms, kept in the tab's session storage."""
from __future__ import annotations

import pytest

from .ui import click_radio, leave_and_return, select_option, set_input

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
        leave_and_return(dash_duo, path, leave)
        dash_duo.wait_for_element(ready, timeout=20)
        for kind, selector, _ in edits:
            dash_duo.wait_for_element(selector, timeout=20)
            until(lambda k=kind, s=selector: _read(dash_duo, k, s) == wanted[s], timeout=10,
                  msg=f"{path} {selector} not kept after {leave}: {_read(dash_duo, kind, selector)!r} "
                      f"instead of {wanted[selector]!r}")
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]


_PLY_ANGLES = ("return [...document.querySelectorAll("
               "'#panel-plies td[data-dash-column=\"angle\"]')].map(td => td.textContent.trim());")


@pytest.mark.browser
def test_the_panel_ply_table_is_kept_across_navigation_and_reload(dash_duo, dash_app):
    """The ply table as the user left it: filled from the preset (switching to the ply table),
    a ply added, one deleted -- all the page's own changes, which a DataTable's persistence does
    not keep -- comes back after navigation and after a reload, with the ply-table mode."""
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/panel", timeout=20)
    dash_duo.wait_for_element("#panel-run", timeout=20)
    click_radio(dash_duo, "#panel-laminate-mode", "plies")
    until(lambda: dash_duo.find_element("#panel-plies-block").is_displayed(), timeout=10)
    until(lambda: len(dash_duo.driver.execute_script(_PLY_ANGLES)) > 0, timeout=10)
    from_preset = dash_duo.driver.execute_script(_PLY_ANGLES)
    dash_duo.driver.execute_script("document.getElementById('panel-add-ply').click();")
    until(lambda: len(dash_duo.driver.execute_script(_PLY_ANGLES)) == len(from_preset) + 1, timeout=10)
    delete = dash_duo.find_elements("#panel-plies td.dash-delete-cell")
    dash_duo.driver.execute_script("arguments[0].click();", delete[0])
    until(lambda: len(dash_duo.driver.execute_script(_PLY_ANGLES)) == len(from_preset), timeout=10)
    left = dash_duo.driver.execute_script(_PLY_ANGLES)
    assert left == from_preset[1:] + from_preset[-1:]          # first ply deleted, the top one copied
    for leave in ("nav", "reload"):
        leave_and_return(dash_duo, "/panel", leave)
        dash_duo.wait_for_element("#panel-run", timeout=20)
        until(lambda: dash_duo.find_element("#panel-plies-block").is_displayed(), timeout=10,
              msg=f"the ply-table mode was not kept after {leave}")
        until(lambda: dash_duo.driver.execute_script(_PLY_ANGLES) == left, timeout=10,
              msg=f"the ply table was not kept after {leave}: {dash_duo.driver.execute_script(_PLY_ANGLES)}")
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
