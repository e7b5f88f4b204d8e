"""The Design page's layout: the element ids, the controls (a slider with a typed entry
beside it, kept in step in the browser by :func:`sync_js`; plain numeric, text and
radio inputs), the cards, the input form (:func:`form`) and the results column with its
graph cards and stats (:func:`results`).  Dash components only: the callbacks are in
:mod:`app.pages.design`, the views they fill from a result in :mod:`app.design_views`.

The inputs show the units and bounds of :data:`app.designs.fields.FIELDS` (lengths in
in, angles in deg, ply shares in %, the flight condition's altitude in ft, density in
slug/ft³, weight in lb; the flutter sweep's altitude in ft, density in slug/ft³, true
airspeeds in ft/s); the member caps and webs are in in.

Stable element ids (tests and docs rely on them): ``design-semispan``,
``design-semispan-input``, ``design-sweep``, ``design-sweep-input``, ``design-nspars``,
``design-nribs``, ``design-preset``, ``design-order``, ``design-error``,
``design-planform-fig``, ``design-mode-fig``, ``design-mode-select``, ``design-mode-view``,
``design-weight-fig``, ``design-static-fig``, ``design-modes-table``, ``design-save``,
``design-upload``, ``design-share-url``, ``design-status``, ``design-mach``,
``design-aeroelastic``, ``design-lift-fig``, ``design-margin-fig``, ``design-margin-case``,
``design-margin-layer``, ``design-buckling-fig``, ``design-buckling-skin``, ``design-skins-fig``
(``design-skins-view``, ``design-skins-layer``), ``design-governing``
(the governing margin; its button ``design-governing-show``),
``design-weight-total``, ``design-weight-skins``, ``design-sized-skins``,
``design-sized-title``, ``design-sized-summary``, ``design-sized-replace``,
``design-warnings`` (the engine's warnings, inside ``design-warnings-wrap``; absent when
there are none), ``design-divergence`` (in the lift caption), ``design-flutter`` (the
flutter box), ``design-flutter-block``, ``design-flutter-vg-fig``, ``design-flutter-vf-fig``,
``design-flutter-caption`` (with ``design-flutter-speed``, ``design-flutter-frequency``,
``design-flutter-branch``, ``design-flutter-divergence``, ``design-flutter-note``); every input is
``design-<key>`` (its slider) and ``design-<key>-input`` (the typed entry) for the keys
of :data:`app.designs.fields.FIELDS`.
"""
from __future__ import annotations

import math
from typing import Any

from dash import dcc, html

from app import figures
from app.designs import fields, kept_skins, presets
from app.wing_figures import modes, style

# --------------------------------------------------------------------------- ids

#: the element whose ``value`` carries each input (the typed entry for slider fields)
VALUE_IDS: dict[str, str] = {f.key: f.input_id for f in fields.FIELDS}
VALUE_IDS.update({k: f"design-{k}" for k in fields.TEXT_KEYS + fields.TOGGLE_KEYS + fields.CHOICE_KEYS})

#: the mode figure's views (:data:`app.wing_figures.modes.MODE_VIEWS`): a plan-view map of w
#: (the default: drawn in a fraction of the 3D surface's time) or the 3D surface
MODE_VIEW_OPTIONS = [{"label": label, "value": view}
                     for label, view in zip(("Plan view", "3D"), modes.MODE_VIEWS, strict=True)]

GRAPHS = {  # graph id -> (card title, file name of the exported image)
    "design-planform-fig": ("Planform, spars, ribs and tow paths", "planform"),
    "design-mode-fig": ("Mode shapes", "mode"),
    "design-weight-fig": ("Weight breakdown", "weight"),
    "design-static-fig": ("Static deflection", "static-deflection"),
    "design-lift-fig": ("Lift distribution (rigid and elastic)", "lift-distribution"),
    "design-margin-fig": ("Strain margins", "strain-margin"),
    "design-buckling-fig": ("Panel buckling margins", "buckling-margin"),
    "design-flutter-vg-fig": ("Flutter: V-g (damping against true airspeed)", "flutter-vg"),
    "design-flutter-vf-fig": ("Flutter: V-f (frequency against true airspeed)", "flutter-vf"),
    "design-skins-fig": ("Skins: thickness, ply shares and fibre paths", "skins"),
}
MODES_HEAD = ["Mode", "f (Hz)", "Shape"]
#: the skins the buckling-margin figure offers
BUCKLING_SKINS = ("upper", "lower")
#: the flutter caption's class, and with the "Flutter off" figures shown
FLUTTER_CAPTION = "lift-caption flutter-caption"
FLUTTER_CAPTION_OFF = FLUTTER_CAPTION + " flutter-off"


