"""Panel page: one quadrilateral laminated (VAT) panel — buckling, vibration, statics.

The form builds a design file (the same JSON as the CLI and the tests), the Run
button sends it through the result cache (:func:`app.cache.run_with_info`), and the
page shows the buckling factors, natural frequencies, DOF count, solve time and the
mode shapes.  Invalid designs (``engine.design.SpecError``) are reported in an alert.

Stable element ids (tests and docs rely on them): ``panel-run``, ``panel-order``,
``panel-nx``, ``panel-error``, ``panel-buckling-table``, ``panel-freq-table``,
``panel-buckling-mode``, ``panel-vibration-mode``; also ``panel-summary``,
``panel-dof``, ``panel-time``, ``panel-static``.
"""
from __future__ import annotations

import copy
import json
import logging
import math
from typing import Any

import dash
from dash import Input, Output, State, callback, dash_table, dcc, html, no_update

from app import figures
from app.cache import run_with_info
from app.components import card as _card
from app.components import field as _field
from engine.design import SpecError

log = logging.getLogger(__name__)


# --------------------------------------------------------------------------- defaults

DEFAULT_DESIGN: dict = {
    "kind": "plate", "name": "VAT1 square SSSS",
    "corners": [[-5, -5], [5, -5], [5, 5], [-5, 5]],
    "material": {"E1": 22.15e6, "E2": 1.38e6, "G12": 0.86e6, "nu12": 0.321,
                 "G13": 0.86e6, "G23": 0.49e6, "density": 0.058},
    "laminate": {"preset": "VAT1", "ply_thickness": 0.0053},
    "bc": "SSSS", "loads": {"Nx": -100, "Ny": 0, "Nxy": 0, "pressure": 0},
    "analyses": ["buckling", "modes", "static"], "order": 10, "n_modes": 10,
    "probes": [[0, 0]],
}

PRESETS = ["QI", "AP", "VAT1", "VAT2", "VAT3", "UD"]
ANALYSES = [("buckling", "Buckling"), ("modes", "Vibration modes"), ("static", "Static")]
N_BUCKLING_SHOWN = 5
N_FREQ_SHOWN = 10
ORDER_MIN, ORDER_MAX = 4, 16

#: the ply table's starting stack, bottom to top: [0/45/-45/90]s plus one steered pair
DEFAULT_PLIES = [
    {"angle": 0, "phi": None, "T0": None, "T1": None, "thickness": 0.0053},
    {"angle": None, "phi": 0, "T0": 45, "T1": 0, "thickness": 0.0053},
    {"angle": None, "phi": 0, "T0": -45, "T1": 0, "thickness": 0.0053},
    {"angle": 90, "phi": None, "T0": None, "T1": None, "thickness": 0.0053},
    {"angle": 90, "phi": None, "T0": None, "T1": None, "thickness": 0.0053},
    {"angle": None, "phi": 0, "T0": -45, "T1": 0, "thickness": 0.0053},
    {"angle": None, "phi": 0, "T0": 45, "T1": 0, "thickness": 0.0053},
    {"angle": 0, "phi": None, "T0": None, "T1": None, "thickness": 0.0053},
]

# (id suffix, label, unit, key in the design's sub-dict)
MATERIAL_FIELDS = [
    ("e1", "E1", "psi", "E1"), ("e2", "E2", "psi", "E2"), ("g12", "G12", "psi", "G12"),
    ("nu12", "ν12", "–", "nu12"), ("g13", "G13", "psi", "G13"), ("g23", "G23", "psi", "G23"),
    ("density", "Weight density", "lb/in³", "density"),
]
LOAD_FIELDS = [
    ("nx", "Nx", "lbf/in", "Nx"), ("ny", "Ny", "lbf/in", "Ny"),
    ("nxy", "Nxy", "lbf/in", "Nxy"), ("pressure", "Pressure", "psi", "pressure"),
]
CORNER_IDS = [f"panel-c{i}{ax}" for i in range(1, 5) for ax in ("x", "y")]
MATERIAL_IDS = [f"panel-{s}" for s, *_ in MATERIAL_FIELDS]
LOAD_IDS = [f"panel-{s}" for s, *_ in LOAD_FIELDS]
BC_IDS = [f"panel-bc-{k}" for k in range(1, 5)]
NUMERIC_IDS = CORNER_IDS + MATERIAL_IDS + LOAD_IDS + ["panel-ply-thickness"]

