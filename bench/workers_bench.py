"""Scale-out benchmark (issue 18): the 18-case Table 6-3 matrix on one and on two Celery
workers, and the per-task overhead of the fan-out.  Not a timed test: ``make bench-workers``
(``python -m bench --workers``).

It starts what it measures and stops it by PID: a redis-server on a free loopback port
(unless ``--broker URL`` names one) and ``celery -A engine.cluster worker --concurrency 1``
processes, one per worker.

* **speed-up** = wall time (s) of the matrix on one worker / on two (15 distinct sizings,
  the 3 repeats answered from their twin); on a 2-core machine at most 2;
* **busy workers** = the sum of the tasks' times on the workers / the wall time: how many
  workers the fan-out kept busy on average (2 = both all the time); **case-time ratio** =
  the sum of the task times on two workers / on one: above 1 when the cores are shared
  with other work (each case then runs slower), which caps the speed-up at
  busy workers / case-time ratio;
* **per-task overhead** (ms per case) = (wall time on one worker − the sum of the tasks'
  wall times on the worker) / tasks: serialisation, Redis round trips, the worker's
  bookkeeping and the client's polling (0.1 s at most, once at the end);
* **round trip** (ms per task): a matrix of 60 cases that fail at once (an unknown
  constraint: the row says so without sizing), on one worker, so the time is all
  overhead.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen, group: bool = False) -> None:
    if proc.poll() is not None:
        return
    send = (lambda sig: os.killpg(proc.pid, sig)) if group else (lambda sig: os.kill(proc.pid, sig))
    with contextlib.suppress(ProcessLookupError):
        send(signal.SIGTERM)
    try:
        proc.wait(15)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            send(signal.SIGKILL)
        proc.wait(10)


@contextlib.contextmanager
def _redis(url: str | None, folder: Path):
    if url:
        yield url
        return
    exe = shutil.which("redis-server")
    if exe is None:
        raise SystemExit("bench --workers needs redis-server (apt-get install redis-server) or --broker URL")
    port = _free_port()
    proc = subprocess.Popen([exe, "--port", str(port), "--bind", "127.0.0.1", "--save", "", "--appendonly", "no",
                             "--daemonize", "no", "--dir", str(folder)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.STDOUT)
    try:
        import redis
        client = redis.Redis(port=port)
        for _ in range(200):
            with contextlib.suppress(redis.ConnectionError):
                if client.ping():
                    break
            time.sleep(0.05)
        yield f"redis://127.0.0.1:{port}/0"
    finally:
        _stop(proc)


@contextlib.contextmanager
def _workers(url: str, n: int, folder: Path):
    """``n`` engine workers (``celery -A engine.cluster worker --concurrency 1``), ready."""
    from engine import cluster
    env = dict(os.environ, STEERWING_REDIS_URL=url, STEERWING_BLAS_THREADS="1", PYTHONPATH=str(REPO))
    procs = []
    try:
        for i in range(n):
            log = open(folder / f"bench-w{i + 1}.log", "ab")
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "celery", "-A", "engine.cluster", "worker", "--concurrency", "1",
                 "-n", f"bench{i + 1}-{os.getpid()}@%h", "--loglevel", "WARNING", "--without-gossip",
                 "--without-mingle"], cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT,
                start_new_session=True))
            log.close()
        app = cluster._client(url, cluster.visibility_timeout_s())
        deadline = time.monotonic() + 120
        while True:
            try:
                if len(cluster.check_workers(app, timeout=1.0)) >= n:
                    break
            except cluster.ClusterError:
                pass
            if time.monotonic() > deadline:
                raise SystemExit(f"the {n} bench workers did not start (logs in {folder})")
        yield
    finally:
        for p in procs:
            _stop(p, group=True)


def _matrix_run(url: str, matrix: dict) -> dict:
    from engine import cluster
    info: dict = {}
    t0 = time.perf_counter()
    rows = cluster.run_matrix(matrix, url, info=info)
    wall = time.perf_counter() - t0
    computed = [r for r in rows if not str(r.get("message") or "").startswith("same problem")]
    return {"wall_s": wall, "cases": len(rows), "tasks": len(computed),
            "sum_case_s": sum(float(r.get("time_s") or 0.0) for r in computed),
            "sum_task_s": sum(info["task_seconds"].values()),
            "workers_used": sorted({w for w in info["by_worker"].values() if w})}


def bench_workers(broker: str | None = None) -> list[dict]:
    """The rows of the scale-out benchmark (see the module docstring)."""
    from engine.design.matrix import load_matrix
    m = load_matrix("henson-table-6-3")
    quick = {"design": "henson-tow-steered-wing", "order": 5,
             "cases": [{"case": f"x{i}", "constraints": ["no-such-constraint"]} for i in range(60)]}
    rows = []
    with tempfile.TemporaryDirectory(prefix="steerwing-bench-") as tmp, _redis(broker, Path(tmp)) as url:
        with _workers(url, 1, Path(tmp)):
            _matrix_run(url, dict(quick, cases=quick["cases"][:5]))            # warm-up
            rt = _matrix_run(url, quick)
            one = _matrix_run(url, m)
        with _workers(url, 2, Path(tmp)):
            _matrix_run(url, dict(quick, cases=quick["cases"][:5]))
            two = _matrix_run(url, m)
    overhead = (one["wall_s"] - one["sum_task_s"]) / one["tasks"]
    rows.append({"case": "Table 6-3 matrix (18 cases, 15 tasks), 1 worker", "total_s": one["wall_s"],
                 "sum_of_case_times_s": one["sum_case_s"], "workers_used": len(one["workers_used"]),
                 "busy_workers": one["sum_task_s"] / one["wall_s"]})
    rows.append({"case": "Table 6-3 matrix (18 cases, 15 tasks), 2 workers", "total_s": two["wall_s"],
                 "sum_of_case_times_s": two["sum_case_s"], "workers_used": len(two["workers_used"]),
                 "busy_workers": two["sum_task_s"] / two["wall_s"], "speedup": one["wall_s"] / two["wall_s"],
                 "case_time_ratio": two["sum_task_s"] / one["sum_task_s"]})
    rows.append({"case": "per-task overhead on 1 worker (wall - sum of the tasks' times on the worker) / tasks",
                 "overhead_ms_per_case": 1000 * overhead, "sum_task_s": one["sum_task_s"]})
    rows.append({"case": "round trip of a task that fails at once, 60 tasks on 1 worker",
                 "total_s": rt["wall_s"], "ms_per_task": 1000 * rt["wall_s"] / rt["tasks"]})
    return rows
