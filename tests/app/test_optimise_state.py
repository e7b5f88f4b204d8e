"""The Optimise page keeps its last result (issue 16: "An Optimise result ... gone ('Ready.')
with no warning" after a page change): the last finished run of the tab comes back on return
and on reload, labelled as such; a refused run clears it."""
from __future__ import annotations

import pytest

from .ui import click_radio, leave_and_return, select_option, set_input


@pytest.mark.browser
def test_the_last_optimisation_comes_back_after_navigation(dash_duo, dash_app):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/optimise", timeout=20)
    dash_duo.wait_for_element("#opt-run", timeout=20)
    dash_duo.wait_for_element("#opt-preset", timeout=20)
    select_option(dash_duo, "#opt-preset", "henson-tow-steered-wing")
    click_radio(dash_duo, "#opt-family", "UD")
    click_radio(dash_duo, "#opt-layers", "1")
    click_radio(dash_duo, "#opt-nt", "2")
    set_input(dash_duo, "#opt-load-factors", "")
    set_input(dash_duo, "#opt-order", 5)
    set_input(dash_duo, "#opt-maxiter", 30)
    dash_duo.find_element("#opt-run").click()
    until(lambda: dash_duo.find_elements("#opt-verdict") and "Done" in dash_duo.find_element("#opt-status").text,
          timeout=90, msg="no result")
    verdict = dash_duo.find_element("#opt-verdict").text
    until(lambda: dash_duo.find_elements("#opt-skins-fig .js-plotly-plot"), timeout=20, msg="no sized-skin map")
    label = dash_duo.find_element("#opt-result-label").text
    n_rows = len(dash_duo.find_elements("#opt-history-table tbody tr"))
    for leave in ("nav", "reload"):
        leave_and_return(dash_duo, "/optimise", leave)
        until(lambda: dash_duo.find_elements("#opt-verdict"), timeout=30, msg=f"the result was lost ({leave})")
        assert dash_duo.find_element("#opt-verdict").text == verdict
        assert dash_duo.find_element("#opt-result-label").text == label
        assert "the last run, shown again" in dash_duo.find_element("#opt-status").text
        until(lambda: len(dash_duo.find_elements("#opt-history-table tbody tr")) == n_rows, timeout=10)
        assert dash_duo.find_element("#opt-actions").is_displayed()
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