PLY_COLUMNS = [
    ("angle", "angle θ (deg)"), ("phi", "φ (deg)"), ("T0", "T0 (deg)"),
    ("T1", "T1 (deg)"), ("thickness", "thickness (in)"),
]


# ------------------------------------------------------------------ form <-> design

class FormError(ValueError):
    """A form field is empty or malformed (before the design reaches the engine)."""


def _number(value: Any, label: str, *, integer: bool = False) -> float | int:
    if value is None or (isinstance(value, str) and not value.strip()):
        raise FormError(f"{label} is empty or not a number")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise FormError(f"{label} is not a number: {value!r}") from None
    if not math.isfinite(number):
        raise FormError(f"{label} must be finite, got {value!r}")
    if integer:
        if number != int(number):
            raise FormError(f"{label} must be a whole number, got {value!r}")
        return int(number)
    return int(number) if number.is_integer() and abs(number) < 1e15 else number


def _blank(value: Any) -> bool:
    return value is None or (isinstance(value, str) and not value.strip())


def plies_from_table(rows: list[dict] | None) -> list[dict]:
    """Design-file plies from the ply table (bottom to top).

    A row with an angle is a straight ply ``{"angle", "thickness"}``; a row without
    one is a steered ply ``{"phi", "T0", "T1", "thickness"}`` (blank φ means 0).
    """
    rows = [r for r in (rows or []) if any(not _blank(v) for v in r.values())]
    if not rows:
        raise FormError("the ply table is empty: add at least one ply")
    plies = []
    for k, row in enumerate(rows, start=1):
        where = f"ply {k} (from the bottom)"
        thickness = _number(row.get("thickness"), f"{where}: thickness")
        steer = [row.get(c) for c in ("T0", "T1")]
        if not _blank(row.get("angle")):
            if any(not _blank(v) for v in steer):
                raise FormError(f"{where}: give either an angle (straight ply) or T0 and T1 "
                                "(steered ply), not both")
            plies.append({"angle": _number(row["angle"], f"{where}: angle"),
                          "thickness": thickness})
        else:
            if any(_blank(v) for v in steer):
                raise FormError(f"{where}: a straight ply needs an angle, a steered ply "
                                "needs T0 and T1")
            phi = 0 if _blank(row.get("phi")) else _number(row["phi"], f"{where}: φ")
            plies.append({"phi": phi, "T0": _number(row["T0"], f"{where}: T0"),
                          "T1": _number(row["T1"], f"{where}: T1"), "thickness": thickness})
    return plies


def build_design(form: dict) -> dict:
    """The design file of the panel form.

    ``form`` maps the form's ids without the ``panel-`` prefix to their values:
    ``c1x`` … ``c4y``, the material and load fields, ``bc-1`` … ``bc-4``,
    ``laminate-mode`` ("preset" or "plies"), ``preset``, ``ply-thickness``, ``plies``
    (table rows), ``order``, ``analyses``, ``name``.  Raises :class:`FormError` for
    empty or non-numeric fields; everything else is the engine's to validate.
    """
    corners = [[_number(form.get(f"c{i}x"), f"corner {i} x (in)"),
                _number(form.get(f"c{i}y"), f"corner {i} y (in)")] for i in range(1, 5)]
    material = {key: _number(form.get(s), f"{label} ({unit})")
                for s, label, unit, key in MATERIAL_FIELDS}
    loads = {key: _number(form.get(s), f"{label} ({unit})") for s, label, unit, key in LOAD_FIELDS}
    bc = ""
    for k in range(1, 5):
        letter = form.get(f"bc-{k}")
        if letter not in ("S", "C", "F"):
            raise FormError(f"edge {k}: choose a boundary condition (S, C or F)")
        bc += letter
    analyses = [a for a, _ in ANALYSES if a in (form.get("analyses") or [])]
    if not analyses:
        raise FormError("choose at least one analysis")
    order = _number(form.get("order"), "Ritz order", integer=True)
    cx = sum(c[0] for c in corners) / 4.0
    cy = sum(c[1] for c in corners) / 4.0
    design = {
        "kind": "plate",
        "name": (form.get("name") or "").strip() or "panel",
        "corners": corners,
        "material": material,
    }
    if form.get("laminate-mode") == "plies":
        design["plies"] = plies_from_table(form.get("plies"))
    else:
        preset = form.get("preset")
        if not preset:
            raise FormError("choose a laminate preset")
        design["laminate"] = {"preset": preset,
                              "ply_thickness": _number(form.get("ply-thickness"),
                                                       "ply thickness (in)")}
    design.update({
        "bc": bc, "loads": loads, "analyses": analyses, "order": order,
        "n_modes": DEFAULT_DESIGN["n_modes"],
        "probes": [[_clean(cx), _clean(cy)]],
    })
    return design


