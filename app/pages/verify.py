"""Verify page: the Ritz wing against its CalculiX shell twin (:func:`engine.fem.compare.compare`).

Pick the design to verify (``verify-source``: the Design page's current design, the
Optimise page's last sized design, or a wing preset of ``verify-preset``), an FE element
size and a number of modes, and Run: a background callback (the app's
``DiskcacheManager``) runs CalculiX, then the Ritz side, then matches the modes by shape
(MAC).  The page shows a header naming what was verified (the design's name, where it
came from, its short hash and its Ritz weight), the frequencies side by side
(differences beyond 5 % highlighted), a grouped bar chart of them, the tip deflections
per load case, the masses and the run times (the views are :mod:`app.verify_views`).
Without ``ccx`` on the PATH the page says so and Run is disabled.

The current and sized designs: the Design page keeps its working design in its
``design-current`` store and the Optimise page its sized design in ``opt-design-store``;
both are in-memory stores of their own page's layout, so they are gone once the user
navigates here.  This module therefore mirrors them (two client-side callbacks on those
stores, which write nothing to them) into the browser tab's ``sessionStorage`` under
the keys of this page's session stores ``verify-current-design`` (``{"design", "hash"}``
as the Design page holds it) and ``verify-sized-design`` (``{"design"}``), which read
them back when the page mounts.  An empty source (no design yet in this tab) refuses
Run with the message in ``verify-error``.

Whole-wing buckling (``verify-buckling``, of the load case ``verify-buckling-case``,
one of the chosen design's load cases): when on, the same job runs
``engine.fem.wing_buckling.compare_buckling`` after the modal comparison and fills the
buckling card (``verify-buckling-card``: the FE factors with their critical points
against the Ritz panel factors, ``verify-buckling-table``, and their planform scatter,
``verify-buckling-fig``).  The option is disabled, with a note
(``verify-buckling-note``), when that module is missing.  A buckling failure is shown in
the buckling card; the modal results stay.

Run's inputs are checked in the request, before a background job starts
(:func:`app.gate.before_job`): the source one of the offered ones, a preset one of the
list, a stored design that fits :data:`STORED` and :data:`engine.design` validates
(at most :data:`app.designs.files.MAX_JSON_BYTES` of JSON, a wing), the element size
and modes within their ranges, an FE mesh of at most :data:`MAX_FE_CELLS` cells per skin
(planform area / element size²), the buckling case one of the design's load cases;
without ``ccx`` no job starts.

Stable ids: ``verify-source``, ``verify-preset``, ``verify-element-size``,
``verify-modes``, ``verify-run``, ``verify-cancel``, ``verify-status``,
``verify-table``, ``verify-freq-fig``, ``verify-error``; also ``verify-static-table``,
``verify-summary``, ``verify-source-note``, ``verify-header`` (``verify-header-name``,
``verify-header-detail``), ``verify-current-design``, ``verify-sized-design``,
``verify-buckling``, ``verify-buckling-case``, ``verify-buckling-note``,
``verify-buckling-card``, ``verify-buckling-wrap``, ``verify-buckling-table``,
``verify-buckling-fig``.
"""
from __future__ import annotations

import importlib
import json
import logging
import math
import shutil
import time

import dash
from dash import Input, Output, State, callback, clientside_callback, dcc, html, no_update

from app import gate, jobs, validate
from app.components import card as _card
from app.components import field as _field
from app.components import persisted
from app.designs.files import MAX_JSON_BYTES
from app.designs.presets import wing_presets
from app.forms import FormError, number, refused, whole
from app.validate import ANY, Maybe, Obj
from app.verify_views import (
    HIGHLIGHT_PCT,  # noqa: F401  (part of the page's interface)
    buckling_view,
    empty_freq_figure,
    error_box,
    freq_figure,
    freq_table,
    header,
    static_table,
    summary,
)
from engine.design import SpecError

log = logging.getLogger(__name__)


