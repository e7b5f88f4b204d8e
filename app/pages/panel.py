"""Panel page: one quadrilateral laminated (VAT) panel — buckling, vibration, statics.

The form builds a design file (the same JSON as the CLI and the tests), the Run
button sends it through the result cache (:func:`app.cache.run_with_info`), and the
page shows the buckling factors, natural frequencies, DOF count, solve time and the
mode shapes.  Invalid designs (``engine.design.SpecError``) are reported in an alert.
The form and the results column are built by :mod:`app.panel_layout`, the tables and
stats filled from a result by :mod:`app.panel_views`.

Every value from the browser is checked before use (:mod:`app.validate`): numbers
typed in the form (finite), the boundary conditions, laminate mode and preset, the
analyses and the Ritz order against the options and range the form offers, the ply
table against :data:`PLIES`, the design store against :data:`PANEL_DESIGN`, the mode
pickers against the modes of the result (else mode 1, as for a stale value).

Stable element ids (tests and docs rely on them): ``panel-run``, ``panel-order``,
``panel-nx``, ``panel-error``, ``panel-buckling-table``, ``panel-freq-table``,
``panel-buckling-mode``, ``panel-vibration-mode``; also ``panel-summary``,
``panel-dof``, ``panel-time``, ``panel-static``.
"""
from __future__ import annotations

import json
import logging
from typing import Any

import dash
from dash import Input, Output, State, callback, clientside_callback, dcc, html, no_update

from app import figures, validate
from app.cache import run_with_info
from app.components import persisted
from app.forms import FormError, number, whole
from app.panel_layout import (
    ANALYSES,
    BC_IDS,
    BCS,
    BUCKLING_HEAD,
    FREQ_HEAD,
    LAMINATE_MODES,
    LOAD_FIELDS,
    MATERIAL_FIELDS,
    MAX_PLIES,
    NUMERIC_IDS,
    ORDER_MAX,
    ORDER_MIN,
    PLY_COLUMNS,
    PRESETS,
    form_column,
    placeholder_table,
    results_column,
)
from app.panel_views import N_BUCKLING_SHOWN, N_FREQ_SHOWN, buckling_table, error_box, freq_table, mode_options, summary
from app.validate import NUMBER, ListOf, Maybe, Obj, OneOf
from engine.design import SpecError

log = logging.getLogger(__name__)

__all__ = ["FormError", "DEFAULT_DESIGN", "PLIES", "PANEL_DESIGN", "plies_from_table", "build_design",
           "form_values", "layout"]

#: the ply table (``panel-plies``): rows of the table's columns, numbers or typed text
PLIES = ListOf(Obj({c: Maybe(OneOf(NUMBER, str)) for c, _ in PLY_COLUMNS}), max_items=MAX_PLIES)
#: the design store (``panel-design``): a plate design file with its four corners (in)
PANEL_DESIGN = Obj({"kind": "plate", "name": str,
                    "corners": ListOf(ListOf(NUMBER, max_items=2, min_items=2), max_items=4, min_items=4)},
                   extra=True, required=("kind", "corners"))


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

def _number(value: Any, label: str) -> float | int:
    """A finite number typed in the form (:func:`app.forms.number`), whole ones as int."""
    x = number(value, label)
    return int(x) if x.is_integer() and abs(x) < 1e15 else x


def _blank(value: Any) -> bool:
    return value is None or (isinstance(value, str) and not value.strip())


