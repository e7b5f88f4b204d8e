"""The background jobs of each browser session, on record, so that a page re-attaches to its job.

A Dash background callback (Optimise, Trades, Verify) runs in a process of its own; the browser
polls it only while the page that started it is open in that tab.  Leave the page, or reload it,
and without this module the job's progress and result would have nowhere to go.  So every job
keeps a record of its state, keyed by the browser session (the ``steerwing_session`` cookie,
:data:`app.cache.SESSION_COOKIE`) and the page::

    {"job": "<hex id>", "page": "optimise", "state": "running" | "done" | "failed" | "cancelled",
     "started": <unix s>, "updated": <unix s>, "progress": [<the progress outputs' values>],
     "outputs": {<the callback's outputs by name>}, "cancel": false}

and the page, when it is shown again, reads the record (:func:`restore_callback`): a running
job's last progress is shown and polled each second until the job ends, a finished job's
outputs are shown once.  A running job updates ``updated`` every :data:`HEARTBEAT_S` seconds
from a thread of its own, so a job whose process died (server restarted, process killed) is
recognised after :data:`STALE_S` seconds and reported as lost instead of "running" for ever.

The records are JSON files ``<STEERWING_CACHE_DIR>/jobs/<session>/<page>.json``, written with an
atomic rename (the job is another process), or, with ``STEERWING_REDIS_URL`` set, Redis keys
``steerwing:job:<session>:<page>`` (the job may run on another machine).  Either way a record
expires after :data:`KEEP_S` seconds.
"""
from __future__ import annotations

import functools
import json
import logging
import os
import tempfile
import threading
import time
import uuid
from pathlib import Path
from typing import Any, Callable

from dash import Input, Output, callback, no_update
from dash.exceptions import PreventUpdate
from plotly.utils import PlotlyJSONEncoder

from . import settings as _settings
from .settings import SESSION_COOKIE, valid_session_id

log = logging.getLogger(__name__)

#: how often a running job says it is alive (s)
HEARTBEAT_S = 5.0
#: a running record not updated for this long belongs to a job that died (s)
STALE_S = 45.0
#: how long a record is kept (s)
KEEP_S = 24 * 3600
#: how often a page polls the record of a running job it re-attached to (ms)
POLL_MS = 1000
#: added to the status line of a finished job shown again (after navigation or a reload)
SHOWN_AGAIN = " (the last run, shown again)"


class JobCancelled(BaseException):
    """The user cancelled the job from a page that re-attached to it.  A BaseException, like
    KeyboardInterrupt, so that the job's own ``except Exception`` (which turns failures into
    messages) lets it through."""


# --------------------------------------------------------------------------- the store

class _FileStore:
    def __init__(self, root: Path):
        self.root = root

    def _path(self, sid: str, page: str) -> Path:
        return self.root / sid / f"{page}.json"

    def read(self, sid: str, page: str) -> dict | None:
        path = self._path(sid, page)
        try:
            if time.time() - path.stat().st_mtime > KEEP_S:
                return None
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def write(self, sid: str, page: str, record: dict) -> None:
        path = self._path(sid, page)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{page}.", suffix=".json")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(_dumps(record))
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


class _RedisStore:
    def __init__(self, url: str):
        import redis

        self.client = redis.Redis.from_url(url)

    @staticmethod
    def _key(sid: str, page: str) -> str:
        return f"steerwing:job:{sid}:{page}"

    def read(self, sid: str, page: str) -> dict | None:
        raw = self.client.get(self._key(sid, page))
        try:
            return json.loads(raw) if raw else None
        except ValueError:
            return None

    def write(self, sid: str, page: str, record: dict) -> None:
        self.client.set(self._key(sid, page), _dumps(record), ex=KEEP_S)


_store_lock = threading.Lock()
_stores: dict[tuple, Any] = {}


def store():
    """The record store of the current settings (one per process and setting)."""
    s = _settings.load()
    key = (s.redis_url, str(s.jobs_dir), os.getpid())
    with _store_lock:
        if key not in _stores:
            _stores[key] = _RedisStore(s.redis_url) if s.redis_url else _FileStore(s.jobs_dir)
        return _stores[key]


