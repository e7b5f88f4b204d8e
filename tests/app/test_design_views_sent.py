"""What the Design page's callbacks send: only what changed.

Every figure sent costs the browser a full plotly redraw (10-50 ms each, measured in headless
Chromium), and every output sent a pass of Dash's renderer over the page's components, so
the solve (``run_design``) and the views (``draw_views``) keep digests of what the page shows
(``design-shown``, ``design-drawn``) and send a view, a menu or a number only when it differs.
The references here are the callbacks' own first answers: a second call with the same inputs
must send nothing but its digests, and one changed input must send exactly its own view.
"""
from __future__ import annotations

import dash
import pytest

from app.designs import form_values, presets

FIGURES = ("mode", "weight", "skins", "static", "lift", "vg", "vf", "margin", "buckling")


def _solved(page):
    values, template = form_values.values_from_design(presets.default_design())
    first = page.run_design(values=values, template=template)
    return values, template, first


def _views(page, current, drawn, **picked):
    args = dict(mode=0, m_view="plan", s_view="thickness", case=0, m_case=None, b_skin="upper",
                s_layer=0, m_layer=None, f_class=None)
    args.update(picked)
    return page.draw_views(current, drawn=drawn, **args)


def _sent(out: dict, keys=FIGURES) -> set:
    return {k for k in keys if out[k] is not dash.no_update}


def test_the_solve_sends_only_the_outputs_that_changed(dash_app):
    import app.pages.design as page

    values, template, first = _solved(page)
    assert first["error_hidden"] is True and first["status"] is not dash.no_update
    # the status says "from the cache" the second time; the third time nothing has changed
    second = page.run_design(values=values, template=template, history=first["history"],
                             shown=first["shown"])
    history = first["history"] if second["history"] is dash.no_update else second["history"]
    again = page.run_design(values=values, template=template, history=history, shown=second["shown"])
    # the same design: the numbers, tables, link and governing margin are on the page already
    assert _sent(again, page.SHOWN) == set(), again
    assert again["current"] is dash.no_update          # the same design: the views are not redrawn
    assert again["history"] is dash.no_update          # and the undo history has it already
    # another semispan: the numbers and the link change, the error box stays hidden (not sent)
    longer = page.run_design(values=dict(values, semispan=float(values["semispan"]) + 12),
                             template=template, history=history, shown=again["shown"])
    sent = _sent(longer, page.SHOWN)
    assert {"current", "status", "share", "table"} <= sent, sent
    assert "error" not in sent and "error_hidden" not in sent, sent
    # an error is sent, and its clearing after it
    bad = page.run_design(values=dict(values, sweep=75), template=template, history=longer["history"],
                          shown=longer["shown"])
    assert bad["error_hidden"] is False and bad["status"] is dash.no_update
    ok = page.run_design(values=values, template=template, history=longer["history"], shown=bad["shown"])
    assert ok["error_hidden"] is True and ok["error"] is None


def test_the_views_send_only_the_figures_that_changed(dash_app):
    import app.pages.design as page

    _values, _template, first = _solved(page)
    current = first["current"]
    out = _views(page, current, {})
    assert _sent(out) == set(FIGURES)                     # a new page: every figure
    # the solve's default menus: the critical margin case and its governing skin
    assert isinstance(out["mc_value"], str) and out["b_skin"] in ("upper", "lower")
    picked = dict(m_case=out["mc_value"], b_skin=out["b_skin"], m_layer=out["ml_layer"])
    same = _views(page, current, out["drawn"], **picked)
    assert _sent(same) == set(), same                      # nothing changed: nothing sent
    assert all(same[k] is dash.no_update for k in ("m_options", "c_options", "mc_options", "s_options",
                                                   "ml_options", "mc_value", "b_skin", "ml_layer"))
    n_modes = len(out["m_options"])
    assert n_modes >= 2
    mode2 = _views(page, current, same["drawn"], mode=1, **picked)
    assert _sent(mode2) == {"mode"}, _sent(mode2)          # a mode picked: its figure alone
    skin = "lower" if picked["b_skin"] == "upper" else "upper"
    other = _views(page, current, mode2["drawn"], mode=1, **dict(picked, b_skin=skin))
    assert _sent(other) == {"buckling"}, _sent(other)
    # the page re-opened (its stores are new): everything again
    assert _sent(_views(page, current, {}, mode=1, **picked)) == set(FIGURES)


def test_the_views_clamp_a_mode_the_result_does_not_have(dash_app):
    import app.pages.design as page

    _values, _template, first = _solved(page)
    out = _views(page, first["current"], {}, mode=99)
    assert out["m_value"] == 0                             # the menu is told, as the figure drew


