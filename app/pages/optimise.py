"""Optimise page: minimum skin weight sizing of a wing preset (:func:`engine.sizing.optimize`).

Pick a wing preset, a laminate family (UD / UDrot / VAT), one layer with fixed ply
percentages or four layers, the constraint groups, the loads — trimmed load factors
and fixed angles of attack (with an optional lift requirement L >= n W / 2 at those
angles), on rigid (fixed vortex-lattice) or elastic (the coupled aeroelastic wing,
solved exactly at every design) aerodynamic loads — the bounds (minimum gauge t_min,
maximum thickness t_max, fibre-angle bounds for UDrot / VAT, ply-percentage bounds,
ply-drop rate, flutter ratio, strain knockdown), the Legendre thickness order and the
Ritz order, and Run: a background callback (the app's ``DiskcacheManager``) runs SLSQP
and reports every iteration, so the design history table, the weight-vs-iteration plot
and the progress bar update live.  Cancel stops the job (Dash terminates the
background process; the history so far is kept).  :func:`check_inputs` turns the form
into ``(design, SizingOptions)``, with a :class:`FormError` naming the bad input;
ValueErrors of the engine (e.g. ``SizingOptions`` validation) show as "Invalid design
or options" (:func:`app.optimise_views.failure`).  The form is built by
:mod:`app.optimise_layout`, the result views by :mod:`app.optimise_views`.

The result panel says prominently whether the run converged to a feasible design (a
non-converged or infeasible result says so, with the optimiser's message), and shows
the weights, active constraints, fibre angles and run time, the trim angle (deg) and
half-wing lift (lbf) of every aerodynamic case (with the lift requirement, if any),
and the minimum panel-buckling factor when buckling is on; "Apply to Design page"
links to ``/design?d=<sized design>`` (:func:`app.designs.files.encode_design`), and
"Download history (CSV)" saves the iteration history.

Every value from the browser is checked before use (:mod:`app.validate`): the preset,
family, layers, thickness order, aero loads and checklists against what the form
offers, the numbers against their ranges (:func:`check_inputs`), the history and
sized-design stores against :data:`HISTORY` and :data:`SIZED_DESIGN`.  Run's inputs
are checked in the request, before a background job starts
(:func:`app.gate.before_job`): bad ones show the error and no job starts.

Stable ids: ``opt-preset``, ``opt-family``, ``opt-layers``, ``opt-constraints``,
``opt-run``, ``opt-cancel``, ``opt-progress``, ``opt-history-table``,
``opt-history-fig``, ``opt-result``, ``opt-apply``, ``opt-download``; also
``opt-status``, ``opt-error``, ``opt-load-factors``, ``opt-design-loads``, ``opt-nt``,
``opt-order``, ``opt-maxiter``, ``opt-links``, ``opt-p0`` / ``opt-p45`` / ``opt-p90``,
``opt-download-button``, ``opt-history-store``, ``opt-design-button`` /
``opt-design-download`` (the sized design file, JSON); loads and bounds:
``opt-aero-loads``, ``opt-alpha-cases``, ``opt-lift-factor``, ``opt-t-min``,
``opt-t-max``, ``opt-theta-block`` (``opt-theta-low`` / ``opt-theta-high``),
``opt-ply-bounds-block`` (``opt-ply-low`` / ``opt-ply-high``), ``opt-ply-drop``,
``opt-flutter-ratio``, ``opt-knockdown``; results: ``opt-aero`` (table of the
aerodynamic cases, rows ``opt-aero-row``), ``opt-lift``, ``opt-buckling``.
"""
from __future__ import annotations

import dataclasses
import logging
import time

import dash
from dash import Input, Output, State, callback, dash_table, dcc, html, no_update