def form_values(design: dict) -> dict:
    """The form values (as :func:`build_design` takes them) of a preset-laminate design."""
    form = {f"c{i}{ax}": design["corners"][i - 1][j]
            for i in range(1, 5) for j, ax in enumerate("xy")}
    form.update({s: design["material"][key] for s, _l, _u, key in MATERIAL_FIELDS})
    form.update({s: design["loads"].get(key, 0) for s, _l, _u, key in LOAD_FIELDS})
    form.update({f"bc-{k + 1}": design["bc"][k] for k in range(4)})
    form.update({"name": design.get("name", ""), "order": design.get("order", 10),
                 "analyses": list(design.get("analyses", [a for a, _ in ANALYSES]))})
    if "plies" in design:
        form.update({"laminate-mode": "plies", "plies": [
            {c: p.get(c) for c, _ in PLY_COLUMNS} for p in design["plies"]]})
    else:
        form.update({"laminate-mode": "preset", "preset": design["laminate"]["preset"],
                     "ply-thickness": design["laminate"].get("ply_thickness")})
    return form


def _clean(v: float) -> float | int:
    return int(v) if float(v).is_integer() else v


# ------------------------------------------------------------------------- layout

def _num_input(id_: str, value, *, width: str = "100%", **kw) -> dcc.Input:
    return dcc.Input(id=id_, type="number", value=value, step="any", className="num-input",
                     style={"width": width}, **kw)


