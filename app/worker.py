"""The Celery worker entry of the dashboard::

    STEERWING_REDIS_URL=redis://host:6379/0 celery -A app.worker worker --concurrency 2

Importing :mod:`app.main` builds the Dash app with its ``CeleryManager``, which registers
every page's background callback (Optimise, Trades, Verify) as a task of
:func:`app.celery_app.get`; that app also has the trade-case task of
:mod:`engine.cluster`, so the same workers run the pages' jobs and the trade cases.
``-Q steerwing-cases`` makes a worker that runs trade cases only, ``-Q steerwing-jobs``
one that runs the pages' jobs only (see README, "Running on several machines").
"""
from __future__ import annotations

import os

from app import celery_app as _celery_app
from app import settings as _settings

if not _settings.load().redis_url:
    raise SystemExit("app.worker: set STEERWING_REDIS_URL (redis://host:6379/0) before starting a Celery worker")

app = _celery_app.get()

from app import main as _main  # noqa: E402,F401  (registers the pages' background callbacks on app)

if getattr(_main.background_callback_manager, "handle", None) is not app:
    raise RuntimeError("app.main did not build its CeleryManager on app.celery_app.get(): the workers would "
                       "not know the pages' jobs")


@app.task(name="steerwing.cached_run")
def cached_run(design: dict) -> dict:
    """Solve ``design`` through the shared cache on a worker (``app.cache.run_with_info``):
    ``{"key", "from_cache", "worker", "result_keys"}`` (the cache key, whether it was a hit,
    ``host:pid`` of the worker, the number of the result's top-level entries); the result
    itself stays in the cache.  Warms the
    shared cache from a script (``app.send_task("steerwing.cached_run", args=(design,))``)
    and shows which worker solved and which was served from the cache."""
    import socket

    from app import cache

    result, hit = cache.run_with_info(design)
    return {"key": cache.cache_key(design), "from_cache": hit, "worker": f"{socket.gethostname()}:{os.getpid()}",
            "result_keys": len(result)}
