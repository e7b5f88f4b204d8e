"""Design page: a whole wing — planform, spars and ribs, tow-steered skins — solved as
the engine's Ritz equivalent plate on every change.

Inputs (sliders with a typed entry beside each, units and bounds from
:data:`app.designs.fields.FIELDS`; the layout is built by :mod:`app.design_layout`)
build a wing design file (:func:`app.designs.builder.build_design`, the same JSON as the
CLI and the presets); it goes through the result cache
(:func:`app.cache.run_with_info`, keyed by the design hash).  The planform is drawn from
the inputs at once (``update_geometry``, ``draw_planform``: no engine call); the solve
(``run_design``) fills the numbers and tables, and then one callback (``draw_views``) draws
every other figure of the result from the figure cache with its menus, in one response.
Both send only what changed (digests of what the page shows in ``design-shown`` and
``design-drawn``): a mode or layer picked sends its own figure alone.  A design whose result
is in the cache opens with its numbers, figures and digests in the layout
(:func:`_prefill_results`): the page draws as it mounts and asks for no figure.  The slider
sync outputs the slider alone (the typed entry by ``set_props``), so that Dash asks for the
solve at once.  With the "Flutter" box on (:mod:`app.designs.flutter`)
the design asks for the engine's flutter sweep and ``flutter_view`` gives V-g and V-f
(:mod:`app.wing_figures.flutter`) with their caption.  Invalid inputs (:class:`app.designs.fields.FormError`) and
designs (``engine.design.SpecError``) are reported in ``design-error`` and the last good
figures stay.

Designs: a preset (``design-preset``), a design file (``design-upload``; a malformed
one is reported in ``design-load-message`` and the current design stays), a shared
link ``/design?d=<token>`` (:func:`app.designs.files.encode_design`; a damaged one shows the
message and the default design) or ``/design?preset=<name>``; ``design-save`` downloads
the current design file.

Sized skins: a design whose skins the root/tip and ply-percentage inputs cannot show
(the Optimise page's sized designs with Legendre-coefficient thicknesses, +45 ≠ −45,
...) loads with its skins kept verbatim in the template store (``design-template``, see
:mod:`app.designs.kept_skins`).  The skin card then shows the badge
``design-sized-skins`` ("Sized skins from the design file / optimiser — thickness
controls disabled"), the thickness and ply inputs and the "Lower skin = upper skin" box
are disabled (they show the nearest editable skins; the kept skins say whether the
lower skin is its own), and the fibre-angle inputs stay editable (they set the kept
skins' reference paths) unless the skins forbid it (layers with their own paths,
angles outside the inputs' range: then disabled too, and the badge says why).  Every other input rebuilds the design with the kept skins, so
the figures, the saved file and the link carry the sized wing.  ``design-sized-replace``
("Replace with editable skins") puts the nearest root/tip skins in the inputs
(:func:`app.designs.kept_skins.replace_sized_skins`) and enables them again.

Every value from the browser is checked before use (:mod:`app.validate`): the inputs
and the template store by :func:`app.designs.builder.build_design` (a bad one is the
page's "Check the inputs" error), the current-design and geometry stores against
their schemas (:data:`CURRENT`, :data:`app.designs.builder.GEOMETRY`; a malformed one
updates nothing), the mode, load-case, layer and skin selectors against the options
the result offers (else their default, as for a stale value), the preset against the
preset list.  Figures are cached under the hash of the result the server computed,
never under a hash from the browser.

Stable element ids (tests and docs rely on them): see :mod:`app.design_layout`.
"""
from __future__ import annotations

import hashlib
import json
import logging
import secrets

import dash
from dash import Input, Output, State, callback, clientside_callback, ctx, dcc, html, no_update

from app import design_views, figures, library_ui, validate
from app.cache import (
    SESSION_COOKIE,
    cached_figure,
    is_cached,
    keep_working_design,
    run_with_info,
    valid_session_id,
    working_design,
)
from app.components import each_component
from app.design_layout import (
    BUCKLING_SKINS,
    FLUTTER_CAPTION,
    FLUTTER_CAPTION_OFF,
    GRAPHS,
    MODE_VIEW_OPTIONS,
    POSITIONS_ID,
    VALUE_IDS,
    form,
    lower_same_options,
    results,
    sized_skins_note,
    stat,
    sync_js,
)
from app.design_views import (
    error_box,
    flutter_caption,
    fmt,
    lift_caption,
    margin_case_options,
    modes_table,
    sentence,
    status,
)
from app.designs import builder, fields, files, kept_skins, presets
from app.designs import history as design_history
from app.designs.template import check_template
from app.validate import ANY, Maybe, Obj
from app.wing_figures import flutter, lift, margins, modes, planform, skins, static, weight
from engine.design import SpecError

log = logging.getLogger(__name__)


#: the inputs that kept skins may disable (their sliders and typed entries)
LOCKABLE_KEYS = fields.SKIN_THICKNESS_KEYS + fields.ANGLE_KEYS
#: the ``design-current`` store: the wing design solved last (the engine validates it
#: again when its result is read back) and its result's hash (informative only)
CURRENT = Obj({"design": Obj({"kind": "wing"}, extra=True, required=("kind",)), "hash": Maybe(ANY)},
              required=("design",))


