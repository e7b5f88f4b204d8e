"""Real services for the scale-out tests (issue 18): a redis-server on a free loopback port
and Celery worker processes of ``app.worker``, each started by Popen and stopped by its PID.

* :func:`redis_url` (session): Debian's ``redis-server`` (``make sysdeps`` installs it as
  root, like Chromium and CalculiX) on ``127.0.0.1:<free port>``, no persistence; the
  tests that use it skip, with the reason, when it is missing.
* :func:`celery_cluster` (session): a :class:`Cluster` of two workers ``w1``, ``w2``
  (``celery -A app.worker worker --concurrency 1``), each in its own process group (its
  main process and its one pool process), with ``STEERWING_REDIS_URL`` and a temporary
  ``STEERWING_CACHE_DIR`` in their environment and a visibility timeout of
  :data:`TEST_VISIBILITY_S` seconds (instead of 300 s) so that a killed worker's case is
  redelivered within the test.  Stopped with SIGTERM, then SIGKILL, by PID.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

#: the workers' visibility timeout in the tests (s): longer than a Table 6-3 case on this
#: busy 2-core machine (2-15 s), short enough for the kill test to see the redelivery
TEST_VISIBILITY_S = 25
REPO = Path(__file__).resolve().parent.parent


def free_port() -> int:
    """A TCP port free on 127.0.0.1 (the OS's choice)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def redis_server_path() -> str | None:
    return shutil.which("redis-server") or next(
        (p for p in ("/usr/bin/redis-server", "/usr/local/bin/redis-server") if os.path.isfile(p)), None)


def stop_pid(proc: subprocess.Popen, group: bool = False, grace_s: float = 10.0) -> None:
    """SIGTERM the process (its group, with ``group``), then SIGKILL after ``grace_s``."""
    if proc.poll() is not None:
        return
    send = (lambda sig: os.killpg(proc.pid, sig)) if group else (lambda sig: os.kill(proc.pid, sig))
    with contextlib.suppress(ProcessLookupError):
        send(signal.SIGTERM)
    try:
        proc.wait(grace_s)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            send(signal.SIGKILL)
        proc.wait(10)
    if group:  # the pool process may outlive its parent for a moment
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)


@pytest.fixture(scope="session")
def redis_url(tmp_path_factory):
    """``redis://127.0.0.1:<port>/0`` of a redis-server started for the session."""
    exe = redis_server_path()
    if exe is None:
        pytest.skip("the scale-out tests need redis-server (Debian: apt-get install redis-server; "
                    "`make sysdeps` installs it as root)")
    import redis
    port = free_port()
    folder = tmp_path_factory.mktemp("redis")
    log = open(folder / "redis.log", "wb")
    proc = subprocess.Popen([exe, "--port", str(port), "--bind", "127.0.0.1", "--save", "", "--appendonly", "no",
                             "--daemonize", "no", "--dir", str(folder)], stdout=log, stderr=subprocess.STDOUT)
    url = f"redis://127.0.0.1:{port}/0"
    client = redis.Redis.from_url(url)
    try:
        deadline = time.monotonic() + 20
        while True:
            try:
                if client.ping():
                    break
            except redis.ConnectionError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"redis-server did not start: {(folder / 'redis.log').read_text()[-2000:]}")
            time.sleep(0.05)
        yield url
    finally:
        client.close()
        stop_pid(proc)
        log.close()


class Cluster:
    """Celery workers of ``app.worker`` on one Redis, by name (``w1``, ``w2``)."""

    def __init__(self, url: str, folder: Path):
        self.url, self.folder = url, folder
        self.procs: dict[str, subprocess.Popen] = {}
        self.env = dict(os.environ, STEERWING_REDIS_URL=url, STEERWING_CACHE_DIR=str(folder / "cache"),
                        STEERWING_VISIBILITY_TIMEOUT=str(TEST_VISIBILITY_S), STEERWING_BLAS_THREADS="1",
                        PYTHONPATH=str(REPO))

    def start(self, name: str) -> subprocess.Popen:
        """Start worker ``name`` (``--concurrency 1``, its own process group)."""
        log = open(self.folder / f"{name}.log", "ab")
        cmd = [sys.executable, "-m", "celery", "-A", "app.worker", "worker", "--concurrency", "1",
               "-n", f"{name}@%h", "--loglevel", "INFO", "--without-gossip", "--without-mingle"]
        self.procs[name] = subprocess.Popen(cmd, cwd=REPO, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                            start_new_session=True)
        log.close()
        return self.procs[name]

    def names(self) -> list[str]:
        """The hostnames (``w1@host``) of the workers that answer on the cases queue."""
        from engine import cluster
        try:
            return cluster.check_workers(cluster._client(self.url, TEST_VISIBILITY_S), timeout=1.0)
        except cluster.ClusterError:
            return []

    def wait_ready(self, expected: set[str], timeout_s: float = 120.0) -> None:
        """Wait until the workers named ``expected`` answer."""
        deadline = time.monotonic() + timeout_s
        while True:
            up = {n.split("@")[0] for n in self.names()}
            if expected <= up:
                return
            dead = [n for n, p in self.procs.items() if p.poll() is not None and n in expected]
            if dead or time.monotonic() > deadline:
                logs = {n: (self.folder / f"{n}.log").read_text(errors="replace")[-3000:] for n in expected}
                raise RuntimeError(f"workers {sorted(expected - up)} did not start (dead: {dead}): {logs}")
            time.sleep(0.5)

    def kill(self, name: str) -> None:
        """SIGKILL worker ``name``'s process group (its main and pool process: a machine lost)."""
        proc = self.procs[name]
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(10)

    def stop(self, name: str) -> None:
        stop_pid(self.procs.pop(name), group=True)

    def log(self, name: str) -> str:
        return (self.folder / f"{name}.log").read_text(errors="replace")


@pytest.fixture(scope="session")
def celery_cluster(redis_url, tmp_path_factory):
    """Two Celery workers (w1, w2) of ``app.worker`` on the session's Redis."""
    cl = Cluster(redis_url, tmp_path_factory.mktemp("celery"))
    try:
        for name in ("w1", "w2"):
            cl.start(name)
        cl.wait_ready({"w1", "w2"})
        yield cl
    finally:
        for name in list(cl.procs):
            cl.stop(name)


@pytest.fixture()
def two_workers(celery_cluster):
    """The session's cluster with both workers running (a test before may have killed one)."""
    for name in ("w1", "w2"):
        if name not in celery_cluster.procs or celery_cluster.procs[name].poll() is not None:
            celery_cluster.start(name)
    celery_cluster.wait_ready({"w1", "w2"})
    return celery_cluster
