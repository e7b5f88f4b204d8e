"""The Optimise page's layout: the form's choices, defaults and bounds, the numeric
inputs, the history table's columns and the input form (:func:`form_column`: wing and
laminate, constraints and loads, bounds and limits, resolution, Run / Cancel and the
progress bar).  Dash components only: the callbacks and the input checks are in
:mod:`app.pages.optimise`, the views of a result in :mod:`app.optimise_views`.

Units: load factors and the lift requirement in g, thicknesses (t_min, t_max) in in,
fibre angles in deg, ply percentages and their bounds in % (of a layer's thickness),
the ply-drop rate in in/in; the flutter ratio (torsion/bending eigenvalues) and the
strain knockdown are dimensionless.
"""
from __future__ import annotations

from dash import dcc, html

from app.components import card as _card
from app.components import field as _field
from app.designs import presets
from engine.sizing import T_MIN_DEFAULT, SizingOptions

DEFAULT_PRESET = "business-jet"
FAMILIES = ("UD", "UDrot", "VAT")
LAYERS = (1, 4)                       # layers per skin the radio offers
THICKNESS_ORDERS = (2, 3)             # Legendre terms per direction of a thickness law
LINKS = [("pm45", "link +45 / −45 thicknesses (4 layers)"), ("skins", "link upper and lower skins")]
DESIGN_LOADS = "yes"                  # the box "also the design's static load cases"
CONSTRAINTS = [("strain", "Strain"), ("flutter", "Flutter (torsion/bending separation)"),
               ("flutter_speed", "Flutter speed (p-k: V_f ≥ margin × V_D)"),
               ("ply_percent", "Ply percentages (4 layers, bounds below)"),
               ("buckling", "Panel buckling")]
CONSTRAINT_TYPES = ("strain", "flutter", "flutter_speed", "buckling", "lift", "curvature")  # the history's g types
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


def wing_presets() -> list[str]:
    return presets.wing_presets()


def _num(id_, value, lo, hi, step="any", placeholder=None):
    """A number input.  No browser min / max / step: dcc.Input hands the server None for a value
    outside them, which read as "empty"; the server checks the range and says it (the range
    is in the field's label or hint)."""
    del step, lo, hi
    return dcc.Input(id=id_, type="number", value=value, step="any",
                     placeholder=placeholder, className="num-input", style={"width": "100%"})


HISTORY_COLUMNS = ([("iteration", "Iteration"), ("weight_lb", "Weight (lb)")]
                   + [(f"max_{t}", f"max g {t}") for t in CONSTRAINT_TYPES]
                   + [("time_s", "Time (s)")])


def form_column() -> html.Div:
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
              dcc.Checklist(id="opt-links", value=[v for v, _ in LINKS], className="check-col",
                            options=[{"label": f" {lab}", "value": v} for v, lab in LINKS]),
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
                                      "value": DESIGN_LOADS}]),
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
        html.Div(className="run-bar", children=[   # Run, progress and status stay in view
            html.Div(className="actions", children=[
                html.Button("Run", id="opt-run", n_clicks=0, className="button button-primary"),
                html.Button("Cancel", id="opt-cancel", n_clicks=0, disabled=True, className="button"),
            ]),
            html.Progress(id="opt-progress", value="0", max=str(MAXITER_DEFAULT),
                          className="run-progress"),
            html.Div(id="opt-status", className="verify-status", role="status", children="Ready."),
        ]),
    ])