def _session_id() -> str | None:
    """This browser session's id (its cookie), None outside a request or without one."""
    try:
        import flask

        sid = flask.request.cookies.get(SESSION_COOKIE)
    except RuntimeError:
        return None
    return sid if valid_session_id(sid) else None


def _keep_for_session(design: dict) -> None:
    """Keep the solved design as the session's working design (a new session gets its
    cookie with this response), so that the page comes back as it was left."""
    sid = _session_id()
    if sid is None:
        sid = secrets.token_hex(16)
        try:
            ctx.response.set_cookie(SESSION_COOKIE, sid, httponly=True, samesite="Lax")
        except Exception:  # noqa: BLE001 - outside a request (tests call the function directly)
            return
    keep_working_design(sid, design)


def _initial(d: str | None, preset: str | None, library: str | None = None, version: str | None = None):
    """(values, template, preset shown, message) of the page's first design: the link's, the
    preset's, the library design's (``?library=<id>&version=<n>``), the design this browser
    session left here, or the default."""
    message = None
    if library is not None and d is None and preset is None:
        design, message = library_ui.library_design(library, version)
        if design is not None:
            try:
                _built, values, template = files.check_design(design)
                return values, template, None, None
            except fields.DesignFileError as exc:
                message = f"The library design could not be opened — {sentence(exc)}"
        _built, values, template = files.check_design(presets.default_design())
        return values, template, presets.DEFAULT_PRESET, f"{message} Showing the default design."
    if d is None and preset is None:
        kept = working_design(_session_id())
        if kept is not None:
            try:
                _built, values, template = files.check_design(kept)
                return values, template, None, None
            except (fields.DesignFileError, SpecError, ValueError, TypeError, KeyError):
                pass                          # a design an older version kept: the default
    if d is not None:
        try:
            _built, values, template = files.check_design(files.decode_design(d))
            return values, template, None, None
        except fields.DesignFileError as exc:
            message = f"The shared link could not be opened — {sentence(exc)} Showing the default design."
    elif preset is not None:
        if preset in presets.wing_presets():
            import engine.design.presets

            _built, values, template = files.check_design(engine.design.presets.load_design(preset))
            return values, template, preset, None
        message = f"No wing preset named {validate.short(preset)}. Showing the default design."
    _built, values, template = files.check_design(presets.default_design())
    return values, template, presets.DEFAULT_PRESET, message


def layout(d: str | None = None, preset: str | None = None, library: str | None = None,
           version: str | None = None, **_query):
    values, template, shown_preset, message = _initial(d, preset, library, version)
    page = html.Div(className="page design-page", children=[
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
        # the undo / redo history of this browser tab (sessionStorage); the working design
        # itself is kept on the server for the browser session (app.cache.working_design)
        dcc.Store(id="design-history", storage_type="session"),
        dcc.Store(id="design-geometry"),
        # digests of the views this page shows now (draw_views sends only the changed ones)
        dcc.Store(id="design-drawn", data={}),
        dcc.Store(id="design-shown", data={}),      # and of the solve's outputs (run_design)
        html.Div(className="design-layout", children=[
            html.Aside([form(values, template, shown_preset), library_ui.save_block("design")],
                       className="sidebar design-sidebar"),
            html.Main(results(message), className="main"),
        ]),
    ])
    _prefill(page, {**_KIND_OUTPUTS, **_SIZED_OUTPUTS}, {
        **dict(zip(_KIND_OUTPUTS, show_structure_kind(template))),
        **dict(zip(_SIZED_OUTPUTS, show_sized_skins(template)))})
    _prefill_results(page, values, template)
    return page


def _prefill(page, outputs: dict, values: dict) -> None:
    """Set in the layout ``page`` each value of ``values`` (not ``no_update``) on the
    component and property its key's Output in ``outputs`` names."""
    props: dict[str, dict] = {}
    for key, value in values.items():
        if value is not no_update:
            out = outputs[key]
            props.setdefault(out.component_id, {})[out.component_property] = value

    def fill(c):
        for prop, value in props.get(getattr(c, "id", None), {}).items():
            setattr(c, prop, value)
    each_component(page, fill)


def _prefill_results(page, values: dict, template: dict) -> None:
    """A design whose result is in the cache comes with its numbers, views and menus in the
    layout, and with their digests (``design-shown``, ``design-drawn``): the page draws it as it
    mounts, and the first calls of the solve and the views find nothing to send.  (Without a
    cached result the page asks for it, its placeholders say "Solving…".)"""
    values, template = _as_browser_sends(values), _as_browser_sends(template)
    try:
        design = builder.build_design(values, template)
        if not is_cached(design):
            return
        solved = run_design(values, template)
        if solved["current"] is no_update:
            return
        views = draw_views(solved["current"], 0, MODE_VIEW_OPTIONS[0]["value"], "thickness", 0, None,
                           BUCKLING_SKINS[0], 0, None, None, {})
        geometry, note = update_geometry(values, template, None)
        planform_fig = draw_planform(geometry)
    except Exception:  # noqa: BLE001 - the page opens with its placeholders; the callbacks retry
        log.exception("could not fill the Design page from the cache")
        return
    # the save block's name, as its prefill (which follows design-current) would have set it:
    # Dash does not call that for the layout's own design-current
    name = library_ui.suggested_name(solved["current"]["design"])
    lib = library_ui.ids("design")
    _prefill(page, {**_SOLVE_OUTPUTS, **_VIEW_OUTPUTS, **_PLANFORM_OUTPUTS,
                    "lib_name": Output(lib["name"], "value"), "lib_auto": Output(lib["auto"], "data")},
             {**{k: v for k, v in solved.items() if k not in ("history", "undo_off", "redo_off")},
              **views, "geometry": geometry, "airfoil_note": note, "planform": planform_fig,
              **({"lib_name": name, "lib_auto": name} if name else {})})


