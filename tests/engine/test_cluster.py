"""Trade matrices and the shared cache on real Celery workers and a real Redis (issue 18).

The fixtures (:mod:`tests.redis_fixture`) start a redis-server on a free loopback port and
two ``celery -A app.worker worker --concurrency 1`` processes (w1, w2); the tests skip,
with the reason, when redis-server is missing.  The workers run with a visibility timeout
of ``TEST_VISIBILITY_S`` = 25 s instead of the default 300 s, so that the case of a worker
killed mid-matrix comes back within the test.
"""
from __future__ import annotations

import base64
import json
import math
import re
import subprocess
import sys
import time
import uuid

import pytest

from engine import cluster
from engine.design.matrix import load_matrix
from engine.design.presets import load_design
from engine.sizing import trade as T
from tests.redis_fixture import TEST_VISIBILITY_S

pytestmark = [pytest.mark.redis, pytest.mark.slow]

WEIGHTS = ("weight_total_lb", "weight_upper_lb", "weight_lower_lb", "weight_structure_lb")
SMALL = {"design": "henson-tow-steered-wing", "order": 5, "nt": [2, 2],
         "cases": [{"case": "A", "family": "UD", "n_layers": 1, "ply_percent": [60, 30, 10], "constraints": ["strain"]},
                   {"case": "B", "family": "VAT", "n_layers": 4, "constraints": ["strain", "flutter"]},
                   {"case": "bad", "family": "VAT", "n_layers": 4, "constraints": ["nonsense"]}]}


@pytest.fixture(scope="module")
def table_6_3():
    """The Table 6-3 matrix and its rows from the local run (two processes)."""
    m = load_matrix("henson-table-6-3")
    t0 = time.perf_counter()
    rows = T.run_matrix(m, processes=2)
    print(f"local Table 6-3: {time.perf_counter() - t0:.1f} s")
    return m, rows


def _same_weights(got, want):
    """The same cases in the same order with the same converged flags and weights (lb):
    the workers run the same code on the same JSON, so the same numbers to 1e-9."""
    assert [r["case"] for r in got] == [r["case"] for r in want]
    for g, w in zip(got, want):
        assert g["converged"] == w["converged"] and g["feasible"] == w["feasible"], g["case"]
        for k in WEIGHTS:
            assert math.isclose(g[k], w[k], rel_tol=1e-9), (g["case"], k, g[k], w[k])
        assert g["message"] == w["message"], g["case"]


def test_table_6_3_through_two_workers_gives_the_local_weights(two_workers, table_6_3):
    m, local = table_6_3
    seen = []
    info = {}
    t0 = time.perf_counter()
    rows = cluster.run_matrix(m, two_workers.url, progress=lambda d, n, r: seen.append((d, n, r["case"])),
                              visibility_timeout=TEST_VISIBILITY_S, timeout_s=600, info=info)
    print(f"Table 6-3 on two workers: {time.perf_counter() - t0:.1f} s, by worker {info['by_worker']}")
    assert len(rows) == 18 and rows.meta["matrix_hash"] == T.matrix_hash(m)
    _same_weights(rows, local)
    # progress after every row, 1..18, every case once
    assert [d for d, _, _ in seen] == list(range(1, 19)) and {n for _, n, _ in seen} == {18}
    assert sorted(c for _, _, c in seen) == sorted(c["case"] for c in m["cases"])
    # both workers computed cases (15 distinct problems; the 3 repeats come from their twin)
    hosts = {w.split("@")[0] for w in info["by_worker"].values()}
    assert hosts == {"w1", "w2"}, info["by_worker"]
    # each of the 15 tasks was delivered to one worker, once (no worker died here)
    logs = two_workers.log("w1") + two_workers.log("w2")
    for tid in info["task_ids"]:
        assert len(re.findall(rf"trade_case\[{tid}\] received", logs)) == 1, tid


