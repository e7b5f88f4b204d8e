"""Trade matrices on Celery workers: one task per case, through Redis (issue 18).

    python -m engine trade henson-table-6-3 --broker redis://127.0.0.1:6379/0

:func:`run_matrix` sends every distinct case of a matrix as one Celery task (a
``group``) to the queue :data:`CASES_QUEUE` and collects the rows in the matrix's order,
exactly as :func:`engine.sizing.trade.run_matrix` does in local processes: the same rows
(cases that pose the same problem are sized once), the same ``progress(done, total,
row)`` after each row, the same :class:`~engine.sizing.trade.TradeTable`.  Nothing here
schedules: Celery and Redis do (the workers take one case at a time, whoever is free).

Workers: any ``celery worker`` whose app has the case task registered (:func:`register`)
and consumes :data:`CASES_QUEUE`; ``celery -A app.worker worker`` (the dashboard's pool,
which also runs the pages' background jobs) or, on a machine without the web stack,
``celery -A engine.cluster worker`` (broker from ``STEERWING_REDIS_URL``).

Reliability (:func:`configure`):

* payloads and results are JSON only (``task_serializer``, ``result_serializer``,
  ``accept_content``): a worker never unpickles what arrives over the network; a task
  carries the matrix (its design as design JSON, not a preset name) and one case, and
  returns the row as JSON;
* late acknowledgement (``task_acks_late``) with ``task_reject_on_worker_lost`` and a
  prefetch of one: a case is acknowledged only after its row is stored, so a case whose
  worker dies mid-run (its process killed, its machine gone) goes back to the queue.  A
  lost pool process is requeued at once; a lost worker's unacknowledged case is
  redelivered by Redis after the *visibility timeout* (:func:`visibility_timeout_s`,
  default :data:`DEFAULT_VISIBILITY_TIMEOUT_S` = 300 s, not Redis transport's default of
  one hour);
* every case comes back exactly once: the rows are collected by case index, each task
  id has one result, and a redelivered case (computed twice) fills its row once;
* a worker whose engine differs from the client's (:func:`engine_fingerprint`: version
  plus a digest of the engine's code and presets) answers the case with an error row
  rather than a result of another engine;
* a cancelled run (``KeyboardInterrupt``, ``SIGTERM``: the Trades page's Cancel revokes
  its job with SIGTERM) revokes the cases it sent, so the workers drop them.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import multiprocessing
import os
import signal
import threading
import time
from pathlib import Path
from typing import Any, Callable

from celery import Celery, group, signals
from kombu import Queue
from kombu.utils.url import maybe_sanitize_url

from .design.fields import SpecError
from .design.matrix import check_matrix
from .design.presets import load_design
from .sizing import trade as T
from .version import __version__

#: the Celery name of the per-case task (the same on every app that registers it)
CASE_TASK = "steerwing.trade_case"
#: queue of the trade cases
CASES_QUEUE = "steerwing-cases"
#: queue of the dashboard's background jobs (Optimise, Trades, Verify); the default queue
JOBS_QUEUE = "steerwing-jobs"
#: environment variable of the visibility timeout (s)
VISIBILITY_ENV = "STEERWING_VISIBILITY_TIMEOUT"
#: Default visibility timeout (s): how long an unacknowledged case waits before Redis hands
#: it to another worker.  It must exceed the longest case, or a case still running is
#: handed out a second time (harmless for the table, which keeps one row per case, but it
#: costs a worker): the longest shipped case is the 8-spar panel-buckling sizing (43-48 s
#: on this 2-core machine when quiet, about twice that when busy), a Table 6-3 case takes
#: 2-10 s.  300 s is three times the busy 8-spar case and still brings a dead worker's
#: case back "within a few minutes"; set STEERWING_VISIBILITY_TIMEOUT for longer cases.
DEFAULT_VISIBILITY_TIMEOUT_S = 300
#: results of the cases are kept this long in Redis (s), then expire
RESULT_EXPIRES_S = 24 * 3600
#: seconds to wait for the workers' answer to "who consumes the cases queue?"
WORKER_CHECK_S = 2.0
#: when no case has started this many seconds after the fan-out, :func:`run_matrix` asks
#: which workers consume the cases (and fails with the reason when none does)
WORKER_CHECK_AFTER_S = 3.0

_SCHEMES = ("redis://", "rediss://", "unix://")


class ClusterError(RuntimeError):
    """The broker cannot be reached, no worker consumes the cases, or a case's task failed."""


class Cancelled(Exception):
    """A run of the matrix was cancelled (SIGTERM) while its cases ran."""


