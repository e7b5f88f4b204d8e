"""What the Design page's callbacks show from an engine result: the status stats
(degrees of freedom, solve time in s, weight in lb, first frequency in Hz), the natural
frequencies table (Hz, the engine's mode labels), the lift caption (CL, angles of attack
and tip twist in deg, tip deflection in in, the divergence dynamic pressure in psi and
speed in ft/s), the engine's warnings box (results outside the linear range, one line
each) and the margin case options; the error
box the page shows for a bad input or design; and the formatting they share
(:func:`fmt`: a number to significant digits, "–" if missing; :func:`sentence`).
"""
from __future__ import annotations

import math

from dash import html

from app.design_layout import MODES_HEAD, stat
from app.wing_figures import flutter, lift

N_MODES_TABLE = 20


def fmt(v, digits: int = 4) -> str:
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
    rows = [html.Tr([html.Td(str(i + 1)), html.Td(fmt(f, 5), className="num freq"),
                     html.Td(labels[i] if i < len(labels) else "", className="label")])
            for i, f in enumerate(freqs)]
    return html.Table(id="design-modes-table", className="results-table modes-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in MODES_HEAD])), html.Tbody(rows)])


def status(result: dict, from_cache: bool, design: dict) -> list:
    t = result.get("timings_s") or {}
    parts = [f"{k} {fmt(t[k], 2)} s" for k in ("assembly", "modes", "static", "lattice",
                                               "aeroelastic", "flutter") if k in t]
    modes = result.get("modes") or {}
    freqs, labels = modes.get("frequencies_hz") or [], modes.get("labels") or []
    w = (result.get("weight") or {}).get("total")
    segs = result.get("segments", 1)
    stats = [
        stat("Degrees of freedom", f"{result.get('dof', '–')}",
              f"Ritz order {design.get('order')}, {segs} segment{'s' if segs != 1 else ''}",
              "design-dof"),
        stat("Solve time", f"{fmt(t.get('total'), 3)} s",
              ("from cache · " if from_cache else "") + ", ".join(parts), "design-time"),
    ]
    if w is not None:
        stats.append(stat("Weight (half wing)", f"{fmt(w, 5)} lb", "skins, spars, ribs, core",
                           "design-weight-total"))
    w_skins = (result.get("weight") or {}).get("skins")
    if w_skins:
        stats.append(stat("Skin weight", f"{fmt(w_skins, 5)} lb", "upper and lower skins",
                           "design-weight-skins"))
    if freqs:
        stats.append(stat("First mode", f"{fmt(freqs[0], 5)} Hz", labels[0] if labels else "",
                           "design-f1"))
    return stats


def lift_caption(result: dict) -> list:
    """The caption under the lift figure: CL, alpha rigid vs elastic, tip deflection and
    twist, iterations, the engine's warning as a badge."""
    s = lift.lift_summary(result)
    if s is None:
        return [html.Span("No flight analysis: tick “Aeroelastic” under Flight condition.",
                          className="hint")]
    conv = "converged" if s["converged"] else "not converged"
    items = [
        stat("CL (elastic)", fmt(s["CL"]), f"rigid {fmt(s['CL_rigid'])}", "design-lift-cl"),
        stat("α rigid → elastic", f"{fmt(s['alpha_rigid'], 3)}° → {fmt(s['alpha_elastic'], 3)}°",
              "angle of attack", "design-lift-alpha"),
        stat("Tip deflection", f"{fmt(s['tip_deflection'])} in", "mean of tip LE and TE",
              "design-lift-tipw"),
        stat("Tip twist", f"{fmt(s['tip_twist_deg'], 3)}°", "nose up positive", "design-lift-twist"),
        stat("Iterations", f"{s['iterations'] if s['iterations'] is not None else '–'}", conv,
              "design-lift-iterations"),
    ]
    # a warning the caution box at the top already lists is not repeated here
    listed = [str(w) for w in result.get("warnings") or []]
    badges = [html.Div(className="warning-badge", role="status", children=[
        html.Span("⚠ warning", className="badge-label"), html.Span(w)])
        for w in s["warnings"] if not any(str(w) in line for line in listed)]
    if not s["converged"]:
        badges.append(html.Div(className="warning-badge", children=[
            html.Span("⚠ warning", className="badge-label"),
            html.Span("the aeroelastic loop did not converge")]))
    return [html.Div(className="summary lift-summary", children=items),
            *divergence_line(result),
            *([html.Div(id="design-lift-warning", children=badges)] if badges else [])]


def divergence_text(result: dict) -> str | None:
    """"Divergence: q_D = … psi (… × flight q), V_D = … ft/s" of the aeroelastic result's
    divergence block (the engine's numbers); a line saying there is none when the engine
    found no divergence root; None without an aeroelastic result."""
    ae = result.get("aeroelastic")
    if not ae:
        return None
    div = ae.get("divergence") or {}
    if div.get("q_psi") is None:
        return "Divergence: no static divergence root found at this Mach number"
    eas = div.get("eas_ft_s")
    return (f"Divergence: q_D = {fmt(div['q_psi'])} psi ({fmt(div.get('ratio'))} × flight q), "
            f"V_D = {fmt(div.get('speed_ft_s'))} ft/s"
            + (f" ({fmt(eas)} ft/s EAS)" if eas is not None else ""))


def divergence_line(result: dict) -> list:
    text = divergence_text(result)
    return [html.P(text, id="design-divergence", className="hint divergence-line")] if text else []


def flutter_caption(result: dict) -> list:
    """The caption under the flutter figures: the flutter speed (ft/s true airspeed and kt
    EAS, q in psi), frequency (Hz, k), the unstable branch, the divergence speed (ft/s) or
    the engine's divergence note, the engine's note in words and the sweep; a hint when
    flutter is off."""
    s = flutter.flutter_summary(result)
    if s is None:
        return [html.Span("No flutter analysis: tick “Flutter” under Flutter sweep.", className="hint")]
    if s["speed_ft_s"] is None:
        speed = [stat("Flutter speed", "none in the sweep", "no branch crosses g = 0", "design-flutter-speed")]
    else:
        speed = [stat("Flutter speed", f"{fmt(s['speed_ft_s'])} ft/s",
                      f"true airspeed; {fmt(s['eas_kt'])} kt EAS, q = {fmt(s['q_psi'])} psi",
                      "design-flutter-speed"),
                 stat("Flutter frequency", f"{fmt(s['frequency_hz'])} Hz", f"k = {fmt(s['k'], 3)}",
                      "design-flutter-frequency"),
                 stat("Unstable branch", s["branch"] or "–", "the mode it starts from",
                      "design-flutter-branch")]
    if s["divergence_speed_ft_s"] is not None:
        div = stat("Divergence speed", f"{fmt(s['divergence_speed_ft_s'])} ft/s",
                   f"{fmt(s['divergence_eas_kt'])} kt EAS", "design-flutter-divergence")
    else:
        div = stat("Divergence speed", "none in the sweep", "see below", "design-flutter-divergence")
    sweep = (f"Sweep: M {fmt(s['mach'], 3)}, ρ = {fmt(s['density_slug_ft3'])} slug/ft³, V = {fmt(s['v_min'])} to "
             f"{fmt(s['v_max'])} ft/s ({s['n_points']} points), {s['n_modes']} modes, g_s = "
             f"{fmt(s['structural_damping'], 3)}, {s['boxes']} doublet-lattice boxes; flutter analysis "
             f"{fmt(s['time_s'], 2)} s.")
    out = [html.Div(className="summary lift-summary flutter-summary", children=[*speed, div]),
           html.P(sentence(f"Flutter: {s['note']}"), id="design-flutter-note", className="hint flutter-note")]
    if s["divergence_note"]:
        out.append(html.P(sentence(f"Divergence: {s['divergence_note']}"), className="hint divergence-line"))
    return out + [html.P(sweep, className="hint")]


def warnings_box(result: dict) -> html.Div | None:
    """Every line of the engine's ``warnings`` (results outside the linear range,
    divergence, the lattice's range) in a caution box; None when there are none."""
    lines = [str(w) for w in result.get("warnings") or [] if w]
    if not lines:
        return None
    n = len(lines)
    return html.Div(id="design-warnings", className="warning-badge warning-box", role="status", children=[
        html.Span("⚠ caution", className="badge-label"),
        html.Div([html.Strong(f"{n} engine warning{'s' if n != 1 else ''}: check "
                              f"{'these results' if n != 1 else 'this result'}"),
                  html.Ul([html.Li(w) for w in lines])])])


def margin_case_options(result: dict) -> list[dict]:
    """{name, label} of each margin case (the label carries its lowest margin and what it is:
    strain or buckling, and which skin)."""
    out = []
    for c in ((result.get("margins") or {}).get("cases")) or []:
        label = c.get("name", "case")
        g = c.get("governing")
        if g is None:
            ms = [(c.get(k) or {}).get("min_margin") for k in ("strain", "buckling")]
            ms = [float(m) for m in ms if m is not None]
            if ms:
                label += f" (min {min(ms):+.2f})"
        else:
            label += f" (min {float(g['margin']):+.2f}, {g['kind']}, {g['surface']} skin)"
        out.append({"name": c.get("name", "case"), "label": label})
    return out


def governing_text(g: dict) -> str:
    """One line naming the lowest margin of the design and where it is."""
    where = (f"layer {g['layer']}" if g["kind"] == "strain"
             else f"panel ({g['panel'][0]}, {g['panel'][1]})")
    return (f"{float(g['margin']):+.3f} — {g['kind']} of the {g['surface']} skin, {where}, at "
            f"x = {float(g['x_in']):.1f} in, y = {float(g['y_in']):.1f} in, under “{g['case']}”")


def governing_box(result: dict) -> list:
    """The governing-margin summary above the margin views (``design-governing-body``): the
    lowest margin over every load case, skin, layer, strain and buckling, and where it is;
    failing (below zero) in red.  [] without margins (the page then hides the summary and its
    "Show it" button)."""
    g = (result.get("margins") or {}).get("governing")
    if not g:
        return []
    fails = float(g["margin"]) < 0
    return [html.Strong("Governing margin: "),
            html.Span(governing_text(g), id="design-governing-text",
                      className="margin-fail" if fails else "margin-ok"),
            html.Span(" (fails)" if fails else " (holds)", className="margin-fail" if fails else "hint")]


def sentence(message: str) -> str:
    message = str(message).strip()
    return message if message.endswith((".", "!", "?")) else message + "."


def error_box(title: str, message: str) -> list:
    return [html.Strong(title), html.Span(sentence(message)),
            html.Span(" The figures show the last valid design.", className="alert-note")]
