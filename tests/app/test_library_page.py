"""The Library page and the "Save to library" blocks (issue 17), on a real SQLite file.

What is checked: the Library page lists 200 designs in under 300 ms of server time;
search, the empty-library message, a damaged library link on the Design page; in the
browser: a design saved from the Design page (twice: versions 1 and 2) is still in the
library after the app server is restarted on the same database, opens in Design, shows
its versions, gives the Compare link for two ticked designs and is deleted after the
confirmation.  The Optimise block saves a sized result with its sizing record.
"""
from __future__ import annotations

import statistics
import time

import pytest

import engine
import engine.design.presets
from app.library import store
from app.library.summary import summarise

from .ui import set_input

PRESET = "henson-tow-steered-wing"


@pytest.fixture
def library(tmp_path, dash_app):
    """The app's default library re-pointed at a fresh SQLite file (restored afterwards)."""
    url = f"sqlite:///{tmp_path / 'library.sqlite'}"
    lib = store.configure(url)
    yield lib
    store.configure(None)


@pytest.fixture(scope="module")
def henson():
    d = engine.design.presets.load_design(PRESET)
    return d, summarise(engine.run(d))


def _texts(component) -> str:
    """All the text of a Dash component tree."""
    if component is None or isinstance(component, (bool, int, float)):
        return "" if component is None or isinstance(component, bool) else str(component)
    if isinstance(component, str):
        return component
    if isinstance(component, (list, tuple)):
        return " ".join(_texts(c) for c in component)
    return _texts(getattr(component, "children", None))


def test_the_library_page_lists_200_designs_in_under_300_ms(library, henson):
    from app.pages import library as page

    design, summary = henson
    for i in range(200):
        library.save(f"Design {i:03d}", design, notes=f"note {i}", tags=("bulk", "even" if i % 2 == 0 else "odd"),
                     summary=summary)
    page.show(None, 0)                                    # warm: the schema check, the first connection
    times = []
    for _ in range(5):
        t = time.perf_counter()
        page.layout()
        data, _sel, _ids, _style, _empty, _empty_hidden, count, _err, err_hidden = page.show(None, 0)
        times.append(time.perf_counter() - t)
    rows = data
    columns = page.table([]).columns
    assert len(rows) == 200 and err_hidden and count.startswith("200 designs")
    assert statistics.median(times) < 0.300, f"median {1000 * statistics.median(times):.0f} ms"
    # newest first, with the summary's numbers; units in the headings
    assert rows[0]["name"] == "Design 199" and rows[0]["total_lb"] == pytest.approx(summary["weights_lb"]["total"])
    assert rows[0]["f1_hz"] == pytest.approx(summary["frequencies_hz"][0])
    assert rows[0]["margin"] == pytest.approx(summary["governing"]["margin"])
    assert rows[0]["open"].endswith(f"(/design?library={rows[0]['id']}&version=1)")
    assert {"Total weight (lb)", "1st frequency (Hz)", "Created (UTC)"} <= {c["name"] for c in columns}
    # search: case-insensitive, over tags too
    data, *_rest = page.show("EVEN", 0)
    assert len(data) == 100 and "matching “EVEN”" in _rest[5]


def test_empty_and_no_match_messages(library):
    from app.pages import library as page

    data, _s, _i, style, empty, empty_hidden, *_ = page.show("", 0)
    assert data == [] and style == {"display": "none"} and empty_hidden is False
    assert "Save a design from the Design page" in empty
    _d, _s, _i, _st, none, *_ = page.show("nothing like this", 0)
    assert "No design matches" in none
    *_, err, hidden = page.show("x" * 201, 0)
    assert hidden is False and "at most 200 characters" in _texts(err)


def test_an_unusable_database_is_reported_in_red(tmp_path, dash_app):
    from app.pages import library as page

    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    store.configure(f"sqlite:///{blocker / 'library.sqlite'}")      # its folder is a file
    try:
        *_, err, hidden = page.show("", 0)
    finally:
        store.configure(None)
    assert hidden is False and "cannot be used" in _texts(err) and "STEERWING_DATABASE_URL" in _texts(err)


