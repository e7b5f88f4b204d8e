"""Every callback of the app fed crafted values (issue 13): no request reaches an
unhandled exception.

The callbacks are enumerated from ``/_dash-dependencies`` (the app's callback map), so
a new callback is covered without touching this file.  Each one is posted through
the Flask test client to ``/_dash-update-component`` as the Dash renderer would, with
every input and state at its value on the page (from the pages' layouts, buttons
clicked once, then settled by running the callbacks twice, as the browser does) except
one, which takes each of
:data:`PAYLOADS` in turn: wrong types (text, objects, lists, booleans, null), huge
numbers (1e308, -1e308, a 400-digit integer literal, 1e400), nesting 1000 deep, lone
surrogates (escaped in the JSON), a 100,000-character string, empty objects and
lists.  Values that are objects (the stores) are also mutated one and two keys deep
(:func:`_mutations`, :func:`test_stores_mutated_key_by_key`).  Every response must be 200 (JSON), 204 (no update) or a 4xx
with a one-line reason, never 500, never a traceback or Python exception text, and
nothing may be logged as an error (a swallowed exception counts as a failure).

Background callbacks (Optimise, Trades, Verify run in the DiskcacheManager): the
manager's ``call_job_fn`` is replaced by one that records the call, and no test may
start a job.  Their validation is the check marked with ``app.gate.before_job``,
which the gate runs in the request before a job would start: it is called directly
for each input and state with each payload (it returns the page's error outputs or
None, never raises), and posted with every state crafted at once (the gate answers
with the page's error, no job starts).  The request envelope itself (malformed JSON,
deep or huge bodies, gzip bombs, unknown or client-side outputs, mismatched
dependencies) is covered by :func:`test_malformed_requests_are_refused_with_a_reason`.

Deterministic: a fixed list of payloads, no randomness.  About 30-50 s on two cores.
"""
from __future__ import annotations

import copy
import gzip
import json
import logging
import re

import pytest

SENTINEL = "@@crafted@@"
#: crafted values as raw JSON text (so a 400-digit literal and an escaped lone
#: surrogate reach the server as written)
PAYLOADS: dict[str, str] = {
    "text": '"abc"',
    "object": '{"a": 1}',
    "empty object": "{}",
    "list": '[1, "a", null]',
    "empty list": "[]",
    "list of objects": '[{"a": 1}]',
    "true": "true",
    "null": "null",
    "1e308": "1e308",
    "-1e308": "-1e308",
    "400 digits": "1" + "0" * 400,
    "1e400": "1e400",
    "nested 1000 deep": "[" * 1000 + "]" * 1000,
    "lone surrogate": '"x\\udfff\\ud800y"',
    "100k characters": '"' + "x" * 100_000 + '"',
}
#: the payloads a store's keys are mutated with (one and two keys deep)
DEEP_PAYLOADS = ("text", "object", "null", "-1e308", "lone surrogate")

EXCEPTION_TEXT = re.compile(
    r"Traceback|File \"|(?:Type|Value|Key|Attribute|Index|Overflow|Recursion|ZeroDivision|Runtime|Assertion|"
    r"Name|Lookup|UnicodeEncode|UnicodeDecode)Error|object has no attribute|is not subscriptable|"
    r"object is not iterable|not supported between instances|unsupported operand|could not convert|"
    r"invalid literal for|index out of range|takes \d+ positional")


#: callbacks that write a review report (HTML with plotly inlined, or a PDF printed by
#: Chromium): fuzzed on their own, with a few payloads (test_report_downloads_survive_...)
SLOW_OUTPUTS = ("cmp-report-download.data", "cmp-pdf-download.data")

_SCRIPT = re.compile(r"<script\b.*?</script>", re.S | re.I)


def _without_scripts(v):
    """A response with the <script> blocks of any HTML document in it removed: a downloaded
    review report inlines plotly.js, whose source says "TypeError" without any error."""
    if isinstance(v, str):
        return _SCRIPT.sub("<script/>", v) if v.lstrip()[:15].lower().startswith("<!doctype html") else v
    if isinstance(v, list):
        return [_without_scripts(x) for x in v]
    if isinstance(v, dict):
        return {k: _without_scripts(x) for k, x in v.items()}
    return v


# ---------------------------------------------------------------------- fixtures

class _Errors(logging.Handler):
    """Records every ERROR (or worse) log record of the app, Flask and Dash."""

    def __init__(self):
        super().__init__(logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record):
        self.records.append(record)


