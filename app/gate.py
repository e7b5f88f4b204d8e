"""The callback request gate: every POST to Dash's ``_dash-update-component`` is checked
before Dash reads it (:func:`install`, a Flask ``before_request`` hook).

A request is refused with a 4xx and a one-line plain-text reason (never a traceback)
when

* its body is not JSON the bounded reader accepts (:func:`engine.design.files.parse_json`:
  nesting at most 64, integer literals of at most 30 digits, no NaN / Infinity) or has
  a number that overflows to infinity (400), is not UTF-8 (400), is gzip that does not
  inflate within the request limit (413 / 400), or is neither JSON nor gzip (415);
* it is not the envelope the Dash renderer sends for one of the app's server-side
  callbacks: ``output`` a key of the callback map with a Python function, ``outputs``,
  ``inputs`` and ``state`` exactly the callback's declared ids and properties,
  ``changedPropIds`` a list of strings (400);
* a property whose type the component fixes is of another type (:data:`PROP_TYPES`:
  click and submit counts are whole numbers, the location's path and query string,
  an upload's contents and file name are valid Unicode text) (400).

What the user chose (dropdown, radio, checklist and typed values, stores) is checked
by each callback against what its page offered (:mod:`app.validate`).

Background callbacks: a function marked with :func:`before_job` has its check run
here, in the request, with the callback's inputs and states by name, before the job
is started; when it returns outputs (the page's error message), they are the
response and no job starts.
"""
from __future__ import annotations

import json
import logging
import secrets
import zlib
from typing import Any, Callable

import flask
from dash._grouping import map_grouping
from dash._utils import split_callback_id, to_json

import engine.design.files
from app.validate import short
from engine.design import SpecError
from engine.design.fields import nonfinite_path

__all__ = ["PROP_TYPES", "Refused", "install", "before_job", "job_check", "check_request"]

log = logging.getLogger(__name__)

_BEFORE_JOB = "steerwing_before_job"
_MAX_ID_CHARS = 2000


class Refused(Exception):
    """A request the gate refuses: ``status`` and a one-line reason."""

    def __init__(self, status: int, reason: str):
        super().__init__(reason)
        self.status = status


def _unicode(v: Any) -> bool:
    try:
        v.encode("utf-8")
        return True
    except UnicodeEncodeError:
        return False


def _count(v: Any) -> bool:
    return v is None or (isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**53)


def _text(max_chars: int, prefix: str = "") -> Callable[[Any], bool]:
    def ok(v: Any) -> bool:
        return v is None or (isinstance(v, str) and len(v) <= max_chars and _unicode(v)
                             and (not v or v.startswith(prefix)))
    return ok


#: properties whose type the component fixes: name -> (test, what it must be)
PROP_TYPES: dict[str, tuple[Callable[[Any], bool], str]] = {
    "n_clicks": (_count, "a whole number of clicks"),
    "n_submit": (_count, "a whole number of submits"),
    "pathname": (_text(_MAX_ID_CHARS, "/"), "a path starting with /"),
    "search": (_text(100_000, "?"), "a query string starting with ?"),
    "contents": (_text(2**31), "an upload's contents (text)"),
    "filename": (_text(1000), "a file name (text)"),
}


def before_job(check: Callable[..., dict | None]):
    """Mark a background callback's function: ``check(**inputs_and_states)`` runs in the
    request before the job starts; a dict of outputs (by the callback's output names)
    is the response instead of the job, None starts the job.  Put it under ``@callback``."""
    def mark(func):
        setattr(func, _BEFORE_JOB, check)
        return func
    return mark


def job_check(entry: dict) -> Callable[..., dict | None] | None:
    """The :func:`before_job` check of a callback-map entry (None without one)."""
    return getattr(entry.get("callback"), _BEFORE_JOB, None)


# ------------------------------------------------------------------------- the body