def _running(log: str) -> set[str]:
    """Ids of the trade cases a worker's log shows received and not finished."""
    got = set(re.findall(r"Task steerwing\.trade_case\[([0-9a-f-]+)\] received", log))
    done = set(re.findall(r"Task steerwing\.trade_case\[([0-9a-f-]+)\] (?:succeeded|failed|retry)", log))
    return got - done


def test_a_worker_killed_mid_matrix_still_gives_every_case_once(two_workers, table_6_3):
    """w1 is SIGKILLed (its main and its pool process: the machine lost) while it runs a
    case; Redis hands that unacknowledged case to w2 after the visibility timeout (25 s
    here) and the table still has all 18 cases, each once, with the local weights."""
    m, local = table_6_3
    killed = {}

    def progress(done, total, row):
        if not killed and done >= 2:
            lost = _running(two_workers.log("w1"))
            if lost:
                two_workers.kill("w1")
                killed.update(ids=lost, at=time.perf_counter(), done=done)

    info = {}
    t0 = time.perf_counter()
    rows = cluster.run_matrix(m, two_workers.url, progress, visibility_timeout=TEST_VISIBILITY_S,
                              timeout_s=600, info=info)
    t_end = time.perf_counter()
    assert killed, "w1 never had a case running when a row arrived"
    print(f"killed w1 after {killed['done']} rows, {killed['at'] - t0:.1f} s; the matrix ended "
          f"{t_end - killed['at']:.1f} s later")
    assert len(rows) == 18
    assert [r["case"] for r in rows] == [c["case"] for c in m["cases"]]         # every case, once, in order
    _same_weights(rows, local)
    # the case w1 was running was redelivered to w2 and finished there
    w2 = two_workers.log("w2")
    for tid in killed["ids"]:
        assert re.search(rf"Task steerwing\.trade_case\[{tid}\] succeeded", w2), tid
    assert t_end - killed["at"] >= TEST_VISIBILITY_S - 12  # it waited for the visibility timeout


def test_the_cache_written_by_one_worker_is_hit_by_the_other(two_workers):
    from celery.utils import worker_direct

    import app.cache
    from app import celery_app

    capp = celery_app.make(two_workers.url, TEST_VISIBILITY_S)
    d = load_design("henson-tow-steered-wing")
    d["name"] = f"cache test {uuid.uuid4().hex[:8]}"                  # a design no one solved yet
    hosts = {n.split("@")[0]: n for n in two_workers.names()}
    first = capp.send_task("steerwing.cached_run", args=(d,), queue=worker_direct(hosts["w1"])).get(timeout=120)
    second = capp.send_task("steerwing.cached_run", args=(d,), queue=worker_direct(hosts["w2"])).get(timeout=120)
    assert first["from_cache"] is False and second["from_cache"] is True
    assert first["key"] == second["key"] and first["worker"] != second["worker"]
    # the entry is JSON under the app's key, prefixed, with an expiry
    import redis
    client = redis.Redis.from_url(two_workers.url)
    raw = client.get(app.cache.REDIS_PREFIX + first["key"])
    assert raw is not None and json.loads(raw)["kind"] == "wing"
    assert 0 < client.ttl(app.cache.REDIS_PREFIX + first["key"]) <= app.cache.REDIS_EXPIRE_S