def _form(d: dict) -> html.Div:
    corners = d["corners"]
    corner_rows = [
        html.Div(className="corner-row", children=[
            html.Span(f"{i}", className="corner-index", title=f"corner {i}"),
            _num_input(f"panel-c{i}x", corners[i - 1][0]),
            _num_input(f"panel-c{i}y", corners[i - 1][1]),
        ]) for i in range(1, 5)
    ]
    mat = d["material"]
    loads = d["loads"]
    edges = [f"{k} → {k % 4 + 1}" for k in range(1, 5)]
    return html.Div(className="form", children=[
        _card("Design", _field("Name", "", dcc.Input(id="panel-name", type="text",
                                                      value=d["name"], debounce=True,
                                                      className="text-input"))),
        _card("Geometry",
              html.P("Corners in order (counter-clockwise); edge k runs from corner k to k+1.",
                     className="hint"),
              html.Div(className="corner-row corner-head",
                       children=[html.Span("#"), html.Span("x (in)"), html.Span("y (in)")]),
              *corner_rows),
        _card("Laminate",
              dcc.RadioItems(
                  id="panel-laminate-mode", value="preset", inline=True, className="radio",
                  options=[{"label": "Preset", "value": "preset"},
                           {"label": "Ply table", "value": "plies"}]),
              html.Div(id="panel-preset-block", children=[
                  _field("Preset", "", dcc.Dropdown(
                      id="panel-preset", options=PRESETS, value=d["laminate"]["preset"],
                      clearable=False, searchable=False)),
                  _field("Ply thickness", "in", _num_input(
                      "panel-ply-thickness", d["laminate"]["ply_thickness"])),
              ]),
              html.Div(id="panel-plies-block", hidden=True, children=[
                  html.P("Bottom to top. Straight ply: angle. Steered ply φ⟨T0|T1⟩: "
                         "leave the angle blank.", className="hint"),
                  dash_table.DataTable(
                      id="panel-plies", data=copy.deepcopy(DEFAULT_PLIES),
                      columns=[{"id": c, "name": n, "type": "numeric", "editable": True}
                               for c, n in PLY_COLUMNS],
                      editable=True, row_deletable=True,
                      style_table={"overflowX": "auto"},
                      style_cell={"fontFamily": "inherit", "fontSize": "13px",
                                  "padding": "3px 6px", "minWidth": "52px",
                                  "textAlign": "right"},
                      style_header={"fontWeight": "600", "backgroundColor": "#f1f4f7",
                                    "whiteSpace": "normal", "height": "auto"},
                  ),
                  html.Button("Add ply", id="panel-add-ply", n_clicks=0,
                              className="button button-small"),
              ]),
              ),
        _card("Material", html.Div(className="field-grid", children=[
            _field(label, unit, _num_input(f"panel-{s}", mat[key]))
            for s, label, unit, key in MATERIAL_FIELDS
        ])),
        _card("Boundary conditions",
              html.P("S simply supported, C clamped, F free.", className="hint"),
              html.Div(className="field-grid bc-grid", children=[
                  _field(f"Edge {edges[k]}", "", dcc.Dropdown(
                      id=BC_IDS[k], options=["S", "C", "F"], value=d["bc"][k],
                      clearable=False, searchable=False))
                  for k in range(4)
              ])),
        _card("Loads",
              html.P("Uniform edge loads; compression is negative.", className="hint"),
              html.Div(className="field-grid", children=[
                  _field(label, unit, _num_input(f"panel-{s}", loads[key]))
                  for s, label, unit, key in LOAD_FIELDS
              ])),
        _card("Analysis",
              _field("Ritz order (terms per direction)", "", dcc.Slider(
                  id="panel-order", min=ORDER_MIN, max=ORDER_MAX, step=1, value=d["order"],
                  marks={k: str(k) for k in range(ORDER_MIN, ORDER_MAX + 1, 2)},
                  allow_direct_input=True, className="order-slider")),
              dcc.Checklist(id="panel-analyses", inline=True, className="checklist",
                            options=[{"label": lbl, "value": v} for v, lbl in ANALYSES],
                            value=list(d["analyses"]))),
        html.Div(className="actions", children=[
            html.Button("Run", id="panel-run", n_clicks=0, className="button button-primary"),
            html.Button("Download design (JSON)", id="panel-download-button", n_clicks=0,
                        className="button"),
            dcc.Download(id="panel-download"),
        ]),
    ])


def _placeholder_table(id_: str, head: list[str], message: str) -> html.Table:
    return html.Table(id=id_, className="results-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in head])),
        html.Tbody(html.Tr(html.Td(message, colSpan=len(head), className="empty"))),
    ])


BUCKLING_HEAD = ["Mode", "λ"]
FREQ_HEAD = ["Mode", "f (Hz)"]


def _results() -> html.Div:
    return html.Div(className="results", children=[
        html.Div(id="panel-error", className="alert", role="alert", hidden=True),
        html.Div(id="panel-summary", className="summary"),
        html.Div(className="two-col", children=[
            _card("Buckling factors λ (× applied load)",
                  html.Div(id="panel-buckling-wrap", children=_placeholder_table(
                      "panel-buckling-table", BUCKLING_HEAD, "Press Run")),
                  html.P(id="panel-buckling-note", className="hint")),
            _card("Natural frequencies",
                  html.Div(id="panel-freq-wrap", children=_placeholder_table(
                      "panel-freq-table", FREQ_HEAD, "Press Run"))),
        ]),
        html.Div(className="two-col", children=[
            _card("Buckling mode shape",
                  html.Div(className="mode-picker-row", children=[
                      html.Span("Mode", className="mode-picker-label"),
                      dcc.RadioItems(id="panel-buckling-mode-index", options=[], value=0,
                                     inline=True, className="mode-picker")]),
                  dcc.Graph(id="panel-buckling-mode", figure=figures.empty_figure("Press Run"),
                            config={"displaylogo": False}, className="mode-graph"),
                  class_name="figure-card"),
            _card("Vibration mode shape",
                  html.Div(className="mode-picker-row", children=[
                      html.Span("Mode", className="mode-picker-label"),
                      dcc.RadioItems(id="panel-vibration-mode-index", options=[], value=0,
                                     inline=True, className="mode-picker")]),
                  dcc.Graph(id="panel-vibration-mode", figure=figures.empty_figure("Press Run"),
                            config={"displaylogo": False}, className="mode-graph"),
                  class_name="figure-card"),
        ]),
        html.Div(id="panel-static-wrap", hidden=True, children=_card(
            "Static deflection",
            dcc.Graph(id="panel-static", figure=figures.empty_figure(""),
                      config={"displaylogo": False}, className="mode-graph"),
            class_name="figure-card")),
    ])


