"""Trades page: a matrix of sizing cases of one wing (:mod:`engine.sizing.trade`) as a table.

Either a preset matrix (``henson-table-6-3``: the dissertation's Table 6-3, 18 cases;
about 30 s at Ritz order 8 with two processes, order 6 is a quick run) or a user sweep
built on the page: laminate families x numbers of layers (x spar counts), on one wing
preset, with one constraint set and loads (trimmed load factors on rigid or elastic
vortex-lattice loads, the matrix key ``aero_loads``; a preset keeps its own).  The
matrix runs in a background callback
(the app's ``DiskcacheManager``) through :func:`engine.sizing.trade.run_matrix`; the progress
bar and the table fill case by case, Cancel stops the job.

The table is sortable and filterable (filters are not case-sensitive: "vat" finds VAT);
its headers come from :func:`engine.sizing.trade.header` (one unit each, the same
headers as the CSV): the spar and rib counts, the skin weight (what the sizing
minimises) beside the structural weight of the sized design (skins + spars + ribs +
core), the constraint maxima, the minimum panel-buckling factor, the angle of attack of
each aerodynamic case as a numeric column of its own.  Minus signs on screen are ``−``
(U+2212: the table's number format and the chart's), the files keep ASCII ``-``.  The
first column opens the row's sized design on the Design page (``/design?d=<token>``,
the Optimise page's "Apply to Design page" link).  The chart shows the rows the table
shows, filtered and sorted as on screen (``derived_virtual_data``): per case the skins
coloured by laminate (hatched: not converged / infeasible) and the spars, ribs and core
stacked on top.  An identical matrix (same canonical matrix, same engine) comes from a
disk cache of trade tables (:func:`app.trades_views.run_cached`); a Run whose matrices
are all there is answered in the request, without a background job.  "Export CSV" downloads
:func:`engine.sizing.trade.to_csv` (a header block with the matrix, design, Ritz order,
loads and engine version above the table; text cells neutralised against spreadsheet
formula injection), "Export JSON" :func:`engine.sizing.trade.to_json` (with each row's
sized design), both named ``<design>_<matrix>_<date>_<hash>``
(:func:`engine.sizing.trade.file_stem`).  The views are in :mod:`app.trades_views`.

Every value from the browser is checked before use (:mod:`app.validate`): the matrix
and the wing preset against the lists the page offers, the families, layers,
constraints, aero loads and thickness order against their option sets, the numbers
against their ranges, the row and metadata stores and the table's shown rows against
:data:`app.trades_views.ROWS`, ``META`` and ``SHOWN``; a bad Run is refused in the
request, before a background job starts (:func:`app.gate.before_job`).

Stable ids: ``trade-preset``, ``trade-order``, ``trade-run``, ``trade-cancel``,
``trade-progress``, ``trade-table``, ``trade-fig``, ``trade-export``; also
``trade-status``, ``trade-error``, ``trade-design``, ``trade-families``,
``trade-layers``, ``trade-spars``, ``trade-constraints``, ``trade-load-factors``,
``trade-aero-loads``, ``trade-nt``, ``trade-processes``, ``trade-download``,
``trade-store``, ``trade-meta``, ``trade-export-json``; the table's link column
``open``.
"""
from __future__ import annotations

import logging
import os
import time

import dash
from dash import Input, Output, State, callback, dash_table, dcc, html, no_update

import engine.design.matrix as M
import engine.sizing.trade as T
from app import forms, gate, jobs, settings, validate
from app import trades_views as V
from app.components import card as _card
from app.components import field as _field
from app.components import persisted
from app.designs.presets import wing_presets
from app.forms import FormError, refused, whole
from app.trades_views import MAX_CASES, ROWS, columns, empty_figure, label, table_rows, weight_figure
from engine.design import SpecError

log = logging.getLogger(__name__)


SWEEP = "__sweep__"
DEFAULT_MATRIX = "henson-table-6-3"
DEFAULT_DESIGN = "business-jet"
ORDER_DEFAULT, ORDER_MIN, ORDER_MAX = 6, 3, 12
FAMILIES = ("UD", "UDrot", "VAT")
LAYERS = (1, 4)                       # layers per skin the sweep offers
THICKNESS_ORDERS = (2, 3)
CONSTRAINTS = [("strain", "Strain"), ("flutter", "Flutter (surrogate)"), ("flutter_speed", "Flutter speed (p-k)"),
               ("ply_percent", "Ply percentages (4 layers)"), ("buckling", "Panel buckling")]
