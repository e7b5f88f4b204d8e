"""The load test (issue 13: "20 users, 60 s, 0 errors" must keep holding): the Procfile's
gunicorn with two workers, 20 simulated users for 20 s (the suite's share of the minute)
each looping over a page load and the requests its callbacks make — every foreground
callback's request as the browser sends it with the page's settled values (recorded
in-process by the callback-fuzz test's machinery). Every response must be 200 / 204 and
the 95th percentile under 5 s on this 2-core machine."""
from __future__ import annotations

import json
import os
import random
import shlex
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from tests.app.test_callback_fuzz import site  # noqa: F401 - the fixture

pytestmark = pytest.mark.slow

USERS, SECONDS, P95_S = 20, 20.0, 5.0
PAGES = ["/", "/design", "/optimise", "/panel", "/trades", "/verify", "/_dash-layout", "/_dash-dependencies"]


def _gunicorn(tmp_path):
    root = Path(__file__).resolve().parents[2]
    line = (root / "Procfile").read_text().split("web:", 1)[1].splitlines()[0].strip()
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    args = shlex.split(line.replace("${WEB_CONCURRENCY:-3}", "2").replace("0.0.0.0:${PORT:-8050}",
                                                                         f"127.0.0.1:{port}"))
    args[0] = str(Path(sys.executable).with_name("gunicorn"))
    env = dict(os.environ, STEERWING_CACHE_DIR=str(tmp_path / "cache"))
    proc = subprocess.Popen(args, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    for _ in range(160):
        try:
            if urllib.request.urlopen(url + "/", timeout=5).status == 200:
                return proc, url
        except (urllib.error.URLError, ConnectionError, TimeoutError):   # still importing the app
            time.sleep(0.25)
    proc.kill()
    pytest.fail("gunicorn did not start")


def test_twenty_users_get_no_errors(site, tmp_path):  # noqa: F811 - the imported fixture
    bodies = [json.dumps(site.body(dep, site.baseline(dep))).encode() for dep in site.server_deps(background=False)]
    assert len(bodies) > 10
    proc, url = _gunicorn(tmp_path)
    results: list[tuple[str, int, float]] = []
    lock = threading.Lock()
    stop = time.monotonic() + SECONDS

    def user(seed):
        rng = random.Random(seed)
        while time.monotonic() < stop:
            if rng.random() < 0.3:
                req = urllib.request.Request(url + rng.choice(PAGES))
            else:
                req = urllib.request.Request(url + "/_dash-update-component", data=rng.choice(bodies),
                                             headers={"Content-Type": "application/json"})
            t = time.monotonic()
            try:
                with urllib.request.urlopen(req, timeout=60) as r:
                    r.read()
                    code = r.status
            except urllib.error.HTTPError as e:
                code = e.code
            except (urllib.error.URLError, ConnectionError, TimeoutError) as e:
                code = f"{type(e).__name__}"
            with lock:
                results.append((req.full_url, code, time.monotonic() - t))

    try:
        threads = [threading.Thread(target=user, args=(i,)) for i in range(USERS)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
    errors = [r for r in results if r[1] not in (200, 204)]
    times = sorted(r[2] for r in results)
    p95 = times[int(0.95 * (len(times) - 1))]
    print(f"load: {len(results)} requests, {len(errors)} errors, p95 {p95:.2f} s, max {times[-1]:.2f} s")
    assert not errors, errors[:5]
    assert len(results) > 4 * USERS and p95 < P95_S, (len(results), p95)
