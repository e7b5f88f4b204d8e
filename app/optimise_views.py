"""What the Optimise page shows of a sizing run: the design-history rows (weight in
lb, the largest constraint value g of each type, time in s), the weight-vs-iteration
figure and its placeholder, the history as CSV, the result panel (the verdict, skin
weights in lb, active constraints, fibre angles in deg, run time in s, the minimum
panel-buckling factor) with the aerodynamic cases (trim angle in deg, half-wing lift in
lbf, the lift requirement), the JSON-safe form of the engine's result, the "Apply to
Design page" link and the error banner of a failed run (:func:`failure`).
"""
from __future__ import annotations

import csv
import io
import math

import numpy as np
import plotly.graph_objects as go
from dash import html

from app.components import empty_figure as _empty_figure
from app.designs import files
from app.forms import FormError
from app.optimise_layout import CONSTRAINT_TYPES, HISTORY_COLUMNS
from engine.design import SpecError

WEIGHT_COLOR = "#1d5f8a"


def empty_figure(text="Run an optimisation to see the weight history") -> go.Figure:
    return _empty_figure(text, height=300)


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