def _as_browser_sends(data):
    """``data`` as the browser hands it back (JSON from JavaScript, where 192.0 is 192): the
    layout's first answers then equal those of the callbacks' first calls, digits and all."""
    def number(text: str):
        x = float(text)
        return int(x) if x.is_integer() and abs(x) < 2**53 else x
    return json.loads(json.dumps(data), parse_float=number)


def _share_url(token: str) -> str:
    path = dash.get_relative_path("/design") + f"?d={token}"
    try:
        import flask

        return flask.request.host_url.rstrip("/") + path
    except RuntimeError:  # outside a request (unit tests)
        return path


# ---------------------------------------------------------------------- callbacks

_VALUES = {k: Input(i, "value") for k, i in VALUE_IDS.items()}


_SOLVE_OUTPUTS = dict(
    current=Output("design-current", "data"),
    error=Output("design-error", "children"),
    error_hidden=Output("design-error", "hidden"),
    status=Output("design-status", "children"),
    warnings=Output("design-warnings-wrap", "children"),
    share=Output("design-share-url", "value"),
    table=Output("design-modes-wrap", "children"),
    governing=Output("design-governing-body", "children"),
    governing_off=Output("design-governing-show", "hidden"),
    history=Output("design-history", "data"),
    undo_off=Output("design-undo", "disabled"),
    redo_off=Output("design-redo", "disabled"),
    shown=Output("design-shown", "data"),
)


@callback(
    output=_SOLVE_OUTPUTS,
    inputs=dict(values=_VALUES, template=Input("design-template", "data"),
                history=State("design-history", "data"), shown=State("design-shown", "data")),
    running=[(Output("design-status", "className"), "summary busy", "summary")],
)
def run_design(values, template, history=None, shown=None):
    """Build the design from the inputs, solve it through the cache, fill the numbers and
    tables; keep the design for the browser session (``app.cache.keep_working_design``) and
    in the undo history (``design-history``).  Outputs the page shows already are not sent
    again (their digests in ``design-shown``): each output sent costs the page's renderer a
    pass over all its components.  The views and their menus come from :func:`draw_views`,
    which a new ``design-current`` calls."""
    out = _run_design(values, template, history)
    out["history"] = _changed(history, out["history"])
    sent, digests = _only_changed({k: out[k] for k in SHOWN}, shown)
    return {**out, **sent, "shown": digests}


#: the outputs of :func:`run_design` sent only when they change (no other callback writes them;
#: the solved design's store among them: the views redraw only for a new one)
SHOWN = ("current", "error", "error_hidden", "status", "warnings", "share", "table", "governing",
         "governing_off", "undo_off", "redo_off")


def _run_design(values, template, history) -> dict:
    keep = {k: no_update for k in ("current", "status", "warnings", "share", "table", "governing",
                                   "governing_off", "history", "undo_off", "redo_off")}
    try:
        design = builder.build_design(values, template)
        result, from_cache = run_with_info(design)
    except fields.FormError as exc:
        return {**keep, "error": error_box("Check the inputs: ", str(exc)), "error_hidden": False}
    except SpecError as exc:
        return {**keep, "error": error_box("Invalid design: ", str(exc)), "error_hidden": False}
    except Exception as exc:  # noqa: BLE001 — the page must survive an engine failure
        log.exception("engine run failed")
        return {**keep, "error": error_box("The engine failed: ", f"{type(exc).__name__}: {exc}"),
                "error_hidden": False}
    history = design_history.record(history, design, result.get("hash"))
    governing = design_views.governing_box(result)
    _keep_for_session(design)
    return dict(
        history=history,
        undo_off=not design_history.can_undo(history), redo_off=not design_history.can_redo(history),
        governing=governing, governing_off=not governing,
        current={"design": design, "hash": result.get("hash")},
        error=None, error_hidden=True,
        status=status(result, from_cache, design), warnings=design_views.warnings_box(result),
        share=_share_url(files.encode_design(design)),
        table=modes_table(result),
    )