def check_broker_url(url: Any) -> str:
    """``url`` stripped, when it is a Redis URL (``redis://[:password@]host:port/db``,
    ``rediss://`` with TLS, ``unix://`` socket); a :class:`SpecError` otherwise.
    Only Redis: the redelivery of a dead worker's case relies on Redis's visibility
    timeout."""
    if not isinstance(url, str) or not url.strip().lower().startswith(_SCHEMES):
        raise SpecError("broker", maybe_sanitize_url(url) if isinstance(url, str) else url,
                        "a Redis URL: redis://host:6379/0, rediss://host:6380/0 (TLS) or unix:///path/redis.sock")
    return url.strip()


def visibility_timeout_s(value: Any = None) -> int:
    """The visibility timeout in seconds: ``value``, else ``$STEERWING_VISIBILITY_TIMEOUT``,
    else :data:`DEFAULT_VISIBILITY_TIMEOUT_S`; a whole number 5..86400 (a
    :class:`SpecError` otherwise)."""
    raw = value if value is not None else os.environ.get(VISIBILITY_ENV, "").strip() or DEFAULT_VISIBILITY_TIMEOUT_S
    try:
        n = int(raw)
    except (TypeError, ValueError):
        n = None
    if n is None or isinstance(raw, bool) or not 5 <= n <= 86400 or (isinstance(raw, float) and raw != n):
        raise SpecError(VISIBILITY_ENV, raw, "a whole number of seconds 5..86400 (the longest case, with margin)")
    return n


def configure(app: Celery, broker: str, visibility_timeout: Any = None) -> Celery:
    """Set the broker (and the result backend: the same Redis) and the reliability
    options of the module docstring on ``app``; returns ``app``.  The dashboard's Celery
    app (``app.celery_app``) uses the same function, so both sides agree."""
    url = check_broker_url(broker)
    vt = visibility_timeout_s(visibility_timeout)
    app.conf.update(
        broker_url=url,
        result_backend=url,
        task_serializer="json",
        result_serializer="json",
        accept_content=["json"],
        result_accept_content=["json"],
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        worker_prefetch_multiplier=1,
        # a worker that loses the broker cancels its late-acked tasks (they are redelivered)
        worker_cancel_long_running_tasks_on_connection_loss=True,
        broker_transport_options={"visibility_timeout": vt},
        result_backend_transport_options={"visibility_timeout": vt},
        broker_connection_retry_on_startup=True,
        task_track_started=True,
        result_expires=RESULT_EXPIRES_S,
        task_queues=(Queue(JOBS_QUEUE), Queue(CASES_QUEUE)),
        task_default_queue=JOBS_QUEUE,
        task_routes={CASE_TASK: {"queue": CASES_QUEUE}},
        worker_hijack_root_logger=False,
        # every worker also consumes its own queue (celery.utils.worker_direct(hostname)):
        # a task can be sent to one named worker (the tests; a machine's own warm-up)
        worker_direct=True,
    )
    return app


@functools.lru_cache(maxsize=1)
def engine_fingerprint() -> str:
    """``<version>+<digest>``: the engine's version and a sha256 (16 hex digits) of its
    Python files and JSON presets; two machines with the same fingerprint compute the same
    rows."""
    digest = hashlib.sha256()
    root = Path(__file__).resolve().parent
    for path in sorted(p for p in root.rglob("*") if p.is_file() and p.suffix in {".py", ".json"}
                       and "__pycache__" not in p.parts):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return f"{__version__}+{digest.hexdigest()[:16]}"


def plain(v):
    """``v`` in JSON types: numpy arrays as lists, numpy scalars as numbers, tuples as
    lists (non-finite floats stay as they are, as in the local table)."""
    if isinstance(v, bool) or v is None or isinstance(v, (str, int, float)):
        return v
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    tolist = getattr(v, "tolist", None)  # numpy arrays and scalars
    if callable(tolist):
        return plain(tolist())
    return str(v)


def run_case_task(task, matrix: dict, case: dict, index: int, fingerprint: str | None = None) -> dict:
    """The per-case task: ``{"index", "row", "worker", "pid", "seconds"}`` with the row of
    :func:`engine.sizing.trade.run_case` in JSON types and the task's own wall time (s).  A worker whose
    :func:`engine_fingerprint` differs from the client's ``fingerprint`` returns an error
    row instead of computing."""
    t0 = time.perf_counter()
    mine = engine_fingerprint()
    if fingerprint and fingerprint != mine:
        row = {"case": case.get("case"), "laminate": case.get("family"), "n_layers": case.get("n_layers"),
               "converged": False, "feasible": False, "time_s": 0.0,
               "message": f"error: the worker's engine {mine} differs from the client's {fingerprint}: "
                          "install the same steerwing on every machine"}
    else:
        row = T.run_case(matrix, case)
    hostname = getattr(getattr(task, "request", None), "hostname", None)
    return {"index": index, "row": plain(row), "worker": hostname, "pid": os.getpid(),
            "seconds": time.perf_counter() - t0}