@pytest.fixture(scope="module")
def site(dash_app):
    """The test client, the callback map, the baseline value of every (id, property),
    the recorder of background jobs and of error logs."""
    import dash

    import app.main

    client = dash_app.server.test_client()
    assert client.get("/").status_code == 200            # Dash fills the callback map on first use
    jobs: list = []
    manager = app.main.background_callback_manager
    real_call = manager.call_job_fn
    manager.call_job_fn = lambda *args, **kwargs: jobs.append(args) or 0
    errors = _Errors()
    loggers = [logging.getLogger(n) for n in ("app", "dash", "werkzeug", "flask")]
    for lg in loggers:
        lg.addHandler(errors)
    deps = client.get("/_dash-dependencies").get_json()
    values: dict[tuple[str, str], object] = {}
    for page in dash.page_registry.values():
        layout = page["layout"]
        _walk(layout() if callable(layout) else layout, values)
    _walk(dash_app.layout, values)
    values[("_pages_location", "pathname")] = "/design"
    values[("_pages_location", "search")] = ""
    for key in [k for k in values if k[1] in ("n_clicks", "n_submit")]:
        values[key] = 1                       # clicked once: the callbacks read their states
    s = Site(client, dash_app.callback_map, deps, values, jobs, errors)
    s.settle()
    try:
        yield s
    finally:
        manager.call_job_fn = real_call
        for lg in loggers:
            lg.removeHandler(errors)


def _walk(component, out: dict) -> None:
    """Every property of every component with a string id, into ``out``."""
    if isinstance(component, (list, tuple)):
        for c in component:
            _walk(c, out)
        return
    if not hasattr(component, "_prop_names"):
        return
    cid = getattr(component, "id", None)
    for prop in component._prop_names:
        v = getattr(component, prop, None)
        if isinstance(cid, str):
            out[(cid, prop)] = v.to_plotly_json() if hasattr(v, "to_plotly_json") else v
        if hasattr(v, "_prop_names") or isinstance(v, (list, tuple)):
            _walk(v, out)


class Site:
    def __init__(self, client, callback_map, deps, values, jobs, errors):
        self.client, self.callback_map, self.deps = client, callback_map, deps
        self.values, self.jobs, self.errors = values, jobs, errors

    def server_deps(self, background: bool | None = False, slow: bool = False) -> list[dict]:
        """The server-side callbacks (background or not); the review-report downloads (seconds
        each: figures, plotly inlined, a Chromium print) only with ``slow``."""
        out = [d for d in self.deps if "callback" in self.callback_map[d["output"]]
               and (slow or not any(o in d["output"] for o in SLOW_OUTPUTS))]
        if background is None:
            return out
        return [d for d in out if bool(self.callback_map[d["output"]].get("background")) == background]

    def slots(self, dep) -> list[dict]:
        return dep["inputs"] + dep["state"]

    def baseline(self, dep) -> list:
        return [copy.deepcopy(self.values.get((i["id"], i["property"]))) for i in self.slots(dep)]

    def body(self, dep, vals, trigger: int = 0) -> dict:
        from dash._utils import split_callback_id

        items = [{"id": i["id"], "property": i["property"], "value": v} for i, v in zip(self.slots(dep), vals)]
        n = len(dep["inputs"])
        trig = items[trigger if trigger < n else 0]
        body = {"output": dep["output"], "outputs": split_callback_id(dep["output"]), "inputs": items[:n],
                "changedPropIds": [f"{trig['id']}.{trig['property']}"]}
        if dep["state"]:
            body["state"] = items[n:]
        return body

    def post(self, data, raw: str | None = None, headers=None):
        """POST a body (a dict with SENTINEL where ``raw`` JSON goes, or bytes)."""
        if not isinstance(data, (bytes, str)):
            data = json.dumps(data)
            if raw is not None:
                data = data.replace(json.dumps(SENTINEL), raw)
        return self.client.post("/_dash-update-component", data=data,
                                headers=headers or {"Content-Type": "application/json"})

    def settle(self) -> None:
        """Run every foreground callback with the page values, twice, and keep the outputs
        that other callbacks read (the stores the browser would hold)."""
        wanted = {(i["id"], i["property"]) for d in self.deps for i in d["inputs"] + d["state"]}
        for _ in range(2):
            for dep in self.server_deps(background=False):
                r = self.post(self.body(dep, self.baseline(dep)))
                if r.status_code != 200:
                    continue
                for cid, props in (r.get_json().get("response") or {}).items():
                    for prop, v in props.items():
                        if (cid, prop.split("@")[0]) in wanted:
                            self.values[(cid, prop.split("@")[0])] = v
        assert self.values.get(("design-current", "data")), "the Design page solved its default design"
        assert self.values.get(("panel-design", "data")), "the Panel page solved its default design"

    def check(self, r, what: str) -> None:
        """A response the app may give: 200 JSON, 204, or a 4xx with a reason; never a
        500, a traceback or exception text, nor an error in the log."""
        text = r.get_data(as_text=True)
        assert r.status_code in (200, 204) or 400 <= r.status_code < 500, f"{what}: HTTP {r.status_code}"
        scanned = text
        if r.status_code == 200:
            try:
                scanned = json.dumps(_without_scripts(json.loads(text)))
            except ValueError:
                pass
        assert not EXCEPTION_TEXT.search(scanned), \
            f"{what}: {EXCEPTION_TEXT.search(scanned).group()} in {scanned[:300]!r}"
        if r.status_code == 200:
            json.loads(text)
        elif r.status_code != 204:
            assert text.startswith("Bad callback request: ") or r.status_code == 413, f"{what}: {text[:200]!r}"
        self.assert_no_errors(what)

    def assert_no_errors(self, what: str) -> None:
        if self.errors.records:
            rec = self.errors.records[0]
            self.errors.records.clear()
            pytest.fail(f"{what}: logged {rec.getMessage()[:200]!r} {rec.exc_info[1] if rec.exc_info else ''!r}")


