"""The "Save to library" block of the Design and Optimise pages, and the library look-ups
the Design page's ``?library=<id>&version=<n>`` link uses.

:func:`save_block` is one card: the name (prefilled from the design's name), tags (comma
separated), notes, a Save button and a status line ("Saved 'Business jet' as version 3."
or the error, in red, with what to do).  Ids: ``lib-save-<page>-name``, ``-tags``,
``-notes``, ``-button``, ``-status`` and ``-auto`` (the name last filled in
automatically: a name the user typed is never overwritten), ``<page>`` ``design`` or
``optimise``.

* Design: saves the session's working design, the one the page solved last
  (:func:`app.cache.working_design` of the session cookie), kind ``"design"``.
* Optimise: saves the sized design (``opt-design-store``) as kind ``"sized"`` with the
  run's record from ``opt-last`` (``sizing = {"options", "label", "history", "result"}``);
  the button is disabled until a result exists.

The summary is computed from the engine result through the app's result cache
(:func:`app.cache.cached_run`; the design was solved already, so this is a cache read).
Everything from the browser is checked by the library before anything is written
(:class:`app.library.store.LibraryError`); the stores are only read as data.
"""
from __future__ import annotations

import logging
from typing import Any

from dash import Input, Output, State, callback, clientside_callback, dcc, html, no_update

from app import validate
from app.cache import SESSION_COOKIE, cached_run, valid_session_id, working_design
from app.library.store import (
    NAME_MAX_CHARS,
    NOTES_MAX_CHARS,
    Entry,
    LibraryError,
    LibraryUnavailable,
    default_library,
)
from app.library.summary import summarise
from engine.design import SpecError

__all__ = ["PAGES", "save_block", "ids", "suggested_name", "library_design", "sizing_record", "saved_message"]

log = logging.getLogger(__name__)

PAGES = ("design", "optimise")
#: the most iterations a sizing record keeps (the Optimise page allows 10 x its max iterations)
HISTORY_MAX = 5000


def ids(page: str) -> dict[str, str]:
    """The block's element ids on ``page``."""
    return {k: f"lib-save-{page}-{k}" for k in ("name", "tags", "notes", "button", "status", "auto")}


def save_block(page: str) -> html.Section:
    """The "Save to library" card of ``page`` (``"design"`` or ``"optimise"``)."""
    if page not in PAGES:
        raise ValueError(f"page is one of {PAGES}, got {page!r}")
    i = ids(page)
    what = ("the design solved last on this page" if page == "design"
            else "the sized design of the last run, with its options and history")
    return html.Section(className="card lib-save", id=f"lib-save-{page}", children=[
        html.H3("Save to library", className="card-title"),
        html.P(className="hint", children=[
            f"Saves {what} as the next version of its name; the ",
            dcc.Link("Library", href="/library"), " lists, compares and reopens it."]),
        dcc.Store(id=i["auto"], data=None),
        html.Label(className="field", children=[
            html.Span("Name", className="field-label"),
            dcc.Input(id=i["name"], type="text", maxLength=NAME_MAX_CHARS, debounce=False,
                      placeholder="e.g. Business jet", style={"width": "100%"})]),
        html.Label(className="field", children=[
            html.Span("Tags (comma separated)", className="field-label"),
            dcc.Input(id=i["tags"], type="text", maxLength=1000, placeholder="baseline, steered",
                      style={"width": "100%"})]),
        html.Label(className="field", children=[
            html.Span("Notes", className="field-label"),
            dcc.Textarea(id=i["notes"], maxLength=NOTES_MAX_CHARS, placeholder="What changed, and why",
                         style={"width": "100%", "minHeight": "3.5rem"})]),
        html.Button("Save to library", id=i["button"], n_clicks=0, className="button button-primary",
                    disabled=page == "optimise"),
        html.Div(id=i["status"], role="status", className="hint", style={"marginTop": "0.4rem"},
                 children="" if page == "design" else "Run an optimisation first: its sized design is saved."),
    ])


def saved_message(entry: Entry) -> list:
    """The status line of a save: "Saved 'Business jet' as version 3." and a link."""
    return [html.Span(f"Saved '{entry.name}' as version {entry.version}. ", className="lib-save-ok"),
            dcc.Link("Open the library", href="/library")]