MAX_PROCESSES = max(1, min(4, os.cpu_count() or 1))
AERO_LOADS = ("rigid", "elastic")
SWEEP_LABEL = "user-sweep"            # the sweep's name in the metadata and the file names
__all__ = ["MAX_CASES", "ROWS", "build_matrices", "columns", "empty_figure", "label", "table_rows",
           "weight_figure"]


def matrix_options() -> list[dict]:
    out = []
    for name in M.trade_names():
        try:
            n = len(M.load_matrix(name).get("cases", []))
        except (OSError, ValueError):
            continue
        out.append({"label": f"{name} ({n} cases)", "value": name})
    return out + [{"label": "User sweep (below)", "value": SWEEP}]


def parse_load_factors(text) -> list[float]:
    """The sweep's load factors as a list (`app.forms.parse_load_factors`)."""
    return list(forms.parse_load_factors(text))


def parse_spars(text) -> list[int | None]:
    """``"2, 3"`` -> ``[2, 3]``; empty -> ``[None]`` (the design's spars)."""
    text = validate.text(text, "spar counts", max_chars=2000)
    if not text.strip():
        return [None]
    out = []
    for part in text.split(","):
        if part.strip():
            out.append(whole(part.strip(), 2, 8, "spar count"))
    return out or [None]


def build_matrices(preset, order, design, families, layers, spars, constraints, load_factors,
                   nt, processes, aero_loads="rigid") -> list[dict]:
    """The matrices to run (one per spar count of a sweep); :class:`FormError` otherwise
    (also for a matrix, a preset or a choice the page did not offer).

    ``aero_loads`` ("rigid" / "elastic") applies to a sweep's load factors; a preset
    matrix keeps its own."""
    order_i = whole(order, ORDER_MIN, ORDER_MAX, "Ritz order")
    if preset and preset != SWEEP:
        if not isinstance(preset, str) or preset not in M.trade_names():
            raise FormError("choose a trade matrix")
        m = M.load_matrix(preset)
        m["order"] = order_i
        return [m]
    if not isinstance(design, str) or design not in wing_presets():
        raise FormError("choose a wing preset for the sweep")
    chosen = validate.choices(families, FAMILIES, "laminate families")
    fams = [f for f in FAMILIES if f in chosen]
    lays = sorted(validate.choices(layers, LAYERS, "layers"))
    if not fams or not lays:
        raise FormError("the sweep needs at least one laminate family and one number of layers")
    chosen = validate.choices(constraints, [c for c, _ in CONSTRAINTS], "constraints")
    cons = [c for c, _ in CONSTRAINTS if c in chosen]
    if not cons:
        raise FormError("switch on at least one constraint")
    factors = parse_load_factors(load_factors)
    kind = validate.choice(aero_loads or "rigid", AERO_LOADS, "aero loads")
    if kind == "elastic" and not factors:
        raise FormError("elastic aero loads apply to the load factors: enter load factors, or "
                        "choose rigid loads")
    import engine.design.presets
    d = engine.design.presets.load_design(design)
    if factors and not d.get("flight"):
        raise FormError(f"the preset {design} has no flight section: clear the load factors to "
                        "size it for its load cases")
    if not factors and not d.get("load_cases"):
        raise FormError(f"the preset {design} has no load cases: enter load factors")
    nt_i = validate.choice(nt, THICKNESS_ORDERS, "thickness order")
    counts = parse_spars(spars)
    if len(fams) * len(lays) * len(counts) > MAX_CASES:
        raise FormError(f"the sweep has more than {MAX_CASES} cases")
    out = []
    for count in counts:
        cases = []
        for f in fams:
            for n in lays:
                name = f"{f}-{n}L" + ("" if count is None else f"-{count}sp")
                case = {"case": name, "family": f, "n_layers": n,
                        "constraints": [c for c in cons if c != "ply_percent" or n == 4]}
                if n == 1:
                    case["ply_percent"] = [60, 30, 10]
                cases.append(case)
        m = {"name": "user sweep", "design": design, "order": order_i, "nt": [nt_i, nt_i],
             "load_factors": factors, "use_design_loads": not factors, "cases": cases,
             "processes": processes}
        if factors:
            m["aero_loads"] = kind
        if count is not None:
            m["spars"] = {"count": count}
        out.append(m)
    return out