# ------------------------------------------------------------------- layout helpers

def _fmt_bound(v: float) -> str:
    return f"{v:g}"


def _clamp(f: fields.Field, v: Any) -> float:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return f.lo
    return min(max(v, f.lo), f.hi) if math.isfinite(v) else f.lo


def _label(text, unit: str = "", *, for_id: str | None = None, id_: str | None = None):
    """A field's label with its unit drawn at the right (the ``data-unit`` attribute and the
    stylesheet's ``::after``: one component per label, not two -- the page's renderer checks
    every component on each update, about 0.2 ms per change for each)."""
    kw = {"htmlFor": for_id} if for_id else {}
    if unit:
        kw["data-unit"] = unit
    return html.Label(className="field-label", **kw, children=html.Span(text, id=id_) if id_ else text)


def _num(id_: str, value, f: fields.Field, **kw) -> dcc.Input:
    """A number input.  No browser min / max: dcc.Input hands the server None for a value
    outside them, which read as "empty"; the server says the range."""
    return dcc.Input(id=id_, type="number", value=value, step="any", debounce=True, className="num-input", **kw)


def _slider_field(key: str, values: dict, *, label_id: str | None = None,
                  disabled: bool = False) -> html.Div:
    f = fields.FIELD[key]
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


def sync_js(f: fields.Field, positions: bool) -> str:
    """The slider and its typed entry show one value (a typed value outside the slider's
    range leaves the slider alone: the builder reports it).  For the member counts a
    position list of another length is cleared (back to even spacing).

    The callback's only output is the slider: a moved slider hands its value to the typed
    entry (and a cleared position list to its input) with ``dash_clientside.set_props``.  The
    solve reads the typed entries; had they been outputs here, the page's renderer would hold
    every solve back until this callback had run (about 50 ms more per change)."""
    clear = """
        if (v !== null && v !== undefined && typeof p === 'string' && p.trim()) {
            const n = p.split(/[\\s,;]+/).filter(s => s.length).length;
            if (n !== Number(v)) { set({'%s': {value: ''}}); }
        }""" % POSITIONS_ID[f.key] if positions else ""
    args = "s, i, p" if positions else "s, i"
    return f"""
    function({args}) {{
        const dc = window.dash_clientside, nu = dc.no_update;
        const set = props => {{ for (const id in props) {{ dc.set_props(id, props[id]); }} }};
        const trig = (dc.callback_context.triggered || []).map(t => t.prop_id);
        const typed = trig.some(t => t.startsWith('{f.input_id}.'));
        const inRange = x => typeof x === 'number' && isFinite(x) && x >= {f.lo} && x <= {f.hi};
        const hand = v => {{ {clear}
            if (!typed) {{ set({{'{f.input_id}': {{value: v}}}}); }}
        }};
        if (typed) {{ hand(i); return inRange(i) && i !== s ? i : nu; }}
        // a burst of slider steps from the keyboard (arrow keys) hands on only its last value,
        // {SLIDER_QUIET_MS} ms after the last step, so that one solve runs instead of one per step;
        // a mouse change (one value per release) is handed on at once
        if (!window._steerwingSliderKeys) {{
            window._steerwingSliderKeys = true;
            document.addEventListener('keydown', e => {{
                if (e.target && e.target.closest && e.target.closest('.design-slider, [role=slider]')) {{
                    window._steerwingSliderKeyAt = performance.now();
                }}
            }}, true);
        }}
        const seqs = window._steerwingSliderSeq = window._steerwingSliderSeq || {{}};
        const seq = (seqs['{f.key}'] || 0) + 1;
        seqs['{f.key}'] = seq;
        const keyed = performance.now() - (window._steerwingSliderKeyAt || -1e9) < {SLIDER_KEY_MS};
        if (!keyed) {{ hand(s); return nu; }}
        setTimeout(() => {{ if (seqs['{f.key}'] === seq) {{ hand(s); }} }}, {SLIDER_QUIET_MS});
        return nu;
    }}"""


#: the position list cleared when a member count changes to another number of members
POSITIONS_ID = {"nspars": "design-spar-positions", "nribs": "design-rib-positions"}


#: the quiet time (ms) after a keyboard slider step before its value is handed on (bursts coalesce)
SLIDER_QUIET_MS = 250
#: a slider change this soon (ms) after a key press on a slider counts as a keyboard step
SLIDER_KEY_MS = 1000


SIZED_TITLE = "Sized skins from the design file / optimiser — thickness controls disabled"


LOWER_SAME_LABEL = "Lower skin = upper skin"


def lower_same_options(locked: bool) -> list[dict]:
    return [{"label": LOWER_SAME_LABEL, "value": fields.TOGGLES["lower-same"], "disabled": locked}]