def plies_from_table(rows: list[dict] | None) -> list[dict]:
    """Design-file plies from the ply table (bottom to top).

    A row with an angle is a straight ply ``{"angle", "thickness"}``; a row without
    one is a steered ply ``{"phi", "T0", "T1", "thickness"}`` (blank φ means 0).  The
    table must fit :data:`PLIES` (at most ``MAX_PLIES`` rows of the table's columns).
    """
    rows = validate.conform(rows or [], PLIES, "the ply table")
    rows = [r for r in rows if any(not _blank(v) for v in r.values())]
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
    empty or non-numeric fields and for choices the form does not offer (boundary
    conditions, laminate mode and preset, analyses, a Ritz order outside its slider);
    everything else is the engine's to validate.
    """
    corners = [[_number(form.get(f"c{i}x"), f"corner {i} x (in)"),
                _number(form.get(f"c{i}y"), f"corner {i} y (in)")] for i in range(1, 5)]
    material = {key: _number(form.get(s), f"{label} ({unit})")
                for s, label, unit, key in MATERIAL_FIELDS}
    loads = {key: _number(form.get(s), f"{label} ({unit})") for s, label, unit, key in LOAD_FIELDS}
    bc = "".join(validate.choice(form.get(f"bc-{k}"), BCS, f"edge {k}: boundary condition")
                 for k in range(1, 5))
    chosen = validate.choices(form.get("analyses"), [a for a, _ in ANALYSES], "analyses")
    analyses = [a for a, _ in ANALYSES if a in chosen]
    if not analyses:
        raise FormError("choose at least one analysis")
    order = whole(form.get("order"), ORDER_MIN, ORDER_MAX, "Ritz order")
    cx = sum(c[0] for c in corners) / 4.0
    cy = sum(c[1] for c in corners) / 4.0
    design = {
        "kind": "plate",
        "name": validate.text(form.get("name"), "name").strip() or "panel",
        "corners": corners,
        "material": material,
    }
    if validate.choice(form.get("laminate-mode") or LAMINATE_MODES[0], LAMINATE_MODES, "laminate") == "plies":
        design["plies"] = plies_from_table(form.get("plies"))
    else:
        preset = form.get("preset")
        if not preset:
            raise FormError("choose a laminate preset")
        preset = validate.choice(preset, PRESETS, "laminate preset")
        design["laminate"] = {"preset": preset,
                              "ply_thickness": _number(form.get("ply-thickness"),
                                                       "ply thickness (in)")}
    design.update({
        "bc": bc, "loads": loads, "analyses": analyses, "order": order,
        "n_modes": DEFAULT_DESIGN["n_modes"],
        "probes": [[_clean(cx), _clean(cy)]],
    })
    return design


def runnable(design: dict) -> tuple[dict, str]:
    """(design, note): buckling ticked with no in-plane load is dropped with a note, so the
    modes and the static response still run (the whole run was refused); :class:`FormError`
    when nothing would be left."""
    loads = design["loads"]
    if "buckling" not in design["analyses"] or any(loads.get(k) for k in ("Nx", "Ny", "Nxy")):
        return design, ""
    design = dict(design, analyses=[a for a in design["analyses"] if a != "buckling"])
    if not design["analyses"]:
        raise FormError("nothing to buckle: set an in-plane load Nx, Ny or Nxy (lbf/in), or tick modes "
                        "or static")
    return design, "Buckling skipped: no in-plane load (Nx = Ny = Nxy = 0 lbf/in); the other analyses ran."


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
        # the ply table as the user left it, for the browser session (a DataTable's own
        # persistence keeps typed cells only, not rows added or filled in by the page)
        dcc.Store(id="panel-plies-kept", storage_type="session"),
        html.Div(id="panel-stale", className="alert notice stale-note", role="status", hidden=True,
                 children="The form has changed since the last Run: the results below are of the previous "
                          "form. Press Run to update them."),
        html.Div(className="panel-layout", children=[
            html.Aside(persisted(form_column(DEFAULT_DESIGN)), className="sidebar"),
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
        design, skipped = runnable(build_design(form))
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
    if skipped:
        note = skipped
    n_b = len(((result.get("buckling") or {}).get("shapes")) or [])
    n_v = len(((result.get("modes") or {}).get("shapes")) or [])
    n_b = min(n_b, N_BUCKLING_SHOWN)
    n_v = min(n_v, N_FREQ_SHOWN)
    # a static result is only worth a figure when something pushes the panel sideways
    has_static = bool(result.get("static")) and bool(design["loads"].get("pressure"))
    return dict(
        design=design, buckling=table, note=note, freqs=freq_table(result),
        summary=summary(result, from_cache, design), error=None, error_hidden=True,
        b_options=mode_options(n_b), b_value=validate.index(b_value, n_b),
        v_options=mode_options(n_v), v_value=validate.index(v_value, n_v),
        static_hidden=not has_static,
    )


@callback(Output("panel-stale", "hidden"),
          inputs=dict(form={k: Input(v.component_id, v.component_property) for k, v in _FORM_STATE.items()},
                      design=Input("panel-design", "data")))
def mark_stale(form, design):
    """Results of another form than the one shown are marked stale (boundary-condition and
    preset changes do not re-run: Run does)."""
    if not design:
        return True
    try:
        now, _ = runnable(build_design(form))
    except FormError:
        return False
    return now == design


@callback(
    Output("panel-buckling-mode", "figure"),
    Output("panel-vibration-mode", "figure"),
    Output("panel-static", "figure"),
    Input("panel-design", "data"),
    Input("panel-buckling-mode-index", "value"),
    Input("panel-vibration-mode-index", "value"),
)
def draw_modes(design, b_index, v_index):
    """Mode-shape contours of the last design run (read back from the cache); a design
    store that does not fit :data:`PANEL_DESIGN` updates nothing."""
    if not design:
        blank = figures.empty_figure("No result")
        return blank, blank, blank
    if validate.mismatch(design, PANEL_DESIGN):
        raise dash.exceptions.PreventUpdate
    try:
        result, _ = run_with_info(design)
    except SpecError as exc:
        blank = figures.empty_figure(f"No result: {exc}")
        return blank, blank, blank
    except Exception:  # noqa: BLE001
        log.exception("could not read back the result")
        blank = figures.empty_figure("No result: the engine failed on this design")
        return blank, blank, blank
    corners = design["corners"]
    n_b = len(((result.get("buckling") or {}).get("shapes")) or [])
    n_v = len(((result.get("modes") or {}).get("shapes")) or [])
    return (figures.buckling_mode_figure(result, corners, validate.index(b_index, n_b)),
            figures.vibration_mode_figure(result, corners, validate.index(v_index, n_v)),
            figures.static_deflection_figure(result, corners))


@callback(
    Output("panel-preset-block", "hidden"),
    Output("panel-plies-block", "hidden"),
    Input("panel-laminate-mode", "value"),
)
def toggle_laminate(mode):
    mode = validate.or_prevent(validate.choice, mode, LAMINATE_MODES, "laminate")
    return mode == "plies", mode != "plies"


@callback(
    Output("panel-plies", "data", allow_duplicate=True),
    Output("panel-name", "value", allow_duplicate=True),
    Input("panel-laminate-mode", "value"),
    State("panel-preset", "value"), State("panel-ply-thickness", "value"), State("panel-name", "value"),
    prevent_initial_call=True,
)
def plies_from_preset(mode, preset, ply_thickness, name):
    """Switching to the ply table starts it from the preset in use, ply for ply (it showed a
    stack of its own under the preset's name: VAT1 became [0/<45|0>/<-45|0>/90]s, lambda_1
    0.2245 -> 0.2500), and the name says it is now an edited copy."""
    if validate.or_prevent(validate.choice, mode, LAMINATE_MODES, "laminate") != "plies":
        raise dash.exceptions.PreventUpdate
    if not isinstance(preset, str) or preset not in PRESETS:
        raise dash.exceptions.PreventUpdate
    from engine.design.presets import laminates

    try:
        t = float(ply_thickness)
    except (TypeError, ValueError):
        t = None
    rows = [{c: p.get(c) for c, _ in PLY_COLUMNS} for p in laminates.laminate(preset, t if t and t > 0 else None)]
    base = (name or "").strip() or "panel"
    return rows, base if base.endswith("(ply table)") else f"{base} — {preset} (ply table)"


# every change of the ply table (typed, added, deleted, filled from a preset) is kept for the
# session; on the page's first call the kept table comes back (a kept table equal to the one
# shown changes nothing, so keeping and restoring cannot call each other for ever)
clientside_callback(
    "function(rows) { return Array.isArray(rows) ? rows : window.dash_clientside.no_update; }",
    Output("panel-plies-kept", "data"),
    Input("panel-plies", "data"),
    prevent_initial_call=True,
)
clientside_callback(
    """
    function(_ts, kept, rows) {
        const nu = window.dash_clientside.no_update;
        if (!Array.isArray(kept) || !kept.length || JSON.stringify(kept) === JSON.stringify(rows)) { return nu; }
        return kept;
    }
    """,
    Output("panel-plies", "data", allow_duplicate=True),
    Input("panel-plies-kept", "modified_timestamp"),
    State("panel-plies-kept", "data"), State("panel-plies", "data"),
    prevent_initial_call="initial_duplicate",
)


@callback(
    Output("panel-plies", "data"),
    Input("panel-add-ply", "n_clicks"),
    State("panel-plies", "data"),
    prevent_initial_call=True,
)
def add_ply(_clicks, rows):
    """A copy of the top ply added (a table that does not fit :data:`PLIES`, or is
    full, updates nothing)."""
    rows = list(validate.or_prevent(validate.conform, rows or [], PLIES, "the ply table"))
    if len(rows) >= MAX_PLIES:
        raise dash.exceptions.PreventUpdate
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
    """The last design run as a file (a store that does not fit :data:`PANEL_DESIGN`: nothing)."""
    if not design or validate.mismatch(design, PANEL_DESIGN):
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
