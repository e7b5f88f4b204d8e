"""Panel page: one quadrilateral laminated (VAT) panel — buckling, vibration, statics.

The form builds a design file (the same JSON as the CLI and the tests), the Run
button sends it through the result cache (:func:`app.cache.run_with_info`), and the
page shows the buckling factors, natural frequencies, DOF count, solve time and the
mode shapes.  Invalid designs (``engine.design.SpecError``) are reported in an alert.
The form and the results column are built by :mod:`app.panel_layout`, the tables and
stats filled from a result by :mod:`app.panel_views`.

Stable element ids (tests and docs rely on them): ``panel-run``, ``panel-order``,
``panel-nx``, ``panel-error``, ``panel-buckling-table``, ``panel-freq-table``,
``panel-buckling-mode``, ``panel-vibration-mode``; also ``panel-summary``,
``panel-dof``, ``panel-time``, ``panel-static``.
"""
from __future__ import annotations

import json
import logging
import math
from typing import Any

import dash
from dash import Input, Output, State, callback, dcc, html, no_update

from app import figures
from app.cache import run_with_info
from app.panel_layout import (
    ANALYSES,
    BC_IDS,
    BUCKLING_HEAD,
    FREQ_HEAD,
    LOAD_FIELDS,
    MATERIAL_FIELDS,
    NUMERIC_IDS,
    PLY_COLUMNS,
    form_column,
    placeholder_table,
    results_column,
)
from app.panel_views import N_BUCKLING_SHOWN, N_FREQ_SHOWN, buckling_table, error_box, freq_table, mode_options, summary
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
            html.Aside(form_column(DEFAULT_DESIGN), className="sidebar"),
            html.Main(dcc.Loading(results_column(), type="dot", delay_show=400,
                                  overlay_style={"visibility": "visible", "opacity": 0.55}),
                      className="main"),
        ]),
    ])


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
        buckling=placeholder_table("panel-buckling-table", BUCKLING_HEAD, "No result"),
        note="",
        freqs=placeholder_table("panel-freq-table", FREQ_HEAD, "No result"),
        summary=[], b_options=[], b_value=0, v_options=[], v_value=0, static_hidden=True,
    )
    try:
        design = build_design(form)
        result, from_cache = run_with_info(design)
    except FormError as exc:
        return {**cleared, "error": error_box("Check the form: ", str(exc)),
                "error_hidden": False}
    except SpecError as exc:
        return {**cleared, "error": error_box("Invalid design: ", str(exc)),
                "error_hidden": False}
    except Exception as exc:  # noqa: BLE001 — the page must survive an engine failure
        log.exception("engine run failed")
        return {**cleared,
                "error": error_box("The engine failed: ", f"{type(exc).__name__}: {exc}"),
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
        b_options=mode_options(n_b), b_value=b_value if (b_value or 0) < n_b else 0,
        v_options=mode_options(n_v), v_value=v_value if (v_value or 0) < n_v else 0,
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