# ------------------------------------------------------------------------- layout

def _num(id_, value, lo, hi, step=1):
    return dcc.Input(id=id_, type="number", value=value, min=lo, max=hi, step=step,
                     className="num-input", style={"width": "100%"})


def _form() -> html.Div:
    presets = wing_presets()
    return html.Div(className="form", children=[
        _card("Matrix",
              _field("Trade matrix", "", dcc.Dropdown(
                  id="trade-preset", options=matrix_options(), value=DEFAULT_MATRIX,
                  clearable=False)),
              html.Div(className="field-grid", children=[
                  _field("Ritz order", "", _num("trade-order", ORDER_DEFAULT, ORDER_MIN, ORDER_MAX)),
                  _field("Processes", "", _num("trade-processes", MAX_PROCESSES, 1, MAX_PROCESSES)),
              ]),
              html.P(id="trade-order-hint", className="hint", children=(
                  "henson-table-6-3 (18 cases) takes about 30 s at order 8, the dissertation's "
                  "order, with two processes; order 6 is a quick run.")),
              *([html.P(id="trade-workers-hint", className="hint", children=(
                  "The cases run on the Celery workers (STEERWING_REDIS_URL is set): one task per "
                  "case, as many at once as the workers have processes; the Processes field is "
                  "not used."))] if settings.load().redis_url else [])),
        _card("User sweep", html.Div(id="trade-sweep-block", children=[
            _field("Wing preset", "", dcc.Dropdown(
                id="trade-design", options=[{"label": n, "value": n} for n in presets],
                value=DEFAULT_DESIGN if DEFAULT_DESIGN in presets else (presets or [None])[0],
                clearable=False)),
            _field("Laminate families", "", dcc.Checklist(
                id="trade-families", value=["UD", "VAT"], inline=True, className="radio-row",
                options=[{"label": f" {f}", "value": f} for f in FAMILIES])),
            _field("Layers", "", dcc.Checklist(
                id="trade-layers", value=list(LAYERS), inline=True, className="radio-row",
                options=[{"label": " 1 (60/30/10)", "value": 1}, {"label": " 4", "value": 4}])),
            _field("Spar counts", "", dcc.Input(
                id="trade-spars", type="text", value="", placeholder="e.g. 2, 3 (empty: the design's)",
                className="text-input", style={"width": "100%"})),
            _field("Constraints", "", dcc.Checklist(
                id="trade-constraints", value=["strain"], className="check-col",
                options=[{"label": f" {lab}", "value": v} for v, lab in CONSTRAINTS])),
            _field("Load factors", "g", dcc.Input(
                id="trade-load-factors", type="text", value="2.5, -1",
                placeholder="empty: the design's load cases", className="text-input",
                style={"width": "100%"})),
            _field("Aero loads", "", dcc.RadioItems(
                id="trade-aero-loads", value="rigid", inline=True, className="radio-row",
                options=[{"label": " rigid", "value": "rigid"},
                         {"label": " elastic", "value": "elastic"}])),
            html.P("Rigid: the trimmed loads of the undeformed wing, fixed while sizing. "
                   "Elastic: the coupled aeroelastic wing trimmed exactly at every design "
                   "(slower; a swept wing washes out and trims at a higher angle).",
                   className="hint"),
            _field("Thickness order", "", dcc.RadioItems(
                id="trade-nt", value=3, inline=True, className="radio-row",
                options=[{"label": " 2×2", "value": 2}, {"label": " 3×3", "value": 3}])),
            html.P("Cases: families × layers (× spar counts). Pick “User sweep” above to run it.",
                   className="hint"),
        ])),
        html.Div(className="run-bar", children=[   # Run, progress and status stay in view
            html.Div(className="actions", children=[
                html.Button("Run", id="trade-run", n_clicks=0, className="button button-primary"),
                html.Button("Cancel", id="trade-cancel", n_clicks=0, disabled=True, className="button"),
            ]),
            html.Progress(id="trade-progress", value="0", max="1", className="run-progress"),
            html.Div(id="trade-status", className="verify-status", role="status", children="Ready."),
        ]),
    ])