def _dumps(obj: Any) -> str:
    """JSON of a record: Dash components and plotly figures as the JSON Dash sends them."""
    return json.dumps(obj, cls=PlotlyJSONEncoder, allow_nan=False)


def _plain(obj: Any) -> Any:
    """``obj`` as plain JSON values (components as dicts), as a record would read it back."""
    return json.loads(_dumps(obj))


def session_id() -> str | None:
    """The browser session of the current callback (or job): its cookie, or None."""
    sid = None
    try:
        from dash import callback_context

        sid = (callback_context.cookies or {}).get(SESSION_COOKIE)
    except Exception:  # noqa: BLE001 - outside a callback
        sid = None
    if sid is None:
        try:
            import flask

            sid = flask.request.cookies.get(SESSION_COOKIE)
        except RuntimeError:
            sid = None
    return sid if valid_session_id(sid) else None


def read(sid: str | None, page: str) -> dict | None:
    """The record of ``page``'s last job in session ``sid`` (None without one)."""
    if sid is None:
        return None
    try:
        return store().read(sid, page)
    except Exception:  # noqa: BLE001 - an unreadable store only costs the re-attach
        log.exception("could not read the %s job record", page)
        return None


def _update(sid: str, page: str, job: str, **fields) -> dict | None:
    """Merge ``fields`` into the record of ``job`` (a newer job's record is left alone)."""
    try:
        rec = store().read(sid, page)
        if rec is None or rec.get("job") != job:
            return rec
        rec.update(fields, updated=time.time())
        store().write(sid, page, rec)
        return rec
    except Exception:  # noqa: BLE001
        log.exception("could not update the %s job record", page)
        return None


def cancel_job(sid: str | None, page: str) -> bool:
    """Record that the user cancelled ``page``'s running job; True when there was one.

    A job this tab started is ended by Dash itself; a job the page re-attached to (after a
    reload) sees the request at its next progress report and stops.  Either way the record
    says "cancelled" at once, so the page offers Run again."""
    if sid is None:
        return False
    rec = read(sid, page)
    if not rec or rec.get("state") != "running":
        return False
    _update(sid, page, rec["job"], state="cancelled", cancel=True)
    return True


def is_stale(rec: dict, now: float | None = None) -> bool:
    """A running record whose job stopped saying it is alive."""
    return rec.get("state") == "running" and (now or time.time()) - float(rec.get("updated", 0)) > STALE_S


# ----------------------------------------------------------------------- the job side

def recorded(page: str):
    """Decorate a background callback's function (``fn(set_progress, **values)``, under
    ``@callback`` and any ``@gate.before_job``) so that it keeps the session's record of
    ``page``: started, each progress value, a heartbeat, and its outputs when it ends.

    A cancel requested through the record (:func:`cancel_job`), or a newer job of the same page
    in the session, stops the job at its next progress report; its outputs are then left as
    they are (``PreventUpdate``)."""
    def deco(fn: Callable):
        @functools.wraps(fn)
        def wrapper(set_progress, *args, **kwargs):
            sid = session_id()
            if sid is None:
                return fn(set_progress, *args, **kwargs)
            job = uuid.uuid4().hex
            now = time.time()
            try:
                store().write(sid, page, {"job": job, "page": page, "state": "running", "started": now,
                                          "updated": now, "progress": None, "outputs": None,
                                          "cancel": False})
            except Exception:  # noqa: BLE001 - no record: the job still runs
                log.exception("could not record the %s job", page)
                return fn(set_progress, *args, **kwargs)
            done = threading.Event()

            def beat():
                while not done.wait(HEARTBEAT_S):
                    _update(sid, page, job)
            threading.Thread(target=beat, name=f"{page}-job-heartbeat", daemon=True).start()

            def progress(values):
                set_progress(values)
                rec = _update(sid, page, job, progress=_plain(list(values)))
                if rec and (rec.get("job") != job or rec.get("cancel")):
                    raise JobCancelled(page)
            try:
                out = fn(progress, *args, **kwargs)
            except JobCancelled:
                done.set()
                _update(sid, page, job, state="cancelled")
                raise PreventUpdate from None
            except BaseException:
                done.set()
                _update(sid, page, job, state="failed")
                raise
            done.set()
            _update(sid, page, job, state="done", outputs=_plain(out), finished=time.time())
            return out
        return wrapper
    return deco