def _read_body(limit: int | None) -> Any:
    req = flask.request
    raw = req.get_data(cache=True)            # over MAX_CONTENT_LENGTH: 413 before it is read
    encoding = req.headers.get("Content-Encoding", "").strip().lower()
    if "gzip" in encoding:
        inflate = zlib.decompressobj(zlib.MAX_WBITS | 16)
        try:
            raw = inflate.decompress(raw, (limit or 2**31) + 1)
        except zlib.error:
            raise Refused(400, "the body is not gzip") from None
        if limit is not None and len(raw) > limit:
            raise Refused(413, f"the inflated body is larger than {limit} bytes")
        if not inflate.eof:
            raise Refused(400, "the gzip body is incomplete")
    elif encoding not in ("", "identity"):
        raise Refused(415, f"Content-Encoding {short(encoding)} is not supported")
    elif not req.is_json:
        raise Refused(415, "the body must be JSON (Content-Type: application/json)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise Refused(400, "the body is not UTF-8") from None
    try:
        body = engine.design.files.parse_json(text, "the request")
    except json.JSONDecodeError as exc:
        raise Refused(400, f"the body is not JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    except SpecError as exc:
        raise Refused(400, str(exc)) from None
    bad = nonfinite_path(body)
    if bad:
        raise Refused(400, f"{bad}: a number too large for a float")
    return body


# --------------------------------------------------------------------- the envelope

def _dep(item: Any, declared: dict, where: str, with_value: bool) -> None:
    """One input, state or output of the request against its declaration."""
    did = declared["id"]
    # a pattern-matching dependency (Dash keeps its id as the JSON string of the dict): a list
    # of {id: dict, property} for ALL / ALLSMALLER, one such object for MATCH
    if isinstance(did, dict) or (isinstance(did, str) and did.startswith("{")):
        one = isinstance(item, dict) and isinstance(item.get("id"), dict)
        if not (one or (isinstance(item, list) and all(isinstance(i, dict) and isinstance(i.get("id"), dict)
                                                       for i in item))):
            raise Refused(400, f"{where}: expected the list of a pattern-matching dependency")
        return
    if not isinstance(item, dict):
        raise Refused(400, f"{where}: expected an object {{id, property}}, got {short(item)}")
    prop = item.get("property")
    if item.get("id") != declared["id"] or not isinstance(prop, str) or \
            prop.split("@")[0] != declared["property"].split("@")[0]:
        raise Refused(400, f"{where}: expected {declared['id']}.{declared['property']}, got "
                           f"{short(item.get('id'))}.{short(prop)}")
    if with_value and prop in PROP_TYPES and "value" in item:
        ok, want = PROP_TYPES[prop]
        if not ok(item["value"]):
            raise Refused(400, f"{where} ({declared['id']}.{prop}): expected {want}, got "
                               f"{short(item['value'])}")


def _deps(items: Any, declared: list, where: str, with_value: bool = True) -> None:
    if not isinstance(items, list) or len(items) != len(declared):
        raise Refused(400, f"{where}: expected a list of {len(declared)}, got {short(items)}")
    for k, (item, dec) in enumerate(zip(items, declared)):
        _dep(item, dec, f"{where}[{k}]", with_value)


def check_request(body: Any, callback_map: dict) -> dict:
    """The callback-map entry a request body addresses, after checking the envelope
    and the component-typed properties; :class:`Refused` otherwise."""
    if not isinstance(body, dict):
        raise Refused(400, f"the body must be a JSON object, got {short(body)}")
    output = body.get("output")
    entry = callback_map.get(output) if isinstance(output, str) and len(output) < 100_000 else None
    if entry is None or "callback" not in entry:
        raise Refused(400, f"no server-side callback has the output {short(output)}")
    declared = split_callback_id(output)
    if isinstance(declared, list):
        _deps(body.get("outputs"), declared, "outputs", with_value=False)
    else:
        _dep(body.get("outputs"), declared, "outputs", with_value=False)
    _deps(body.get("inputs"), entry["inputs"], "inputs")
    state = body.get("state")
    if entry["state"] or state is not None:
        _deps(state, entry["state"], "state")
    changed = body.get("changedPropIds", [])
    if not (isinstance(changed, list) and all(isinstance(c, str) and len(c) <= _MAX_ID_CHARS for c in changed)):
        raise Refused(400, f"changedPropIds: expected a list of property ids, got {short(changed)}")
    return entry


# ----------------------------------------------------------------- background jobs

def _job_response(entry: dict, body: dict) -> flask.Response | None:
    """The response of a background callback whose :func:`before_job` check refuses
    the inputs (None: start the job)."""
    check = job_check(entry)
    if check is None or flask.request.args.get("cacheKey"):
        return None                              # no check, or a poll of a running job
    flat = [i.get("value") for i in body["inputs"] + (body.get("state") or [])]
    args = map_grouping(lambda i: flat[i], entry["inputs_state_indices"])
    try:
        outputs = check(**args) if isinstance(args, dict) else check(*args)
    except Exception:  # noqa: BLE001 — a failing check must not start a job either
        log.exception("the pre-job check of %s failed", body["output"][:80])
        raise Refused(400, "the inputs could not be checked") from None
    if outputs is None:
        return None
    specs = split_callback_id(body["output"])
    specs = specs if isinstance(specs, list) else [specs]
    indices = entry["outputs_indices"]
    response: dict = {}
    for name, value in outputs.items():
        spec = specs[indices[name] if isinstance(indices, dict) else name]
        response.setdefault(spec["id"], {})[spec["property"].split("@")[0]] = value
    return flask.Response(to_json({"multi": True, "response": response}), mimetype="application/json")


def install(dash_app) -> None:
    """Check every callback request of ``dash_app`` (see the module docstring)."""
    route = dash_app.config.routes_pathname_prefix + "_dash-update-component"

    def gate():
        req = flask.request
        if req.method != "POST" or req.path != route:
            return None
        try:
            body = _read_body(flask.current_app.config.get("MAX_CONTENT_LENGTH"))
            entry = check_request(body, dash_app.callback_map)
            return _job_response(entry, body)
        except Refused as exc:
            return flask.Response(f"Bad callback request: {exc}\n", status=exc.status, mimetype="text/plain")

    dash_app.server.before_request(gate)
    dash_app.server.after_request(_session_cookie)


def _session_cookie(response):
    """Give a browser without one its session cookie (a random id, for the length of the
    browser session): the working design and the background jobs are kept under it."""
    from .settings import SESSION_COOKIE, valid_session_id

    if not valid_session_id(flask.request.cookies.get(SESSION_COOKIE)) and not any(
            h.startswith(f"{SESSION_COOKIE}=") for h in response.headers.getlist("Set-Cookie")):
        response.set_cookie(SESSION_COOKIE, secrets.token_hex(16), httponly=True, samesite="Lax")
    return response