DEFAULT_PRESET = "henson-trapezoidal-plate"
ELEMENT_SIZE_DEFAULT, ELEMENT_SIZE_MIN, ELEMENT_SIZE_MAX = 6, 2, 24
MODES_DEFAULT, MODES_MIN, MODES_MAX = 6, 1, 20
#: the largest FE mesh: planform area / element size² per skin (every preset fits at 2 in)
MAX_FE_CELLS = 4000
BUCKLING_FACTORS = 5
CCX_HINT = "apt-get install calculix-ccx"

#: the design sources of ``verify-source``: value -> (radio label, header label)
SOURCES = {
    "current": ("Current design (Design page)", "current design (Design page)"),
    "sized": ("Last sized design (Optimise page)", "last sized design (Optimise page)"),
    "preset": ("Preset", "preset"),
}
DEFAULT_SOURCE = "preset"
#: the mirrored stores (``verify-current-design``, ``verify-sized-design``)
STORED = Obj({"design": Obj({"kind": "wing"}, extra=True, required=("kind",)), "hash": Maybe(ANY)},
             required=("design",))
EMPTY_SOURCE = {
    "current": ("there is no current design in this browser tab yet: open the Design page, "
                "set up the wing there, then come back"),
    "sized": ("there is no sized design in this browser tab yet: run the Optimise page "
              "first (its last sized design is verified here)"),
}
BUCKLING_MODULE = "engine.fem.wing_buckling"


def ccx_path() -> str | None:
    return shutil.which("ccx")


def buckling_function():
    """``engine.fem.wing_buckling.compare_buckling``, or None while that module (or the
    function) is missing."""
    try:
        module = importlib.import_module(BUCKLING_MODULE)
    except ImportError:
        return None
    fn = getattr(module, "compare_buckling", None)
    return fn if callable(fn) else None


def check_inputs(preset, element_size, n_modes) -> tuple[str, float, int]:
    """The validated (preset, element size in in, modes): the preset one of the list,
    the size from ELEMENT_SIZE_MIN to ELEMENT_SIZE_MAX in, the modes a whole number from
    MODES_MIN to MODES_MAX; :class:`FormError` otherwise."""
    if not isinstance(preset, str) or preset not in wing_presets():
        raise FormError("choose a wing preset")
    h, n = _size_and_modes(element_size, n_modes)
    return preset, h, n


def _size_and_modes(element_size, n_modes) -> tuple[float, int]:
    try:
        h = number(element_size, "element size", "in", ELEMENT_SIZE_MIN, ELEMENT_SIZE_MAX)
    except FormError as exc:
        raise FormError(f"{exc} (element sizes are between {ELEMENT_SIZE_MIN} and {ELEMENT_SIZE_MAX} in)") from None
    n = whole(n_modes, MODES_MIN, MODES_MAX, "number of modes")
    return h, n


# ---------------------------------------------------------------- the design

def _stored_design(source: str, stored) -> dict:
    """The design dict of a mirrored store; FormError when empty or malformed."""
    if not stored:
        raise FormError(EMPTY_SOURCE[source])
    miss = validate.mismatch(stored, STORED, "the stored design")
    if miss:
        raise FormError(f"the {SOURCES[source][1]} in this browser tab cannot be read ({miss})")
    return stored["design"]


def resolve_design(source, preset=None, current=None, sized=None) -> tuple[dict, dict]:
    """``(design dict, label)`` of the chosen source: ``label`` has the design's
    ``name``, the ``source_label`` for the header and the short ``hash``.  The design
    is a wing the engine validates (``SpecError`` otherwise) of at most MAX_JSON_BYTES
    of JSON; :class:`FormError` for an empty source or a bad choice."""
    import engine.design
    import engine.design.presets

    source = validate.choice(source, SOURCES, "design to verify")
    if source == "preset":
        if not isinstance(preset, str) or preset not in wing_presets():
            raise FormError("choose a wing preset")
        design = engine.design.presets.load_design(preset)
        where = f"preset {preset}"
    else:
        design = _stored_design(source, current if source == "current" else sized)
        where = SOURCES[source][1]
    try:
        text = json.dumps(design, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError):
        raise FormError(f"the {where} is not a JSON design file") from None
    if len(text.encode("utf-8")) > MAX_JSON_BYTES:
        raise FormError(f"the {where} is larger than {MAX_JSON_BYTES} bytes of JSON")
    try:
        parsed = engine.design.from_dict(design)
    except SpecError:
        raise
    except Exception:  # noqa: BLE001 — a forged store: never an exception's text
        raise FormError(f"the {where} could not be read as a wing design file") from None
    if getattr(parsed, "kind", None) != "wing":
        raise FormError(f"the {where} is not a wing design")
    name = design.get("name")
    name = name.strip() if isinstance(name, str) and name.strip() else "wing"
    label = {"name": name if len(name) <= 80 else name[:79] + "…",
             "source": source, "source_label": where,
             "hash": engine.design.design_hash(design)[:8]}
    return design, label