def test_the_design_page_opens_a_library_design_or_says_why_not(library, henson):
    from app.pages import design as design_page

    design, summary = henson
    sized = {**design, "name": "Henson, renamed in the library"}
    e = library.save("Opened", sized, summary=summary)
    values, _template, preset, message = design_page._initial(None, None, str(e.id), str(e.version))
    assert message is None and values["name"] == "Henson, renamed in the library" and preset is None
    for bad in (("999", None), ("x", None), (str(e.id), "7"), (str(e.id), "-1")):
        values, _t, preset, message = design_page._initial(None, None, *bad)
        assert message and "Showing the default design" in message and preset is not None


def test_the_optimise_block_saves_a_sized_result_with_its_record(library):
    from app import library_ui
    from app.optimise_views import jsonable
    from app.pages.optimise import check_inputs, run_label
    from engine.sizing import optimize

    design, opts = check_inputs(PRESET, "UD", 1, 60, 30, 10, ["strain"], "", ["yes"], 2, 4, 3)
    res = jsonable(optimize(design, opts).to_dict())
    last = {"res": res, "label": run_label(PRESET, design, opts), "status": "Done", "href": None}
    disabled, name, auto, _s, _c = library_ui._enable_optimise(res["design"], None, None)
    assert disabled is False and name == auto and name.startswith(design["name"]) and name.endswith("(sized)")
    assert "(sized) (sized)" not in name
    status, cls = library_ui._save_sized(1, name, "sized, UD", "first sizing", res["design"], last)
    assert "notice" in cls and f"Saved '{name}' as version 1." in _texts(status)
    e = library.list()[0]
    got = library.get(e.id)
    assert got.kind == "sized" and got.tags == ("sized", "UD")
    assert got.sizing["history"] == res["history"] and got.sizing["label"] == last["label"]
    assert got.sizing["result"]["weight_lb"] == pytest.approx(res["weight"])
    assert got.summary["weights_lb"]["total"] == pytest.approx(engine.run(res["design"])["weight"]["total"])
    # no result yet: disabled, and a save without one says what to do
    assert library_ui._enable_optimise(None, None, None)[0] is True
    status, cls = library_ui._save_sized(1, name, "", "", None, None)
    assert "alert" in cls and "Run an optimisation" in _texts(status)
    # a forged sized design never reaches the database
    status, cls = library_ui._save_sized(1, "Forged", "", "", {"kind": "wing", "name": "x"}, last)
    assert "alert" in cls and [x.name for x in library.list()] == [name]


def _status(dash_duo) -> str:
    return dash_duo.find_element("#lib-save-design-status").text


