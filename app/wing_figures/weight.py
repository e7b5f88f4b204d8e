"""The weight breakdown of the half wing (lb): each skin layer, spars, ribs, core,
solid plate."""
from __future__ import annotations

from typing import Mapping

import plotly.graph_objects as go

from app.figures import MUTED, empty_figure
from app.wing_figures.style import ACCENT, RIB, SPAR, layout

__all__ = ["weight_figure"]


def _layer_label(item: Mapping) -> str:
    name = str(item.get("name", ""))
    surface = item.get("surface") or name.split(" ")[0]
    if "(" in name and name.endswith(")"):
        phi = name[name.rindex("(") + 1:-1]
        try:
            v = float(phi)
            phi = "0" if v == 0 else f"{v:+g}"
        except ValueError:
            pass
        return f"{surface} {phi}°"
    return name


def weight_figure(result: Mapping) -> go.Figure:
    """Weight breakdown (lb): each skin layer, spars, ribs, core, solid plate."""
    w = result.get("weight") or {}
    if not w:
        return empty_figure("No weight in the result")
    cats, vals, colours = [], [], []
    for item in w.get("skin_layers") or []:
        cats.append(_layer_label(item))
        vals.append(float(item.get("weight", 0.0)))
        colours.append(ACCENT if item.get("surface") == "upper" else "#6aa6cf")
    for key, label, colour in (("spars", "spars", SPAR), ("ribs", "ribs", RIB),
                               ("core", "core", "#d4a017"), ("solid", "solid plate", "#8892a0")):
        v = float(w.get(key) or 0.0)
        if v > 0:
            cats.append(label)
            vals.append(v)
            colours.append(colour)
    total = float(w.get("total", sum(vals)))
    fig = go.Figure(go.Bar(
        x=cats, y=vals, marker=dict(color=colours), text=[f"{v:.1f}" for v in vals],
        textposition="outside", cliponaxis=False, textfont=dict(size=11),
        hovertemplate="%{x}: %{y:.2f} lb<extra></extra>"))
    parts = [f"{k} {float(w[k]):.1f}" for k in ("skins", "spars", "ribs", "core", "solid")
             if float(w.get(k) or 0) > 0]
    title = (f"Weight: {total:.1f} lb (half wing)<br><span style='font-size:12px;color:{MUTED}'>"
             f"{' · '.join(parts)} lb</span>")
    layout(fig, title, margin=dict(l=64, r=24, t=84, b=80))
    fig.update_yaxes(title_text="weight (lb)", gridcolor="#eef1f4", zeroline=True,
                     zerolinecolor="#c5ccd3", rangemode="tozero",
                     range=[0, 1.15 * max(vals)] if vals else None)
    fig.update_xaxes(tickangle=-35, showline=True, linecolor="#c5ccd3")
    fig.update_layout(bargap=0.25)
    return fig
