"""The steerwing Dash app: ``app`` (Dash) and ``server`` (its Flask app, for gunicorn).

Everything is built at import time, at module level, so every gunicorn worker and
every background-callback process that imports ``app.main`` sees the same app, pages
and callbacks (dash issues #2219, #2683)::

    gunicorn app.main:server        # production (see the Procfile)
    python -m app                   # development server on STEERWING_HOST:STEERWING_PORT

Settings come from the environment (see :mod:`app.settings`); set them before the
import.  Engine results are cached on disk in ``<STEERWING_CACHE_DIR>/results``
(:mod:`app.cache`), background callbacks use a ``DiskcacheManager`` on
``<STEERWING_CACHE_DIR>/callbacks``; with ``STEERWING_REDIS_URL`` set, a ``CeleryManager``
on :func:`app.celery_app.get` (jobs on ``celery -A app.worker worker`` processes) and the
cache in Redis.  Every callback request passes :mod:`app.gate`
first (a malformed or oversized one is refused with a 4xx), and every callback checks
its values against what its page offered (:mod:`app.validate`).
"""
from __future__ import annotations

from pathlib import Path

import dash
import diskcache
from dash import Dash, DiskcacheManager, dcc, html

from app import cache as _cache
from app import gate as _gate
from app import settings as _settings

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_DIR = PACKAGE_DIR.parent

settings = _settings.load()
settings.cache_dir.mkdir(parents=True, exist_ok=True)
_cache.configure(settings.results_dir)

if settings.redis_url:
    # scale-out (README "Running on several machines"): the background callbacks are Celery
    # tasks on Redis, run by `celery -A app.worker worker` processes on any machine; Cancel
    # revokes the task.  The request context (cookies included) travels with the job as
    # with the DiskcacheManager.
    from dash import CeleryManager

    from app import celery_app as _celery_app
    background_callback_manager = CeleryManager(_celery_app.get())
else:
    background_cache = diskcache.Cache(str(settings.callbacks_dir))
    background_callback_manager = DiskcacheManager(background_cache)

# use_pages without a pages folder: Dash does not scan and import the page files
# itself; this module imports them below, once, after the app exists (which
# `dash.register_page` requires), so each page module is the ordinary import.
app = Dash(
    "app",
    use_pages=True,
    pages_folder="",
    assets_folder=str(REPO_DIR / "assets"),
    background_callback_manager=background_callback_manager,
    title="steerwing",
    update_title=None,
    # every component library's code (plotly.js too) with the page, not when a component first
    # renders: measured, the Design page draws in 1.4-1.5 s instead of 1.9 s on a first load,
    # a change's numbers in 95 ms instead of 140 and its figures in 0.38 s instead of 0.55
    eager_loading=True,
    suppress_callback_exceptions=True,  # page callbacks refer to ids of other pages
)
server = app.server
# an oversized request is refused (413) before its body is read; a design file is at most
# 1 MB (app.designs.files.MAX_JSON_BYTES), base64 in the upload adds a third
server.config["MAX_CONTENT_LENGTH"] = settings.max_request_bytes
# every callback request is checked before Dash reads it (app.gate): bounded JSON, the
# envelope of one of the app's callbacks, component-typed properties, background checks
_gate.install(app)

from app.pages import compare, design, home, library, optimise, panel, trades, verify  # noqa: E402,F401  (register the pages)


def _nav() -> html.Nav:
    links = [
        dcc.Link(page["name"], href=page["relative_path"], className="nav-link",
                 id=f"nav-{page['name'].lower().replace(' ', '-')}")
        for page in dash.page_registry.values()
    ]
    return html.Nav(className="nav", children=links)


app.layout = html.Div(className="shell", children=[
    html.Header(className="topbar", children=[
        dcc.Link(className="brand", href="/", children=[
            html.Span("steer", className="brand-a"), html.Span("wing", className="brand-b"),
        ]),
        html.Span("tow-steered composite wing design", className="tagline"),
        _nav(),
    ]),
    html.Div(dash.page_container, className="content"),
    html.Footer(className="footer", children=[
        "steerwing · units: in, lbf, psi, lb/in³, Hz, degrees.",
    ]),
])