def buckling_cases(design: dict) -> tuple[list[str], str | None]:
    """``(load cases, reason)`` for whole-wing buckling of a validated wing design: the
    cases ``compare_buckling`` accepts (the design's load cases, and its rigid aero loads
    with a flight condition: ``wing_buckling.case_names``), and why the design cannot be
    buckled (None when it can: skin panels need a built-up or core wing with two or more
    spars, and a case to load them)."""
    import engine.design

    st = engine.design.from_dict(design).structure
    if st.kind == "solid" or st.spars is None or st.spars.count < 2:
        return [], "no skin panels to buckle (whole-wing buckling needs two or more spars)"
    try:
        module = importlib.import_module(BUCKLING_MODULE)
        names = list(module.case_names(design))
    except (ImportError, AttributeError):
        names = [c.get("name") for c in design.get("load_cases") or [] if isinstance(c, dict)]
    names = [n for n in names if isinstance(n, str)]
    return names, None if names else "no load cases to buckle under"


def _mesh_cells(design: dict, h: float) -> tuple[float, float]:
    """(cells per skin, planform area in²) of the FE mesh of ``design`` at size ``h``."""
    import engine.design
    from engine.geometry.planform import Planform

    pf = Planform.from_dict(dict(engine.design.from_dict(design).planform))
    return pf.area / (h * h), pf.area


def check_run(source, preset, element_size, n_modes, current=None, sized=None,
              buckling=None, buckling_case=None) -> tuple[dict, dict, float, int, str | None]:
    """Run's inputs: ``(design, label, element size, modes, buckling case or None)``
    with CalculiX on the PATH; FormError / SpecError otherwise."""
    if ccx_path() is None:
        raise FormError(f"CalculiX (ccx) is not on the PATH ({CCX_HINT})")
    design, label = resolve_design(source, preset, current, sized)
    h, n = _size_and_modes(element_size, n_modes)
    cells, area = _mesh_cells(design, h)
    if cells > MAX_FE_CELLS:
        h_min = math.ceil(10 * math.sqrt(area / MAX_FE_CELLS)) / 10
        raise FormError(f"an element size of {h:g} in gives about {cells:.0f} elements per skin on "
                        f"this wing's {area:.0f} in² planform, more than the page's {MAX_FE_CELLS}: "
                        f"choose an element size of at least {h_min:g} in")
    case = None
    if validate.choices(buckling, ["on"], "whole-wing buckling"):
        if buckling_function() is None:
            raise FormError(f"whole-wing buckling is not available ({BUCKLING_MODULE} is missing)")
        names, reason = buckling_cases(design)
        if reason:
            raise FormError(f"the {label['source_label']} has {reason}")
        case = validate.choice(buckling_case, names, "buckling load case")
    return design, label, h, n, case


def _refused(exc: Exception) -> dict:
    return refused(exc, "Invalid design:", "The comparison failed:")


def _check_before_job(n_clicks, preset, element_size, n_modes, source=DEFAULT_SOURCE,
                      current=None, sized=None, buckling=None, buckling_case=None):
    """Run's inputs checked in the request, before a background job starts
    (:func:`app.gate.before_job`): the page's error for bad inputs, else None."""
    try:
        check_run(source, preset, element_size, n_modes, current, sized, buckling, buckling_case)
    except (FormError, SpecError) as exc:
        return _refused(exc)
    return None


