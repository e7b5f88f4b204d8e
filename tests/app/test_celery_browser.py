"""The Optimise page's job through Dash's ``CeleryManager`` on real Celery workers (issue 18).

The dashboard is built with ``STEERWING_REDIS_URL`` set before ``app.main`` is imported,
so it runs in its own process (``python -m app`` on a free port, started by Popen and
stopped by PID) beside the two workers of :mod:`tests.redis_fixture`; headless Chromium
drives it.  A run shows its progress and its result, which a worker computed; a second,
longer run is cancelled mid-way: the worker terminates the task (revoke with SIGTERM) and
no result arrives.
"""
from __future__ import annotations

import re
import subprocess
import sys
import time
import urllib.request

import pytest

from tests.redis_fixture import REPO, free_port, stop_pid

from .ui import click_radio, select_option, set_input

pytestmark = [pytest.mark.redis, pytest.mark.browser, pytest.mark.slow]


@pytest.fixture(scope="module")
def celery_web(celery_cluster):
    """URL of the dashboard in its own process, its jobs on the Celery workers."""
    port = free_port()
    env = dict(celery_cluster.env, STEERWING_HOST="127.0.0.1", STEERWING_PORT=str(port))
    log = open(celery_cluster.folder / "web.log", "ab")
    proc = subprocess.Popen([sys.executable, "-m", "app"], cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            try:
                with urllib.request.urlopen(url + "/", timeout=5) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("the dashboard did not start: "
                                   + (celery_cluster.folder / "web.log").read_text(errors="replace")[-3000:])
            time.sleep(0.5)
        yield url
    finally:
        stop_pid(proc)
        log.close()


def _status(br) -> str:
    return br.find_element("#opt-status").text


def test_an_optimise_job_runs_on_a_worker_with_progress_and_cancel(dash_br, two_workers, celery_web):
    from dash.testing.wait import until

    dash_br.server_url = celery_web
    dash_br.driver.get(f"{celery_web}/optimise")
    dash_br.wait_for_element("#opt-run", timeout=30)
    dash_br.wait_for_element("#opt-preset", timeout=30)
    # 1. a short run to the end: the result, computed by a worker (it may end before the page
    #    polls its progress: the progress is checked on the longer run below)
    select_option(dash_br, "#opt-preset", "henson-tow-steered-wing")
    click_radio(dash_br, "#opt-family", "UD")
    click_radio(dash_br, "#opt-layers", "1")
    click_radio(dash_br, "#opt-nt", "2")
    set_input(dash_br, "#opt-load-factors", "")
    set_input(dash_br, "#opt-order", 5)
    set_input(dash_br, "#opt-maxiter", 30)
    dash_br.find_element("#opt-run").click()
    seen = []
    until(lambda: seen.append(_status(dash_br)) or ("Done" in seen[-1] and dash_br.find_elements("#opt-verdict")),
          timeout=120, msg=f"no result through the workers: {seen[-3:]}")
    assert "lb" in _status(dash_br)
    logs = two_workers.log("w1") + two_workers.log("w2")
    jobs = re.findall(r"Task (background_callback_[0-9a-f]+)\[([0-9a-f-]+)\] succeeded", logs)
    assert jobs, "no worker ran the Optimise job"

    # 2. a longer run: its progress (iterations) reaches the page; cancelled mid-way
    select_option(dash_br, "#opt-preset", "business-jet")
    click_radio(dash_br, "#opt-family", "VAT")
    click_radio(dash_br, "#opt-layers", "4")
    click_radio(dash_br, "#opt-nt", "3")
    set_input(dash_br, "#opt-load-factors", "2.5, -1")
    set_input(dash_br, "#opt-order", 8)
    set_input(dash_br, "#opt-maxiter", 200)
    dash_br.find_element("#opt-run").click()
    until(lambda: dash_br.find_element("#opt-cancel").is_enabled(), timeout=30, msg="Cancel never enabled")
    until(lambda: _status(dash_br).startswith("Iteration"), timeout=90,
          msg=f"no iteration reported: {_status(dash_br)!r}")
    t_cancel = time.monotonic()
    dash_br.find_element("#opt-cancel").click()
    until(lambda: dash_br.find_element("#opt-run").is_enabled() and not dash_br.find_element("#opt-cancel").is_enabled(),
          timeout=30, msg="Run did not come back after Cancel")
    # the worker terminated the task (Dash's CeleryManager revokes it with SIGTERM)
    found = []
    until(lambda: found.extend(re.findall(r"Terminating ([0-9a-f-]+) \(", two_workers.log("w1") + two_workers.log("w2")))
          or found, timeout=30, msg="no worker terminated the cancelled job")
    time.sleep(max(0.0, 8 - (time.monotonic() - t_cancel)))
    status = _status(dash_br)                 # the page says so, and no result came
    assert not status.startswith("Done") and "Cancel" in status, status
    logs = two_workers.log("w1") + two_workers.log("w2")
    assert not re.search(rf"\[{found[0]}\] succeeded", logs), "the cancelled job ran to its end"
    errors = [e for e in dash_br.get_logs() or [] if e.get("level") == "SEVERE"]
    assert not errors, errors