def layout(**_query):
    return html.Div(className="page panel-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Single panel"),
            html.P(className="lead", children=(
                "A quadrilateral laminated panel, straight-fibre or tow-steered, solved "
                "with the Ritz method: linear buckling under the edge loads, free "
                "vibration and the static response to pressure.")),
        ]),
        dcc.Store(id="panel-design", storage_type="memory"),
        html.Div(className="panel-layout", children=[
            html.Aside(_form(DEFAULT_DESIGN), className="sidebar"),
            html.Main(dcc.Loading(_results(), type="dot", delay_show=400,
                                  overlay_style={"visibility": "visible", "opacity": 0.55}),
                      className="main"),
        ]),
    ])


# ------------------------------------------------------------------ result views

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
        return _placeholder_table("panel-buckling-table", BUCKLING_HEAD,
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
        return _placeholder_table("panel-buckling-table", head, msg), note
    rows = [html.Tr([html.Td(str(i + 1)), html.Td(_fmt(lam), className="num factor")]
                    + [html.Td(_fmt(lam * n, 4), className="num") for _, n in comps])
            for i, lam in enumerate(factors)]
    table = html.Table(id="panel-buckling-table", className="results-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(rows)])
    return table, note


def freq_table(result: dict) -> html.Table:
    modes = result.get("modes")
    if modes is None:
        return _placeholder_table("panel-freq-table", FREQ_HEAD, "Vibration not requested")
    freqs = list(modes.get("frequencies_hz") or [])[:N_FREQ_SHOWN]
    if not freqs:
        return _placeholder_table("panel-freq-table", FREQ_HEAD, "No modes")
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


def _mode_options(n: int) -> list[dict]:
    return [{"label": str(i + 1), "value": i} for i in range(n)]


def _error_box(title: str, message: str) -> list:
    return [html.Strong(title), html.Span(message)]


# ---------------------------------------------------------------------- callbacks

_FORM_STATE = {
    **{i.removeprefix("panel-"): State(i, "value") for i in NUMERIC_IDS + BC_IDS},
    "name": State("panel-name", "value"),
    "laminate-mode": State("panel-laminate-mode", "value"),
    "preset": State("panel-preset", "value"),
    "plies": State("panel-plies", "data"),
    "order": State("panel-order", "value"),
    "analyses": State("panel-analyses", "value"),
}


@callback(
    output=dict(
        design=Output("panel-design", "data"),
        buckling=Output("panel-buckling-wrap", "children"),
        note=Output("panel-buckling-note", "children"),
        freqs=Output("panel-freq-wrap", "children"),
        summary=Output("panel-summary", "children"),
        error=Output("panel-error", "children"),
        error_hidden=Output("panel-error", "hidden"),
        b_options=Output("panel-buckling-mode-index", "options"),
        b_value=Output("panel-buckling-mode-index", "value"),
        v_options=Output("panel-vibration-mode-index", "options"),
        v_value=Output("panel-vibration-mode-index", "value"),
        static_hidden=Output("panel-static-wrap", "hidden"),
    ),
    inputs=dict(
        clicks=Input("panel-run", "n_clicks"),
        submits=[Input(i, "n_submit") for i in NUMERIC_IDS],
        form=_FORM_STATE,
        b_value=State("panel-buckling-mode-index", "value"),
        v_value=State("panel-vibration-mode-index", "value"),
    ),
    running=[(Output("panel-run", "disabled"), True, False),
             (Output("panel-run", "children"), "Running…", "Run")],
)
def run_panel(clicks, submits, form, b_value, v_value):
    """Build the design from the form, solve it through the cache, fill the tables."""
    cleared = dict(
        design=None,
        buckling=_placeholder_table("panel-buckling-table", BUCKLING_HEAD, "No result"),
        note="",
        freqs=_placeholder_table("panel-freq-table", FREQ_HEAD, "No result"),
        summary=[], b_options=[], b_value=0, v_options=[], v_value=0, static_hidden=True,
    )
    try:
        design = build_design(form)
        result, from_cache = run_with_info(design)
    except FormError as exc:
        return {**cleared, "error": _error_box("Check the form: ", str(exc)),
                "error_hidden": False}
    except SpecError as exc:
        return {**cleared, "error": _error_box("Invalid design: ", str(exc)),
                "error_hidden": False}
    except Exception as exc:  # noqa: BLE001 — the page must survive an engine failure
        log.exception("engine run failed")
        return {**cleared,
                "error": _error_box("The engine failed: ", f"{type(exc).__name__}: {exc}"),
                "error_hidden": False}

    table, note = buckling_table(result, design["loads"])
    n_b = len(((result.get("buckling") or {}).get("shapes")) or [])
    n_v = len(((result.get("modes") or {}).get("shapes")) or [])
    n_b = min(n_b, N_BUCKLING_SHOWN)
    n_v = min(n_v, N_FREQ_SHOWN)
    # a static result is only worth a figure when something pushes the panel sideways
    has_static = bool(result.get("static")) and bool(design["loads"].get("pressure"))
    return dict(
        design=design, buckling=table, note=note, freqs=freq_table(result),
        summary=summary(result, from_cache, design), error=None, error_hidden=True,
        b_options=_mode_options(n_b), b_value=b_value if (b_value or 0) < n_b else 0,
        v_options=_mode_options(n_v), v_value=v_value if (v_value or 0) < n_v else 0,
        static_hidden=not has_static,
    )


@callback(
    Output("panel-buckling-mode", "figure"),
    Output("panel-vibration-mode", "figure"),
    Output("panel-static", "figure"),
    Input("panel-design", "data"),
    Input("panel-buckling-mode-index", "value"),
    Input("panel-vibration-mode-index", "value"),
)
def draw_modes(design, b_index, v_index):
    """Mode-shape contours of the last design run (read back from the cache)."""
    if not design:
        blank = figures.empty_figure("No result")
        return blank, blank, blank
    try:
        result, _ = run_with_info(design)
    except Exception as exc:  # noqa: BLE001
        log.exception("could not read back the result")
        blank = figures.empty_figure(f"No result: {exc}")
        return blank, blank, blank
    corners = design["corners"]
    return (figures.buckling_mode_figure(result, corners, b_index or 0),
            figures.vibration_mode_figure(result, corners, v_index or 0),
            figures.static_deflection_figure(result, corners))


@callback(
    Output("panel-preset-block", "hidden"),
    Output("panel-plies-block", "hidden"),
    Input("panel-laminate-mode", "value"),
)
def toggle_laminate(mode):
    return mode == "plies", mode != "plies"


@callback(
    Output("panel-plies", "data"),
    Input("panel-add-ply", "n_clicks"),
    State("panel-plies", "data"),
    prevent_initial_call=True,
)
def add_ply(_clicks, rows):
    rows = list(rows or [])
    new = dict(rows[-1]) if rows else {"angle": 0, "phi": None, "T0": None, "T1": None,
                                        "thickness": 0.0053}
    return rows + [new]


@callback(
    Output("panel-download", "data"),
    Input("panel-download-button", "n_clicks"),
    State("panel-design", "data"),
    prevent_initial_call=True,
)
def download_design(_clicks, design):
    if not design:
        return no_update
    name = "".join(c if c.isalnum() or c in "-_" else "_" for c in design.get("name", "panel"))
    return dict(content=json.dumps(design, indent=2), filename=f"{name or 'panel'}.json",
                type="application/json")


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/panel", name="Panel", order=10, title="steerwing · panel",
    description=("A single quadrilateral laminated panel, straight or tow-steered: "
                 "buckling factors, natural frequencies and mode shapes."),
    layout=layout,
)