# ------------------------------------------------------------------------- layout

def _buckling_block(available: bool) -> html.Div:
    return html.Div(className="verify-buckling-block", children=[
        dcc.Checklist(id="verify-buckling", value=[], className="check-col", options=[{
            "label": " Whole-wing buckling (CalculiX *BUCKLE) of load case", "value": "on",
            "disabled": not available}]),
        dcc.Dropdown(id="verify-buckling-case", options=[], value=None, clearable=False,
                     disabled=not available, placeholder="load case"),
        html.P(id="verify-buckling-note", className="hint", children=(
            "After the modes, the same job runs CalculiX's buckling step on the shell twin "
            "under the chosen load case and compares it with the Ritz skin-panel buckling."
            if available else
            f"Whole-wing buckling needs {BUCKLING_MODULE}, which this installation does not "
            "have yet: the option is disabled.")),
    ])


def _form(have_ccx: bool, have_buckling: bool) -> html.Div:
    presets = wing_presets()
    default = DEFAULT_PRESET if DEFAULT_PRESET in presets else (presets[0] if presets else None)
    ccx_note = (html.P(["CalculiX: ", html.Code(ccx_path())], className="hint") if have_ccx else
                html.Div(id="verify-no-ccx", className="alert", role="alert", children=[
                    html.Strong("CalculiX is needed."),
                    html.Span(["This page compares the Ritz model with a CalculiX shell model, "
                               "and the solver ccx is not on the PATH. Install it (Debian: ",
                               html.Code(CCX_HINT), ") and reload the page."]),
                ]))
    return html.Div(className="form", children=[
        dcc.Store(id="verify-current-design", storage_type="session"),
        dcc.Store(id="verify-sized-design", storage_type="session"),
        # the tab's last finished comparison (sessionStorage): shown again on coming back
        dcc.Store(id="verify-last", storage_type="session"),
        *jobs.components("verify"),
        _card("Design to verify",
              dcc.RadioItems(id="verify-source", value=DEFAULT_SOURCE, className="check-col",
                             options=[{"label": f" {lab}", "value": v} for v, (lab, _) in SOURCES.items()]),
              _field("Wing preset", "", dcc.Dropdown(
                  id="verify-preset", options=[{"label": n, "value": n} for n in presets],
                  value=default, clearable=False)),
              html.P(id="verify-source-note", className="hint")),
        _card("Comparison",
              html.Div(className="field-grid", children=[
                  _field("Element size", "in", dcc.Input(
                      id="verify-element-size", type="number", value=ELEMENT_SIZE_DEFAULT,
                      min=ELEMENT_SIZE_MIN, max=ELEMENT_SIZE_MAX, step="any",
                      className="num-input", style={"width": "100%"})),
                  _field("Modes", "", dcc.Input(
                      id="verify-modes", type="number", value=MODES_DEFAULT,
                      min=MODES_MIN, max=MODES_MAX, step=1,
                      className="num-input", style={"width": "100%"})),
              ]),
              html.P(f"FE shell element size {ELEMENT_SIZE_MIN}–{ELEMENT_SIZE_MAX} in: smaller "
                     "is more accurate and slower (CalculiX runs for seconds to minutes).",
                     className="hint"),
              _buckling_block(have_buckling),
              ccx_note),
        html.Div(className="run-bar", children=[   # Run and status stay in view
            html.Div(className="actions", children=[
                html.Button("Run", id="verify-run", n_clicks=0, disabled=not have_ccx,
                            className="button button-primary"),
                html.Button("Cancel", id="verify-cancel", n_clicks=0, disabled=True,
                            className="button"),
            ]),
            html.Div(id="verify-status", className="verify-status", role="status",
                     children="Ready." if have_ccx else "CalculiX (ccx) not found: Run is disabled."),
        ]),
    ])