def test_buckling_bands_never_straddle_zero_and_keep_few_traces():
    from app.designs import builder
    from app.wing_figures import margins

    bands = margins.BUCKLING_BANDS
    assert 0.0 in bands and bands[0] == margins.MARGIN_RANGE[0] and bands[-1] == margins.MARGIN_RANGE[1]
    assert margins.buckling_band(-1e-9) == bands.index(0.0) - 1     # just failing: the band below 0
    assert margins.buckling_band(0.0) == bands.index(0.0)           # zero passes
    assert margins.buckling_band(-7) == 0 and margins.buckling_band(9) == len(bands) - 2
    assert margins.buckling_band(None) is None
    for k in range(len(bands) - 1):                                  # failing bands are red, passing not
        r, g, b = (int(margins.band_colour(k)[i:i + 2], 16) for i in (1, 3, 5))
        assert (r > g + 40) == (bands[k + 1] <= 0.0), (k, margins.band_colour(k))
    import engine

    values, template = form_values.values_from_design(presets.default_design())
    result = engine.run(builder.build_design(values, template))
    fig = margins.buckling_figure(result, 0, "lower")
    fills = [t for t in fig.data if t.fill == "toself"]
    panels = sum(list(t.x).count(None) for t in fills)
    assert panels > 20 and len(fills) <= len(bands), (panels, len(fills))


@pytest.mark.parametrize("key", ["semispan", "nspars"])
def test_the_slider_sync_writes_no_typed_entry_as_an_output(key, dash_app):
    """The solve reads the typed entries; a callback with one of them as an output makes Dash
    hold the solve back until that callback has run (about 50 ms per change in Chromium), so
    the slider sync hands its value on with ``set_props`` and outputs the slider alone."""
    from dash._callback import GLOBAL_CALLBACK_LIST

    from app.designs import fields

    f = fields.FIELD[key]
    # the registered callbacks: still in dash's global list, or moved into the app once it served
    callbacks = list(GLOBAL_CALLBACK_LIST) + list(getattr(dash_app, "_callback_list", []))
    syncs = [cb for cb in callbacks
             if any(f"{i['id']}.{i['property']}" == f"{f.slider_id}.value" for i in cb.get("inputs", []))]
    assert len(syncs) == 1, syncs
    assert f"{f.input_id}.value" not in syncs[0]["output"], syncs[0]["output"]
    assert f"{f.slider_id}.value" in syncs[0]["output"]


def _find(c, id_):
    if isinstance(c, (list, tuple)):
        for x in c:
            r = _find(x, id_)
            if r is not None:
                return r
        return None
    if not hasattr(c, "_type"):
        return None
    if getattr(c, "id", None) == id_:
        return c
    return _find(getattr(c, "children", None), id_)


def _js(x):
    """``x`` through JavaScript's JSON: a float with no fraction comes back an integer."""
    if isinstance(x, dict):
        return {k: _js(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_js(v) for v in x]
    if isinstance(x, float) and x.is_integer():
        return int(x)
    return x


def test_a_cached_design_opens_drawn_and_its_first_calls_send_nothing(dash_app):
    """The layout of a design whose result is cached carries its numbers, views and menus and
    their digests: the page draws as it mounts, and the solve's first call (with the values
    as the browser sends them back: JSON, 192.0 as 192) sends nothing but its digests."""
    import json

    import app.pages.design as page

    with dash_app.server.test_request_context("/design"):
        values, template, *_ = page._initial(None, None)
        values = {k: values.get(k) for k in page.VALUE_IDS}
        page.run_design(values=values, template=template)          # another user solved it
        lay = page.layout()
        mode = _find(lay, "design-mode-fig").figure
        assert "Solving" not in json.dumps(mode) and mode["data"], "the mode figure is not drawn"
        assert "design-weight-total" in json.dumps(_find(lay, "design-status").children, default=str)
        drawn, shown = _find(lay, "design-drawn").data, _find(lay, "design-shown").data
        assert set(FIGURES) <= set(drawn) and set(page.SHOWN) <= set(shown)
        assert _find(lay, "design-margin-case").value in [o["value"] for o in _find(lay, "design-margin-case").options]
        first = page.run_design(values=_js(values), template=_js(template), shown=shown)
        assert _sent(first, page.SHOWN) == set(), _sent(first, page.SHOWN)


def test_a_design_not_in_the_cache_opens_with_placeholders(dash_app, monkeypatch):
    import json

    import app.pages.design as page

    monkeypatch.setattr(page, "is_cached", lambda design: False)
    with dash_app.server.test_request_context("/design"):
        lay = page.layout()
    assert "Solving" in json.dumps(_find(lay, "design-mode-fig").figure)
    assert _find(lay, "design-drawn").data == {} and _find(lay, "design-shown").data == {}