def layout(**_query) -> html.Div:
    return html.Div(className="page trades-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Trades: sizing matrices"),
            html.P(className="lead", children=(
                "Minimum-weight skin sizings of one wing for several laminate configurations and "
                "constraint sets, side by side. The skin weight is what the sizing minimises; the "
                "structural weight adds the spars, ribs and core of the sized design (lb). "
                "Constraint values g ≤ 0 are satisfied.")),
        ]),
        dcc.Store(id="trade-store", data=[]),
        dcc.Store(id="trade-meta", data=None),
        *jobs.components("trades"),
        dcc.Download(id="trade-download"),
        html.Div(className="panel-layout", children=[
            html.Aside(persisted(_form()), className="sidebar"),
            html.Div(className="results main", children=[
                html.Div(id="trade-error", className="alert", role="alert", hidden=True),
                _card("Weight per case", dcc.Graph(id="trade-fig", figure=empty_figure(),
                                                   config={"displaylogo": False}),
                      class_name="figure-card"),
                html.Section(className="card", children=[
                    html.Div(className="card-head", children=[
                        html.H3("Cases", className="card-title"),
                        html.Div(style={"display": "flex", "gap": "0.5rem"}, children=[
                            html.Button("Export CSV", id="trade-export", n_clicks=0,
                                        className="button button-small"),
                            html.Button("Export JSON", id="trade-export-json", n_clicks=0,
                                        className="button button-small"),
                        ]),
                    ]),
                    html.P("Click a header to sort; type in the row under the headers to filter "
                           "(e.g. vat, > 100; not case-sensitive). The chart shows the rows the "
                           "table shows. “Open in Design” opens the row's sized design on the "
                           "Design page.", className="hint"),
                    dash_table.DataTable(
                        id="trade-table", data=[], columns=columns(),
                        sort_action="native", filter_action="native", page_action="none",
                        filter_options={"case": "insensitive"},
                        markdown_options={"link_target": "_self"},
                        css=[{"selector": "td[data-dash-column='open'] p", "rule": "margin: 0;"}],
                        style_table={"overflowX": "auto"},
                        style_cell={"fontFamily": "inherit", "fontSize": "13px", "padding": "3px 6px",
                                    "textAlign": "right", "minWidth": "56px", "maxWidth": "260px",
                                    "overflow": "hidden", "textOverflow": "ellipsis"},
                        style_cell_conditional=[{"if": {"column_id": c}, "textAlign": "left"}
                                                for c in [V.OPEN, *T.COLUMNS] if c in T.TEXT | {V.OPEN}] + [
                            # every start's weight and angles: wrapped, not cut off
                            {"if": {"column_id": "starts"}, "whiteSpace": "normal",
                             "minWidth": "220px", "maxWidth": "360px"},
                            {"if": {"column_id": V.OPEN}, "minWidth": "110px"}],
                        style_data_conditional=[
                            {"if": {"filter_query": "{converged} = no"},
                             "backgroundColor": "#fdecea", "color": "#9b2c2c"}],
                        style_header={"fontWeight": "600", "backgroundColor": "#f1f4f7",
                                      "whiteSpace": "normal", "height": "auto"},
                        tooltip_duration=None),
                ]),
            ]),
        ]),
    ])


# ---------------------------------------------------------------------- callbacks

@callback(Output("trade-sweep-block", "className"), Input("trade-preset", "value"))
def _sweep_block(preset):
    if not isinstance(preset, str) or (preset != SWEEP and preset not in M.trade_names()):
        raise dash.exceptions.PreventUpdate          # not a matrix the dropdown offered
    return "sweep-on" if preset == SWEEP else "sweep-off"


def _refused(exc: Exception) -> dict:
    return refused(exc, "Invalid matrix:", "The matrix failed:")


def _matrices(preset, order, processes, design, families, layers, spars, constraints, load_factors,
              nt, aero_loads="rigid") -> tuple[int, list[dict]]:
    """(processes, matrices) of Run's inputs; :class:`FormError` otherwise."""
    n_proc = whole(processes, 1, MAX_PROCESSES, "processes")
    return n_proc, build_matrices(preset, order, design, families, layers, spars, constraints,
                                  load_factors, nt, n_proc, aero_loads)