def layout(**_query) -> html.Div:
    have_ccx = ccx_path() is not None
    return html.Div(className="page verify-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Verify: Ritz against CalculiX"),
            html.P(className="lead", children=(
                "The Ritz equivalent-plate model of a wing (the Design page's current design, "
                "the Optimise page's last sized design or a preset) against a CalculiX shell "
                "model of the same wing. FE modes are matched to Ritz modes by shape (MAC); "
                "difference = 100 (f_Ritz − f_FE) / f_FE.")),
        ]),
        html.Div(className="panel-layout", children=[
            html.Aside(persisted(_form(have_ccx, buckling_function() is not None)), className="sidebar"),
            html.Div(className="results main", children=[
                html.Div(id="verify-error", className="alert", role="alert", hidden=True),
                html.Div(id="verify-header", className="verify-header",
                         children=html.P(NO_COMPARISON, className="hint")),
                html.Div(id="verify-summary", className="summary"),
                html.Div(className="two-col", children=[
                    _card("Natural frequencies", html.Div(id="verify-table-wrap", children=
                          html.P("No result yet.", className="hint"))),
                    _card("FE vs Ritz", dcc.Graph(id="verify-freq-fig", figure=empty_freq_figure(),
                                                  config={"displaylogo": False}),
                          class_name="figure-card"),
                ]),
                _card("Tip deflections per load case", html.Div(id="verify-static-wrap", children=
                      html.P("No result yet.", className="hint"))),
                _card("Whole-wing buckling", html.Div(id="verify-buckling-wrap"),
                      id="verify-buckling-card", hidden=True),
            ]),
        ]),
    ])


# ------------------------------------------------------------------------ the job

#: seconds between the elapsed-time updates of a running CalculiX job
TICK_S = 1.0


def with_elapsed(work, say, what: str):
    """``work()`` in a thread while ``say`` reports "<what>… <n> s" every TICK_S (a 31 s
    CalculiX run showed nothing but its first message); its result, or its exception."""
    import concurrent.futures

    t0 = time.perf_counter()
    say(f"{what}…")
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        job = pool.submit(work)
        while True:
            try:
                return job.result(timeout=TICK_S)
            except concurrent.futures.TimeoutError:
                say(f"{what}… {time.perf_counter() - t0:.0f} s")


def run_comparison(design: dict, element_size: float, n_modes: int, progress=None,
                   name: str = "the wing") -> dict:
    """compare() of a design in stages (CalculiX, Ritz, matching), reporting each."""
    import engine.design
    from engine.fem.calculix_wing import solve_wing
    from engine.fem.compare import compare, ritz_side

    say = progress or (lambda _msg: None)
    engine.design.from_dict(design)  # SpecError before ccx runs
    t0 = time.perf_counter()
    fe = with_elapsed(lambda: solve_wing(design, element_size, n_modes=n_modes), say,
                      f"Running CalculiX on {name} (element size {element_size:g} in, {n_modes} modes)")
    say(f"CalculiX done in {time.perf_counter() - t0:.1f} s; solving the Ritz model…")
    ritz = ritz_side(design, n_modes)
    say("Matching the modes (MAC) and comparing the static cases…")
    return compare(design, element_size, n_modes=n_modes, fe=fe, ritz=ritz)


def run_buckling(design: dict, element_size: float, case: str, progress=None) -> dict:
    """``compare_buckling`` of one load case (CalculiX *BUCKLE against the Ritz panels)."""
    fn = buckling_function()
    if fn is None:
        raise RuntimeError(f"{BUCKLING_MODULE} is not available")
    return with_elapsed(lambda: fn(design, element_size, case=case, n_factors=BUCKLING_FACTORS, threads=2),
                        progress or (lambda _msg: None),
                        f"Whole-wing buckling: CalculiX *BUCKLE of load case {case} (element size "
                        f"{element_size:g} in)")


# ---------------------------------------------------------------------- callbacks

#: the outputs of a run, by name (also those a page re-attaching to its job restores)
RUN_OUTPUTS = dict(
    table=Output("verify-table-wrap", "children"),
    header=Output("verify-header", "children"),
    figure=Output("verify-freq-fig", "figure"),
    static=Output("verify-static-wrap", "children"),
    summary=Output("verify-summary", "children"),
    buckling=Output("verify-buckling-wrap", "children"),
    buckling_hidden=Output("verify-buckling-card", "hidden"),
    error=Output("verify-error", "children"),
    error_hidden=Output("verify-error", "hidden"),
    status=Output("verify-status", "children"),
    last=Output("verify-last", "data"),
)
#: the progress outputs of a run, in order
RUN_PROGRESS = [Output("verify-status", "children"), Output("verify-error", "hidden")]