import engine.design.presets
from app import gate, jobs, library_ui, validate
from app.cache import cached_run
from app.components import card as _card
from app.components import persisted
from app.forms import FormError, number, parse_angles, parse_load_factors, whole
from app.optimise_layout import (
    AERO_LOADS,
    CONSTRAINTS,
    DESIGN_LOADS,
    FAMILIES,
    FLUTTER_RATIO_DEFAULT,
    FLUTTER_RATIO_MAX,
    HISTORY_COLUMNS,
    LAYERS,
    LIFT_FACTOR_MAX,
    LINKS,
    MAXITER_MAX,
    MAXITER_MIN,
    ORDER_MAX,
    ORDER_MIN,
    PLY_BOUNDS_DEFAULT,
    PLY_DROP_MAX,
    T_LIMIT,
    T_MAX_DEFAULT,
    THETA_DEFAULT,
    THETA_LIMIT,
    THICKNESS_ORDERS,
    form_column,
    wing_presets,
)
from app.optimise_views import (
    apply_href,
    empty_figure,
    failure,
    history_csv,
    history_figure,
    history_row,
    jsonable,
    result_panel,
)
from app.validate import NUMBER, ListOf, Maybe, Obj
from app.wing_figures import skins
from engine.design import SpecError
from engine.sizing import T_MIN_DEFAULT, SizingOptions

log = logging.getLogger(__name__)

#: the history store (``opt-history-store``): one row per iteration, the table's columns
HISTORY = ListOf(Obj({c: Maybe(NUMBER) for c, _ in HISTORY_COLUMNS}), max_items=10 * MAXITER_MAX)
#: the sized design store (``opt-design-store``): a wing design file
SIZED_DESIGN = Obj({"kind": "wing"}, extra=True, required=("kind",))


