"""The dashboard's Celery app (only when ``STEERWING_REDIS_URL`` is set).

With a Redis URL in the settings, :mod:`app.main` hands this app to Dash's
``CeleryManager``: the pages' background callbacks (Optimise, Trades, Verify) become
Celery tasks that ``celery -A app.worker worker`` processes run, on this machine or on
others, with their progress, results and Cancel (a revoke with SIGTERM) through the same
Redis.  The trade cases of :mod:`engine.cluster` are registered on the same app, so one
worker pool serves both.

Broker and result backend are the one Redis of ``STEERWING_REDIS_URL``; the options are
:func:`engine.cluster.configure`'s: JSON only (no pickle), late acknowledgement, a
requeue when a worker process is lost, a prefetch of one, a visibility timeout of
``STEERWING_VISIBILITY_TIMEOUT`` seconds (default 300) after which a dead worker's task
is redelivered.  Dash jobs go to the queue ``steerwing-jobs``, trade cases to
``steerwing-cases``; a worker started without ``-Q`` consumes both.
"""
from __future__ import annotations

import functools

from celery import Celery

from app import settings as _settings
from engine import cluster

#: the Celery app's name (task names of Dash's jobs are ``background_callback_<hash>``)
NAME = "steerwing"


def make(redis_url: str, visibility_timeout=None) -> Celery:
    """A Celery app on ``redis_url`` (broker and results) with the reliability options of
    :func:`engine.cluster.configure` and the trade-case task registered."""
    app = Celery(NAME, set_as_current=False)
    cluster.configure(app, redis_url, visibility_timeout)
    cluster.register(app)
    return app


@functools.lru_cache(maxsize=1)
def get() -> Celery:
    """The app of the settings' ``redis_url`` (one per process); a ``ValueError`` naming
    ``STEERWING_REDIS_URL`` when it is not set."""
    url = _settings.load().redis_url
    if not url:
        raise ValueError("STEERWING_REDIS_URL is not set: the dashboard runs its jobs in local processes "
                         "(set it to redis://host:6379/0 to run them on Celery workers)")
    return make(url)