@callback(
    output=RUN_OUTPUTS,
    inputs=dict(n_clicks=Input("verify-run", "n_clicks")),
    state=dict(preset=State("verify-preset", "value"),
               element_size=State("verify-element-size", "value"),
               n_modes=State("verify-modes", "value"),
               source=State("verify-source", "value"),
               current=State("verify-current-design", "data"),
               sized=State("verify-sized-design", "data"),
               buckling=State("verify-buckling", "value"),
               buckling_case=State("verify-buckling-case", "value")),
    background=True,
    running=[(Output("verify-run", "disabled"), True, False),
             (Output("verify-cancel", "disabled"), False, True)],
    progress=RUN_PROGRESS,
    cancel=[Input("verify-cancel", "n_clicks")],
    prevent_initial_call=True,
)
@gate.before_job(_check_before_job)
@jobs.recorded("verify")
def _run(set_progress, n_clicks, preset, element_size, n_modes, source=DEFAULT_SOURCE,
         current=None, sized=None, buckling=None, buckling_case=None):
    keep = dict(header=no_update, table=no_update, figure=no_update, static=no_update,
                summary=no_update, buckling=no_update, buckling_hidden=no_update)
    t0 = time.perf_counter()

    def say(msg):
        set_progress((msg, True))       # the job has started: a previous error is stale

    label = None
    try:
        design, label, h, n, case = check_run(source, preset, element_size, n_modes, current,
                                              sized, buckling, buckling_case)
        result = run_comparison(design, h, n, progress=say, name=label["name"])
    except (FormError, SpecError) as exc:
        return {**keep, **_refused(exc)}
    except Exception as exc:  # noqa: BLE001  (ccx failure, parse errors, ...)
        log.exception("verify %s failed", label["name"] if label else validate.short(preset))
        return {**keep, **_refused(exc)}
    out = dict(header=header(label, result, h, n), table=freq_table(result),
               figure=freq_figure(result), static=static_table(result), summary=summary(result),
               buckling=None, buckling_hidden=True, error=None, error_hidden=True)
    what = f"{label['name']} ({label['source_label']}), element size {h:g} in, {n} modes"
    if case is not None:
        try:
            out["buckling"] = buckling_view(run_buckling(design, h, case, progress=say), design)
            what += f", buckling of {case}"
        except Exception as exc:  # noqa: BLE001  (the modal results stay)
            if isinstance(exc, SpecError):          # the design cannot be buckled as asked
                box = error_box("Whole-wing buckling refused the design: ", str(exc))
            else:
                log.exception("verify buckling of %s failed", label["name"])
                box = error_box("The buckling comparison failed: ", f"{type(exc).__name__}: {exc}")
            out["buckling"] = html.Div(id="verify-buckling-error", className="alert", role="alert",
                                       children=box)
            what += " (the buckling comparison failed)"
        out["buckling_hidden"] = False
    out["status"] = f"Done in {time.perf_counter() - t0:.1f} s: {what}."
    out["last"] = {k: out[k] for k in LAST_KEYS}
    return out


#: the results header of a page that has shown no comparison yet
NO_COMPARISON = "No comparison yet."
#: the outputs of a finished comparison kept for the tab (``verify-last``)
LAST_KEYS = ("header", "table", "figure", "static", "summary", "buckling", "buckling_hidden", "status")


@callback(Output("verify-header", "children", allow_duplicate=True),
          Output("verify-table-wrap", "children", allow_duplicate=True),
          Output("verify-freq-fig", "figure", allow_duplicate=True),
          Output("verify-static-wrap", "children", allow_duplicate=True),
          Output("verify-summary", "children", allow_duplicate=True),
          Output("verify-buckling-wrap", "children", allow_duplicate=True),
          Output("verify-buckling-card", "hidden", allow_duplicate=True),
          Output("verify-status", "children", allow_duplicate=True),
          Input("verify-last", "modified_timestamp"), State("verify-last", "data"),
          State("verify-header", "children"), prevent_initial_call="initial_duplicate")