def check_inputs(preset, family, layers, p0, p45, p90, constraints, load_factors, design_loads,
                 nt, order, maxiter, links=("pm45", "skins"), *, aero_loads="rigid",
                 alpha_cases="", lift_factor=None, t_min=None, t_max=T_MAX_DEFAULT,
                 theta_low=THETA_DEFAULT[0], theta_high=THETA_DEFAULT[1],
                 ply_low=PLY_BOUNDS_DEFAULT[0], ply_high=PLY_BOUNDS_DEFAULT[1], ply_drop=None,
                 flutter_ratio=FLUTTER_RATIO_DEFAULT, knockdown=1.0):
    """The validated ``(design dict, SizingOptions)``; :class:`FormError` otherwise.

    Units: angles of attack and fibre-angle bounds in deg, load factors in g, t_min /
    t_max in in, ply-percentage bounds in % (per layer of a 4-layer skin), ply drop in
    in/in.  Empty t_min: the engine's default gauge; empty ply drop: no limit.  Inputs
    that do not apply are not checked (fibre-angle bounds for UD, ply-percentage bounds
    without that constraint, the flutter ratio without flutter).  The preset, the
    family, the layers, the thickness order, the aero loads and the checklists must be
    ones the page offered (:mod:`app.validate`).  ``SizingOptions``'s own validation
    raises a plain ValueError (shown as "Invalid design or options").
    """
    from engine.structures.allowables import Allowables

    if not isinstance(preset, str) or preset not in wing_presets():
        raise FormError("choose a wing preset")
    family = validate.choice(family, FAMILIES, "laminate family")
    n_layers = validate.choice(layers, LAYERS, "number of layers")
    plies = (60.0, 30.0, 10.0)
    if n_layers == 1:
        plies = tuple(number(v, f"{name} ply percentage", "%", 0.0, 100.0)
                      for v, name in zip((p0, p45, p90), ("0°", "±45°", "90°")))
        if abs(sum(plies) - 100.0) > 1e-6:
            raise FormError(f"ply percentages must sum to 100, got {sum(plies):g}")
    cons = set(validate.choices(constraints, [v for v, _ in CONSTRAINTS], "constraints"))
    links = validate.choices(links, [v for v, _ in LINKS], "links")
    design_loads = validate.choices(design_loads, [DESIGN_LOADS], "the design's load cases")
    factors = parse_load_factors(load_factors)
    # aerodynamic loads: rigid / elastic, fixed angles of attack and their lift requirement
    kind = validate.choice(aero_loads or "rigid", AERO_LOADS, "aero loads")
    alphas = parse_angles(alpha_cases)
    lift_n = number(lift_factor, "lift-requirement load factor", "g", 0.0, LIFT_FACTOR_MAX,
                     lo_open=True, optional=True)
    if lift_n is not None and not alphas:
        raise FormError("the lift requirement (L ≥ n W/2) applies to the fixed angles of attack: "
                        "enter angles of attack, or clear the lift load factor (trimmed load "
                        "factors carry n W/2 by construction)")
    aero = bool(factors or alphas)
    if kind == "elastic" and not aero:
        raise FormError("elastic aero loads apply to the load factors and angles of attack: "
                        "enter some, or choose rigid loads")
    # bounds
    t_lo = number(t_min, "minimum gauge t_min", "in", 0.0, T_LIMIT, lo_open=True, optional=True)
    t_hi = number(t_max, "maximum thickness t_max", "in", 0.0, T_LIMIT, lo_open=True)
    gauge = t_lo if t_lo is not None else T_MIN_DEFAULT[n_layers]
    if n_layers == 1:   # one layer: its thinnest ply at the gauge sets the total
        share = min(s for s in (plies[0], plies[1] / 2, plies[2]) if s > 0) / 100.0
        floor, what = gauge / share, (f"the minimum total of one layer ({gauge:g} in on its "
                                      f"thinnest ply of {100 * share:g} % = {gauge / share:.4g} in)")
    else:
        floor, what = gauge, f"the minimum gauge ({gauge:g} in)"
    if not t_hi > floor:
        raise FormError(f"the maximum thickness t_max ({t_hi:g} in) must be greater than {what}")
    theta = THETA_DEFAULT
    if family != "UD":
        lo = number(theta_low, "fibre-angle lower bound θ low", "°", -THETA_LIMIT, THETA_LIMIT)
        hi = number(theta_high, "fibre-angle upper bound θ high", "°", -THETA_LIMIT, THETA_LIMIT)
        if not lo < hi:
            raise FormError(f"fibre-angle bounds: θ low ({lo:g}°) must be less than θ high ({hi:g}°)")
        theta = (lo, hi)
    ply_bounds = None
    if "ply_percent" in cons and n_layers == 4:
        pl = number(ply_low, "ply-percentage lower bound", "%", 0.0, 100.0)
        ph = number(ply_high, "ply-percentage upper bound", "%", 0.0, 100.0)
        if not pl < ph:
            raise FormError(f"ply-percentage bounds: low ({pl:g} %) must be less than high ({ph:g} %)")
        if not pl <= 25.0 <= ph:   # four layers share 100 %: each at most low, at least high
            raise FormError(f"ply-percentage bounds {pl:g}–{ph:g} % cannot be met by four layers "
                            "(0/+45/−45/90) summing to 100 %: low must be ≤ 25 % and high ≥ 25 %")
        ply_bounds = (pl / 100.0, ph / 100.0)
    drop = number(ply_drop, "ply-drop rate limit", "in/in", 0.0, PLY_DROP_MAX, lo_open=True,
                   optional=True)
    ratio = FLUTTER_RATIO_DEFAULT
    if "flutter" in cons:
        ratio = number(flutter_ratio, "flutter ratio (torsion/bending eigenvalues)", "", 1.0,
                        FLUTTER_RATIO_MAX, lo_open=True)
    kd = number(knockdown, "strain knockdown", "", 0.0, 1.0, lo_open=True)
    nt_i = validate.choice(nt, THICKNESS_ORDERS, "thickness order")
    order_i = whole(order, ORDER_MIN, ORDER_MAX, "Ritz order")
    maxiter_i = whole(maxiter, MAXITER_MIN, MAXITER_MAX, "max iterations")
    design = engine.design.presets.load_design(preset)
    design["order"] = order_i
    if aero and not design.get("flight"):
        raise FormError(f"the preset {preset} has no flight section, so it cannot be trimmed at "
                        "load factors or set at angles of attack: clear the load factors and "
                        "angles to size it for its load cases")
    use_design = bool(design_loads) or not aero
    if use_design and not design.get("load_cases") and not aero:
        raise FormError(f"the preset {preset} has no load cases: enter load factors")
    if not cons:
        raise FormError("switch on at least one constraint")
    if "flutter_speed" in cons and not design.get("flight") and not design.get("flutter"):
        raise FormError(f"the preset {preset} has no flight condition (nor a flutter object) to give the "
                        "flutter Mach number, density and dive speed: choose another preset or switch the "
                        "flutter-speed constraint off")
    opts = SizingOptions(
        family=family, n_layers=n_layers, ply_percent=plies, nt=(nt_i, nt_i),
        link_pm45="pm45" in links, link_skins="skins" in links,
        strain="strain" in cons, flutter="flutter" in cons, flutter_speed="flutter_speed" in cons,
        buckling="buckling" in cons,
        ply_percent_bounds=ply_bounds, curvature=True, load_factors=factors,
        alpha_cases=alphas, aero_loads=kind, lift_factor=lift_n, use_design_loads=use_design,
        t_min=t_lo, t_max=t_hi, theta_bounds=theta, ply_drop=drop, flutter_ratio=ratio,
        allowables=Allowables(knockdown=kd), maxiter=maxiter_i)
    return design, opts


