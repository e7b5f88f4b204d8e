"""Design page: a whole wing — planform, spars and ribs, tow-steered skins — solved as
the engine's Ritz equivalent plate on every change.

Inputs (sliders with a typed entry beside each, units and bounds from
:data:`app.designs.FIELDS`) build a wing design file (:func:`app.designs.build_design`,
the same JSON as the CLI and the presets); it goes through the result cache
(:func:`app.cache.run_with_info`, keyed by the design hash), and the figures are drawn
from the cached result by one callback each, so a change redraws only what it affects:
the planform only when the geometry changes, the 3D mode when the result or the mode
selection changes, and so on.  Invalid inputs (:class:`app.designs.FormError`) and
designs (``engine.design.SpecError``) are reported in ``design-error`` and the last good
figures stay.

Designs: a preset (``design-preset``), a design file (``design-upload``; a malformed
one is reported in ``design-load-message`` and the current design stays), a shared
link ``/design?d=<token>`` (:func:`app.designs.encode_design`; a damaged one shows the
message and the default design) or ``/design?preset=<name>``; ``design-save`` downloads
the current design file.

Sized skins: a design whose skins the root/tip and ply-percentage inputs cannot show
(the Optimise page's sized designs with Legendre-coefficient thicknesses, +45 ≠ −45,
...) loads with its skins kept verbatim in the template store (``design-template``, see
"Kept skins" in :mod:`app.designs`).  The skin card then shows the badge
``design-sized-skins`` ("Sized skins from the design file / optimiser — thickness
controls disabled"), the thickness and ply inputs and the "Lower skin = upper skin" box
are disabled (they show the nearest editable skins; the kept skins say whether the
lower skin is its own), and the fibre-angle inputs stay editable (they set the kept
skins' reference paths) unless the skins forbid it (layers with their own paths,
angles outside the inputs' range: then disabled too, and the badge says why).  Every other input rebuilds the design with the kept skins, so
the figures, the saved file and the link carry the sized wing.  ``design-sized-replace``
("Replace with editable skins") puts the nearest root/tip skins in the inputs
(:func:`app.designs.replace_sized_skins`) and enables them again.

Stable element ids (tests and docs rely on them): ``design-semispan``,
``design-semispan-input``, ``design-sweep``, ``design-sweep-input``, ``design-nspars``,
``design-nribs``, ``design-preset``, ``design-order``, ``design-error``,
``design-planform-fig``, ``design-mode-fig``, ``design-mode-select``,
``design-weight-fig``, ``design-static-fig``, ``design-modes-table``, ``design-save``,
``design-upload``, ``design-share-url``, ``design-status``, ``design-mach``,
``design-aeroelastic``, ``design-lift-fig``, ``design-margin-fig``, ``design-margin-case``,
``design-margin-layer``, ``design-buckling-fig``, ``design-buckling-skin``,
``design-weight-total``, ``design-weight-skins``, ``design-sized-skins``,
``design-sized-title``, ``design-sized-summary``, ``design-sized-replace``; every input is
``design-<key>`` (its slider) and ``design-<key>-input`` (the typed entry) for the keys
of :data:`app.designs.FIELDS`.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
from typing import Any

import dash
from dash import Input, Output, State, callback, clientside_callback, ctx, dcc, html, no_update

from app import designs as D
from app import wing_figures as WF
from app.cache import cached_figure, run_with_info
from engine.design import SpecError

log = logging.getLogger(__name__)


# --------------------------------------------------------------------------- ids

#: the element whose ``value`` carries each input (the typed entry for slider fields)
VALUE_IDS: dict[str, str] = {f.key: f.input_id for f in D.FIELDS}
VALUE_IDS.update({k: f"design-{k}" for k in D.TEXT_KEYS + D.TOGGLE_KEYS + D.CHOICE_KEYS})

GRAPHS = {  # graph id -> (card title, file name of the exported image)
    "design-planform-fig": ("Planform, spars, ribs and tow paths", "planform"),
    "design-mode-fig": ("Mode shapes", "mode"),
    "design-weight-fig": ("Weight breakdown", "weight"),
    "design-static-fig": ("Static deflection", "static-deflection"),
    "design-lift-fig": ("Lift distribution (rigid and elastic)", "lift-distribution"),
    "design-margin-fig": ("Strain margins", "strain-margin"),
    "design-buckling-fig": ("Panel buckling margins", "buckling-margin"),
}
MODES_HEAD = ["Mode", "f (Hz)", "Shape"]
N_MODES_TABLE = 20


# ------------------------------------------------------------------- layout helpers

def _fmt_bound(v: float) -> str:
    return f"{v:g}"


def _clamp(f: D.Field, v: Any) -> float:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return f.lo
    return min(max(v, f.lo), f.hi) if math.isfinite(v) else f.lo


def _label(text, unit: str = "", *, for_id: str | None = None, id_: str | None = None):
    kw = {"htmlFor": for_id} if for_id else {}
    return html.Label(className="field-label", **kw, children=[
        html.Span(text, id=id_) if id_ else text, html.Span(unit, className="unit")])


def _num(id_: str, value, f: D.Field, **kw) -> dcc.Input:
    return dcc.Input(id=id_, type="number", value=value, min=f.lo, max=f.hi, step="any",
                     debounce=True, className="num-input", **kw)


def _slider_field(key: str, values: dict, *, label_id: str | None = None,
                  disabled: bool = False) -> html.Div:
    f = D.FIELD[key]
    return html.Div(className="field", children=[
        _label(f.label, f.unit, for_id=f.input_id, id_=label_id),
        html.Div(className="slider-row", children=[
            dcc.Slider(id=f.slider_id, min=f.lo, max=f.hi, step=f.step,
                       value=_clamp(f, values.get(key)), updatemode="mouseup",
                       allow_direct_input=False, className="design-slider",
                       marks={f.lo: _fmt_bound(f.lo), f.hi: _fmt_bound(f.hi)},
                       disabled=disabled),
            _num(f.input_id, values.get(key), f, disabled=disabled),
        ]),
    ])


SIZED_TITLE = "Sized skins from the design file / optimiser — thickness controls disabled"
#: the inputs that kept skins may disable (their sliders and typed entries)
LOCKABLE_KEYS = D.SKIN_THICKNESS_KEYS + D.ANGLE_KEYS
LOWER_SAME_LABEL = "Lower skin = upper skin"


def _lower_same_options(locked: bool) -> list[dict]:
    return [{"label": LOWER_SAME_LABEL, "value": "same", "disabled": locked}]


def sized_skins_note(template: dict | None) -> list:
    """The text of the kept-skins badge: the skins, why the inputs cannot show them and
    whether the fibre angles stay editable."""
    kept = D.sized_skins(template)
    if kept is None:
        return []
    if kept.get("angles_editable"):
        angles = ("The fibre angles θ0, θ1 stay editable: they set the kept skins' reference "
                  "paths. The thickness and ply inputs show the nearest editable skins (unused).")
    else:
        angles = (f"The fibre angles are disabled too ({kept.get('angles_note')}). The thickness "
                  "and ply inputs show the nearest editable skins (unused).")
    return [html.Div(kept.get("summary") or "", id="design-sized-summary", className="sized-summary"),
            html.Div(f"Not editable here: {kept.get('reason')}", className="sized-reason"),
            html.Div(angles, className="sized-angles")]


def _sized_block(template: dict | None) -> html.Div:
    """The kept-skins badge of the skin card, with "Replace with editable skins"."""
    kept = D.sized_skins(template)
    return html.Div(id="design-sized-skins", hidden=kept is None, children=html.Div(
        className="warning-badge sized-badge", role="status", children=[
            html.Span("sized skins", className="badge-label"),
            html.Div(className="sized-body", children=[
                html.Strong(SIZED_TITLE, id="design-sized-title"),
                html.Div(id="design-sized-note", children=sized_skins_note(template)),
                html.Button("Replace with editable skins", id="design-sized-replace", n_clicks=0,
                            className="button button-small", style={"marginTop": "0.4rem"},
                            title=("Root and tip thicknesses: each layer's thickness at mid-chord "
                                   "of the root and the tip (the engine's Legendre evaluation); "
                                   "ply shares of their span mean")),
            ]),
        ]))


def _plain_field(key: str, values: dict, label: str | None = None) -> html.Div:
    f = D.FIELD[key]
    return html.Div(className="field", children=[
        _label(label or f.label, f.unit, for_id=f.input_id),
        _num(f.input_id, values.get(key), f),
    ])


def _text_field(key: str, values: dict, label: str, unit: str = "", **kw) -> html.Div:
    return html.Div(className="field", children=[
        _label(label, unit, for_id=f"design-{key}"),
        dcc.Input(id=f"design-{key}", type="text", value=values.get(key) or "", debounce=True,
                  className="text-input", **kw),
    ])


def _card(title, *children, class_name: str = "", head_extra=None, title_id: str | None = None,
          **kw) -> html.Section:
    head = html.Div(className="card-title card-head", children=[
        html.Span(title, **({"id": title_id} if title_id else {})),
        *([head_extra] if head_extra is not None else [])])
    return html.Section(className=f"card {class_name}".strip(), **kw, children=[head, *children])


def _graph_card(graph_id: str, *above, below=None, class_name: str = "") -> html.Section:
    title, filename = GRAPHS[graph_id]
    png = html.Button("PNG", id=f"{graph_id}-png", n_clicks=0, title="Download as PNG",
                      className="button button-small fig-png")
    return _card(title, *above,
                 dcc.Graph(id=graph_id, figure=WF.empty_figure("Solving…"),
                           config=WF.graph_config(filename), className=f"design-graph {graph_id}"),
                 *([below] if below is not None else []),
                 class_name=f"figure-card {class_name}".strip(), head_extra=png)


def _placeholder(title: str, text: str, id_: str) -> html.Section:
    return _card(title, html.Div(text, className="placeholder-body"), class_name="placeholder-card",
                 id=id_)


def _stat(label: str, value, detail="", id_: str | None = None) -> html.Div:
    kw = {"id": id_} if id_ else {}
    return html.Div(className="stat", children=[
        html.Div(label, className="stat-label"),
        html.Div(value, className="stat-value", **kw),
        html.Div(detail, className="stat-detail"),
    ])


def _form(values: dict, template: dict, preset: str | None) -> html.Div:
    locked = set(D.locked_keys(template))

    def slider(key, **kw):
        return _slider_field(key, values, disabled=key in locked, **kw)

    options = [{"label": name if reason is None else f"{name} (not editable here)",
                "value": name, "disabled": reason is not None, "title": reason or name}
               for name, reason in D.preset_options()]
    return html.Div(className="form", children=[
        _card("Design",
              _text_field("name", values, "Name"),
              html.Div(className="field", children=[
                  _label("Preset", for_id="design-preset"),
                  dcc.Dropdown(id="design-preset", options=options,
                               value=preset if preset in {o["value"] for o in options} else None,
                               clearable=False,
                               searchable=False, placeholder="Load a preset…"),
              ]),
              html.Div(className="file-actions", children=[
                  html.Button("Save design (JSON)", id="design-save", n_clicks=0,
                              className="button button-small"),
                  dcc.Upload(id="design-upload", accept=".json,application/json", multiple=False,
                             className="upload", children=html.Button(
                                 "Load design file…", className="button button-small",
                                 id="design-upload-button")),
                  dcc.Download(id="design-download"),
              ]),
              html.Div(className="field share", children=[
                  _label("Shareable link", for_id="design-share-url"),
                  html.Div(className="share-row", children=[
                      dcc.Input(id="design-share-url", type="text", readOnly=True, value="",
                                className="text-input share-input"),
                      dcc.Clipboard(target_id="design-share-url", title="Copy the link",
                                    className="clipboard"),
                  ]),
              ]),
              html.P(id="design-kind-note", className="hint")),
        _card("Planform",
              *[_slider_field(k, values) for k in ("semispan", "chord", "taper", "sweep",
                                                   "tc-root", "tc-tip")],
              html.Div(className="field-grid", children=[
                  _text_field("airfoil-root", values, "Root section", "NACA", maxLength=8),
                  _text_field("airfoil-tip", values, "Tip section", "NACA", maxLength=8),
              ]),
              html.P(className="hint", children=(
                  "NACA 4-digit code (its camber); the t/c above sets the thickness. "
                  "\"box\" for a constant-depth box section.")),
              html.P(id="design-airfoil-note", className="hint hint-strong")),
        _card("Substructure",
              html.Div(id="design-members-block", children=[
                  _slider_field("nspars", values),
                  _text_field("spar-positions", values, "Spar positions", "chord fractions",
                              placeholder="evenly spaced"),
                  _slider_field("nribs", values),
                  _text_field("rib-positions", values, "Rib positions", "span fractions",
                              placeholder="evenly spaced, root to tip"),
                  html.Div(className="member-grid", children=[
                      html.Span(""), html.Span("cap width", className="unit"),
                      html.Span("cap thick.", className="unit"), html.Span("web thick.", className="unit"),
                      html.Span("Spars (in)", className="member-name"),
                      *[_num(VALUE_IDS[k], values.get(k), D.FIELD[k])
                        for k in ("spar-cap-width", "spar-cap-thickness", "spar-web-thickness")],
                      html.Span("Ribs (in)", className="member-name"),
                      *[_num(VALUE_IDS[k], values.get(k), D.FIELD[k])
                        for k in ("rib-cap-width", "rib-cap-thickness", "rib-web-thickness")],
                  ]),
              ]),
              html.P(id="design-members-note", className="hint", hidden=True)),
        _card("Skin laminate",
              _sized_block(template),
              html.Div(id="design-skins-block", children=[
                  html.P(className="hint", children=(
                      "Reference tow path θ(y) = θ0 + (θ1 − θ0) y/s, from +y towards the "
                      "leading edge; layers at 0, +45, −45 and 90° from it.")),
                  slider("upper-theta0"),
                  slider("upper-theta1"),
                  dcc.Checklist(id="design-lower-same", className="checklist",
                                options=_lower_same_options(bool(locked)),
                                value=values.get("lower-same") or []),
                  html.Div(id="design-lower-block", children=[
                      slider("lower-theta0"),
                      slider("lower-theta1"),
                  ]),
                  slider("p0"),
                  slider("p45"),
                  html.Div(className="field p90", children=[
                      _label("90° plies (the rest of 100 %)", "%"),
                      html.Div(id="design-p90", className="computed"),
                  ]),
              ]),
              slider("t-root", label_id="design-t-root-label"),
              slider("t-tip", label_id="design-t-tip-label"),
              title_id="design-skins-title"),
        _card("Analysis",
              _slider_field("order", values),
              _plain_field("nmodes", values, "Number of modes")),
        _flight_card(values),
    ])


def _radio(key: str, values: dict, options: list[tuple[str, str]]) -> dcc.RadioItems:
    return dcc.RadioItems(id=f"design-{key}", inline=True, className="radio-row",
                          options=[{"label": lab, "value": v} for v, lab in options],
                          value=values.get(key) or options[0][0])


def _flight_card(values: dict) -> html.Section:
    """The flight condition of the static aeroelastic analysis (the engine's ``flight``)."""
    return _card(
        "Flight condition",
        dcc.Checklist(id="design-aeroelastic", className="checklist",
                      options=[{"label": "Aeroelastic (lift, trim and aero-load margins)",
                                "value": "on"}],
                      value=values.get("aeroelastic") or []),
        html.Div(id="design-flight-block", className="flight-block", children=[
            _plain_field("mach", values),
            _radio("atmosphere", values, [("altitude", "Altitude"), ("density", "Density")]),
            html.Div(id="design-altitude-field", children=_plain_field("altitude", values)),
            html.Div(id="design-density-field", children=_plain_field("density", values)),
            _radio("flight-mode", values, [("trim", "Trim (n, W)"), ("alpha", "Fixed α")]),
            html.Div(id="design-trim-fields", className="field-grid", children=[
                _plain_field("load-factor", values), _plain_field("weight", values)]),
            html.Div(id="design-alpha-field", children=_plain_field("alpha", values)),
            html.P(className="hint", children=(
                "Vortex lattice (Prandtl–Glauert) coupled to the Ritz wing. Trim finds α so "
                "the half wing carries n·W/2. Off: no flight analysis (faster).")),
        ]))


def _results(message: str | None = None) -> html.Div:
    return html.Div(className="results", children=[
        html.Div(id="design-load-message", role="status",
                 className="alert load-alert" if message else "notice", hidden=not message,
                 children=[html.Strong("Shared link: "), html.Span(message)] if message else None),
        html.Div(id="design-error", className="alert", role="alert", hidden=True),
        html.Div(id="design-status", className="summary", children=[
            _stat("Degrees of freedom", "…", "", "design-dof"),
            _stat("Solve time", "…", "", "design-time"),
        ]),
        _graph_card("design-planform-fig", class_name="planform-card"),
        html.Div(className="two-col", children=[
            _graph_card("design-mode-fig", html.Div(className="mode-picker-row", children=[
                html.Span("Mode", className="mode-picker-label"),
                dcc.RadioItems(id="design-mode-select", options=[], value=0, inline=True,
                               className="mode-picker")])),
            _card("Natural frequencies", html.Div(id="design-modes-wrap", children=html.Table(
                id="design-modes-table-empty", className="results-table", children=[
                    html.Thead(html.Tr([html.Th(h) for h in MODES_HEAD])),
                    html.Tbody(html.Tr(html.Td("Solving…", colSpan=3, className="empty")))])),
                  html.P(className="hint", children=(
                      "Shapes are named from each mode's share of spanwise bending, twist, "
                      "chordwise bending and in-plane motion (the engine's labels)."))),
        ]),
        html.Div(className="two-col", children=[
            _graph_card("design-weight-fig"),
            _graph_card("design-static-fig", html.Div(className="mode-picker-row", children=[
                html.Span("Load case", className="mode-picker-label"),
                dcc.RadioItems(id="design-static-case", options=[], value=0, inline=True,
                               className="mode-picker case-picker")]),
                below=html.Div(id="design-tip", className="summary tip-summary")),
        ]),
        _graph_card("design-lift-fig", class_name="lift-card",
                    below=html.Div(id="design-lift-caption", className="lift-caption")),
        html.Div(className="margin-case-row", children=[
            html.Span("Margins for load case", className="mode-picker-label"),
            dcc.Dropdown(id="design-margin-case", options=[], value=None, clearable=False,
                         searchable=False, className="margin-case"),
            html.Span("margin = allowable / actual − 1; below zero fails", className="hint"),
        ]),
        html.Div(className="two-col", children=[
            _graph_card("design-margin-fig", html.Div(className="mode-picker-row", children=[
                html.Span("Skin layer", className="mode-picker-label"),
                dcc.Dropdown(id="design-margin-layer", options=[], value=None, clearable=False,
                             searchable=False, className="margin-layer")])),
            _graph_card("design-buckling-fig", html.Div(className="mode-picker-row", children=[
                html.Span("Skin", className="mode-picker-label"),
                dcc.RadioItems(id="design-buckling-skin", inline=True, value="upper",
                               className="radio-row", options=[
                                   {"label": "upper", "value": "upper"},
                                   {"label": "lower", "value": "lower"}])])),
        ]),
    ])


def _initial(d: str | None, preset: str | None):
    """(values, template, preset shown, message) of the page's first design."""
    message = None
    if d is not None:
        try:
            _built, values, template = D.check_design(D.decode_design(d))
            return values, template, None, None
        except D.DesignFileError as exc:
            message = f"The shared link could not be opened — {_sentence(exc)} Showing the default design."
    elif preset is not None:
        if preset in D.wing_presets():
            import engine.design.presets

            _built, values, template = D.check_design(engine.design.presets.load_design(preset))
            return values, template, preset, None
        message = f"No wing preset named {preset!r}. Showing the default design."
    _built, values, template = D.check_design(D.default_design())
    return values, template, D.DEFAULT_PRESET, message


def layout(d: str | None = None, preset: str | None = None, **_query):
    values, template, shown_preset, message = _initial(d, preset)
    return html.Div(className="page design-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Wing design"),
            html.P(className="lead", children=(
                "A built-up wing with tow-steered skins as a Ritz equivalent plate: change "
                "the planform, the spars and ribs or the fibre paths and see the modes, the "
                "static deflection and the weight. Every design is cached, so going back is "
                "instant.")),
        ]),
        dcc.Store(id="design-template", data=template),
        dcc.Store(id="design-current"),
        dcc.Store(id="design-geometry"),
        html.Div(className="design-layout", children=[
            html.Aside(_form(values, template, shown_preset), className="sidebar design-sidebar"),
            html.Main(_results(message), className="main"),
        ]),
    ])