@pytest.mark.browser
def test_a_saved_design_survives_an_app_restart_and_is_managed_in_the_library(dash_duo, dash_app, library):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/design", timeout=20)
    dash_duo.wait_for_element("#design-modes-table", timeout=60)
    until(lambda: dash_duo.find_element("#lib-save-design-name").get_attribute("value"), timeout=20,
          msg="the name was not prefilled from the design")
    set_input(dash_duo, "#lib-save-design-name", "Steered baseline")
    set_input(dash_duo, "#lib-save-design-tags", "baseline, steered")
    set_input(dash_duo, "#lib-save-design-notes", "The Henson wing as the preset gives it")
    dash_duo.find_element("#lib-save-design-button").click()
    until(lambda: "Saved 'Steered baseline' as version 1." in _status(dash_duo), timeout=30,
          msg=f"not saved: {_status(dash_duo)!r}")
    dash_duo.find_element("#lib-save-design-button").click()
    until(lambda: "as version 2." in _status(dash_duo), timeout=30, msg="the second save is not version 2")
    set_input(dash_duo, "#lib-save-design-name", "")
    dash_duo.find_element("#lib-save-design-button").click()
    until(lambda: "needs a name" in _status(dash_duo), timeout=30, msg="an empty name was not refused")

    # restart: a new server, and a new Library (new connections) on the same database file
    dash_duo.server.stop()
    store.configure(library.url)
    # a second design, saved by another Library object while the app is down
    renamed = {**engine.design.presets.load_design(PRESET), "name": "Straight wing from the library"}
    store.Library(library.url).save("Straight", renamed, tags="straight")
    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/library", timeout=20)
    until(lambda: len(_rows(dash_duo)) == 2, timeout=30,
          msg="the saved designs are not in the library after the restart")
    texts = [r.text for r in _rows(dash_duo)]
    assert "Steered baseline" in texts[1] and "baseline, steered" in texts[1] and "design" in texts[1]
    steered = store.default_library().list("Steered baseline")[0]
    straight = store.default_library().list("straight")[0]
    assert steered.version == 2
    open_link = _rows(dash_duo)[1].find_element("css selector", "a")
    assert open_link.get_attribute("href").endswith(f"/design?library={steered.id}&version=2")
    # search
    set_input(dash_duo, "#lib-search", "STEERED")
    until(lambda: len(_rows(dash_duo)) == 1, timeout=10, msg="search did not filter")
    set_input(dash_duo, "#lib-search", "")
    until(lambda: len(_rows(dash_duo)) == 2, timeout=10)
    # tick one: its versions, Open and Delete
    _tick(dash_duo, 1)
    until(lambda: len(dash_duo.find_elements("#lib-versions-table tr.lib-version-row")) == 2, timeout=10,
          msg="the versions are not shown")
    assert "Versions of Steered baseline (2)" in dash_duo.find_element("#lib-versions-card").text
    assert dash_duo.find_element("#lib-open-link").get_attribute("href").endswith(
        f"/design?library={steered.id}&version=2")
    # tick a second: the Compare link, the first ticked the baseline; Swap
    _tick(dash_duo, 0)
    want = f"/compare?baseline=library:{steered.id}:2&candidate=library:{straight.id}:1"
    until(lambda: dash_duo.find_element("#lib-compare-link").get_attribute("href").endswith(want), timeout=10,
          msg="no compare link for the two ticked designs")
    dash_duo.find_element("#lib-swap").click()
    until(lambda: dash_duo.find_element("#lib-compare-link").get_attribute("href").endswith(
        f"/compare?baseline=library:{straight.id}:1&candidate=library:{steered.id}:2"), timeout=10)
    # untick the straight one, delete the steered one, confirmed
    _tick(dash_duo, 0)
    until(lambda: dash_duo.find_element("#lib-delete").get_attribute("disabled") is None, timeout=10)
    dash_duo.find_element("#lib-delete").click()
    until(lambda: _alert(dash_duo), timeout=10, msg="no confirmation")
    alert = dash_duo.driver.switch_to.alert
    assert "Steered baseline" in alert.text and "2 versions" in alert.text
    alert.accept()
    until(lambda: len(_rows(dash_duo)) == 1, timeout=10, msg="not deleted")
    assert "Deleted" in dash_duo.find_element("#lib-message").text
    assert [e.name for e in store.default_library().list()] == ["Straight"]
    # open the remaining one in Design: the page loads it (its own design name, not the preset's)
    _rows(dash_duo)[0].find_element("css selector", "a").click()
    dash_duo.wait_for_element("#design-modes-table", timeout=60)
    until(lambda: dash_duo.find_element("#lib-save-design-name").get_attribute("value") ==
          "Straight wing from the library", timeout=30, msg="the library design was not opened")
    assert f"library={straight.id}" in dash_duo.driver.current_url
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
    assert not severe, [e["message"][:3000] for e in severe]


def _rows(dash_duo) -> list:
    """The data rows of the library table (read again while the table is being redrawn)."""
    from selenium.common.exceptions import StaleElementReferenceException

    for _ in range(50):
        try:
            return [r for r in dash_duo.find_elements("#lib-table tbody tr")
                    if r.find_elements("css selector", "td")]
        except StaleElementReferenceException:
            time.sleep(0.1)
    raise AssertionError("the library table never settled")


def _tick(dash_duo, k: int) -> None:
    """Tick (or untick) the selection box of the k-th row."""
    box = _rows(dash_duo)[k].find_element("css selector", "input[type=checkbox]")
    dash_duo.driver.execute_script("arguments[0].click();", box)


def _alert(dash_duo) -> bool:
    try:
        dash_duo.driver.switch_to.alert.text  # noqa: B018
        return True
    except Exception:  # noqa: BLE001 - NoAlertPresentException
        return False


@pytest.mark.browser
def test_the_optimise_save_block_waits_for_a_result(dash_duo, dash_app, library):
    from dash.testing.wait import until

    dash_duo.start_server(dash_app)
    dash_duo.wait_for_page(url=f"{dash_duo.server_url}/optimise", timeout=20)
    dash_duo.wait_for_element("#lib-save-optimise-button", timeout=20)
    until(lambda: "Run an optimisation first" in dash_duo.find_element("#lib-save-optimise-status").text,
          timeout=20, msg="the block does not say a result is needed")
    assert dash_duo.find_element("#lib-save-optimise-button").get_attribute("disabled") is not None
    assert not [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