# ------------------------------------------------------------------------- layout

def layout(**_query) -> html.Div:
    return html.Div(className="page optimise-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Optimise: minimum skin weight"),
            html.P(className="lead", children=(
                "Size the skins of a wing for minimum weight (SLSQP with exact sensitivities): "
                "Legendre thickness distributions per layer and, for UDrot / VAT, the fibre "
                "angles, under strain, flutter, ply-percentage and panel-buckling constraints. "
                "Constraint values g ≤ 0 are satisfied.")),
        ]),
        dcc.Store(id="opt-history-store", data=[]),
        dcc.Download(id="opt-download"),
        dcc.Store(id="opt-design-store", data=None),
        # the last finished run of this browser tab (sessionStorage): shown again on coming back
        dcc.Store(id="opt-last", storage_type="session"),
        *jobs.components("optimise"),
        dcc.Download(id="opt-design-download"),
        html.Div(className="panel-layout", children=[
            html.Aside(persisted(form_column()), className="sidebar"),
            html.Div(className="results main", children=[
                html.Div(id="opt-error", className="alert", role="alert", hidden=True),
                html.Div(id="opt-result", className="opt-result",
                         children=html.P("No result yet.", className="hint")),
                html.Div(className="actions opt-actions", children=[
                    html.Span(id="opt-actions", hidden=True, children=dcc.Link(
                        "Apply to Design page", id="opt-apply", href="/design",
                        className="button button-primary")),
                    html.Button("Download history (CSV)", id="opt-download-button", n_clicks=0,
                                className="button"),
                    html.Span(id="opt-design-actions", hidden=True, children=html.Button(
                        "Download sized design (JSON)", id="opt-design-button", n_clicks=0,
                        className="button")),
                ]),
                library_ui.save_block("optimise"),
                _card("Weight vs iteration", dcc.Graph(
                    id="opt-history-fig", figure=empty_figure(), config={"displaylogo": False}),
                    class_name="figure-card"),
                html.Div(children=[
                    _card("Design history", dash_table.DataTable(
                        id="opt-history-table", data=[],
                        columns=[{"id": c, "name": n, "type": "numeric"} for c, n in HISTORY_COLUMNS],
                        page_action="none", fixed_rows={"headers": True},
                        style_table={"maxHeight": "360px", "overflowY": "auto"},
                        style_cell={"fontFamily": "inherit", "fontSize": "13px",
                                    "padding": "3px 8px", "textAlign": "right", "minWidth": "80px"},
                        style_header={"fontWeight": "600", "backgroundColor": "#f1f4f7",
                                      "whiteSpace": "normal", "height": "auto"})),
                ]),
            ]),
        ]),
    ])


# ---------------------------------------------------------------------- callbacks

@callback(Output("opt-ply-block", "hidden"), Input("opt-layers", "value"))
def _ply_block(layers):
    return validate.or_prevent(validate.choice, layers, LAYERS, "layers") != 1


@callback(Output("opt-theta-block", "hidden"), Input("opt-family", "value"))
def _theta_block(family):
    return validate.or_prevent(validate.choice, family, FAMILIES, "family") == "UD"


@callback(Output("opt-ply-bounds-block", "hidden"), Input("opt-layers", "value"),
          Input("opt-constraints", "value"))
def _ply_bounds_block(layers, constraints):
    layers = validate.or_prevent(validate.choice, layers, LAYERS, "layers")
    constraints = validate.or_prevent(validate.choices, constraints, [v for v, _ in CONSTRAINTS], "constraints")
    return not (layers == 4 and "ply_percent" in constraints)


#: the outputs that clear a previous result (a failed or refused run leaves none standing:
#: no "Converged" banner and no live "Apply to Design page" under a new error)
CLEARED = dict(result=[], actions_hidden=True, design_hidden=True, design=None, href="/design", last=None)