def _mutations(value, depth: int = 2, path: tuple = ()):
    """(path, value with SENTINEL at path) for each key of a store, ``depth`` keys deep
    (lists: their first item)."""
    if depth == 0:
        return
    if isinstance(value, dict):
        keys = list(value)[:40]
    elif isinstance(value, list) and value:
        keys = [0]
    else:
        return
    for k in keys:
        mutated = copy.deepcopy(value)
        mutated[k] = SENTINEL
        yield path + (k,), mutated
        for sub_path, sub in _mutations(value[k], depth - 1, path + (k,)):
            mutated = copy.deepcopy(value)
            mutated[k] = sub
            yield sub_path, mutated


def _name(dep) -> str:
    return dep["output"].strip(".").split("...")[0]


# ------------------------------------------------------------------------- tests

def test_every_foreground_callback_survives_crafted_values(site):
    deps = site.server_deps(background=False)
    assert len(deps) >= 30                                  # the pages' callbacks and Dash's own
    for dep in deps:
        base = site.baseline(dep)
        for k, slot in enumerate(site.slots(dep)):
            for name, raw in PAYLOADS.items():
                vals = list(base)
                vals[k] = SENTINEL
                r = site.post(site.body(dep, vals, trigger=k), raw)
                site.check(r, f"{_name(dep)} <- {slot['id']}.{slot['property']} = {name}")
    assert not site.jobs


def test_stores_mutated_key_by_key(site):
    """The stores (design, template, geometry, ply table, ...) with a key one or two
    levels deep replaced by crafted values: every callback that reads a store gets
    every first-level mutation; the second-level ones go round the readers in turn, so
    each is posted once."""
    from collections import defaultdict

    readers: dict[tuple, list] = defaultdict(list)
    for dep in site.server_deps(background=False):
        for k, slot in enumerate(site.slots(dep)):
            value = site.values.get((slot["id"], slot["property"]))
            if isinstance(value, (dict, list)) and value:
                readers[(slot["id"], slot["property"])].append((dep, k))
    assert ("design-template", "data") in readers and ("design-current", "data") in readers
    n = 0
    for key, deps in readers.items():
        for i, (path, mutated) in enumerate(_mutations(site.values[key])):
            for dep, k in deps if len(path) == 1 else [deps[i % len(deps)]]:
                vals = site.baseline(dep)
                vals[k] = mutated
                for name in DEEP_PAYLOADS:
                    r = site.post(site.body(dep, vals, trigger=k), PAYLOADS[name])
                    site.check(r, f"{_name(dep)} <- {key[0]}.{key[1]}{list(path)} = {name}")
                    n += 1
    assert n > 100 and not site.jobs