def _error(text: str, todo: str = "") -> tuple[list, str]:
    return ([html.Strong("Not saved: "), html.Span(text.rstrip(".") + "."),
             html.Span(f" {todo}" if todo else "", className="alert-note")], "alert lib-save-error")


def _save(name, tags, notes, design, sizing=None) -> tuple[list, str]:
    """Save through the default library: (status children, status class)."""
    try:
        name = validate.text(name, "the name", max_chars=NAME_MAX_CHARS + 100)
        tags = validate.text(tags, "the tags", max_chars=2000)
        notes = validate.text(notes, "the notes", max_chars=NOTES_MAX_CHARS + 100)
    except validate.FormError as exc:
        return _error(str(exc), "Correct it and save again.")
    if not name.strip():
        return _error("the design needs a name", "Type one in the Name box (1-120 characters).")
    try:
        summary = summarise(cached_run(design))
    except SpecError as exc:
        return _error(f"invalid design: {exc}", "Fix the design first.")
    except Exception as exc:  # noqa: BLE001 - the engine failing is the user's message
        log.exception("engine run for the library failed")
        return _error(f"the engine failed on this design ({type(exc).__name__})")
    try:
        entry = default_library().save(name, design, notes=notes or "", tags=tags or "", summary=summary,
                                       sizing=sizing)
    except LibraryError as exc:
        return _error(str(exc), "Correct it and save again.")
    except LibraryUnavailable as exc:
        return _error(str(exc), "Check STEERWING_DATABASE_URL and that the database is running.")
    return saved_message(entry), "notice lib-save-done"


def _design_name(design: Any) -> str | None:
    name = design.get("name") if isinstance(design, dict) else None
    return name.strip()[:NAME_MAX_CHARS] if isinstance(name, str) and name.strip() else None


#: the name the Design page's save block suggests for a design (trimmed, cut at NAME_MAX_CHARS;
#: None without one): the layout's, as the browser's prefill below computes it
suggested_name = _design_name


def _prefill(name: str | None, current: Any, auto: Any):
    """(name value, auto store) : the suggested name, unless the user typed their own."""
    if name is None:
        return no_update, no_update
    if current in (None, "") or current == auto:
        return name, name
    return no_update, name


# ---------------------------------------------------------------- the Design page

_D = ids("design")


# The name box follows the solved design's name until the user types one (:func:`_prefill`,
# in the browser: it needs nothing from the server, and a server round trip on every solve
# costs the page's renderer about 20 ms).  The name is trimmed and cut at NAME_MAX_CHARS.
clientside_callback(
    f"""
    function(current, name, auto) {{
        const nu = window.dash_clientside.no_update;
        const d = current && typeof current === 'object' ? current.design : null;
        const raw = d && typeof d === 'object' && typeof d.name === 'string' ? d.name.trim() : '';
        if (!raw) {{ return [nu, nu]; }}
        const suggested = Array.from(raw).slice(0, {NAME_MAX_CHARS}).join('');
        if (name === null || name === undefined || name === '' || name === auto) {{ return [suggested, suggested]; }}
        return [nu, suggested];
    }}
    """,
    Output(_D["name"], "value"), Output(_D["auto"], "data"),
    Input("design-current", "data"), State(_D["name"], "value"), State(_D["auto"], "data"))


@callback(Output(_D["status"], "children"), Output(_D["status"], "className"),
          Input(_D["button"], "n_clicks"),
          State(_D["name"], "value"), State(_D["tags"], "value"), State(_D["notes"], "value"),
          prevent_initial_call=True)
def _save_design(n_clicks, name, tags, notes):
    """Save the session's working design (the design the page solved last)."""
    if not n_clicks:
        return no_update, no_update
    try:
        import flask

        sid = flask.request.cookies.get(SESSION_COOKIE)
    except RuntimeError:
        sid = None
    design = working_design(sid) if valid_session_id(sid) else None
    if design is None:
        return _error("there is no solved design in this browser session yet",
                      "Wait for the results to appear (or fix the inputs), then save.")
    return _save(name, tags, notes, design)