def _refused(exc: Exception) -> dict:
    """The outputs of a run that did not start or failed: the error banner and status
    (:func:`app.optimise_views.failure`), and the previous result cleared."""
    error, status = failure(exc)
    return {"error": error, "error_hidden": False, "status": status, **CLEARED}


def _check_before_job(n_clicks, preset, family, layers, p0, p45, p90, constraints, load_factors,
                      design_loads, nt, order, maxiter, links, **options):
    """Run's inputs checked in the request, before a background job starts
    (:func:`app.gate.before_job`): :func:`check_inputs`'s error as the page shows it,
    or None (start the job)."""
    try:
        check_inputs(preset, family, layers, p0, p45, p90, constraints, load_factors, design_loads,
                     nt, order, maxiter, links, **options)
    except (FormError, SpecError, ValueError) as exc:
        return _refused(exc)
    return None


#: the outputs of a run, by name (also those a page re-attaching to its job restores)
RUN_OUTPUTS = dict(
    result=Output("opt-result", "children"),
    error=Output("opt-error", "children"),
    error_hidden=Output("opt-error", "hidden"),
    actions_hidden=Output("opt-actions", "hidden"),
    design_hidden=Output("opt-design-actions", "hidden"),
    design=Output("opt-design-store", "data"),
    href=Output("opt-apply", "href"),
    table=Output("opt-history-table", "data"),
    figure=Output("opt-history-fig", "figure"),
    store=Output("opt-history-store", "data"),
    status=Output("opt-status", "children"),
    bar=Output("opt-progress", "value", allow_duplicate=True),
    bar_max=Output("opt-progress", "max", allow_duplicate=True),
    last=Output("opt-last", "data"),
)
#: the progress outputs of a run, in order (a started run hides the last error at once)
RUN_PROGRESS = [Output("opt-progress", "value"), Output("opt-progress", "max"),
                Output("opt-status", "children"), Output("opt-history-table", "data"),
                Output("opt-history-fig", "figure"), Output("opt-history-store", "data"),
                Output("opt-error", "hidden")]