def view_menus(result: dict, picked: dict) -> dict:
    """The views' menus of a result: options and value of the mode, load-case, margin-case,
    buckling-skin, skin-layer and margin-layer menus, from the values ``picked`` (keys
    :data:`_MENU_VALUES`): each kept when the result offers it, else the default -- the
    critical margin case (with the skin whose panel governs its buckling) and its critical
    layer."""
    n_modes, cases = _n_modes(result), _static_cases(result)
    mc_options = margin_case_options(result)
    names = [o["name"] for o in mc_options]
    m_case, b_skin = picked.get("mc_value"), validate.picked(picked.get("b_skin"), BUCKLING_SKINS,
                                                             BUCKLING_SKINS[0])
    if not (isinstance(m_case, str) and m_case in names):
        m_case = names[margins.critical_case(result)] if names else None
        b_skin = _governing_skin(result, m_case)
    s_options, s_layer = skin_layer_menu(result, picked.get("s_layer"))
    ml_options, ml_layer = margin_layer_menu(result, m_case, picked.get("ml_layer"))
    return dict(
        m_options=[{"label": str(i + 1), "value": i} for i in range(n_modes)],
        m_value=validate.index(picked.get("m_value"), n_modes),
        c_options=[{"label": c.get("name", f"case {i + 1}"), "value": i} for i, c in enumerate(cases)],
        c_value=validate.index(picked.get("c_value"), len(cases)),
        mc_options=[{"label": o["label"], "value": o["name"]} for o in mc_options], mc_value=m_case,
        b_skin=b_skin, s_options=s_options, s_layer=s_layer, ml_options=ml_options, ml_layer=ml_layer)


def _changed(old, new):
    """``new``, or ``no_update`` when it equals ``old`` (a menu value not sent again)."""
    return no_update if new == old and type(new) is type(old) else new


_PLANFORM_OUTPUTS = dict(geometry=Output("design-geometry", "data"),
                         airfoil_note=Output("design-airfoil-note", "children"),
                         planform=Output("design-planform-fig", "figure"))


@callback(
    _PLANFORM_OUTPUTS["geometry"],
    _PLANFORM_OUTPUTS["airfoil_note"],
    inputs=dict(values=_VALUES, template=Input("design-template", "data")),
    state=dict(previous=State("design-geometry", "data")),
)


def update_geometry(values, template, previous):
    """The geometry the planform figure draws (no engine call: it updates at once)."""
    try:
        design = builder.build_design(values, template)
    except (fields.FormError, SpecError, ValueError):
        return no_update, no_update
    geometry = builder.geometry_of(design)
    af = design["planform"]["airfoils"]
    note = f"Root: {fields.section_name(af['root'])} · tip: {fields.section_name(af['tip'])}"
    if geometry == previous:         # the note is the geometry's too
        return no_update, no_update
    return geometry, note


def _n_modes(result: dict) -> int:
    return len((result.get("modes") or {}).get("shapes") or [])


def _static_cases(result: dict) -> list:
    return ((result.get("static") or {}).get("cases")) or []


def _result_of(current) -> tuple[dict | None, str | None]:
    """The result of the current-design store's design (``(None, message)`` without
    one); a store that does not fit :data:`CURRENT` updates nothing (PreventUpdate)."""
    if not current:
        return None, "Solving…"
    if validate.mismatch(current, CURRENT):
        raise dash.exceptions.PreventUpdate
    try:
        result, _ = run_with_info(current["design"])
        return result, None
    except SpecError as exc:
        return None, f"No result: {sentence(exc)}"
    except Exception:  # noqa: BLE001
        log.exception("could not read back the result")
        return None, "No result: the engine failed on this design."


def _figure(result: dict, name: str, args: tuple, build):
    """``build()`` through the figure cache, keyed by the result's own hash (never one
    from the browser: a figure is only ever stored under the design it shows)."""
    h = result.get("hash")
    return cached_figure(name, h, args, build) if isinstance(h, str) and h else build()


# not called for the layout's own geometry (drawn there, or asked for by update_geometry)
@callback(_PLANFORM_OUTPUTS["planform"], Input("design-geometry", "data"), prevent_initial_call=True)
def draw_planform(geometry):
    """The plan view of the geometry store (one that does not fit
    :data:`app.designs.builder.GEOMETRY` updates nothing)."""
    if not geometry or validate.mismatch(geometry, builder.GEOMETRY):
        return no_update
    try:
        key = hashlib.sha256(json.dumps(geometry, sort_keys=True, default=str).encode()).hexdigest()[:32]
        structure = {"kind": geometry.get("kind"), "spars": geometry.get("spars"),
                     "ribs": geometry.get("ribs"),
                     "skins": {"upper": _path_dict(geometry.get("upper")),
                               "lower": _path_dict(geometry.get("lower")) or "upper"}
                     if geometry.get("upper") else None}
        return cached_figure("planform", key, (), lambda: planform.planform_figure(
            {"planform": geometry["planform"], "structure": structure}))
    except (SpecError, ValueError) as exc:      # a planform the engine's geometry refuses
        return figures.empty_figure_dict(f"Cannot draw the planform: {sentence(exc)}")
    except Exception:  # noqa: BLE001
        log.exception("planform figure failed")
        return figures.empty_figure_dict("Cannot draw the planform.")


def _path_dict(path):
    return None if not path else {"theta0": path[0], "theta1": path[1]}


def _governing_skin(result: dict, case_name) -> str:
    """The skin whose panel governs buckling in the named margin case (the buckling view's
    default), else the upper skin."""
    for c in ((result.get("margins") or {}).get("cases")) or []:
        g = c.get("governing") or {}
        if c.get("name") == case_name and g.get("kind") == "buckling" and g.get("surface") in BUCKLING_SKINS:
            return g["surface"]
    return BUCKLING_SKINS[0]