def _python(raw: str):
    """A payload as the Python value the server would parse (the deep list built
    without recursion)."""
    if raw.startswith("[[[[["):
        deep: list = []
        for _ in range(999):
            deep = [deep]
        return deep
    if raw == "1e400":
        return float("inf")
    return json.loads(raw)


def test_background_callbacks_check_every_input_before_a_job(site):
    """The pre-job check of each background callback (Optimise, Trades, Verify), called
    as the gate calls it, with each input and state crafted: the page's error outputs
    or None, never an exception; then each payload posted in every state at once: the
    gate answers with the page's error (or refuses the request), no job starts."""
    from dash._grouping import map_grouping

    from app import gate

    deps = site.server_deps(background=True)
    assert {d["output"].split(".")[2] for d in deps} >= {"opt-result", "trade-table", "verify-table-wrap"}
    for dep in deps:
        entry = site.callback_map[dep["output"]]
        check = gate.job_check(entry)
        assert check is not None, f"{_name(dep)}: a background callback needs an app.gate.before_job check"
        names = entry["outputs_indices"]
        base = site.baseline(dep)
        base[0] = 1                                              # Run was clicked
        for k, slot in enumerate(site.slots(dep)):
            for name, raw in PAYLOADS.items():
                flat = list(base)
                flat[k] = _python(raw)
                out = check(**map_grouping(lambda i: flat[i], entry["inputs_state_indices"]))
                what = f"{_name(dep)} pre-job check <- {slot['id']}.{slot['property']} = {name}"
                assert out is None or (isinstance(out, dict) and set(out) <= set(names)), what
                assert not EXCEPTION_TEXT.search(str(out)), f"{what}: {out}"
                site.assert_no_errors(what)
        for name, raw in PAYLOADS.items():
            vals = [1] + [SENTINEL] * (len(base) - 1)
            body = json.dumps(site.body(dep, vals)).replace(json.dumps(SENTINEL), raw)
            r = site.post(body)
            site.check(r, f"{_name(dep)} <- every state = {name}")
            if r.status_code == 200:
                response = r.get_json()["response"]
                assert "Not run." in json.dumps(response) or "Failed." in json.dumps(response), response
    assert not site.jobs, "a crafted request started a background job"


def _views(site) -> dict:
    """The Design page's callback that draws a result's figures (the weight figure among them)."""
    return next(d for d in site.server_deps() if "design-weight-fig.figure" in d["output"].strip(".").split("..."))


def test_malformed_requests_are_refused_with_a_reason(site):
    """The envelope: bodies that are not the renderer's request for one of the app's
    server-side callbacks are refused (4xx, one line), whatever they carry."""
    limit = site.client.application.config["MAX_CONTENT_LENGTH"]
    dep = _views(site)
    good = site.body(dep, site.baseline(dep))
    bodies = {
        "not JSON": b"{", "null": b"null", "a list": b"[]", "an empty object": b"{}", "a number": b"1",
        "invalid UTF-8": b'{"output": "\xff"}', "NaN": b'{"output": NaN}', "1e400": b'{"output": 1e400}',
        "400 digits": b'{"output": ' + b"9" * 400 + b"}",
        "nested 1000 deep": b'{"output": ' + b"[" * 1000 + b"]" * 1000 + b"}",
        "nested 1,000,000 deep": b"[" * 1_000_000 + b"]" * 1_000_000,
        "lone surrogate output": json.dumps(dict(good, output="\ud800")).encode(),
        "unknown output": json.dumps(dict(good, output="nope.children")).encode(),
        "no inputs": json.dumps({k: v for k, v in good.items() if k != "inputs"}).encode(),
        "inputs not a list": json.dumps(dict(good, inputs={"a": 1})).encode(),
        "an input too many": json.dumps(dict(good, inputs=good["inputs"] * 2)).encode(),
        "another input's id": json.dumps(dict(good, inputs=[dict(good["inputs"][0], id="panel-design")])).encode(),
        "outputs of another callback": json.dumps(dict(good, outputs={"id": "x", "property": "y"})).encode(),
        "changedPropIds a number": json.dumps(dict(good, changedPropIds=5)).encode(),
        "state where none is declared": json.dumps(dict(good, state=[{"id": "a", "property": "b"}])).encode(),
        "clicks as text": json.dumps(site.body(next(d for d in site.server_deps() if d["output"] == "panel-plies.data"),
                                               ["many", []])).encode(),
    }
    for name, data in bodies.items():
        site.check(site.post(data), name)
        assert site.post(data).status_code >= 400, name
    # every client-side callback is refused: it has no server function
    clientside = [d for d in site.deps if "callback" not in site.callback_map[d["output"]]]
    assert clientside
    for d in clientside:
        r = site.post(site.body(d, site.baseline(d)))
        site.check(r, f"client-side {_name(d)}")
        assert r.status_code == 400
    # not JSON, another encoding, gzip that is not gzip or inflates beyond the limit
    site.check(site.post(json.dumps(good), headers={"Content-Type": "text/plain"}), "text/plain")
    gz = {"Content-Type": "application/json", "Content-Encoding": "gzip"}
    assert site.post(gzip.compress(json.dumps(good).encode()), headers=gz).status_code == 200
    site.check(site.post(b"not gzip", headers=gz), "broken gzip")
    bomb = site.post(gzip.compress(b" " * (limit + 1)), headers=gz)
    site.check(bomb, "gzip bomb")
    assert bomb.status_code == 413
    site.check(site.post(json.dumps(good), headers={"Content-Type": "application/json", "Content-Encoding": "br"}),
               "brotli")
    assert not site.jobs