# ---------------------------------------------------------------- the Optimise page

_O = ids("optimise")


def sizing_record(last: Any) -> dict | None:
    """The sizing record kept with a sized result, from the Optimise page's ``opt-last``
    store (``{"res": result, "label": ..., "options": ...}``): ``options`` (the run's
    sizing options, when the page records them), ``label`` (the run in words), ``history``
    (one row per SLSQP iteration, weights in lb) and ``result`` (converged, feasible,
    iterations, weight in lb, active constraints, message, run time in s).  None when the
    store holds no result."""
    if not isinstance(last, dict) or not isinstance(last.get("res"), dict):
        return None
    res = last["res"]
    history = res.get("history")
    if not isinstance(history, list) or len(history) > HISTORY_MAX:
        return None
    label = last.get("label") if isinstance(last.get("label"), str) else ""
    options = last.get("options") if isinstance(last.get("options"), dict) else None
    result = {k: res.get(k) for k in ("converged", "feasible", "iterations", "message", "active", "seconds")}
    result["weight_lb"] = res.get("weight")
    result["weight_breakdown_lb"] = res.get("weight_breakdown")
    return {"options": options, "label": label[:2000], "history": history, "result": result}


@callback(Output(_O["button"], "disabled"), Output(_O["name"], "value"), Output(_O["auto"], "data"),
          Output(_O["status"], "children", allow_duplicate=True),
          Output(_O["status"], "className", allow_duplicate=True),
          Input("opt-design-store", "data"), State(_O["name"], "value"), State(_O["auto"], "data"),
          prevent_initial_call="initial_duplicate")
def _enable_optimise(design, name, auto):
    """Save is enabled once a sized design exists; the name suggests the sized design's
    ("<design> (sized)")."""
    if not isinstance(design, dict) or design.get("kind") != "wing":
        return True, no_update, no_update, "Run an optimisation first: its sized design is saved.", "hint"
    base = _design_name(design)
    if base and "sized" not in base.lower():            # the optimiser names its designs "... (sized)"
        base = f"{base} (sized)"[:NAME_MAX_CHARS]
    value, auto = _prefill(base, name, auto)
    return False, value, auto, "", "hint"


@callback(Output(_O["status"], "children"), Output(_O["status"], "className"),
          Input(_O["button"], "n_clicks"),
          State(_O["name"], "value"), State(_O["tags"], "value"), State(_O["notes"], "value"),
          State("opt-design-store", "data"), State("opt-last", "data"),
          prevent_initial_call=True)
def _save_sized(n_clicks, name, tags, notes, design, last):
    """Save the sized design with its sizing record (kind "sized")."""
    if not n_clicks:
        return no_update, no_update
    if not isinstance(design, dict):
        return _error("there is no sized design yet", "Run an optimisation, then save its result.")
    sizing = sizing_record(last)
    if sizing is None:
        return _error("the run's record (options and history) is missing",
                      "Run the optimisation again in this tab, then save.")
    return _save(name, tags, notes, design, sizing=sizing)


# ---------------------------------------------------------------- opening a library design

def library_design(design_id: Any, version: Any = None) -> tuple[dict | None, str | None]:
    """(design, None) of the library link ``?library=<id>&version=<n>`` (version absent:
    the newest), or (None, message) when the link is bad, the design is gone or the
    library cannot be read."""
    def whole(v: Any) -> int | None:
        if isinstance(v, str) and v.strip().isdigit() and len(v.strip()) < 10:
            return int(v.strip())
        return None
    did = whole(design_id)
    ver = None if version in (None, "") else whole(version)
    if did is None or did < 1 or (version not in (None, "") and (ver is None or ver < 1)):
        return None, "The library link is damaged (library=<id>&version=<n>, whole numbers)."
    try:
        entry = default_library().get(did, ver)
    except KeyError as exc:
        return None, f"Not in the library: {exc.args[0] if exc.args else exc}. It may have been deleted."
    except (LibraryError, LibraryUnavailable) as exc:
        return None, f"The library could not be read: {exc}."
    return entry.design, None