@callback(Output("design-margin-case", "value", allow_duplicate=True),
          Output("design-margin-layer", "value", allow_duplicate=True),
          Output("design-buckling-skin", "value", allow_duplicate=True),
          Input("design-governing-show", "n_clicks"), State("design-current", "data"),
          prevent_initial_call=True)


def show_governing(n_clicks, current):
    """The views of the governing margin: its load case, and its layer (strain) or skin
    (buckling); the figure is scrolled to by the page's script."""
    result, _msg = _result_of(current)
    g = ((result or {}).get("margins") or {}).get("governing")
    if not n_clicks or not g:
        raise dash.exceptions.PreventUpdate
    cases = result["margins"]["cases"]
    case = next((c for c in cases if c.get("name") == g["case"]), None)
    if case is None:
        raise dash.exceptions.PreventUpdate
    layer = no_update
    if g["kind"] == "strain":
        names = [ly.get("name") for ly in (case.get("strain") or {}).get("layers") or []]
        layer = names.index(g["layer"]) if g["layer"] in names else no_update
    skin = g["surface"] if g["kind"] == "buckling" and g["surface"] in BUCKLING_SKINS else no_update
    return g["case"], layer, skin


def _case_index(result: dict, name) -> int:
    """The margin case the dropdown names (one it offered), else the critical one."""
    names = [o["name"] for o in margin_case_options(result)]
    return names.index(name) if isinstance(name, str) and name in names else margins.critical_case(result)


def _layer_index(case: dict, layer) -> int:
    """The skin layer the dropdown picked (one of the case's layers), else the critical one."""
    layers = (case.get("strain") or {}).get("layers") or []
    return validate.index(layer, len(layers), margins.critical_layer(case))


# ---- the result's views: one callback draws every figure of a solved design (one request,
# one reading of the result, one redraw of the page), and a menu redraws only its own figure

def mode_view(result: dict, index, view) -> dict:
    """The mode figure: mode ``index`` in plan view (w / max|w| map, the default) or 3D."""
    index = validate.index(index, _n_modes(result))
    view = validate.picked(view, modes.MODE_VIEWS, modes.MODE_VIEWS[0])
    return _figure(result, "mode", (index, view), lambda: modes.mode_figure(result, index, view))


def weight_view(result: dict) -> dict:
    return _figure(result, "weight", (), lambda: weight.weight_figure(result))


def skin_layer_menu(result: dict, layer) -> tuple[list, int]:
    """The upper skin's layers (their fibre paths) for the skin maps: (options, value)."""
    layers = (((result or {}).get("skins") or {}).get("upper") or {}).get("layers") or []
    options = [{"label": ly.get("name", f"layer {i + 1}").replace("upper ", "", 1), "value": i}
               for i, ly in enumerate(layers)]
    return options, validate.index(layer, len(layers))


def skins_view(result: dict, view, layer) -> dict:
    view = validate.picked(view, skins.SKIN_VIEWS, skins.SKIN_VIEWS[0])
    _options, layer = skin_layer_menu(result, layer)
    return _figure(result, "skins", (view, layer), lambda: skins.skin_map_figure(result, view, layer))


def static_view(result: dict, index) -> tuple[dict, list]:
    """The static deflection map of load case ``index`` and the tip's numbers."""
    cases = _static_cases(result)
    index = validate.index(index, len(cases))
    tip = []
    if cases:
        t = cases[index].get("tip") or {}
        tip = [stat("Tip deflection, LE", f"{fmt(t.get('w_le'))} in", "w at the tip leading edge",
                    "design-tip-wle"),
               stat("Tip deflection, TE", f"{fmt(t.get('w_te'))} in", "w at the tip trailing edge",
                    "design-tip-wte"),
               stat("Tip twist", f"{fmt(t.get('twist_deg'), 3)}°", "nose up positive",
                    "design-tip-twist")]
    return _figure(result, "static", (index,), lambda: static.static_figure(result, index)), tip


def lift_view(result: dict) -> tuple[dict, list]:
    return _figure(result, "lift", (), lambda: lift.lift_figure(result)), lift_caption(result)


def flutter_view(result: dict, shown=None) -> tuple:
    """V-g and V-f of the result's flutter sweep (cached by the result's hash), its caption
    and the caption's class.  Without a flutter result the "Flutter off" figures, unless the
    caption's class says they are shown already (then four ``no_update``)."""
    if flutter.flutter_block(result) is None:
        if shown == FLUTTER_CAPTION_OFF:
            return no_update, no_update, no_update, no_update
        off = figures.empty_figure_dict(flutter.OFF)
        return off, off, flutter_caption(result), FLUTTER_CAPTION_OFF
    return (_figure(result, "flutter-vg", (), lambda: flutter.vg_figure(result)),
            _figure(result, "flutter-vf", (), lambda: flutter.vf_figure(result)), flutter_caption(result),
            FLUTTER_CAPTION)


def draw_flutter(current, shown=None):
    """:func:`flutter_view` of a current-design store (empty figures without a result; the
    "Flutter off" figures already shown: PreventUpdate), for callers that hold the store."""
    result, msg = _result_of(current)
    if not result:
        return figures.empty_figure_dict(msg), figures.empty_figure_dict(msg), [], FLUTTER_CAPTION
    out = flutter_view(result, shown)
    if out[0] is no_update:
        raise dash.exceptions.PreventUpdate
    return out


