"""A real PostgreSQL server for the library tests, started and stopped by a session fixture.

``pg_url`` (session scope): ``initdb`` in a temporary folder (``-U steerwing
--auth=trust``), ``pg_ctl start`` listening on 127.0.0.1 only at a free port with its
socket in that folder, a database ``steerwing_test`` created; it yields
``postgresql+psycopg://steerwing@127.0.0.1:<port>/steerwing_test`` and stops the server
with ``pg_ctl stop -m fast`` (killing the postmaster by its PID if that fails), then
removes the folder.  PostgreSQL refuses to run as root: as root the server runs as the
unprivileged user ``nobody`` (through ``runuser``), the folder chowned to it.  Without
the binaries (PATH or ``/usr/lib/postgresql/*/bin``) the tests using it are skipped with
the reason.

Use it from a test module with ``from .pg_fixture import pg_url  # noqa: F401``.
"""
from __future__ import annotations

import glob
import os
import pwd
import shutil
import signal
import socket
import subprocess
import tempfile
import time

import pytest

SERVICE_USER = "nobody"
DATABASE = "steerwing_test"


def pg_bin(name: str) -> str | None:
    """The path of a PostgreSQL program: PATH first, then Debian's versioned folders."""
    found = shutil.which(name)
    if found:
        return found
    for folder in sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True):
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            return path
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _as_service(cmd: list[str]) -> list[str]:
    """``cmd`` run as the unprivileged user when this process is root."""
    if os.geteuid() != 0:
        return cmd
    runuser = shutil.which("runuser") or "/usr/sbin/runuser"
    return [runuser, "-u", SERVICE_USER, "--", *cmd]


def _run(cmd: list[str], timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(_as_service(cmd), capture_output=True, text=True, timeout=timeout, check=False)


@pytest.fixture(scope="session")
def pg_url():
    """The URL of a fresh database on a PostgreSQL server this fixture runs (see the module
    docstring); skipped when PostgreSQL is not installed."""
    initdb, pg_ctl = pg_bin("initdb"), pg_bin("pg_ctl")
    if not initdb or not pg_ctl:
        pytest.skip("PostgreSQL tests need initdb and pg_ctl (Debian: apt-get install postgresql)")
    if os.geteuid() == 0:
        try:
            service = pwd.getpwnam(SERVICE_USER)
        except KeyError:
            pytest.skip(f"running as root, PostgreSQL needs the unprivileged user {SERVICE_USER!r}")
    root = tempfile.mkdtemp(prefix="steerwing-pg-")
    data = os.path.join(root, "data")
    log = os.path.join(root, "server.log")
    if os.geteuid() == 0:
        os.chown(root, service.pw_uid, service.pw_gid)
    os.chmod(root, 0o700)
    port = _free_port()
    started = False
    try:
        r = _run([initdb, "-D", data, "-U", "steerwing", "--auth=trust", "-E", "UTF8", "--no-instructions"])
        if r.returncode != 0:
            pytest.fail(f"initdb failed: {r.stderr or r.stdout}")
        r = _run([pg_ctl, "-D", data, "-l", log, "-w", "-t", "60",
                  "-o", f"-k {root} -c listen_addresses=127.0.0.1 -p {port} -c fsync=off", "start"], timeout=90)
        started = r.returncode == 0
        if not started:
            tail = open(log).read()[-2000:] if os.path.exists(log) else ""
            pytest.fail(f"pg_ctl start failed: {r.stderr or r.stdout}\n{tail}")
        import psycopg

        with psycopg.connect(host="127.0.0.1", port=port, user="steerwing", dbname="postgres",
                             autocommit=True, connect_timeout=10) as conn:
            conn.execute(f"CREATE DATABASE {DATABASE}")
        yield f"postgresql+psycopg://steerwing@127.0.0.1:{port}/{DATABASE}"
    finally:
        if started:
            _stop(pg_ctl, data)
        shutil.rmtree(root, ignore_errors=True)


def _stop(pg_ctl: str, data: str) -> None:
    """``pg_ctl stop -m fast``; the postmaster killed by its PID if that fails."""
    try:
        r = _run([pg_ctl, "-D", data, "-m", "fast", "-w", "-t", "30", "stop"], timeout=45)
        if r.returncode == 0:
            return
    except subprocess.TimeoutExpired:
        pass
    try:
        with open(os.path.join(data, "postmaster.pid")) as f:
            pid = int(f.readline())
    except (OSError, ValueError):
        return
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.kill(pid, sig)
        except ProcessLookupError:
            return
        time.sleep(2)


_counter = iter(range(1, 10**6))


@pytest.fixture
def fresh_pg_url(pg_url):
    """A new, empty database on the session's PostgreSQL server (one per test)."""
    import psycopg
    from sqlalchemy.engine import make_url

    u = make_url(pg_url)
    name = f"steerwing_t{os.getpid()}_{next(_counter)}"
    with psycopg.connect(host=u.host, port=u.port, user=u.username, dbname="postgres", autocommit=True) as conn:
        conn.execute(f"CREATE DATABASE {name}")
    yield u.set(database=name).render_as_string(hide_password=False)