def sized_skins_note(template: dict | None) -> list:
    """The text of the kept-skins badge: the skins, why the inputs cannot show them and
    whether the fibre angles stay editable."""
    kept = kept_skins.sized_skins(template)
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
    kept = kept_skins.sized_skins(template)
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
    f = fields.FIELD[key]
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
                 dcc.Graph(id=graph_id, figure=figures.empty_figure_dict("Solving…"),
                           config=style.graph_config(filename), className=f"design-graph {graph_id}"),
                 *([below] if below is not None else []),
                 class_name=f"figure-card {class_name}".strip(), head_extra=png)


def _placeholder(title: str, text: str, id_: str) -> html.Section:
    return _card(title, html.Div(text, className="placeholder-body"), class_name="placeholder-card",
                 id=id_)


def stat(label: str, value, detail="", id_: str | None = None) -> html.Div:
    kw = {"id": id_} if id_ else {}
    return html.Div(className="stat", children=[
        html.Div(label, className="stat-label"),
        html.Div(value, className="stat-value", **kw),
        html.Div(detail, className="stat-detail"),
    ])


def form(values: dict, template: dict, preset: str | None) -> html.Div:
    locked = set(kept_skins.locked_keys(template))

    def slider(key, **kw):
        return _slider_field(key, values, disabled=key in locked, **kw)

    options = [{"label": name if reason is None else f"{name} (not editable here)",
                "value": name, "disabled": reason is not None, "title": reason or name}
               for name, reason in presets.preset_options()]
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
              html.Div(className="file-actions history-actions", children=[
                  html.Button("↶ Undo", id="design-undo", n_clicks=0, className="button button-small",
                              disabled=True, title="back to the design before the last change"),
                  html.Button("↷ Redo", id="design-redo", n_clicks=0, className="button button-small",
                              disabled=True),
                  html.Button("Reset to preset", id="design-reset", n_clicks=0,
                              className="button button-small"),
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
                      *[_num(VALUE_IDS[k], values.get(k), fields.FIELD[k])
                        for k in ("spar-cap-width", "spar-cap-thickness", "spar-web-thickness")],
                      html.Span("Ribs (in)", className="member-name"),
                      *[_num(VALUE_IDS[k], values.get(k), fields.FIELD[k])
                        for k in ("rib-cap-width", "rib-cap-thickness", "rib-web-thickness")],
                  ]),
                  html.Div(className="member-options", children=[
                      html.Div(className="field", children=[
                          _label(fields.describe_choice(key), ""), _radio(key, values, fields.CHOICES[key])])
                      for key in ("spar-cap-offset", "spar-web-depth", "rib-cap-offset", "rib-web-depth",
                                  "rib-extent")]),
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
                                options=lower_same_options(bool(locked)),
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
              html.Div(className="field", children=[
                  _label(fields.describe_choice("skin-area"), ""),
                  _radio("skin-area", values, fields.CHOICES["skin-area"])]),
              title_id="design-skins-title"),
        _card("Analysis",
              _slider_field("order", values),
              _plain_field("nmodes", values, "Number of modes")),
        _flight_card(values),
        _flutter_card(values),
    ])


def _radio(key: str, values: dict, options) -> dcc.RadioItems:
    return dcc.RadioItems(id=f"design-{key}", inline=True, className="radio-row",
                          options=[{"label": lab, "value": v} for v, lab in options],
                          value=values.get(key) or options[0][0])


def _switch_card(title: str, toggle: str, label: str, values: dict, block_id: str, children) -> html.Section:
    """A card whose checklist switch (id ``design-<toggle>``, one option: `label`) turns an
    analysis on, above the block of its inputs (id `block_id`)."""
    return _card(
        title,
        dcc.Checklist(id=f"design-{toggle}", className="checklist",
                      options=[{"label": label, "value": fields.TOGGLES[toggle]}],
                      value=values.get(toggle) or []),
        html.Div(id=block_id, className="flight-block", children=children))


def _flight_card(values: dict) -> html.Section:
    """The flight condition of the static aeroelastic analysis (the engine's ``flight``)."""
    return _switch_card(
        "Flight condition", "aeroelastic", "Aeroelastic (lift, trim and aero-load margins)", values,
        "design-flight-block", [
            _plain_field("mach", values),
            _radio("atmosphere", values, fields.CHOICES["atmosphere"]),
            html.Div(id="design-altitude-field", children=_plain_field("altitude", values)),
            html.Div(id="design-density-field", children=_plain_field("density", values)),
            _radio("flight-mode", values, fields.CHOICES["flight-mode"]),
            html.Div(id="design-trim-fields", className="field-grid", children=[
                _plain_field("load-factor", values), _plain_field("weight", values)]),
            html.Div(id="design-alpha-field", children=_plain_field("alpha", values)),
            html.P(className="hint", children=(
                "Vortex lattice (Prandtl–Glauert) coupled to the Ritz wing. Trim finds α so "
                "the half wing carries n·W/2. Off: no flight analysis (faster).")),
        ])