def test_a_figure_is_cached_under_the_design_it_shows(site):
    """A forged hash in the current-design store does not put the figure of one design
    under the hash of another (the figure cache is shared by all users)."""
    from app import cache

    dep = _views(site)
    vals = site.baseline(dep)
    k = next(k for k, slot in enumerate(site.slots(dep)) if slot["id"] == "design-current")
    vals[k] = dict(site.values[("design-current", "data")], hash="f" * 64)
    r = site.post(site.body(dep, vals, trigger=k))
    site.check(r, "forged hash")
    assert r.status_code == 200
    assert not [k for k in cache.get_cache().iterkeys() if "/" + "f" * 64 + "/" in str(k)]


def test_every_value_the_page_offers_is_accepted(site):
    """The checks refuse only what the page did not offer: every option of the pages'
    dropdowns, radios and checklists, posted to the callbacks that read them, is
    answered with an update (200) or no update (204), never a refusal or an error."""
    offered = {}
    for (cid, prop), v in site.values.items():
        if prop == "options" and isinstance(v, list):
            offered[cid] = [o["value"] if isinstance(o, dict) else o for o in v
                            if not (isinstance(o, dict) and o.get("disabled"))]
    n = 0
    for dep in site.server_deps(background=False):
        base = site.baseline(dep)
        for k, slot in enumerate(site.slots(dep)):
            if slot["property"] != "value" or slot["id"] not in offered:
                continue
            multi = isinstance(base[k], list)
            for option in offered[slot["id"]]:
                vals = list(base)
                vals[k] = [option] if multi else option
                r = site.post(site.body(dep, vals, trigger=k))
                site.check(r, f"{_name(dep)} <- {slot['id']} = {option!r}")
                assert r.status_code in (200, 204), f"{slot['id']} = {option!r}: {r.get_data(as_text=True)[:200]}"
                body = r.get_data(as_text=True)
                if r.status_code == 200:
                    body = json.dumps(_without_scripts(json.loads(body)))
                assert ", got " not in body, f"{slot['id']} = {option!r} refused"
                n += 1
    assert n > 20


def test_report_downloads_survive_crafted_stores_and_sources(site):
    """The review-report downloads (too slow for the full crafted-value sweep) against the
    store they read (``opt-last``) and their source pickers: each crafted value is answered
    with a message or a file, never an error."""
    deps = [d for d in site.server_deps(background=False, slow=True)
            if any(o in d["output"] for o in SLOW_OUTPUTS)]
    assert len(deps) == 2
    n = 0
    for dep in deps:
        base = site.baseline(dep)
        pdf = "cmp-pdf-download" in dep["output"]            # a Chromium print each: one call
        for k, slot in enumerate(site.slots(dep)):
            if slot["id"] not in (("opt-last",) if pdf else ("opt-last", "cmp-baseline-source")):
                continue
            for name in (("text",) if pdf else ("text", "object")):
                vals = list(base)
                vals[k] = json.loads(PAYLOADS[name]) if name in PAYLOADS else name
                vals[0] = 1                                     # the button was clicked
                r = site.post(site.body(dep, vals))
                site.check(r, f"{dep['output']} <- {slot['id']} = {name}")
                n += 1
    assert n >= 5
    assert not site.errors.records, [rec.getMessage() for rec in site.errors.records][:3]