@callback(
    output=RUN_OUTPUTS,
    inputs=dict(n_clicks=Input("opt-run", "n_clicks")),
    state=dict(preset=State("opt-preset", "value"), family=State("opt-family", "value"),
               layers=State("opt-layers", "value"), p0=State("opt-p0", "value"),
               p45=State("opt-p45", "value"), p90=State("opt-p90", "value"),
               constraints=State("opt-constraints", "value"),
               load_factors=State("opt-load-factors", "value"),
               design_loads=State("opt-design-loads", "value"),
               nt=State("opt-nt", "value"), order=State("opt-order", "value"),
               maxiter=State("opt-maxiter", "value"), links=State("opt-links", "value"),
               aero_loads=State("opt-aero-loads", "value"),
               alpha_cases=State("opt-alpha-cases", "value"),
               lift_factor=State("opt-lift-factor", "value"), t_min=State("opt-t-min", "value"),
               t_max=State("opt-t-max", "value"), theta_low=State("opt-theta-low", "value"),
               theta_high=State("opt-theta-high", "value"), ply_low=State("opt-ply-low", "value"),
               ply_high=State("opt-ply-high", "value"), ply_drop=State("opt-ply-drop", "value"),
               flutter_ratio=State("opt-flutter-ratio", "value"),
               knockdown=State("opt-knockdown", "value")),
    background=True,
    running=[(Output("opt-run", "disabled"), True, False),
             (Output("opt-cancel", "disabled"), False, True)],
    progress=RUN_PROGRESS,
    cancel=[Input("opt-cancel", "n_clicks")],
    prevent_initial_call=True,
)
@gate.before_job(_check_before_job)
@jobs.recorded("optimise")
def _run(set_progress, n_clicks, preset, family, layers, p0, p45, p90, constraints,
         load_factors, design_loads, nt, order, maxiter, links, **options):
    from engine.sizing import optimize

    keep = dict(table=no_update, figure=no_update, store=no_update, bar="0", bar_max="1", last=None)
    t0 = time.perf_counter()
    try:
        design, opts = check_inputs(preset, family, layers, p0, p45, p90, constraints,
                                    load_factors, design_loads, nt, order, maxiter, links,
                                    **options)
        rows: list[dict] = []
        aero = (f", {opts.aero_loads} aero loads"
                if opts.load_factors or opts.alpha_cases else "")
        set_progress(("0", str(opts.maxiter), f"Setting up {preset} ({family}, {opts.n_layers} "
                      f"layer{'s' if opts.n_layers > 1 else ''}, Ritz order {design['order']}"
                      f"{aero})…", [], empty_figure("Waiting for the first iteration…"), [], True))

        def report(rec):
            rows.append(history_row(rec))
            last = rows[-1]
            set_progress((str(min(last["iteration"], opts.maxiter)), str(opts.maxiter),
                          f"Iteration {last['iteration']} (max {opts.maxiter}): weight "
                          f"{last['weight_lb']:.2f} lb, {time.perf_counter() - t0:.1f} s",
                          list(rows), history_figure(rows), list(rows), True))

        from engine.threads import limited
        with limited():  # STEERWING_BLAS_THREADS (default 1): processes share the cores
            res = jsonable(optimize(design, opts, callback=report).to_dict())
    except Exception as exc:  # noqa: BLE001  (failure() logs the unexpected ones)
        if not isinstance(exc, (FormError, SpecError, ValueError)):
            log.exception("optimise %s failed", preset)
        return {**keep, **_refused(exc)}
    rows = [history_row(r) for r in res["history"]]
    href = apply_href(res["design"])
    verdict = "converged" if res["converged"] else (
        "infeasible" if not res["feasible"] else "NOT converged")
    status = (f"Done in {time.perf_counter() - t0:.1f} s: {verdict} after {res['iterations']} "
              f"iterations, {res['weight']:.2f} lb."
              + ("" if href else " (The sized design is too large for a link.)"))
    figure = history_figure(rows)
    # a full bar at the end: also an output of the job itself, since a progress update sent
    # as the job ends may never be polled (the bar stayed at 10 % after "Done")
    # the status says "Done" only with the result itself (the return), so that nothing acts on
    # a "Done" while the sized design is still on its way
    set_progress(("1", "1", f"Finishing: {verdict} after {res['iterations']} iterations, drawing the result…",
                  rows, figure, rows, True))
    label = run_label(preset, design, opts)
    last = {"res": res, "label": label, "status": status, "href": href,
            "options": jsonable(dataclasses.asdict(opts))}
    return dict(result=_result_children(last), error=None, error_hidden=True, actions_hidden=href is None,
                design_hidden=False, design=res["design"], href=href or "/design", table=rows, figure=figure,
                store=rows, status=status, bar="1", bar_max="1", last=last)


def _result_children(last: dict) -> list:
    """The label, the result panel and the sized skins' maps (the sized design through the
    engine's cache: thickness and fibre paths of both skins)."""
    out = [html.P(last["label"], id="opt-result-label", className="hint")] + result_panel(last["res"])
    try:
        sized = cached_run(last["res"]["design"])
        fig = skins.skin_map_figure(sized, "thickness", 0)
    except Exception:  # noqa: BLE001 - the maps are a view; the result stands without them
        log.exception("could not draw the sized skins")
        return out
    return out + [html.Div(className="card figure-card opt-skins", children=[
        html.H3("Sized skins: total thickness and the first layer's fibre path"),
        dcc.Graph(id="opt-skins-fig", figure=fig, config={"displaylogo": False}),
        html.P("The Design page (Apply) shows every layer's share and path.", className="hint")])]


@callback(Output("opt-result", "children", allow_duplicate=True),
          Output("opt-history-table", "data", allow_duplicate=True),
          Output("opt-history-fig", "figure", allow_duplicate=True),
          Output("opt-history-store", "data", allow_duplicate=True),
          Output("opt-status", "children", allow_duplicate=True),
          Output("opt-design-store", "data", allow_duplicate=True),
          Output("opt-apply", "href", allow_duplicate=True),
          Output("opt-actions", "hidden", allow_duplicate=True),
          Output("opt-design-actions", "hidden", allow_duplicate=True),
          Input("opt-last", "modified_timestamp"), State("opt-last", "data"),
          State("opt-history-store", "data"),
          prevent_initial_call="initial_duplicate")