def _restore_last(ts, last, header):
    """Back on the page (or after a reload): the tab's last finished comparison, as it was
    shown, its status saying so; nothing when the stored one does not fit."""
    # only onto the empty page (a run writing the store finds its own results shown)
    props = header.get("props") if isinstance(header, dict) else None
    empty = isinstance(props, dict) and props.get("children") == NO_COMPARISON
    if not empty or not isinstance(last, dict) or any(k not in last for k in LAST_KEYS):
        raise dash.exceptions.PreventUpdate
    values = [last[k] for k in LAST_KEYS]
    values[-1] = f"{last['status']}{jobs.SHOWN_AGAIN}"
    return tuple(values)


# back on the page while a run goes on (or after a reload): its progress, polled to the end;
# a finished run's outputs
jobs.restore_callback("verify", outputs=RUN_OUTPUTS, progress=RUN_PROGRESS, run="verify-run",
                      cancel="verify-cancel", status="verify-status")


@callback(Output("verify-status", "children", allow_duplicate=True),
          Input("verify-cancel", "n_clicks"), prevent_initial_call=True)
def _cancelled(n_clicks):
    return "Cancelled." if n_clicks else no_update


@callback(
    Output("verify-preset", "disabled"),
    Output("verify-source-note", "children"),
    Output("verify-buckling-case", "options"),
    Output("verify-buckling-case", "value"),
    Input("verify-source", "value"),
    Input("verify-preset", "value"),
    Input("verify-current-design", "data"),
    Input("verify-sized-design", "data"),
    State("verify-buckling-case", "value"),
)
def _source_view(source, preset, current, sized, case):
    """What the chosen source holds (a note) and its load cases for the buckling menu."""
    source = validate.picked(source, SOURCES, DEFAULT_SOURCE)
    try:
        design, label = resolve_design(source, preset, current, sized)
    except FormError as exc:
        text = str(exc)
        return source != "preset", text[:1].upper() + text[1:] + ".", [], None
    except SpecError as exc:
        return source != "preset", f"Invalid design: {exc}", [], None
    names, reason = buckling_cases(design)
    note = (f"{label['name']} · design {label['hash']}" + ("" if source == "preset" else
            f" · the {label['source_label']} of this browser tab"))
    if reason and buckling_function() is not None:
        note += f" · {reason}"
    return (source != "preset", note, [{"label": n, "value": n} for n in names],
            validate.picked(case, names, names[0] if names else None))


# The Design and Optimise pages keep their designs in memory stores of their own
# layouts; these client-side callbacks (they change nothing there: no_update) mirror
# them into this tab's sessionStorage under this page's session-store ids.
_MIRROR_JS = """
function(data) {
    try {
        if (data !== null && data !== undefined) {
            window.sessionStorage.setItem('%(key)s', JSON.stringify(%(value)s));
            window.sessionStorage.setItem('%(key)s-timestamp', Date.now());
        }
    } catch (e) { /* storage full or disabled: nothing to mirror */ }
    return window.dash_clientside.no_update;
}
"""
clientside_callback(_MIRROR_JS % {"key": "verify-current-design", "value": "data"},
                    Output("design-current", "modified_timestamp", allow_duplicate=True),
                    Input("design-current", "data"), prevent_initial_call=True)
clientside_callback(_MIRROR_JS % {"key": "verify-sized-design", "value": "{design: data}"},
                    Output("opt-design-store", "modified_timestamp", allow_duplicate=True),
                    Input("opt-design-store", "data"), prevent_initial_call=True)


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/verify", name="Verify", order=20, title="steerwing · verify",
    description=("The Ritz equivalent plate of a wing (the current design, the last sized "
                 "design or a preset) against its CalculiX shell model: frequencies, mode "
                 "matching (MAC), tip deflections, masses, whole-wing buckling."),
    layout=layout,
)
