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
or options" (:func:`failure`).

The result panel says prominently whether the run converged to a feasible design (a
non-converged or infeasible result says so, with the optimiser's message), and shows
the weights, active constraints, fibre angles and run time, the trim angle (deg) and
half-wing lift (lbf) of every aerodynamic case (with the lift requirement, if any),
and the minimum panel-buckling factor when buckling is on; "Apply to Design page"
links to ``/design?d=<sized design>`` (:func:`app.designs.files.encode_design`), and
"Download history (CSV)" saves the iteration history.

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

import csv
import io
import logging
import math
import time

import dash
import numpy as np
import plotly.graph_objects as go
from dash import Input, Output, State, callback, dash_table, dcc, html, no_update

import engine.design.presets
from app.components import card as _card
from app.components import empty_figure as _empty_figure
from app.components import field as _field
from app.designs import files, presets
from app.forms import FormError, number, parse_angles, parse_load_factors, whole
from engine.design import SpecError
from engine.sizing import T_MIN_DEFAULT, SizingOptions

log = logging.getLogger(__name__)


DEFAULT_PRESET = "business-jet"
FAMILIES = ("UD", "UDrot", "VAT")
CONSTRAINTS = [("strain", "Strain"), ("flutter", "Flutter (torsion/bending separation)"),
               ("ply_percent", "Ply percentages (4 layers, bounds below)"),
               ("buckling", "Panel buckling")]
CONSTRAINT_TYPES = ("strain", "flutter", "buckling", "lift", "curvature")  # the history's g types
ORDER_DEFAULT, ORDER_MIN, ORDER_MAX = 6, 3, 12
MAXITER_DEFAULT, MAXITER_MIN, MAXITER_MAX = 100, 1, 1000
PLY_DEFAULT = (60, 30, 10)
LOAD_FACTORS_DEFAULT = "2.5, -1"
AERO_LOADS = ("rigid", "elastic")
LIFT_FACTOR_MAX = 20.0                # g
_ENGINE_DEFAULTS = SizingOptions()
T_MAX_DEFAULT, T_LIMIT = _ENGINE_DEFAULTS.t_max, 10.0                 # in
THETA_DEFAULT, THETA_LIMIT = tuple(_ENGINE_DEFAULTS.theta_bounds), 90.0  # deg
PLY_BOUNDS_DEFAULT = (10.0, 60.0)     # % of the skin thickness per layer (4 layers)
PLY_DROP_MAX = 1.0                    # in/in
FLUTTER_RATIO_DEFAULT, FLUTTER_RATIO_MAX = _ENGINE_DEFAULTS.flutter_ratio, 100.0
WEIGHT_COLOR = "#1d5f8a"


def wing_presets() -> list[str]:
    return presets.wing_presets()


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
    without that constraint, the flutter ratio without flutter).  ``SizingOptions``'s
    own validation raises a plain ValueError (shown as "Invalid design or options").
    """
    from engine.structures.allowables import Allowables

    if not preset or preset not in wing_presets():
        raise FormError("choose a wing preset")
    if family not in FAMILIES:
        raise FormError(f"laminate family must be one of {', '.join(FAMILIES)}")
    n_layers = whole(layers, 1, 4, "number of layers")
    if n_layers not in (1, 4):
        raise FormError("number of layers must be 1 or 4")
    plies = (60.0, 30.0, 10.0)
    if n_layers == 1:
        try:
            plies = tuple(float(v) for v in (p0, p45, p90))
        except (TypeError, ValueError):
            raise FormError("ply percentages (0 / ±45 / 90) must be numbers") from None
        if any(not math.isfinite(p) or p < 0 for p in plies):
            raise FormError("ply percentages must be ≥ 0")
        if abs(sum(plies) - 100.0) > 1e-6:
            raise FormError(f"ply percentages must sum to 100, got {sum(plies):g}")
    cons = set(constraints or [])
    factors = parse_load_factors(load_factors)
    # aerodynamic loads: rigid / elastic, fixed angles of attack and their lift requirement
    kind = aero_loads or "rigid"
    if kind not in AERO_LOADS:
        raise FormError(f"aero loads must be rigid or elastic, got {aero_loads!r}")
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
    nt_i = whole(nt, 2, 3, "thickness order")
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
    opts = SizingOptions(
        family=family, n_layers=n_layers, ply_percent=plies, nt=(nt_i, nt_i),
        link_pm45="pm45" in (links or ()), link_skins="skins" in (links or ()),
        strain="strain" in cons, flutter="flutter" in cons, buckling="buckling" in cons,
        ply_percent_bounds=ply_bounds, curvature=True, load_factors=factors,
        alpha_cases=alphas, aero_loads=kind, lift_factor=lift_n, use_design_loads=use_design,
        t_min=t_lo, t_max=t_hi, theta_bounds=theta, ply_drop=drop, flutter_ratio=ratio,
        allowables=Allowables(knockdown=kd), maxiter=maxiter_i)
    return design, opts


# ------------------------------------------------------------------------- layout

def _num(id_, value, lo, hi, step="any", placeholder=None):
    return dcc.Input(id=id_, type="number", value=value, min=lo, max=hi, step=step,
                     placeholder=placeholder, className="num-input", style={"width": "100%"})


HISTORY_COLUMNS = ([("iteration", "Iteration"), ("weight_lb", "Weight (lb)")]
                   + [(f"max_{t}", f"max g {t}") for t in CONSTRAINT_TYPES]
                   + [("time_s", "Time (s)")])


def _form() -> html.Div:
    presets = wing_presets()
    default = DEFAULT_PRESET if DEFAULT_PRESET in presets else (presets[0] if presets else None)
    return html.Div(className="form", children=[
        _card("Wing and laminate",
              _field("Wing preset", "", dcc.Dropdown(
                  id="opt-preset", options=[{"label": n, "value": n} for n in presets],
                  value=default, clearable=False)),
              _field("Laminate family", "", dcc.RadioItems(
                  id="opt-family", value="VAT", inline=True, className="radio-row",
                  options=[{"label": " UD", "value": "UD"}, {"label": " UDrot", "value": "UDrot"},
                           {"label": " VAT", "value": "VAT"}])),
              html.P("UD: straight fibres along the span; UDrot: one rotated angle; VAT: the "
                     "angle varies linearly from root (θ0) to tip (θ1).", className="hint"),
              _field("Layers", "", dcc.RadioItems(
                  id="opt-layers", value=4, inline=True, className="radio-row",
                  options=[{"label": " 1 (fixed ply %)", "value": 1},
                           {"label": " 4 (0/±45/90, ±45 linked)", "value": 4}])),
              dcc.Checklist(id="opt-links", value=["pm45", "skins"], className="check-col",
                            options=[{"label": " link +45 / −45 thicknesses (4 layers)",
                                      "value": "pm45"},
                                     {"label": " link upper and lower skins", "value": "skins"}]),
              html.Div(id="opt-ply-block", hidden=True, children=[
                  html.Div(className="field-grid opt-ply-grid", children=[
                      _field("0°", "%", _num("opt-p0", PLY_DEFAULT[0], 0, 100)),
                      _field("±45°", "%", _num("opt-p45", PLY_DEFAULT[1], 0, 100)),
                      _field("90°", "%", _num("opt-p90", PLY_DEFAULT[2], 0, 100)),
                  ]),
                  html.P("Ply percentages must sum to 100.", className="hint"),
              ])),
        _card("Constraints and loads",
              dcc.Checklist(id="opt-constraints", value=["strain"], className="check-col",
                            options=[{"label": f" {lab}", "value": v} for v, lab in CONSTRAINTS]),
              _field("Load factors", "g", dcc.Input(
                  id="opt-load-factors", type="text", value=LOAD_FACTORS_DEFAULT,
                  placeholder="e.g. 2.5, -1 (empty: the design's load cases)",
                  className="text-input", style={"width": "100%"})),
              _field("Angles of attack", "deg", dcc.Input(
                  id="opt-alpha-cases", type="text", value="",
                  placeholder="e.g. 4, 8 (fixed α cases; optional)",
                  className="text-input", style={"width": "100%"})),
              _field("Lift requirement at those angles", "g", _num(
                  "opt-lift-factor", None, 0, LIFT_FACTOR_MAX,
                  placeholder="n: L ≥ n W/2 (optional)")),
              _field("Aero loads", "", dcc.RadioItems(
                  id="opt-aero-loads", value="rigid", inline=True, className="radio-row",
                  options=[{"label": " rigid", "value": "rigid"},
                           {"label": " elastic", "value": "elastic"}])),
              dcc.Checklist(id="opt-design-loads", value=[], className="check-col",
                            options=[{"label": " also the design's static load cases",
                                      "value": "yes"}]),
              html.P("Load factors trim the vortex-lattice loads to n W/2; angles of attack "
                     "fix α (with a lift requirement n, L ≥ n W/2 becomes a constraint). Rigid: "
                     "the loads of the undeformed wing, fixed while sizing. Elastic: the coupled "
                     "aeroelastic wing is solved exactly at every design, so the loads follow "
                     "the skins — a swept wing washes out under load and trims at a higher "
                     "angle. Both need a design with a flight section (e.g. business-jet); "
                     "without load factors or angles the design's static load cases are used.",
                     className="hint")),
        _card("Bounds and limits",
              html.Div(className="field-grid", children=[
                  _field("Minimum gauge t_min", "in", _num(
                      "opt-t-min", None, 0, T_LIMIT, placeholder="default")),
                  _field("Maximum thickness t_max", "in", _num(
                      "opt-t-max", T_MAX_DEFAULT, 0, T_LIMIT)),
              ]),
              html.P(f"t_min: per layer (empty: the default gauge, {T_MIN_DEFAULT[4]:g} in for "
                     f"4 layers, {T_MIN_DEFAULT[1]:g} in for 1); t_max bounds each Legendre "
                     "thickness coefficient of a layer (the total thickness for one layer).",
                     className="hint"),
              html.Div(id="opt-theta-block", children=html.Div(className="field-grid", children=[
                  _field("Fibre angle θ low", "deg", _num(
                      "opt-theta-low", THETA_DEFAULT[0], -THETA_LIMIT, THETA_LIMIT)),
                  _field("Fibre angle θ high", "deg", _num(
                      "opt-theta-high", THETA_DEFAULT[1], -THETA_LIMIT, THETA_LIMIT)),
              ])),
              html.Div(id="opt-ply-bounds-block", children=html.Div(
                  className="field-grid", children=[
                      _field("Ply % low", "%", _num("opt-ply-low", PLY_BOUNDS_DEFAULT[0], 0, 100)),
                      _field("Ply % high", "%", _num("opt-ply-high", PLY_BOUNDS_DEFAULT[1], 0, 100)),
                  ])),
              html.Div(className="field-grid", children=[
                  _field("Ply-drop rate limit", "in/in", _num(
                      "opt-ply-drop", None, 0, PLY_DROP_MAX, placeholder="off")),
                  _field("Flutter ratio", "λt/λb", _num(
                      "opt-flutter-ratio", FLUTTER_RATIO_DEFAULT, 1, FLUTTER_RATIO_MAX)),
                  _field("Strain knockdown", "", _num("opt-knockdown", 1.0, 0, 1)),
              ]),
              html.P("θ bounds apply to UDrot / VAT; ply % bounds to each layer of a 4-layer "
                     "skin with the ply-percentage constraint; the flutter ratio is the required "
                     "torsion/bending eigenvalue ratio (with flutter); the knockdown scales the "
                     "strain allowables.", className="hint")),
        _card("Resolution",
              html.Div(className="field-grid", children=[
                  _field("Thickness order", "", dcc.RadioItems(
                      id="opt-nt", value=3, inline=True, className="radio-row",
                      options=[{"label": " 2×2", "value": 2}, {"label": " 3×3", "value": 3}])),
                  _field("Ritz order", "", _num("opt-order", ORDER_DEFAULT, ORDER_MIN, ORDER_MAX, 1)),
                  _field("Max iterations", "", _num("opt-maxiter", MAXITER_DEFAULT, MAXITER_MIN,
                                                    MAXITER_MAX, 1)),
              ]),
              html.P("Ritz order 6 is quick; the dissertation uses 8.", className="hint")),
        html.Div(className="actions", children=[
            html.Button("Run", id="opt-run", n_clicks=0, className="button button-primary"),
            html.Button("Cancel", id="opt-cancel", n_clicks=0, disabled=True, className="button"),
        ]),
        html.Progress(id="opt-progress", value="0", max=str(MAXITER_DEFAULT),
                      className="run-progress"),
        html.Div(id="opt-status", className="verify-status", role="status", children="Ready."),
    ])


def empty_figure(text="Run an optimisation to see the weight history") -> go.Figure:
    return _empty_figure(text, height=300)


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
        dcc.Download(id="opt-design-download"),
        html.Div(className="panel-layout", children=[
            html.Aside(_form(), className="sidebar"),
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


# ------------------------------------------------------------------------ results

def _f(v):
    """A JSON-safe float (None for missing / non-finite)."""
    if v is None:
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def history_row(rec: dict) -> dict:
    mc = rec.get("max_constraint") or {}
    row = {"iteration": int(rec["iteration"]), "weight_lb": round(float(rec["weight"]), 4),
           "time_s": round(float(rec.get("time_s", 0.0)), 2)}
    for t in CONSTRAINT_TYPES:
        v = _f(mc.get(t))
        row[f"max_{t}"] = None if v is None else float(f"{v:.4g}")
    return row


def history_figure(rows: list[dict]) -> go.Figure:
    if not rows:
        return empty_figure("Waiting for the first iteration…")
    fig = go.Figure(go.Scatter(
        x=[r["iteration"] for r in rows], y=[r["weight_lb"] for r in rows], mode="lines+markers",
        line=dict(color=WEIGHT_COLOR), name="weight",
        hovertemplate="iteration %{x}<br>%{y:.5g} lb<extra></extra>"))
    fig.update_layout(template="plotly_white", height=300, margin=dict(l=60, r=20, t=30, b=50),
                      xaxis=dict(title="iteration", rangemode="tozero"),
                      yaxis=dict(title="skin weight (lb)"), showlegend=False)
    return fig


def history_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow([n for _, n in HISTORY_COLUMNS])
    for r in rows:
        w.writerow(["" if r.get(c) is None else r.get(c) for c, _ in HISTORY_COLUMNS])
    return buf.getvalue()


def _stat(label, value, detail=None, **kw) -> html.Div:
    return html.Div(className="stat", children=[
        html.Div(label, className="stat-label"),
        html.Div(value, className="stat-value", **kw),
        html.Div(detail or "", className="stat-detail"),
    ])


def _angles_text(angles: dict) -> str:
    parts = []
    for surf in ("upper", "lower"):
        a = angles.get(surf)
        if a is None:
            continue
        t0, t1 = (float(v) for v in a)
        parts.append(f"{surf}: θ0 {t0:+.1f}°, θ1 {t1:+.1f}°")
    return "; ".join(parts) or "–"


def result_panel(res: dict) -> list:
    ok = bool(res["converged"])
    if ok:
        banner = html.Div(id="opt-verdict", className="opt-verdict ok", role="status", children=[
            html.Strong("Converged."), html.Span(f" Feasible design found. {res['message']}")])
    else:
        why = "Infeasible" if not res["feasible"] else "NOT converged"
        banner = html.Div(id="opt-verdict", className="opt-verdict bad", role="alert", children=[
            html.Strong(f"{why}:"), html.Span(f" {res['message']}"),
            html.Div("The design below is the optimiser's last iterate, not an optimum.",
                     className="stat-detail")])
    wb = res["weight_breakdown"]
    cons = res.get("constraints") or {}
    mx = {k: v for k, v in (cons.get("max") or {}).items() if v is not None}
    stats = [
        _stat("Skin weight (lb)", f"{res['weight']:.2f}",
              f"upper {_f(wb.get('upper')):.2f} / lower {_f(wb.get('lower')):.2f}", id="opt-weight"),
        _stat("Active constraints", ", ".join(res["active"]) or "none",
              "max g: " + ", ".join(f"{k} {v:+.3g}" for k, v in mx.items()), id="opt-active"),
        _stat("Fibre angles", res["variables"]["family"],
              _angles_text(res["variables"].get("angles") or {}), id="opt-angles"),
        _stat("Run", f"{res['seconds']:.1f} s", f"{res['iterations']} iterations",
              id="opt-time"),
    ]
    kb = _f(cons.get("buckling_min_factor"))
    if kb is not None:
        stats.append(_stat("Min buckling factor", f"{kb:.3g}",
                           "panel buckling (critical when below 1)", id="opt-buckling"))
    return [banner, html.Div(className="summary", children=stats)] + aero_panel(cons)


def aero_panel(cons: dict) -> list:
    """The trim angle (deg) and half-wing lift (lbf) of each aerodynamic case, and the
    lift requirement of the fixed-alpha cases; [] without aerodynamic cases."""
    cases = cons.get("aero") or []
    if not cases:
        return []
    lift = cons.get("lift") or None
    head = html.Thead(html.Tr([html.Th("Aerodynamic case", style={"width": "auto"}),
                               html.Th("Loads"), html.Th("α (deg)"), html.Th("Lift (lbf)")]))
    body = []
    for c in cases:
        a, L = _f(c.get("alpha_deg")), _f(c.get("lift_lbf"))
        body.append(html.Tr(className="opt-aero-row", children=[
            html.Td(str(c.get("case", "")), className="label", style={"width": "auto"}),
            html.Td(str(c.get("loads") or ""), className="label"),
            html.Td("–" if a is None else f"{a:+.3f}", className="opt-aero-alpha"),
            html.Td("–" if L is None else f"{L:,.0f}", className="opt-aero-lift")]))
    out = [html.Table(id="opt-aero", className="results-table opt-aero",
                      children=[head, html.Tbody(body)])]
    detail = "Half-wing lift; trimmed cases carry n W/2 by construction."
    if lift and _f(lift.get("required")) is not None:
        got = ", ".join(f"{_f(v):,.0f}" for v in lift.get("lift") or [] if _f(v) is not None)
        detail = (f"Lift requirement of the fixed-α cases: L ≥ {_f(lift['required']):,.0f} lbf "
                  f"(half wing); lift {got or '–'} lbf. " + detail)
    out.append(html.P(detail, id="opt-lift", className="hint"))
    return out


def jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return _f(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def apply_href(design: dict) -> str | None:
    """``/design?d=<token>`` of a sized design, or None when the link would be too long."""
    token = files.encode_design(design)
    if len(token) > files.MAX_TOKEN_CHARS:
        return None
    return f"/design?d={token}"


def failure(exc: Exception) -> tuple[list, str]:
    """The error banner and status of a run that stopped with `exc`: a bad input
    (:class:`FormError`), a design or options the engine refuses (SpecError or a
    ValueError, e.g. from ``SizingOptions`` validation or a preset without a trim
    weight), or an unexpected failure."""
    if isinstance(exc, FormError):
        return [html.Strong("Check the inputs:"), html.Span(str(exc))], "Not run."
    if isinstance(exc, (SpecError, ValueError)):
        return [html.Strong("Invalid design or options:"), html.Span(str(exc))], "Failed."
    return [html.Strong("The optimisation failed:"),
            html.Span(f"{type(exc).__name__}: {exc}")], "Failed."


# ---------------------------------------------------------------------- callbacks

@callback(Output("opt-ply-block", "hidden"), Input("opt-layers", "value"))
def _ply_block(layers):
    return layers != 1


@callback(Output("opt-theta-block", "hidden"), Input("opt-family", "value"))
def _theta_block(family):
    return family == "UD"


@callback(Output("opt-ply-bounds-block", "hidden"), Input("opt-layers", "value"),
          Input("opt-constraints", "value"))
def _ply_bounds_block(layers, constraints):
    return not (layers == 4 and "ply_percent" in (constraints or []))


@callback(
    output=dict(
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
    ),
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
    progress=[Output("opt-progress", "value"), Output("opt-progress", "max"),
              Output("opt-status", "children"), Output("opt-history-table", "data"),
              Output("opt-history-fig", "figure"), Output("opt-history-store", "data")],
    cancel=[Input("opt-cancel", "n_clicks")],
    prevent_initial_call=True,
)
def _run(set_progress, n_clicks, preset, family, layers, p0, p45, p90, constraints,
         load_factors, design_loads, nt, order, maxiter, links, **options):
    from engine.sizing import optimize

    keep = dict(result=no_update, actions_hidden=no_update, href=no_update, table=no_update,
                figure=no_update, store=no_update, design_hidden=no_update, design=no_update)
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
                      f"{aero})…", [], empty_figure("Waiting for the first iteration…"), []))

        def report(rec):
            rows.append(history_row(rec))
            last = rows[-1]
            set_progress((str(min(last["iteration"], opts.maxiter)), str(opts.maxiter),
                          f"Iteration {last['iteration']} (max {opts.maxiter}): weight "
                          f"{last['weight_lb']:.2f} lb, {time.perf_counter() - t0:.1f} s",
                          list(rows), history_figure(rows), list(rows)))

        from engine.threads import limited
        with limited():  # STEERWING_BLAS_THREADS (default 1): processes share the cores
            res = jsonable(optimize(design, opts, callback=report).to_dict())
    except Exception as exc:  # noqa: BLE001  (failure() logs the unexpected ones)
        if not isinstance(exc, (FormError, SpecError, ValueError)):
            log.exception("optimise %s failed", preset)
        error, status = failure(exc)
        return {**keep, "error": error, "error_hidden": False, "status": status}
    rows = [history_row(r) for r in res["history"]]
    href = apply_href(res["design"])
    verdict = "converged" if res["converged"] else (
        "infeasible" if not res["feasible"] else "NOT converged")
    status = (f"Done in {time.perf_counter() - t0:.1f} s: {verdict} after {res['iterations']} "
              f"iterations, {res['weight']:.2f} lb."
              + ("" if href else " (The sized design is too large for a link.)"))
    figure = history_figure(rows)
    # a full bar at the end (same status and history, whichever update lands last)
    set_progress(("1", "1", status, rows, figure, rows))
    return dict(result=result_panel(res), error=None, error_hidden=True, actions_hidden=href is None,
                design_hidden=False, design=res["design"], href=href or "/design", table=rows, figure=figure, store=rows, status=status)


@callback(Output("opt-status", "children", allow_duplicate=True),
          Output("opt-result", "children", allow_duplicate=True),
          Output("opt-actions", "hidden", allow_duplicate=True),
          Output("opt-design-actions", "hidden", allow_duplicate=True),
          Input("opt-cancel", "n_clicks"), State("opt-history-store", "data"),
          prevent_initial_call=True)
def _cancelled(n_clicks, rows):
    if not n_clicks:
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
    if not n_clicks or not rows:
        return no_update
    return dcc.send_string(history_csv(rows), "optimisation-history.csv", type="text/csv")


@callback(Output("opt-design-download", "data"), Input("opt-design-button", "n_clicks"),
          State("opt-design-store", "data"), State("opt-preset", "value"), prevent_initial_call=True)
def _download_design(n_clicks, design, preset):
    if not n_clicks or not design:
        return no_update
    import json
    return dcc.send_string(json.dumps(design, indent=1), f"{preset or 'wing'}-sized.json",
                           type="application/json")


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/optimise", name="Optimise", order=30, title="steerwing · optimise",
    description=("Minimum skin weight sizing of a wing (UD, UDrot or VAT skins) under strain, "
                 "flutter, ply-percentage and panel-buckling constraints, with live history."),
    layout=layout,
)