# ---------------------------------------------------------------------- the page side

def _key(o: Output) -> tuple[str, str]:
    return (str(o.component_id), o.component_property)


def restore_callback(page: str, *, outputs: dict[str, Output], progress: list[Output],
                     run: str, cancel: str, status: str, lost: Callable[[dict], dict] | None = None):
    """Register the callbacks that re-attach ``page`` to its session's job.

    ``outputs``: the job callback's outputs by name, ``progress``: its progress outputs (in
    order), ``run`` / ``cancel``: the ids of its Run and Cancel buttons, ``status``: the id of
    the status line.  The page layout must hold :func:`components` (``<page>-job-poll``).
    ``lost(rec)``: outputs by name for a job that died (default: the status says so).

    On each showing of the page and each poll: a running job's last progress values are shown,
    Run disabled, Cancel enabled and the poll on; a finished job's outputs are shown (so the
    last result of the session comes back with the page); a lost job says so.  Cancel of a
    re-attached job asks it to stop."""
    slots: list[Output] = []
    index: dict[tuple[str, str], int] = {}
    for o in [*outputs.values(), *progress, Output(run, "disabled"), Output(cancel, "disabled"),
              Output(status, "children")]:
        k = _key(o)
        if k not in index:
            index[k] = len(slots)
            slots.append(Output(o.component_id, o.component_property, allow_duplicate=True))
    poll_id = f"{page}-job-poll"

    @callback(*slots, Output(poll_id, "disabled"), Input(poll_id, "n_intervals"),
              prevent_initial_call="initial_duplicate")
    def _reattach(_n):
        rec = read(session_id(), page)
        values = [no_update] * len(slots)

        def put(o: Output, v):
            values[index[_key(o)]] = v
        if not rec:
            return (*values, True)
        state = rec.get("state")
        if state == "running" and not is_stale(rec):
            for o, v in zip(progress, rec.get("progress") or []):
                put(o, v)
            put(Output(run, "disabled"), True)
            put(Output(cancel, "disabled"), False)
            return (*values, False)
        if state == "done" and isinstance(rec.get("outputs"), dict):
            for name, o in outputs.items():
                if name in rec["outputs"]:
                    v = rec["outputs"][name]
                    if _key(o) == (status, "children") and isinstance(v, str):
                        v = f"{v}{SHOWN_AGAIN}"
                    put(o, v)
        elif state == "running" or state == "failed":          # the job's process died
            for name, v in (lost(rec) if lost else {}).items():
                put(outputs[name], v)
            if not lost:
                started = time.strftime("%H:%M:%S", time.localtime(rec.get("started", 0)))
                put(Output(status, "children"),
                    f"The run started at {started} stopped without a result (its process ended). "
                    "Run it again.")
        elif state == "cancelled":
            put(Output(status, "children"), "Cancelled.")
        put(Output(run, "disabled"), False)
        put(Output(cancel, "disabled"), True)
        return (*values, True)

    # the poll's id, an input that never changes, makes this callback's id differ from the
    # page's own Cancel callback: Dash names a duplicate output after the callback's inputs, and
    # the same inputs would give both one id (the later would replace the earlier)
    @callback(Output(status, "children", allow_duplicate=True), Input(cancel, "n_clicks"),
              Input(poll_id, "id"), prevent_initial_call=True)
    def _cancelled(n_clicks, _poll):
        """The job's own process is ended by Dash when this tab started it; a job this tab
        re-attached to is asked to stop through its record.  Either way the record says so."""
        if not n_clicks:
            raise PreventUpdate
        if not cancel_job(session_id(), page):
            raise PreventUpdate
        return "Cancelled."
    return _reattach


def components(page: str):
    """The layout pieces :func:`restore_callback` needs: the poll of a running job."""
    from dash import dcc

    return [dcc.Interval(id=f"{page}-job-poll", interval=POLL_MS, disabled=True)]
