"""Browser-test setup: headless Debian Chromium + chromedriver for dash[testing].

* ``pytest_setup_options`` (the dash[testing] hook) hands the webdriver our
  Chromium binary and flags.  Without the networking flags Chromium stalls on this
  closed network (component updater, sync, background fetches).
* ``SE_CHROMEDRIVER`` points Selenium at /usr/bin/chromedriver, so Selenium Manager
  (which would try to download a driver) is never run.
* ``pytest_configure`` switches dash's ``--headless`` on, so a plain
  ``python -m pytest -q`` from the repository root runs headless without extra
  command-line options.  ``STEERWING_TEST_HEADED=1`` shows the browser instead.
* Tests marked ``browser`` are skipped, with the reason, when Chromium or
  chromedriver is missing.
"""
from __future__ import annotations

import os
import shutil

import pytest

CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "chrome")
CHROMEDRIVER_CANDIDATES = ("chromedriver",)
CHROME_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-extensions",
    "--disable-default-apps",
    "--window-size=1400,1000",
)


def _which(env: str, names: tuple[str, ...], fallback: str) -> str | None:
    explicit = os.environ.get(env)
    if explicit:
        return explicit if os.path.isfile(explicit) else None
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    return fallback if os.path.isfile(fallback) else None


CHROMIUM = _which("DASH_TEST_CHROMEPATH", CHROMIUM_CANDIDATES, "/usr/bin/chromium")
CHROMEDRIVER = _which("SE_CHROMEDRIVER", CHROMEDRIVER_CANDIDATES, "/usr/bin/chromedriver")
HEADED = os.environ.get("STEERWING_TEST_HEADED", "").lower() in {"1", "true", "yes", "on"}

if CHROMEDRIVER:
    os.environ.setdefault("SE_CHROMEDRIVER", CHROMEDRIVER)


def browser_missing_reason() -> str | None:
    missing = [name for name, path in (("chromium", CHROMIUM), ("chromedriver", CHROMEDRIVER))
               if not path]
    if missing:
        return (f"browser test needs {' and '.join(missing)} "
                "(Debian: apt-get install chromium chromium-driver; or `make sysdeps`)")
    try:
        import dash.testing.browser  # noqa: F401
        import selenium  # noqa: F401
    except ImportError as exc:
        return f"browser test needs dash[testing] and selenium: {exc}"
    return None


def pytest_configure(config):
    if hasattr(config.option, "headless") and not HEADED:
        config.option.headless = True


def pytest_collection_modifyitems(config, items):
    reason = browser_missing_reason()
    if not reason:
        return
    skip = pytest.mark.skip(reason=reason)
    for item in items:
        if item.get_closest_marker("browser"):
            item.add_marker(skip)


def pytest_setup_options():
    from selenium.webdriver.chrome.options import Options

    options = Options()
    for flag in CHROME_FLAGS:
        if HEADED and flag.startswith("--headless"):
            continue
        options.add_argument(flag)
    if CHROMIUM:
        options.binary_location = CHROMIUM
    return options


@pytest.fixture(scope="session")
def app_cache_dir(tmp_path_factory):
    """A fresh STEERWING_CACHE_DIR for the whole app test session."""
    return tmp_path_factory.mktemp("steerwing-cache")


@pytest.fixture(scope="session")
def dash_app(app_cache_dir):
    """``app.main.app`` with its caches in a temporary folder.

    STEERWING_CACHE_DIR is set before ``app.main`` is imported; if another test
    imported it earlier, the result cache is re-pointed with ``app.cache.configure``.
    """
    previous = os.environ.get("STEERWING_CACHE_DIR")
    os.environ["STEERWING_CACHE_DIR"] = str(app_cache_dir)
    try:
        import app.cache
        import app.main

        app.cache.configure(app_cache_dir / "results")
        import app.library.store

        # the design library of the tests: a SQLite file beside their caches, not the user's
        app.library.store.configure(f"sqlite:///{app_cache_dir / 'library.sqlite'}")
        yield app.main.app
    finally:
        if previous is None:
            os.environ.pop("STEERWING_CACHE_DIR", None)
        else:
            os.environ["STEERWING_CACHE_DIR"] = previous