def margin_layer_menu(result: dict, case, layer) -> tuple[list, int | None]:
    """The strain layers of the margin case picked: (options with their minimum, value)."""
    cases = ((result or {}).get("margins") or {}).get("cases") or []
    if not cases:
        return [], None
    c = cases[_case_index(result, case)]
    layers = (c.get("strain") or {}).get("layers") or []
    options = [{"label": f"{ly.get('name', i)} (min {fmt(ly.get('min_margin'), 3)})", "value": i}
               for i, ly in enumerate(layers)]
    return options, _layer_index(c, layer)


def margin_view(result: dict, case, layer) -> dict:
    k = _case_index(result, case)
    cases = ((result.get("margins") or {}).get("cases")) or []
    layer = _layer_index(cases[k], layer) if cases else 0
    return _figure(result, "strain-margin", (k, layer),
                   lambda: margins.strain_margin_figure(result, k, layer))


def buckling_view(result: dict, case, skin) -> dict:
    k = _case_index(result, case)
    skin = validate.picked(skin, BUCKLING_SKINS, BUCKLING_SKINS[0])
    return _figure(result, "buckling", (k, skin), lambda: margins.buckling_figure(result, k, skin))


_VIEW_OUTPUTS = dict(
    mode=Output("design-mode-fig", "figure"),
    weight=Output("design-weight-fig", "figure"),
    skins=Output("design-skins-fig", "figure"),
    static=Output("design-static-fig", "figure"), tip=Output("design-tip", "children"),
    lift=Output("design-lift-fig", "figure"), lift_caption=Output("design-lift-caption", "children"),
    vg=Output("design-flutter-vg-fig", "figure"), vf=Output("design-flutter-vf-fig", "figure"),
    f_caption=Output("design-flutter-caption", "children"),
    f_class=Output("design-flutter-caption", "className"),
    margin=Output("design-margin-fig", "figure"),
    buckling=Output("design-buckling-fig", "figure"),
    # the menus: their values are inputs too (a value changed here does not call this again)
    m_options=Output("design-mode-select", "options"), m_value=Output("design-mode-select", "value"),
    c_options=Output("design-static-case", "options"), c_value=Output("design-static-case", "value"),
    mc_options=Output("design-margin-case", "options"), mc_value=Output("design-margin-case", "value"),
    b_skin=Output("design-buckling-skin", "value"),
    s_options=Output("design-skins-layer", "options"), s_layer=Output("design-skins-layer", "value"),
    ml_options=Output("design-margin-layer", "options"), ml_layer=Output("design-margin-layer", "value"),
    drawn=Output("design-drawn", "data"),
)
#: the menus' values among the views' outputs (sent when they change, as the user's picks)
_MENU_VALUES = ("m_value", "c_value", "mc_value", "b_skin", "s_layer", "ml_layer")


@callback(
    output=_VIEW_OUTPUTS,
    inputs=dict(current=Input("design-current", "data"),
                mode=Input("design-mode-select", "value"), m_view=Input("design-mode-view", "value"),
                s_view=Input("design-skins-view", "value"), case=Input("design-static-case", "value"),
                m_case=Input("design-margin-case", "value"), b_skin=Input("design-buckling-skin", "value"),
                # a layer picked sends its map alone (the others are unchanged)
                s_layer=Input("design-skins-layer", "value"), m_layer=Input("design-margin-layer", "value"),
                f_class=State("design-flutter-caption", "className"), drawn=State("design-drawn", "data")),
    prevent_initial_call=True,   # the layout's own views are drawn there, or come with the solve
)
def draw_views(current, mode, m_view, s_view, case, m_case, b_skin, s_layer=None, m_layer=None,
               f_class=None, drawn=None):
    """Every view of the solved design (``design-current``, from :func:`run_design`), with
    its menus, in one response (the figures come from the figure cache).  The solve's
    response carries only the numbers and tables, so the page shows them first.

    Each call is complete for any trigger (Dash drops the answer of a call overtaken by a
    newer one), but a view or menu list whose digest equals the one the page shows
    (``design-drawn``, sent with the views) is not sent again -- a figure sent costs the
    browser a full redraw (10-50 ms each), the same or not -- and a menu value only when it
    changes."""
    picked = dict(m_value=mode, c_value=case, mc_value=m_case, b_skin=b_skin, s_layer=s_layer, ml_layer=m_layer)
    result, msg = _result_of(current)
    if not result:
        empty = figures.empty_figure_dict(msg)
        views = {**{k: empty for k in ("mode", "weight", "skins", "static", "lift", "vg", "vf",
                                       "margin", "buckling")},
                 "tip": [], "lift_caption": [], "f_caption": [], "f_class": FLUTTER_CAPTION}
        menus = {k: no_update for k in ("m_options", "c_options", "mc_options", "s_options", "ml_options",
                                        *_MENU_VALUES)}
    else:
        menus = view_menus(result, picked)
        views = _views(result, menus, m_view, s_view, f_class)
    sent, digests = _only_changed({**views, **{k: v for k, v in menus.items() if k.endswith("options")}},
                                  drawn)
    return {**sent, "drawn": digests, **{k: _changed(picked[k], menus[k]) for k in _MENU_VALUES}}