# ------------------------------------------------------------------ result views

def _f(v, digits: int = 4) -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return "–"
    return f"{v:.{digits}g}" if math.isfinite(v) else "–"


def modes_table(result: dict) -> html.Table:
    modes = result.get("modes") or {}
    freqs = list(modes.get("frequencies_hz") or [])[:N_MODES_TABLE]
    labels = list(modes.get("labels") or [])
    if not freqs:
        return html.Table(id="design-modes-table", className="results-table", children=[
            html.Thead(html.Tr([html.Th(h) for h in MODES_HEAD])),
            html.Tbody(html.Tr(html.Td("Vibration modes not requested", colSpan=3,
                                       className="empty")))])
    rows = [html.Tr([html.Td(str(i + 1)), html.Td(_f(f, 5), className="num freq"),
                     html.Td(labels[i] if i < len(labels) else "", className="label")])
            for i, f in enumerate(freqs)]
    return html.Table(id="design-modes-table", className="results-table modes-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in MODES_HEAD])), html.Tbody(rows)])


def status(result: dict, from_cache: bool, design: dict) -> list:
    t = result.get("timings_s") or {}
    parts = [f"{k} {_f(t[k], 2)} s" for k in ("assembly", "modes", "static", "lattice",
                                               "aeroelastic") if k in t]
    modes = result.get("modes") or {}
    freqs, labels = modes.get("frequencies_hz") or [], modes.get("labels") or []
    w = (result.get("weight") or {}).get("total")
    segs = result.get("segments", 1)
    stats = [
        _stat("Degrees of freedom", f"{result.get('dof', '–')}",
              f"Ritz order {design.get('order')}, {segs} segment{'s' if segs != 1 else ''}",
              "design-dof"),
        _stat("Solve time", f"{_f(t.get('total'), 3)} s",
              ("from cache · " if from_cache else "") + ", ".join(parts), "design-time"),
    ]
    if w is not None:
        stats.append(_stat("Weight (half wing)", f"{_f(w, 5)} lb", "skins, spars, ribs, core",
                           "design-weight-total"))
    w_skins = (result.get("weight") or {}).get("skins")
    if w_skins:
        stats.append(_stat("Skin weight", f"{_f(w_skins, 5)} lb", "upper and lower skins",
                           "design-weight-skins"))
    if freqs:
        stats.append(_stat("First mode", f"{_f(freqs[0], 5)} Hz", labels[0] if labels else "",
                           "design-f1"))
    return stats


def _sentence(message: str) -> str:
    message = str(message).strip()
    return message if message.endswith((".", "!", "?")) else message + "."


def _error_box(title: str, message: str) -> list:
    return [html.Strong(title), html.Span(_sentence(message)),
            html.Span(" The figures show the last valid design.", className="alert-note")]


def _share_url(token: str) -> str:
    path = dash.get_relative_path("/design") + f"?d={token}"
    try:
        import flask

        return flask.request.host_url.rstrip("/") + path
    except RuntimeError:  # outside a request (unit tests)
        return path


# ---------------------------------------------------------------------- callbacks

_VALUES = {k: Input(i, "value") for k, i in VALUE_IDS.items()}


@callback(
    output=dict(
        current=Output("design-current", "data"),
        error=Output("design-error", "children"),
        error_hidden=Output("design-error", "hidden"),
        status=Output("design-status", "children"),
        share=Output("design-share-url", "value"),
        table=Output("design-modes-wrap", "children"),
        m_options=Output("design-mode-select", "options"),
        m_value=Output("design-mode-select", "value"),
        c_options=Output("design-static-case", "options"),
        c_value=Output("design-static-case", "value"),
        mc_options=Output("design-margin-case", "options"),
        mc_value=Output("design-margin-case", "value"),
    ),
    inputs=dict(values=_VALUES, template=Input("design-template", "data"),
                m_value=State("design-mode-select", "value"),
                c_value=State("design-static-case", "value"),
                mc_value=State("design-margin-case", "value")),
    running=[(Output("design-status", "className"), "summary busy", "summary")],
)
def run_design(values, template, m_value, c_value, mc_value=None):
    """Build the design from the inputs, solve it through the cache, fill the tables."""
    keep = {k: no_update for k in ("current", "status", "share", "table", "m_options",
                                   "m_value", "c_options", "c_value", "mc_options", "mc_value")}
    try:
        design = D.build_design(values, template)
        result, from_cache = run_with_info(design)
    except D.FormError as exc:
        return {**keep, "error": _error_box("Check the inputs: ", str(exc)), "error_hidden": False}
    except SpecError as exc:
        return {**keep, "error": _error_box("Invalid design: ", str(exc)), "error_hidden": False}
    except Exception as exc:  # noqa: BLE001 — the page must survive an engine failure
        log.exception("engine run failed")
        return {**keep, "error": _error_box("The engine failed: ", f"{type(exc).__name__}: {exc}"),
                "error_hidden": False}
    n_modes = len((result.get("modes") or {}).get("shapes") or [])
    cases = ((result.get("static") or {}).get("cases")) or []
    m_value = m_value if isinstance(m_value, int) and 0 <= m_value < n_modes else 0
    c_value = c_value if isinstance(c_value, int) and 0 <= c_value < len(cases) else 0
    mc_options = margin_case_options(result)
    names = [o["name"] for o in mc_options]
    if not (isinstance(mc_value, str) and mc_value in names):
        mc_value = names[WF.critical_case(result)] if names else None
    return dict(
        current={"design": design, "hash": result.get("hash")},
        error=None, error_hidden=True,
        status=status(result, from_cache, design),
        share=_share_url(D.encode_design(design)),
        table=modes_table(result),
        m_options=[{"label": str(i + 1), "value": i} for i in range(n_modes)], m_value=m_value,
        c_options=[{"label": c.get("name", f"case {i + 1}"), "value": i} for i, c in enumerate(cases)],
        c_value=c_value,
        mc_options=[{"label": o["label"], "value": o["name"]} for o in mc_options],
        mc_value=mc_value,
    )


@callback(
    Output("design-geometry", "data"),
    Output("design-airfoil-note", "children"),
    inputs=dict(values=_VALUES, template=Input("design-template", "data")),
    state=dict(previous=State("design-geometry", "data")),
)
def update_geometry(values, template, previous):
    """The geometry the planform figure draws (no engine call: it updates at once)."""
    try:
        design = D.build_design(values, template)
    except (D.FormError, SpecError, ValueError):
        return no_update, no_update
    geometry = D.geometry_of(design)
    af = design["planform"]["airfoils"]
    note = f"Root: {D.section_name(af['root'])} · tip: {D.section_name(af['tip'])}"
    return (no_update if geometry == previous else geometry), note


def _result_of(current) -> tuple[dict | None, str | None]:
    if not current or not current.get("design"):
        return None, "Solving…"
    try:
        result, _ = run_with_info(current["design"])
        return result, None
    except Exception as exc:  # noqa: BLE001
        log.exception("could not read back the result")
        return None, f"No result: {exc}"


def _figure(current, name: str, args: tuple, build):
    """``build()`` through the figure cache, keyed by the current design's hash."""
    h = (current or {}).get("hash")
    return cached_figure(name, h, args, build) if h else build()


@callback(Output("design-planform-fig", "figure"), Input("design-geometry", "data"))
def draw_planform(geometry):
    if not geometry:
        return no_update
    try:
        key = hashlib.sha256(json.dumps(geometry, sort_keys=True, default=str).encode()).hexdigest()[:32]
        structure = {"kind": geometry.get("kind"), "spars": geometry.get("spars"),
                     "ribs": geometry.get("ribs"),
                     "skins": {"upper": _path_dict(geometry.get("upper")),
                               "lower": _path_dict(geometry.get("lower")) or "upper"}
                     if geometry.get("upper") else None}
        return cached_figure("planform", key, (), lambda: WF.planform_figure(
            {"planform": geometry["planform"], "structure": structure}))
    except Exception as exc:  # noqa: BLE001
        log.exception("planform figure failed")
        return WF.empty_figure(f"Cannot draw the planform: {exc}")


def _path_dict(path):
    return None if not path else {"theta0": path[0], "theta1": path[1]}


@callback(Output("design-mode-fig", "figure"),
          Input("design-current", "data"), Input("design-mode-select", "value"))
def draw_mode(current, index):
    result, msg = _result_of(current)
    if not result:
        return WF.empty_figure(msg)
    return _figure(current, "mode", (index or 0,), lambda: WF.mode_figure(result, index or 0))


@callback(Output("design-weight-fig", "figure"), Input("design-current", "data"))
def draw_weight(current):
    result, msg = _result_of(current)
    if not result:
        return WF.empty_figure(msg)
    return _figure(current, "weight", (), lambda: WF.weight_figure(result))


@callback(Output("design-static-fig", "figure"), Output("design-tip", "children"),
          Input("design-current", "data"), Input("design-static-case", "value"))
def draw_static(current, index):
    result, msg = _result_of(current)
    if not result:
        return WF.empty_figure(msg), []
    cases = ((result.get("static") or {}).get("cases")) or []
    tip = []
    if cases:
        c = cases[min(max(int(index or 0), 0), len(cases) - 1)]
        t = c.get("tip") or {}
        tip = [_stat("Tip deflection, LE", f"{_f(t.get('w_le'))} in", "w at the tip leading edge",
                     "design-tip-wle"),
               _stat("Tip deflection, TE", f"{_f(t.get('w_te'))} in", "w at the tip trailing edge",
                     "design-tip-wte"),
               _stat("Tip twist", f"{_f(t.get('twist_deg'), 3)}°", "nose up positive",
                     "design-tip-twist")]
    return _figure(current, "static", (index or 0,), lambda: WF.static_figure(result, index or 0)), tip


def margin_case_options(result: dict) -> list[dict]:
    """{name, label} of each margin case (the label carries its lowest margin)."""
    out = []
    for c in ((result.get("margins") or {}).get("cases")) or []:
        ms = [(c.get(k) or {}).get("min_margin") for k in ("strain", "buckling")]
        ms = [float(m) for m in ms if m is not None]
        label = c.get("name", "case")
        if ms:
            label += f" (min {min(ms):+.2f})"
        out.append({"name": c.get("name", "case"), "label": label})
    return out


def _case_index(result: dict, name) -> int:
    names = [o["name"] for o in margin_case_options(result)]
    return names.index(name) if name in names else WF.critical_case(result)


def lift_caption(result: dict) -> list:
    """The caption under the lift figure: CL, alpha rigid vs elastic, tip deflection and
    twist, iterations, the engine's warning as a badge."""
    s = WF.lift_summary(result)
    if s is None:
        return [html.Span("No flight analysis: tick “Aeroelastic” under Flight condition.",
                          className="hint")]
    conv = "converged" if s["converged"] else "not converged"
    items = [
        _stat("CL (elastic)", _f(s["CL"]), f"rigid {_f(s['CL_rigid'])}", "design-lift-cl"),
        _stat("α rigid → elastic", f"{_f(s['alpha_rigid'], 3)}° → {_f(s['alpha_elastic'], 3)}°",
              "angle of attack", "design-lift-alpha"),
        _stat("Tip deflection", f"{_f(s['tip_deflection'])} in", "mean of tip LE and TE",
              "design-lift-tipw"),
        _stat("Tip twist", f"{_f(s['tip_twist_deg'], 3)}°", "nose up positive", "design-lift-twist"),
        _stat("Iterations", f"{s['iterations'] if s['iterations'] is not None else '–'}", conv,
              "design-lift-iterations"),
    ]
    badges = [html.Div(className="warning-badge", role="status", children=[
        html.Span("⚠ warning", className="badge-label"), html.Span(w)]) for w in s["warnings"]]
    if not s["converged"]:
        badges.append(html.Div(className="warning-badge", children=[
            html.Span("⚠ warning", className="badge-label"),
            html.Span("the aeroelastic loop did not converge")]))
    return [html.Div(className="summary lift-summary", children=items),
            *([html.Div(id="design-lift-warning", children=badges)] if badges else [])]


@callback(Output("design-lift-fig", "figure"), Output("design-lift-caption", "children"),
          Input("design-current", "data"))
def draw_lift(current):
    result, msg = _result_of(current)
    if not result:
        return WF.empty_figure(msg), []
    return _figure(current, "lift", (), lambda: WF.lift_figure(result)), lift_caption(result)


@callback(Output("design-margin-layer", "options"), Output("design-margin-layer", "value"),
          Input("design-current", "data"), Input("design-margin-case", "value"),
          State("design-margin-layer", "value"))
def margin_layers(current, case, layer):
    result, _msg = _result_of(current)
    cases = ((result or {}).get("margins") or {}).get("cases") or []
    if not cases:
        return [], None
    c = cases[_case_index(result, case)]
    layers = (c.get("strain") or {}).get("layers") or []
    options = [{"label": f"{ly.get('name', i)} (min {_f(ly.get('min_margin'), 3)})", "value": i}
               for i, ly in enumerate(layers)]
    if not (isinstance(layer, int) and 0 <= layer < len(layers)):
        layer = WF.critical_layer(c)
    return options, layer


@callback(Output("design-margin-fig", "figure"),
          Input("design-current", "data"), Input("design-margin-case", "value"),
          Input("design-margin-layer", "value"))
def draw_margin(current, case, layer):
    result, msg = _result_of(current)
    if not result:
        return WF.empty_figure(msg)
    k = _case_index(result, case)
    return _figure(current, "strain-margin", (k, layer or 0),
                   lambda: WF.strain_margin_figure(result, k, layer or 0))


@callback(Output("design-buckling-fig", "figure"),
          Input("design-current", "data"), Input("design-margin-case", "value"),
          Input("design-buckling-skin", "value"))
def draw_buckling(current, case, skin):
    result, msg = _result_of(current)
    if not result:
        return WF.empty_figure(msg)
    k = _case_index(result, case)
    return _figure(current, "buckling", (k, skin or "upper"),
                   lambda: WF.buckling_figure(result, k, skin or "upper"))


# ---- loading designs: presets and files (the shared link is read by layout())

_LOAD_OUTPUTS = {k: Output(i, "value", allow_duplicate=True) for k, i in VALUE_IDS.items()}


@callback(
    output=dict(values=_LOAD_OUTPUTS,
                template=Output("design-template", "data"),
                message=Output("design-load-message", "children"),
                message_hidden=Output("design-load-message", "hidden"),
                message_class=Output("design-load-message", "className"),
                preset=Output("design-preset", "value"),
                # cleared, so that loading the same file again (after a fix) fires again
                contents=Output("design-upload", "contents")),
    inputs=dict(preset=Input("design-preset", "value"),
                contents=Input("design-upload", "contents"),
                filename=State("design-upload", "filename")),
    prevent_initial_call=True,
)
def load_design(preset, contents, filename):
    """A preset or an uploaded file -> the inputs; a bad file keeps the current design."""
    unchanged = {k: no_update for k in VALUE_IDS}
    trigger = ctx.triggered_id
    try:
        if trigger == "design-upload":
            design = D.read_design_file(contents, filename)
            label = f"Loaded {filename or 'the design file'}"
            shown = None
        else:
            if not preset:
                return dict(values=unchanged, template=no_update, message=no_update,
                            message_hidden=no_update, message_class=no_update, preset=no_update,
                            contents=no_update)
            import engine.design.presets

            design = engine.design.presets.load_design(preset)
            label = f"Loaded the preset {preset}"
            shown = preset
        _built, values, template = D.check_design(design)
    except D.DesignFileError as exc:
        what = (filename or "the file") if trigger == "design-upload" else f"the preset {preset}"
        return dict(values=unchanged, template=no_update,
                    message=[html.Strong(f"Could not load {what}: "), html.Span(_sentence(exc)),
                             html.Span(" The current design is unchanged.", className="alert-note")],
                    message_hidden=False, message_class="alert load-alert", preset=no_update,
                    contents=None if trigger == "design-upload" else no_update)
    note = [html.Strong(label + ": "), html.Span(values.get("name", ""))]
    if D.sized_skins(template) is not None:
        note.append(html.Span(" — its sized skins are kept as they are (thickness controls "
                              "disabled).", className="alert-note"))
    return dict(values={k: values.get(k) for k in VALUE_IDS}, template=template, message=note,
                message_hidden=False, message_class="notice", preset=shown,
                contents=None if trigger == "design-upload" else no_update)


@callback(
    Output("design-members-block", "hidden"),
    Output("design-members-note", "hidden"),
    Output("design-members-note", "children"),
    Output("design-skins-block", "hidden"),
    Output("design-t-root-label", "children"),
    Output("design-t-tip-label", "children"),
    Output("design-kind-note", "children"),
    Output("design-skins-title", "children"),
    Input("design-template", "data"),
)
def show_structure_kind(template):
    """Show the inputs the structure kind of the design (from its preset or file) uses."""
    kind = D.structure_kind(template)
    if kind == "solid":
        return (True, False, "A solid plate: no spars or ribs.", True,
                "Plate thickness at the root", "Plate thickness at the tip",
                "Structure: a solid plate (from the preset or file).", "Plate")
    if kind == "core":
        return (True, False, "Skins on a full-depth core: no spars or ribs.", False,
                D.FIELD["t-root"].label, D.FIELD["t-tip"].label,
                "Structure: skins on a full-depth core (from the preset or file).", "Skin laminate")
    return (False, True, "", False, D.FIELD["t-root"].label, D.FIELD["t-tip"].label,
            "Structure: built up — skins, spars and ribs.", "Skin laminate")


_LOCK_OUTPUTS = [Output(D.FIELD[k].slider_id, "disabled") for k in LOCKABLE_KEYS] + \
    [Output(D.FIELD[k].input_id, "disabled") for k in LOCKABLE_KEYS]


@callback(
    Output("design-sized-skins", "hidden"),
    Output("design-sized-note", "children"),
    Output("design-lower-same", "options"),
    *_LOCK_OUTPUTS,
    Input("design-template", "data"),
)
def show_sized_skins(template):
    """The kept-skins badge and the inputs it disables (from the design's template)."""
    locked = set(D.locked_keys(template))
    flags = [k in locked for k in LOCKABLE_KEYS]
    return (D.sized_skins(template) is None, sized_skins_note(template),
            _lower_same_options(bool(locked)), *flags, *flags)


@callback(
    Output("design-template", "data", allow_duplicate=True),
    *[Output(VALUE_IDS[k], "value", allow_duplicate=True) for k in LOCKABLE_KEYS],
    Output("design-load-message", "children", allow_duplicate=True),
    Output("design-load-message", "hidden", allow_duplicate=True),
    Output("design-load-message", "className", allow_duplicate=True),
    Input("design-sized-replace", "n_clicks"),
    State("design-template", "data"),
    prevent_initial_call=True,
)
def replace_sized_skins(n_clicks, template):
    """"Replace with editable skins": the nearest root/tip skins in the inputs (each
    layer at mid-chord of the root and the tip, :func:`app.designs.editable_skins`), the
    kept skins dropped from the template, so the inputs set the skins again."""
    if not n_clicks or D.sized_skins(template) is None:
        raise dash.exceptions.PreventUpdate
    try:
        values, template, notes = D.replace_sized_skins(template)
    except ValueError as exc:
        return (no_update, *[no_update] * len(LOCKABLE_KEYS),
                [html.Strong("Could not replace the sized skins: "), html.Span(_sentence(exc))],
                False, "alert load-alert")
    lost = f" ({'; '.join(notes)})" if notes else ""
    message = [html.Strong("Editable skins: "), html.Span(
        f"root {values['t-root']:g} in, tip {values['t-tip']:g} in — each layer at mid-chord of "
        f"the root and the tip; 0° {values['p0']:g} %, ±45° {values['p45']:g} % of their span "
        f"mean{lost}. Chordwise and higher-order thickness variation is dropped.")]
    return (template, *[values[k] for k in LOCKABLE_KEYS], message, False, "notice")


@callback(
    Output("design-download", "data"),
    Input("design-save", "n_clicks"),
    State("design-current", "data"),
    prevent_initial_call=True,
)
def save_design(_clicks, current):
    if not current or not current.get("design"):
        return no_update
    design = current["design"]
    return dict(content=json.dumps(design, indent=1, ensure_ascii=False) + "\n",
                filename=D.design_filename(design), type="application/json")


# ---- browser-side: slider <-> typed entry, the lower skin toggle, 90 % plies, PNG

def _sync_js(f: D.Field, positions: bool) -> str:
    """The slider and its typed entry show one value (a typed value outside the slider's
    range leaves the slider alone: the builder reports it).  For the member counts a
    position list of another length is cleared (back to even spacing)."""
    clear = """
        let pos = nu;
        if (v !== null && v !== undefined && typeof p === 'string' && p.trim()) {
            const n = p.split(/[\\s,;]+/).filter(s => s.length).length;
            if (n !== Number(v)) { pos = ''; }
        }""" if positions else ""
    ret_typed = "[inRange(v) ? v : nu, nu" + (", pos]" if positions else "]")
    ret_slider = "[nu, v" + (", pos]" if positions else "]")
    args = "s, i, p" if positions else "s, i"
    return f"""
    function({args}) {{
        const nu = window.dash_clientside.no_update;
        const trig = (window.dash_clientside.callback_context.triggered || []).map(t => t.prop_id);
        const typed = trig.some(t => t.startsWith('{f.input_id}.'));
        const v = typed ? i : s;
        const inRange = x => typeof x === 'number' && isFinite(x) && x >= {f.lo} && x <= {f.hi};
        {clear}
        return typed ? {ret_typed} : {ret_slider};
    }}"""


for _f_ in D.FIELDS:
    if not _f_.slider:
        continue
    _counts = _f_.key in ("nspars", "nribs")
    _outs = [Output(_f_.slider_id, "value"), Output(_f_.input_id, "value")]
    _ins = [Input(_f_.slider_id, "value"), Input(_f_.input_id, "value")]
    _states = []
    if _counts:
        _pos_id = "design-spar-positions" if _f_.key == "nspars" else "design-rib-positions"
        _outs.append(Output(_pos_id, "value"))
        _states.append(State(_pos_id, "value"))
    clientside_callback(_sync_js(_f_, _counts), *_outs, *_ins, *_states, prevent_initial_call=True)


clientside_callback(
    """
    function(same, u0, u1) {
        const nu = window.dash_clientside.no_update;
        const on = Array.isArray(same) && same.length > 0;
        const trig = (window.dash_clientside.callback_context.triggered || []).map(t => t.prop_id);
        const toggled = trig.some(t => t.startsWith('design-lower-same.'));
        // switching "lower = upper" off starts the lower skin from the upper one
        return [on, toggled && !on ? u0 : nu, toggled && !on ? u1 : nu];
    }
    """,
    Output("design-lower-block", "hidden"),
    Output("design-lower-theta0-input", "value", allow_duplicate=True),
    Output("design-lower-theta1-input", "value", allow_duplicate=True),
    Input("design-lower-same", "value"),
    State("design-upper-theta0-input", "value"),
    State("design-upper-theta1-input", "value"),
    prevent_initial_call="initial_duplicate",
)

clientside_callback(
    """
    function(p0, p45) {
        if (typeof p0 !== 'number' || typeof p45 !== 'number') { return ['–', 'computed']; }
        const p90 = 100 - p0 - p45;
        const txt = (Math.abs(p90) < 1e-9 ? 0 : p90).toFixed(Number.isInteger(p90) ? 0 : 2) + ' %';
        return [p90 < -1e-9 ? txt + ' — 0° and ±45° exceed 100 %' : txt,
                p90 < -1e-9 ? 'computed invalid' : 'computed'];
    }
    """,
    Output("design-p90", "children"),
    Output("design-p90", "className"),
    Input("design-p0-input", "value"),
    Input("design-p45-input", "value"),
)

clientside_callback(
    """
    function(on, atmosphere, mode) {
        const active = Array.isArray(on) && on.length > 0;
        return [atmosphere === 'density', atmosphere !== 'density', mode !== 'trim',
                mode === 'trim', active ? 'flight-block' : 'flight-block flight-off'];
    }
    """,
    Output("design-altitude-field", "hidden"),
    Output("design-density-field", "hidden"),
    Output("design-trim-fields", "hidden"),
    Output("design-alpha-field", "hidden"),
    Output("design-flight-block", "className"),
    Input("design-aeroelastic", "value"),
    Input("design-atmosphere", "value"),
    Input("design-flight-mode", "value"),
)

for _gid, (_title, _fname) in GRAPHS.items():
    clientside_callback(
        f"""
        function(n) {{
            if (!n) {{ return window.dash_clientside.no_update; }}
            const gd = document.querySelector('#{_gid} .js-plotly-plot');
            if (gd && window.Plotly) {{
                window.Plotly.downloadImage(gd, {{format: 'png', filename: '{_fname}', scale: 2}});
            }}
            return 'Download as PNG';
        }}
        """,
        Output(f"{_gid}-png", "title"),
        Input(f"{_gid}-png", "n_clicks"),
        prevent_initial_call=True,
    )


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/design", name="Design", order=5, title="steerwing · design",
    description=("A whole wing: planform, spars and ribs, tow-steered skins; mode shapes, "
                 "static deflection and weight on every change."),
    layout=layout,
)