def test_shared_cache_round_trips_results_figures_and_working_designs(redis_url, monkeypatch):
    """app.cache in Redis mode (in this process): an engine result read back equals the
    computed one, a figure comes back as the plotly JSON dict it was stored as (its arrays
    as plotly's base64 typed arrays, numpy arrays elsewhere as lists), and the working design
    of a session is kept."""
    import numpy as np
    import plotly.graph_objects as go

    import app.cache as cache
    previous = cache._directory
    monkeypatch.setenv("STEERWING_REDIS_URL", redis_url)
    cache.configure(previous)
    try:
        assert isinstance(cache.get_cache(), cache.RedisStore)
        d = load_design("henson-tow-steered-wing")
        d["name"] = f"round trip {uuid.uuid4().hex[:8]}"
        computed, hit0 = cache.run_with_info(d)
        again, hit1 = cache.run_with_info(d)
        assert (hit0, hit1) == (False, True) and again == computed
        h = f"{uuid.uuid4().hex}"
        fig = go.Figure(go.Scatter(x=np.arange(3.0), y=np.array([1.0, 2.5, 4.0]), name="strain"))
        built = cache.cached_figure("test", h, (1,), lambda: fig)
        read = cache.cached_figure("test", h, (1,), lambda: pytest.fail("the figure was built twice"))
        assert read == json.loads(json.dumps(built, default=cache._json_default))
        y = read["data"][0]["y"]          # plotly's typed array (base64), which Dash hands to plotly.js
        assert np.frombuffer(base64.b64decode(y["bdata"]), dtype=y["dtype"]).tolist() == [1.0, 2.5, 4.0]
        assert go.Figure(read).data[0].name == "strain"
        sid = uuid.uuid4().hex
        cache.keep_working_design(sid, d)
        assert cache.working_design(sid) == d and cache.working_design(uuid.uuid4().hex) is None
    finally:
        monkeypatch.delenv("STEERWING_REDIS_URL")
        cache.configure(previous)
    assert not isinstance(cache.get_cache(), cache.RedisStore)        # the embedded default is back


def test_trade_cli_with_broker(two_workers, tmp_path):
    """``python -m engine trade MATRIX --broker URL``: the same CSV rows as the local run;
    a clear one-line error without workers, for a URL that is not Redis, and with
    --processes."""
    f = tmp_path / "m.json"
    f.write_text(json.dumps(SMALL))

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "engine", "trade", str(f), *args], capture_output=True,
                              text=True, timeout=300, cwd=tmp_path)
    out = cli("--broker", two_workers.url, "--out", str(tmp_path / "b"))
    assert out.returncode == 0, out.stderr
    loc = cli("--out", str(tmp_path / "l"))
    assert loc.returncode == 0, loc.stderr
    _, rb = T.read_csv((tmp_path / "b.csv").read_text(encoding=T.CSV_ENCODING))
    _, rl = T.read_csv((tmp_path / "l.csv").read_text(encoding=T.CSV_ENCODING))
    assert [{k: v for k, v in r.items() if "time" not in k.lower()} for r in rb] == \
        [{k: v for k, v in r.items() if "time" not in k.lower()} for r in rl]
    assert rb[2]["Converged"] == "False" and "nonsense" in rb[2]["Message"]
    nobody = cli("--broker", two_workers.url.rsplit("/", 1)[0] + "/7")      # a database no worker listens on
    assert nobody.returncode == 2 and nobody.stderr.startswith("error: no Celery worker consumes")
    assert len(nobody.stderr.strip().splitlines()) == 1
    bad = cli("--broker", "http://localhost:6379")
    assert bad.returncode == 2 and "a Redis URL" in bad.stderr
    both = cli("--broker", two_workers.url, "--processes", "2")
    assert both.returncode == 2 and "exclude each other" in both.stderr


def test_broker_url_and_visibility_timeout_are_checked(monkeypatch):
    from engine.design import SpecError
    with pytest.raises(SpecError, match="a Redis URL"):
        cluster.check_broker_url("amqp://guest@localhost//")
    assert cluster.visibility_timeout_s() == cluster.DEFAULT_VISIBILITY_TIMEOUT_S == 300
    monkeypatch.setenv(cluster.VISIBILITY_ENV, "900")
    assert cluster.visibility_timeout_s() == 900
    monkeypatch.setenv(cluster.VISIBILITY_ENV, "ten minutes")
    with pytest.raises(SpecError, match="whole number of seconds"):
        cluster.visibility_timeout_s()
    app = cluster.make_app("redis://127.0.0.1:1/0", 120)
    c = app.conf
    assert (c.task_serializer, c.result_serializer, list(c.accept_content)) == ("json", "json", ["json"])
    assert c.task_acks_late and c.task_reject_on_worker_lost and c.worker_prefetch_multiplier == 1
    assert c.broker_transport_options["visibility_timeout"] == 120 and c.result_backend == c.broker_url