def _check_before_job(n_clicks, **inputs):
    """Run's inputs checked in the request, before a background job starts
    (:func:`app.gate.before_job`): the page's error for bad inputs; the finished
    outputs when every matrix is in the cache (an identical matrix: no job, no wait for
    a worker process); else None (start the job)."""
    t0 = time.perf_counter()
    try:
        _n, matrices = _matrices(**inputs)
    except (FormError, SpecError) as exc:
        return _refused(exc)
    hits = [V.cached(m) for m in matrices]
    if any(h is None for h in hits):
        return None
    rows = [V.plain(r) for got, _info in hits for r in got]
    return _finished(rows, [info for _got, info in hits], matrices, inputs.get("preset"), t0)


def _finished(rows: list[dict], infos: list[dict], matrices: list[dict], preset, t0: float) -> dict:
    """The outputs of a finished run: the table, its columns, the stores, a full progress
    bar and the status (how long, whether from the cache, how many failed)."""
    computed = max((i["computed"] for i in infos if isinstance(i.get("computed"), str)), default=None)
    meta = V.plain(V.metadata(matrices, preset if preset != SWEEP else SWEEP_LABEL, computed))
    bad = sum(1 for r in rows if not (r.get("converged") and r.get("feasible")))
    cached = sum(1 for i in infos if i["from_cache"])
    source = ""
    if cached:
        took = sum(i["seconds"] or 0.0 for i in infos if i["from_cache"])
        when = str(computed).replace("T", " ").rstrip("Z")
        source = (f" (from the cache: the same matrix and engine, computed {when} UTC in {took:.1f} s)"
                  if cached == len(infos) else f" ({cached} of {len(infos)} matrices from the cache)")
    n = str(max(1, len(rows)))
    return dict(table=table_rows(rows), columns=columns(rows), store=rows, meta=meta, error=None,
                error_hidden=True, progress_value=n, progress_max=n,
                status=f"Done: {len(rows)} cases in {time.perf_counter() - t0:.1f} s{source}"
                       + (f"; {bad} not converged or infeasible (hatched)." if bad else "; all converged."))


#: the outputs of a run, by name (also those a page re-attaching to its job restores)
RUN_OUTPUTS = dict(
    table=Output("trade-table", "data"),
    columns=Output("trade-table", "columns"),
    store=Output("trade-store", "data"),
    meta=Output("trade-meta", "data"),
    progress_value=Output("trade-progress", "value"),
    progress_max=Output("trade-progress", "max"),
    error=Output("trade-error", "children"),
    error_hidden=Output("trade-error", "hidden"),
    status=Output("trade-status", "children"),
)
#: the progress outputs of a run, in order
RUN_PROGRESS = [Output("trade-progress", "value"), Output("trade-progress", "max"),
                Output("trade-status", "children"), Output("trade-table", "data"),
                Output("trade-table", "columns"), Output("trade-store", "data")]