def _views(result: dict, menus: dict, m_view, s_view, f_class) -> dict:
    """The figures and captions of ``result`` for the menus' values (:func:`view_menus`)."""
    out = {"mode": mode_view(result, menus["m_value"], m_view), "weight": weight_view(result),
           "skins": skins_view(result, s_view, menus["s_layer"]),
           "margin": margin_view(result, menus["mc_value"], menus["ml_layer"]),
           "buckling": buckling_view(result, menus["mc_value"], menus["b_skin"])}
    out["static"], out["tip"] = static_view(result, menus["c_value"])
    out["lift"], out["lift_caption"] = lift_view(result)
    out["vg"], out["vf"], out["f_caption"], out["f_class"] = flutter_view(result, f_class)
    return out


def _digest(view) -> str:
    """A digest of a view (a figure or its dict, components, text) by its JSON."""
    def plain(o):
        if hasattr(o, "to_plotly_json"):
            return o.to_plotly_json()
        if hasattr(o, "tobytes"):                     # a numpy array
            return [str(o.dtype), list(o.shape), hashlib.blake2b(o.tobytes(), digest_size=16).hexdigest()]
        return str(o)
    return hashlib.blake2b(json.dumps(view, default=plain).encode(), digest_size=16).hexdigest()


def _only_changed(outputs: dict, shown) -> tuple[dict, dict]:
    """(``outputs`` with ``no_update`` for each the page shows already -- its digest in
    ``shown`` -- , the digests of all of them: an output not sent keeps the digest it had)."""
    shown = shown if isinstance(shown, dict) else {}
    digests = {k: (shown.get(k) if v is no_update else _digest(v)) for k, v in outputs.items()}
    return {k: (no_update if shown.get(k) == digests[k] else v) for k, v in outputs.items()}, digests


# ---- loading designs: presets and files (the shared link is read by layout())

_LOAD_OUTPUTS = {k: Output(i, "value", allow_duplicate=True) for k, i in VALUE_IDS.items()}


def _loaded(design: dict) -> tuple[dict, dict]:
    """(input values, template) of a design the page keeps (its own, so it loads)."""
    _built, values, template = files.check_design(design)
    return {k: values.get(k) for k in VALUE_IDS}, template


@callback(
    output=dict(values=_LOAD_OUTPUTS, template=Output("design-template", "data", allow_duplicate=True),
                history=Output("design-history", "data", allow_duplicate=True)),
    inputs=dict(undo=Input("design-undo", "n_clicks"), redo=Input("design-redo", "n_clicks"),
                history=State("design-history", "data")),
    prevent_initial_call=True,
)


def step_history(undo, redo, history):
    """Undo / redo: the design before (after) the current one in this tab's history."""
    step = -1 if ctx.triggered_id == "design-undo" else 1
    history, design = design_history.step(history, step)
    if design is None:
        raise dash.exceptions.PreventUpdate
    try:
        values, template = _loaded(design)
    except (fields.DesignFileError, SpecError, ValueError, TypeError, KeyError):
        raise dash.exceptions.PreventUpdate from None
    return dict(values=values, template=template, history=history)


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
                reset=Input("design-reset", "n_clicks"),
                filename=State("design-upload", "filename")),
    prevent_initial_call=True,
)


def load_design(preset, contents, filename, reset=None):
    """A preset or an uploaded file -> the inputs; a bad file keeps the current design.
    "Reset to preset" loads the preset in the menu again (the default one when the design
    came from a file), discarding the edits (undo brings them back)."""
    unchanged = {k: no_update for k in VALUE_IDS}
    trigger = ctx.triggered_id
    if trigger == "design-reset":
        preset = preset if isinstance(preset, str) and preset in presets.wing_presets() else presets.DEFAULT_PRESET
    try:
        if trigger == "design-upload":
            design = files.read_design_file(contents, filename)
            label = f"Loaded {filename or 'the design file'}"
            shown = None
        else:
            if not preset:
                return dict(values=unchanged, template=no_update, message=no_update,
                            message_hidden=no_update, message_class=no_update, preset=no_update,
                            contents=no_update)
            if not isinstance(preset, str) or preset not in presets.wing_presets():
                # only what the dropdown offered: never a path, a file's name or its kind
                return dict(values=unchanged, template=no_update,
                            message=[html.Strong("No such wing preset. "),
                                     html.Span(f"Choose one of {', '.join(presets.wing_presets())}."),
                                     html.Span(" The current design is unchanged.", className="alert-note")],
                            message_hidden=False, message_class="alert load-alert", preset=no_update,
                            contents=no_update)
            import engine.design.presets

            design = engine.design.presets.load_design(preset)
            label = f"Loaded the preset {preset}"
            shown = preset
        _built, values, template = files.check_design(design)
    except fields.DesignFileError as exc:
        what = (filename or "the file") if trigger == "design-upload" else f"the preset {preset}"
        return dict(values=unchanged, template=no_update,
                    message=[html.Strong(f"Could not load {what}: "), html.Span(sentence(exc)),
                             html.Span(" The current design is unchanged.", className="alert-note")],
                    message_hidden=False, message_class="alert load-alert", preset=no_update,
                    contents=None if trigger == "design-upload" else no_update)
    note = [html.Strong(label + ": "), html.Span(values.get("name", ""))]
    if kept_skins.sized_skins(template) is not None:
        note.append(html.Span(" — its sized skins are kept as they are (thickness controls "
                              "disabled).", className="alert-note"))
    return dict(values={k: values.get(k) for k in VALUE_IDS}, template=template, message=note,
                message_hidden=False, message_class="notice", preset=shown,
                contents=None if trigger == "design-upload" else no_update)


