"""Selenium helpers shared by the browser tests (dash[testing]'s ``dash_duo``)."""
from __future__ import annotations

import time

from selenium.webdriver.common.keys import Keys


def scroll(dash_duo, el):
    """Centre `el` in the viewport (the sticky header would cover it at the edge)."""
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", el)


def set_input(dash_duo, selector, value):
    """Replace the text of an input; "" leaves it empty (clear() does not reach React's
    onChange, select-all + backspace does)."""
    el = dash_duo.find_element(selector)
    scroll(dash_duo, el)
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(Keys.BACKSPACE)
    if value != "":
        el.send_keys(str(value))


def click_radio(dash_duo, container, value):
    """Click the option `value` of a radio/checklist `container` (by script: it may sit
    under the sticky bar)."""
    for inp in dash_duo.find_elements(f"{container} input"):
        if inp.get_attribute("value") == str(value):
            dash_duo.driver.execute_script("arguments[0].click();", inp)
            return
    raise AssertionError(f"no option {value!r} in {container}")


def select_option(dash_duo, selector, text):
    """Pick the option labelled `text` of a dcc.Dropdown (the option is scrolled into view
    first: an open menu scrolls to the current value, so an option above it can sit under
    the menu's sticky search box)."""
    el = dash_duo.find_element(selector)
    scroll(dash_duo, el)
    el.click()
    menu = dash_duo.wait_for_element(".dash-dropdown-options", timeout=5)
    for option in menu.find_elements("css selector", ".dash-dropdown-option"):
        if option.text == text:
            scroll(dash_duo, option)
            option.click()
            return
    raise AssertionError(f"no option {text!r} in {selector}: {menu.text!r}")


def screenshot(dash_duo, selector, path, block="start"):
    """Scroll `selector` to `block` of the viewport, let it settle and save a screenshot."""
    el = dash_duo.find_element(selector)
    dash_duo.driver.execute_script(f"arguments[0].scrollIntoView({{block: '{block}'}})", el)
    time.sleep(0.3)
    dash_duo.driver.save_screenshot(path)


def assert_no_console_errors(dash_duo):
    severe = [e for e in dash_duo.get_logs() if e.get("level") == "SEVERE"]
    assert severe == [], f"browser console errors: {severe[:3]}"


def leave_and_return(dash_duo, path, how):
    """Leave the page ``path`` and come back: ``how`` "nav" (Home by the navigation bar, then
    back) or "reload" (the browser's reload)."""
    if how == "nav":
        dash_duo.find_element("a.nav-link[href='/']").click()
        dash_duo.wait_for_element(".page.home", timeout=20)
        dash_duo.find_element(f"a.nav-link[href='{path}']").click()
    else:
        dash_duo.driver.refresh()