@callback(
    output=RUN_OUTPUTS,
    inputs=dict(n_clicks=Input("trade-run", "n_clicks")),
    state=dict(preset=State("trade-preset", "value"), order=State("trade-order", "value"),
               processes=State("trade-processes", "value"), design=State("trade-design", "value"),
               families=State("trade-families", "value"), layers=State("trade-layers", "value"),
               spars=State("trade-spars", "value"), constraints=State("trade-constraints", "value"),
               load_factors=State("trade-load-factors", "value"), nt=State("trade-nt", "value"),
               aero_loads=State("trade-aero-loads", "value")),
    background=True,
    running=[(Output("trade-run", "disabled"), True, False),
             (Output("trade-cancel", "disabled"), False, True)],
    progress=RUN_PROGRESS,
    cancel=[Input("trade-cancel", "n_clicks")],
    prevent_initial_call=True,
)
@gate.before_job(_check_before_job)
@jobs.recorded("trades")
def _run(set_progress, n_clicks, preset, order, processes, design, families, layers, spars,
         constraints, load_factors, nt, aero_loads="rigid"):
    keep = dict(table=no_update, columns=no_update, store=no_update, meta=no_update,
                progress_value=no_update, progress_max=no_update)
    t0 = time.perf_counter()
    try:
        n_proc, matrices = _matrices(preset, order, processes, design, families, layers, spars,
                                     constraints, load_factors, nt, aero_loads)
        total = sum(len(m["cases"]) for m in matrices)
        rows: list[dict] = []
        infos: list[dict] = []
        set_progress(("0", str(total), f"Running 0 / {total} cases…", [], columns(), []))
        for m in matrices:
            base = len(rows)
            part = [None] * len(m["cases"])

            def progress(done, _total, row, base=base, part=part, m=m):
                i = next(k for k, c in enumerate(m["cases"]) if c.get("case") == row.get("case")
                         and part[k] is None)
                part[i] = V.plain(row)
                now = rows + [r for r in part if r is not None]
                set_progress((str(base + done), str(total),
                              f"Running: {base + done} / {total} cases done, "
                              f"{time.perf_counter() - t0:.1f} s (last: {row.get('case')})",
                              table_rows(now), columns(now), now))

            got, info = V.run_cached(m, min(n_proc, len(m["cases"])), progress)
            rows.extend(V.plain(r) for r in got)
            infos.append(info)
            if info["from_cache"]:
                set_progress((str(len(rows)), str(total),
                              f"{len(rows)} / {total} cases from the cache", table_rows(rows),
                              columns(rows), rows))
        return _finished(rows, infos, matrices, preset, t0)
    except (FormError, SpecError) as exc:
        return {**keep, **_refused(exc)}
    except Exception as exc:  # noqa: BLE001
        log.exception("trade matrix failed")
        return {**keep, **_refused(exc)}


# back on the page while a run goes on (or after a reload): its progress, polled to the end;
# a finished run's outputs
jobs.restore_callback("trades", outputs=RUN_OUTPUTS, progress=RUN_PROGRESS, run="trade-run",
                      cancel="trade-cancel", status="trade-status")


@callback(Output("trade-fig", "figure"), Input("trade-table", "derived_virtual_data"),
          State("trade-table", "filter_query"))
def _figure(shown, filter_query):
    """The chart of the rows the table shows (filtered and sorted as on screen)."""
    if shown is None:
        return empty_figure()
    if validate.mismatch(shown, V.SHOWN):
        raise dash.exceptions.PreventUpdate
    filtered = isinstance(filter_query, str) and bool(filter_query.strip())
    if not shown and not filtered:
        return empty_figure()
    return weight_figure(shown, filtered=filtered)


@callback(Output("trade-status", "children", allow_duplicate=True),
          Input("trade-cancel", "n_clicks"), State("trade-store", "data"),
          prevent_initial_call=True)
def _cancelled(n_clicks, rows):
    if not n_clicks or validate.mismatch(rows or [], ROWS):
        return no_update
    return f"Cancelled ({len(rows or [])} cases done; they are kept in the table)."


def _download(n_clicks, rows, meta, kind):
    if not n_clicks or not rows or validate.mismatch(rows, ROWS):
        return no_update
    if validate.mismatch(meta, V.META):
        meta = None
    return V.export(rows, meta, kind)


@callback(Output("trade-download", "data"), Input("trade-export", "n_clicks"),
          State("trade-store", "data"), State("trade-meta", "data"), prevent_initial_call=True)
def _export(n_clicks, rows, meta=None):
    """The rows as CSV, named after the run (:func:`app.trades_views.export`); a store that
    does not fit :data:`ROWS`: nothing (metadata that does not fit ``META``: none)."""
    return _download(n_clicks, rows, meta, "csv")


@callback(Output("trade-download", "data", allow_duplicate=True), Input("trade-export-json", "n_clicks"),
          State("trade-store", "data"), State("trade-meta", "data"), prevent_initial_call=True)
def _export_json(n_clicks, rows, meta=None):
    """The rows as JSON, with their sized designs and the metadata."""
    return _download(n_clicks, rows, meta, "json")


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/trades", name="Trades", order=40, title="steerwing · trades",
    description=("Trade studies: a matrix of skin sizings (laminate family, layers, spars, "
                 "constraints) in parallel, as a sortable table, a weight chart and CSV."),
    layout=layout,
)
