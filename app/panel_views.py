"""What the Panel page's callbacks show from an engine result: the buckling-factor
table (the first factors λ with the critical loads λ·N in lbf/in, and a note on negative
factors and the pre-buckling resultants), the natural-frequency table (Hz), the summary
stats (degrees of freedom, solve time in s, weight in lb, the largest static deflection
in in and where, x and y in in), the mode pickers' options and the error box.
"""
from __future__ import annotations

import math

from dash import html

from app.panel_layout import BUCKLING_HEAD, FREQ_HEAD, placeholder_table

N_BUCKLING_SHOWN = 5
N_FREQ_SHOWN = 10


def _fmt(v, digits: int = 5) -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return "–"
    return f"{v:.{digits}g}" if math.isfinite(v) else "–"


def _pos(v) -> str:
    """A coordinate (in) to 0.001 in, without "-0.000"."""
    try:
        v = float(v)
    except (TypeError, ValueError):
        return "–"
    return f"{v + 0.0:.3f}" if abs(v) >= 5e-4 else "0.000"


def buckling_table(result: dict, loads: dict) -> tuple[html.Table, str]:
    """The first buckling factors with the critical loads λ·N of the applied components."""
    buckling = result.get("buckling")
    if buckling is None:
        return placeholder_table("panel-buckling-table", BUCKLING_HEAD,
                                  "Buckling not requested"), ""
    factors = list(buckling.get("factors") or [])[:N_BUCKLING_SHOWN]
    comps = [(k, loads.get(k, 0) or 0) for k in ("Nx", "Ny", "Nxy")]
    comps = [(k, n) for k, n in comps if n]
    head = BUCKLING_HEAD + [f"λ·{k} (lbf/in)" for k, _ in comps]
    note = ""
    negative = list(buckling.get("negative_factors") or [])
    if negative:
        smallest = min(negative, key=abs)
        note = (f"{len(negative)} negative factor(s) too: the panel would also buckle under the "
                f"reversed load, first at λ = {_fmt(smallest, 4)}.")
    pre = buckling.get("prebuckling") or {}
    spans = [f"{k} {_fmt(r['min'], 4)} … {_fmt(r['max'], 4)}" for k, r in pre.items()
             if isinstance(r, dict) and {"min", "max"} <= r.keys()
             and abs(r["max"] - r["min"]) > 1e-6 * (abs(r["max"]) + abs(r["min"]) + 1e-30)]
    if spans:
        note = (f"Pre-buckling resultants over the panel (lbf/in): {', '.join(spans)}. "
                + note).strip()
    if not factors:
        msg = "No positive factor: this load does not buckle the panel"
        return placeholder_table("panel-buckling-table", head, msg), note
    rows = [html.Tr([html.Td(str(i + 1)), html.Td(_fmt(lam), className="num factor")]
                    + [html.Td(_fmt(lam * n, 4), className="num") for _, n in comps])
            for i, lam in enumerate(factors)]
    table = html.Table(id="panel-buckling-table", className="results-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(rows)])
    return table, note


def freq_table(result: dict) -> html.Table:
    modes = result.get("modes")
    if modes is None:
        return placeholder_table("panel-freq-table", FREQ_HEAD, "Vibration not requested")
    freqs = list(modes.get("frequencies_hz") or [])[:N_FREQ_SHOWN]
    if not freqs:
        return placeholder_table("panel-freq-table", FREQ_HEAD, "No modes")
    rows = [html.Tr([html.Td(str(i + 1)), html.Td(_fmt(f), className="num")])
            for i, f in enumerate(freqs)]
    return html.Table(id="panel-freq-table", className="results-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in FREQ_HEAD])), html.Tbody(rows)])


def _stat(label: str, value, detail=None, id_: str | None = None) -> html.Div:
    kw = {"id": id_} if id_ else {}
    return html.Div(className="stat", children=[
        html.Div(label, className="stat-label"),
        html.Div(value, className="stat-value", **kw),
        html.Div(detail or "", className="stat-detail"),
    ])


def summary(result: dict, from_cache: bool, design: dict | None = None) -> list:
    t = result.get("timings_s") or {}
    parts = [f"{k} {_fmt(t[k], 2)} s" for k in ("assembly", "buckling", "modes", "static")
             if k in t]
    stats = [
        _stat("Degrees of freedom", f"{result.get('dof', '–')}",
              f"{result.get('dof_free', '–')} free after boundary conditions", "panel-dof"),
        _stat("Solve time", f"{_fmt(t.get('total'), 3)} s",
              ("from cache · " if from_cache else "") + ", ".join(parts), "panel-time"),
    ]
    if result.get("weight_lb") is not None:
        stats.append(_stat("Weight", f"{_fmt(result['weight_lb'], 4)} lb",
                           f"Ritz order {result.get('order', '–')}"
                           + (f", in-plane edges {result['inplane']}" if result.get("inplane")
                              else "")))
    static = result.get("static") or {}
    peak = static.get("max_deflection")
    if peak and design and design.get("loads", {}).get("pressure"):
        stats.append(_stat("Max deflection |w|", f"{_fmt(peak.get('value'), 4)} in",
                           f"at x = {_pos(peak.get('x'))} in, y = {_pos(peak.get('y'))} in"))
    return stats


def mode_options(n: int) -> list[dict]:
    return [{"label": str(i + 1), "value": i} for i in range(n)]


def error_box(title: str, message: str) -> list:
    return [html.Strong(title), html.Span(message)]