_KIND_OUTPUTS = {f"kind{i}": o for i, o in enumerate([
    Output("design-members-block", "hidden"),
    Output("design-members-note", "hidden"),
    Output("design-members-note", "children"),
    Output("design-skins-block", "hidden"),
    Output("design-t-root-label", "children"),
    Output("design-t-tip-label", "children"),
    Output("design-kind-note", "children"),
    Output("design-skins-title", "children")])}


# not called for the layout's own template: layout() fills these in
@callback(*_KIND_OUTPUTS.values(), Input("design-template", "data"), prevent_initial_call=True)


def show_structure_kind(template):
    """Show the inputs the structure kind of the design (from its preset or file) uses
    (a template that does not fit its schema updates nothing)."""
    kind = fields.structure_kind(validate.or_prevent(check_template, template))
    if kind == "solid":
        return (True, False, "A solid plate: no spars or ribs.", True,
                "Plate thickness at the root", "Plate thickness at the tip",
                "Structure: a solid plate (from the preset or file).", "Plate")
    if kind == "core":
        return (True, False, "Skins on a full-depth core: no spars or ribs.", False,
                fields.FIELD["t-root"].label, fields.FIELD["t-tip"].label,
                "Structure: skins on a full-depth core (from the preset or file).", "Skin laminate")
    return (False, True, "", False, fields.FIELD["t-root"].label, fields.FIELD["t-tip"].label,
            "Structure: built up — skins, spars and ribs.", "Skin laminate")


_LOCK_OUTPUTS = [Output(fields.FIELD[k].slider_id, "disabled") for k in LOCKABLE_KEYS] + \
    [Output(fields.FIELD[k].input_id, "disabled") for k in LOCKABLE_KEYS]


_SIZED_OUTPUTS = {f"sized{i}": o for i, o in enumerate([
    Output("design-sized-skins", "hidden"),
    Output("design-sized-note", "children"),
    Output("design-lower-same", "options"),
    *_LOCK_OUTPUTS])}


@callback(*_SIZED_OUTPUTS.values(), Input("design-template", "data"), prevent_initial_call=True)


def show_sized_skins(template):
    """The kept-skins badge and the inputs it disables (from the design's template; one
    that does not fit its schema updates nothing)."""
    template = validate.or_prevent(check_template, template)
    locked = set(kept_skins.locked_keys(template))
    flags = [k in locked for k in LOCKABLE_KEYS]
    return (kept_skins.sized_skins(template) is None, sized_skins_note(template),
            lower_same_options(bool(locked)), *flags, *flags)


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
    layer at mid-chord of the root and the tip, :func:`app.designs.kept_skins.editable_skins`), the
    kept skins dropped from the template, so the inputs set the skins again."""
    if not n_clicks or kept_skins.sized_skins(validate.or_prevent(check_template, template)) is None:
        raise dash.exceptions.PreventUpdate
    try:
        values, template, notes = kept_skins.replace_sized_skins(template)
    except ValueError as exc:
        return (no_update, *[no_update] * len(LOCKABLE_KEYS),
                [html.Strong("Could not replace the sized skins: "), html.Span(sentence(exc))],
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
    """The current design as a file (a store that does not fit :data:`CURRENT`: nothing)."""
    if not current or validate.mismatch(current, CURRENT):
        return no_update
    design = current["design"]
    return dict(content=json.dumps(design, indent=1, ensure_ascii=False) + "\n",
                filename=files.design_filename(design), type="application/json")


# ---- browser-side: slider <-> typed entry (app.design_layout.sync_js), the lower skin toggle,
# 90 % plies, PNG

for _f_ in fields.FIELDS:
    if not _f_.slider:
        continue
    _counts = _f_.key in POSITIONS_ID
    clientside_callback(sync_js(_f_, _counts), Output(_f_.slider_id, "value"),
                        Input(_f_.slider_id, "value"), Input(_f_.input_id, "value"),
                        *([State(POSITIONS_ID[_f_.key], "value")] if _counts else []),
                        prevent_initial_call=True)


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

clientside_callback(
    """
    function(on, atmosphere) {
        const active = Array.isArray(on) && on.length > 0;
        return [atmosphere === 'density', atmosphere !== 'density',
                active ? 'flight-block' : 'flight-block flight-off'];
    }
    """,
    Output("design-flutter-altitude-field", "hidden"),
    Output("design-flutter-density-field", "hidden"),
    Output("design-flutter-block", "className"),
    Input("design-flutter", "value"),
    Input("design-flutter-atmosphere", "value"),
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