def _allow_children(**_):
    """In a Celery pool process: let it start processes of its own.  Celery's prefork pool
    marks its processes daemonic, and a daemonic process may not have children, but the
    sizing runs its starts in a ``ProcessPoolExecutor`` (``SizingOptions.start_processes``:
    the Optimise page's jobs failed with "daemonic processes are not allowed to have
    children").  Those children read their work from pipes of the pool process and exit
    when it does (also when a Cancel terminates it)."""
    multiprocessing.current_process()._config["daemon"] = False


def register(app: Celery):
    """Register the per-case task (:data:`CASE_TASK`) on ``app`` (once) and let the
    worker's pool processes start processes of their own (:func:`_allow_children`);
    returns the task."""
    signals.worker_process_init.connect(_allow_children, weak=False, dispatch_uid="steerwing-allow-children")
    if CASE_TASK in app.tasks:
        return app.tasks[CASE_TASK]
    return app.task(name=CASE_TASK, bind=True, acks_late=True, reject_on_worker_lost=True)(run_case_task)


def make_app(broker: str, visibility_timeout: Any = None) -> Celery:
    """A Celery app of the engine on ``broker`` (:func:`configure`), the case task
    registered: the client side of :func:`run_matrix`, and the worker app of
    ``celery -A engine.cluster worker``."""
    app = Celery("steerwing-engine", set_as_current=False)
    configure(app, broker, visibility_timeout)
    register(app)
    return app


@functools.lru_cache(maxsize=8)
def _client(broker: str, visibility_timeout: int) -> Celery:
    return make_app(broker, visibility_timeout)


def __getattr__(name: str):
    """``engine.cluster.app``: the worker app on ``$STEERWING_REDIS_URL`` (what
    ``celery -A engine.cluster worker`` finds)."""
    if name == "app":
        url = os.environ.get("STEERWING_REDIS_URL", "").strip()
        if not url:
            raise SpecError("STEERWING_REDIS_URL", None, "the Redis URL of the broker (redis://host:6379/0)")
        return _client(check_broker_url(url), visibility_timeout_s())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def payload(matrix: dict) -> dict:
    """The matrix as the tasks carry it: checked, without its cases (each task carries its
    own), its design as design JSON (a preset name replaced by the preset's file)."""
    m = {k: v for k, v in check_matrix(matrix).items() if k != "cases"}
    d = m.get("design", "business-jet")
    if isinstance(d, str):
        m["design"] = load_design(d)
    return m


def check_workers(app: Celery, timeout: float = WORKER_CHECK_S) -> list[str]:
    """The names of the workers consuming :data:`CASES_QUEUE`; a :class:`ClusterError`
    naming the (password-masked) broker when it cannot be reached or none answers."""
    where = maybe_sanitize_url(app.conf.broker_url)
    try:
        # a connection of its own, closed at once: a broadcast's connection left in the
        # app's pool makes processes forked later (ProcessPoolExecutor) hang at their exit
        with app.connection_for_write() as conn:
            queues = app.control.inspect(timeout=timeout, connection=conn).active_queues() or {}
    except Exception as exc:  # noqa: BLE001 - kombu/redis connection errors
        raise ClusterError(f"cannot reach the broker at {where}: {type(exc).__name__}: {exc}") from None
    names = sorted(w for w, qs in queues.items() if any(q.get("name") == CASES_QUEUE for q in qs or []))
    if not names:
        raise ClusterError(f"no Celery worker consumes the queue {CASES_QUEUE!r} at {where} (answered: "
                           f"{', '.join(sorted(queues)) or 'none'}); start one with "
                           f"STEERWING_REDIS_URL=... celery -A app.worker worker (or -A engine.cluster)")
    return names