def _restore_last(ts, last, shown):
    """Back on the page (or after a reload): the last finished run of this tab, as it was
    shown.  Nothing when there is none, when this page already shows one, or when the stored
    one does not fit (the store comes back from the browser)."""
    if ts is None or not isinstance(last, dict) or shown:
        raise dash.exceptions.PreventUpdate
    res = last.get("res")
    try:
        rows = [history_row(r) for r in res["history"]]
        children = _result_children(last)
    except Exception:  # noqa: BLE001 - a damaged or older stored run is not shown
        raise dash.exceptions.PreventUpdate from None
    href = last.get("href") if isinstance(last.get("href"), str) else None
    status = f"{last.get('status', '')}{jobs.SHOWN_AGAIN}"
    return (children, rows, history_figure(rows), rows, status, res.get("design"), href or "/design",
            href is None, False)


# back on the page while a run goes on (or after a reload): its progress, polled to the end
jobs.restore_callback("optimise", outputs=RUN_OUTPUTS, progress=RUN_PROGRESS, run="opt-run",
                      cancel="opt-cancel", status="opt-status")


def run_label(preset: str, design: dict, opts) -> str:
    """What the result is of: the preset, the laminate, the variables, the constraints, the
    loads and the Ritz order."""
    loads = []
    if opts.use_design_loads:
        loads.append("the design's load cases")
    if opts.load_factors:
        loads.append(f"trimmed at n = {', '.join(f'{n:g}' for n in opts.load_factors)} g ({opts.aero_loads} aero)")
    if opts.alpha_cases:
        loads.append(f"α = {', '.join(f'{a:g}' for a in opts.alpha_cases)}° ({opts.aero_loads} aero)")
    cons = [k for k in ("strain", "buckling", "flutter", "flutter_speed", "curvature") if getattr(opts, k, False)]
    return (f"Result of {preset} ({design.get('name', preset)}): {opts.family}, {opts.n_layers} layer"
            f"{'s' if opts.n_layers != 1 else ''}, thickness terms {opts.nt[0]} × {opts.nt[1]}, Ritz order "
            f"{design.get('order')}; constraints {', '.join(cons) or 'gauge only'}; loads "
            f"{'; '.join(loads) or 'none'}; at most {opts.maxiter} iterations.")


@callback(Output("opt-status", "children", allow_duplicate=True),
          Output("opt-result", "children", allow_duplicate=True),
          Output("opt-actions", "hidden", allow_duplicate=True),
          Output("opt-design-actions", "hidden", allow_duplicate=True),
          Input("opt-cancel", "n_clicks"), State("opt-history-store", "data"),
          prevent_initial_call=True)
def _cancelled(n_clicks, rows):
    if not n_clicks or validate.mismatch(rows, Maybe(HISTORY)):
        return no_update, no_update, no_update, no_update
    n = len(rows or [])
    return ("Cancelled.",
            html.Div(id="opt-verdict", className="opt-verdict bad", role="alert", children=[
                html.Strong("Cancelled:"),
                html.Span(f" the optimisation was cancelled by the user after {n} iteration"
                          f"{'' if n == 1 else 's'}; the history so far is kept.")]),
            True, True)


@callback(Output("opt-download", "data"), Input("opt-download-button", "n_clicks"),
          State("opt-history-store", "data"), prevent_initial_call=True)
def _download(n_clicks, rows):
    """The history as CSV (a store that does not fit :data:`HISTORY`: nothing)."""
    if not n_clicks or not rows or validate.mismatch(rows, HISTORY):
        return no_update
    return dcc.send_string(history_csv(rows), "optimisation-history.csv", type="text/csv")


@callback(Output("opt-design-download", "data"), Input("opt-design-button", "n_clicks"),
          State("opt-design-store", "data"), State("opt-preset", "value"), prevent_initial_call=True)
def _download_design(n_clicks, design, preset):
    """The sized design file, named after the preset (one the page offered, else "wing")."""
    if not n_clicks or not design or validate.mismatch(design, SIZED_DESIGN):
        return no_update
    import json
    name = validate.picked(preset, wing_presets(), "wing")
    return dcc.send_string(json.dumps(design, indent=1), f"{name}-sized.json", type="application/json")


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/optimise", name="Optimise", order=30, title="steerwing · optimise",
    description=("Minimum skin weight sizing of a wing (UD, UDrot or VAT skins) under strain, "
                 "flutter, ply-percentage and panel-buckling constraints, with live history."),
    layout=layout,
)