def _flutter_card(values: dict) -> html.Section:
    """The flutter sweep (the engine's ``flutter``): Mach number, altitude (ft) or density
    (slug/ft³), true airspeeds from, to (ft/s) and their number, modes, structural damping
    g_s and doublet-lattice boxes; the labels here are short, the error messages name
    the full ones (:data:`app.designs.fields.FIELDS`)."""
    return _switch_card(
        "Flutter sweep", "flutter", "Flutter (p-k on the doublet lattice: V-g and V-f)", values,
        "design-flutter-block", [
            _plain_field("flutter-mach", values, "Mach number"),
            _radio("flutter-atmosphere", values, fields.CHOICES["flutter-atmosphere"]),
            html.Div(id="design-flutter-altitude-field",
                     children=_plain_field("flutter-altitude", values, "Altitude (ISA)")),
            html.Div(id="design-flutter-density-field",
                     children=_plain_field("flutter-density", values, "Air density")),
            html.Div(className="field-grid", children=[
                _plain_field("flutter-v-start", values, "Speeds from"),
                _plain_field("flutter-v-stop", values, "to")]),
            html.Div(className="field-grid", children=[
                _plain_field("flutter-n", values, "Speeds (points)"),
                _plain_field("flutter-nmodes", values, "Modes")]),
            _plain_field("flutter-damping", values, "Structural damping g_s"),
            html.Div(className="field-grid", children=[
                _plain_field("flutter-dlm-chord", values, "Boxes per strip"),
                _plain_field("flutter-dlm-span", values, "Strips (half wing)")]),
            html.P(className="hint", children=(
                "True airspeeds at one density, the aerodynamics at this Mach number; the lowest "
                "modes of the Ritz wing, structural damping K(1 + i g_s). Off: no flutter analysis "
                "(faster).")),
        ])


def results(message: str | None = None) -> html.Div:
    return html.Div(className="results", children=[
        html.Div(id="design-load-message", role="status",
                 className="alert load-alert" if message else "notice", hidden=not message,
                 children=[html.Strong("Shared link: "), html.Span(message)] if message else None),
        html.Div(id="design-error", className="alert", role="alert", hidden=True),
        html.Div(id="design-status", className="summary", children=[
            stat("Degrees of freedom", "…", "", "design-dof"),
            stat("Solve time", "…", "", "design-time"),
        ]),
        html.Div(id="design-warnings-wrap"),   # the engine's warnings (design_views.warnings_box)
        _graph_card("design-planform-fig", class_name="planform-card"),
        html.Div(className="two-col", children=[
            _graph_card("design-mode-fig", html.Div(className="mode-picker-row", children=[
                html.Span("Mode", className="mode-picker-label"),
                dcc.RadioItems(id="design-mode-select", options=[], value=0, inline=True,
                               className="mode-picker"),
                dcc.RadioItems(id="design-mode-view", options=MODE_VIEW_OPTIONS, value=MODE_VIEW_OPTIONS[0]["value"],
                               inline=True, className="mode-picker mode-view-picker")])),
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
        _graph_card("design-flutter-vg-fig", class_name="flutter-card"),
        _graph_card("design-flutter-vf-fig", class_name="flutter-card",
                    below=html.Div(id="design-flutter-caption", className=FLUTTER_CAPTION)),
        # the summary's text is replaced on every solve; its button stays (a new button would
        # fire its callback on insertion)
        html.Div(id="design-governing", className="summary governing-summary", role="status", children=[
            html.Span(id="design-governing-body", className="governing-body"),
            html.Button("Show it", id="design-governing-show", n_clicks=0, hidden=True, className="btn small")]),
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
                                   {"label": skin, "value": skin} for skin in BUCKLING_SKINS])])),
        ]),
        _graph_card("design-skins-fig", html.Div(className="mode-picker-row", children=[
            html.Span("Show", className="mode-picker-label"),
            dcc.RadioItems(id="design-skins-view", inline=True, value="thickness", className="radio-row",
                           options=[{"label": "total thickness", "value": "thickness"},
                                    {"label": "layer share", "value": "share"}]),
            html.Span("Layer (fibre path)", className="mode-picker-label"),
            dcc.Dropdown(id="design-skins-layer", options=[], value=0, clearable=False, searchable=False,
                         className="margin-layer")]), class_name="skins-card"),
    ])
