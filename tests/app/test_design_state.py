"""The Design page keeps its state (issue 16: "Edit the semispan, click Home, come back: it is
the preset again"; no reset, no undo): the working design survives navigation and reload in
the tab, Undo / Redo walk the edits (at least 20 kept), Reset to preset discards them."""
from __future__ import annotations

import pytest
from selenium.webdriver.common.keys import Keys

from app.designs import history

from .ui import set_input


def _design(semispan: float) -> dict:
    return {"kind": "wing", "name": f"w{semispan}", "planform": {"semispan": semispan}}


def test_the_history_records_edits_and_steps_back_and_forth():
    h = None
    for k in range(30):
        h = history.record(h, _design(100 + k), f"h{k}")
    assert len(h["past"]) == history.DEPTH and h["past"][-1]["hash"] == "h29"
    assert history.record(h, _design(129), "h29") == h                   # the same design again
    h, d = history.step(h, -1)
    assert d["planform"]["semispan"] == 128 and history.can_redo(h)
    h = history.record(h, d, "h28")                                      # the undo's own solve
    assert history.can_redo(h) and h["pending"] is None
    h, d = history.step(h, +1)
    assert d["planform"]["semispan"] == 129 and not history.can_redo(history.record(h, d, "h29"))
    h2 = history.record(history.step(h, -1)[0], _design(999), "new")     # an edit after undo
    assert not history.can_redo(h2) and h2["past"][-1]["hash"] == "new"
    for bad in ({"past": "x"}, {"past": [{"hash": 1}], "future": []}, [], "oops"):
        assert history.record(bad, _design(1), "a")["past"][0]["hash"] == "a"


def _semispan(dash_duo) -> str:
    return dash_duo.find_element("#design-semispan-input").get_attribute("value")


def _status(dash_duo) -> str:
    return dash_duo.find_element("#design-status").text


@pytest.mark.browser
def test_the_design_survives_navigation_and_undo_redo_reset_work(dash_duo, dash_app):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    dash_duo.wait_for_element("#design-modes-table", timeout=60)
    start = _semispan(dash_duo)
    for value in ("300", "310"):
        weight = dash_duo.find_element("#design-weight-total").text
        set_input(dash_duo, "#design-semispan-input", value)
        dash_duo.find_element("#design-semispan-input").send_keys(Keys.TAB)
        # the edit is solved (and so kept for the session) once the numbers show it: the Undo
        # button alone is no sign after the first edit
        until(lambda w=weight: dash_duo.find_element("#design-weight-total").text != w, timeout=60,
              msg=f"the semispan {value} was not solved")
        until(lambda: dash_duo.find_element("#design-undo").get_attribute("disabled") is None, timeout=30,
              msg="Undo never enabled")
    until(lambda: _semispan(dash_duo) == "310", timeout=10)
    # away and back: the edited design, not the preset
    dash_duo.find_element("a.nav-link[href='/']").click()
    dash_duo.wait_for_element(".page.home", timeout=20)
    dash_duo.find_element("a.nav-link[href='/design']").click()
    until(lambda: dash_duo.find_elements("#design-semispan-input") and _semispan(dash_duo) == "310",
          timeout=30, msg="the edited semispan was lost on navigation")
    # a reload too
    dash_duo.driver.refresh()
    until(lambda: dash_duo.find_elements("#design-semispan-input") and _semispan(dash_duo) == "310",
          timeout=30, msg="the edited semispan was lost on reload")
    # undo, redo
    until(lambda: dash_duo.find_element("#design-undo").get_attribute("disabled") is None, timeout=30)
    dash_duo.find_element("#design-undo").click()
    until(lambda: _semispan(dash_duo) == "300", timeout=30, msg="undo did not go back")
    until(lambda: dash_duo.find_element("#design-redo").get_attribute("disabled") is None, timeout=30)
    dash_duo.find_element("#design-redo").click()
    until(lambda: _semispan(dash_duo) == "310", timeout=30, msg="redo did not come forward")
    # reset to the preset
    dash_duo.find_element("#design-reset").click()
    until(lambda: _semispan(dash_duo) == start, timeout=30, msg="reset did not restore the preset")
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