@contextlib.contextmanager
def _sigterm_cancels():
    """SIGTERM raises :class:`Cancelled` inside the block (main thread only: a Celery
    pool process, the command line); elsewhere nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise Cancelled("the trade matrix was cancelled (SIGTERM)")
    try:
        old = signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main interpreter
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def run_matrix(matrix: dict, broker: str, progress: Callable | None = None, *,
               visibility_timeout: Any = None, timeout_s: float | None = None,
               poll_s: float = 0.1, info: dict | None = None) -> T.TradeTable:
    """Every case's row, in order, as :func:`engine.sizing.trade.run_matrix` gives it, but
    computed by the Celery workers on ``broker`` (one task per distinct case, in a
    ``group``).  ``progress(done, total, row)`` after each row, in the order the rows
    arrive.  ``timeout_s``: give up (revoking the cases still out) after that many
    seconds; None waits as long as cases are out.  ``info`` (a dict, optional) receives
    ``workers`` (the case workers that answered), ``by_worker`` (case label -> worker),
    ``task_seconds`` (case label -> the task's wall time on its worker, s), ``task_ids``
    and ``seconds`` (wall time of the fan-out and collection, s).

    Raises :class:`ClusterError` when no worker consumes the cases (asked when none has
    started :data:`WORKER_CHECK_AFTER_S` after the fan-out) or a task failed
    (rather than returned a row), :class:`Cancelled` on SIGTERM, ``SpecError`` for a
    malformed matrix or broker URL."""
    matrix = check_matrix(matrix)
    app = _client(check_broker_url(broker), visibility_timeout_s(visibility_timeout))
    meta = T.metadata(matrix)
    cases = matrix["cases"]
    keys = [T._problem_key(matrix, c) for c in cases]
    first: dict[str, int] = {}
    for i, k in enumerate(keys):
        if k is not None:
            first.setdefault(k, i)
    unique = [i for i in range(len(cases)) if keys[i] is None or first[keys[i]] == i]
    body = payload(matrix)
    fp = engine_fingerprint()
    t0 = time.perf_counter()
    rows: list[dict | None] = [None] * len(cases)
    by_worker: dict[str, str | None] = {}
    task_s: dict[str, float] = {}
    done = 0

    def finish(i: int, row: dict):
        nonlocal done
        rows[i] = row
        done += 1
        if progress:
            progress(done, len(cases), row)
        for j in range(len(cases)):
            if j != i and keys[j] is not None and keys[j] == keys[i] and rows[j] is None:
                rows[j] = T.same_problem_row(matrix, cases[j], row)
                by_worker[str(cases[j].get("case"))] = by_worker.get(str(row.get("case")))
                done += 1
                if progress:
                    progress(done, len(cases), rows[j])

    sigs = [app.signature(CASE_TASK, args=(body, dict(cases[i]), i, fp), queue=CASES_QUEUE) for i in unique]
    try:
        result = group(sigs).apply_async()
    except Exception as exc:  # noqa: BLE001 - kombu/redis connection errors
        raise ClusterError(f"cannot send the cases to {maybe_sanitize_url(app.conf.broker_url)}: "
                           f"{type(exc).__name__}: {exc}") from None
    pending = {r.id: (i, r) for i, r in zip(unique, result.results)}
    workers: list[str] = []
    checked = False
    finished = False
    try:
        with _sigterm_cancels():
            wait = poll_s / 4
            while pending:
                if timeout_s is not None and time.perf_counter() - t0 > timeout_s:
                    raise ClusterError(f"{len(pending)} of {len(unique)} cases still out after {timeout_s:g} s")
                got = False
                started = False
                for tid, (i, r) in list(pending.items()):
                    state = r.state
                    started = started or state not in ("PENDING", "RECEIVED")
                    if state == "SUCCESS":
                        out = r.result
                        del pending[tid]
                        if not isinstance(out, dict) or not isinstance(out.get("row"), dict) or out.get("index") != i:
                            raise ClusterError(f"case {cases[i].get('case')}: the worker's answer is not a row")
                        if rows[i] is None:  # exactly once, even if the case ran twice
                            by_worker[str(cases[i].get("case"))] = out.get("worker")
                            if isinstance(out.get("seconds"), (int, float)):
                                task_s[str(cases[i].get("case"))] = float(out["seconds"])
                            finish(i, out["row"])
                        got = True
                    elif state in ("FAILURE", "REVOKED"):
                        raise ClusterError(f"case {cases[i].get('case')}: the task {state.lower()}: {r.result!r}")
                if not (got or started or checked) and time.perf_counter() - t0 > WORKER_CHECK_AFTER_S \
                        and len(pending) == len(unique):
                    workers, checked = check_workers(app), True  # nothing started yet: is anyone there?
                if not got:
                    time.sleep(wait)
                    wait = min(poll_s, wait * 2)
                else:
                    wait = poll_s / 4
            finished = True
    finally:
        if not finished:
            with contextlib.suppress(Exception):
                app.control.revoke([tid for tid in pending], terminate=True)
        for r in result.results:  # the rows are collected: free their keys in Redis
            with contextlib.suppress(Exception):
                r.forget()
    if info is not None:
        ran = sorted({w for w in by_worker.values() if w})
        info.update(workers=ran or workers, by_worker=by_worker, task_seconds=task_s, task_ids=[r.id for r in result.results],
                    seconds=time.perf_counter() - t0)
    return T.TradeTable(rows, meta)


