"""Maps of a design's skins (the engine's ``skins`` block): per skin the total thickness (in)
as a plan-view heatmap with the fibre path of one layer drawn over it as short strokes, or
one layer's share of the laminate (%) -- what a sized design's Legendre thickness laws and
steered paths look like (the Optimise page showed numbers only, the Design page locked
controls)."""
from __future__ import annotations

from typing import Mapping

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from app.figures import MUTED, empty_figure
from app.wing_figures.result_grid import outline_from_grid, resample_segments, segment_arrays
from app.wing_figures.style import layout, plan_axes

__all__ = ["skin_map_figure", "SKIN_VIEWS"]

#: what the map shows: the total thickness, or the share of the layer picked
SKIN_VIEWS = ("thickness", "share")
INK = "#22303c"


def _strokes(segs_ang, segs_any, every: int = 3):
    """Short strokes along the fibre direction at every `every`-th grid point (x, y lists)."""
    xs, ys = [], []
    for (X, Y, A), _ in zip(segs_ang, segs_any):
        size = 0.6 * min(np.ptp(X) / max(X.shape[1] - 1, 1) * every, np.ptp(Y) / max(X.shape[0] - 1, 1) * every)
        for i in range(0, X.shape[0], every):
            for j in range(0, X.shape[1], every):
                a = np.radians(A[i, j])                   # from +y towards the LE (-x)
                dy, dx = np.cos(a) * size / 2, -np.sin(a) * size / 2
                xs += [X[i, j] - dx, X[i, j] + dx, None]
                ys += [Y[i, j] - dy, Y[i, j] + dy, None]
    return xs, ys


def skin_map_figure(result: Mapping, view: str = "thickness", layer: int = 0) -> go.Figure:
    """Upper and lower skins side by side: the total thickness (``view`` "thickness") or the
    share of layer ``layer`` (``view`` "share"), with that layer's fibre path as strokes."""
    skins = result.get("skins") or {}
    grid = result.get("grid") or {}
    surfaces = [s for s in ("upper", "lower") if s in skins]
    if not surfaces:
        return empty_figure("No skins (a solid plate)")
    fig = make_subplots(rows=1, cols=len(surfaces), horizontal_spacing=0.08,
                        subplot_titles=[f"{s} skin" for s in surfaces])
    zmax = max(float(np.nanmax(np.concatenate([np.ravel(a) for a in skins[s]["total"]]))) for s in surfaces)
    name = ""
    for c, surf in enumerate(surfaces, start=1):
        sk = skins[surf]
        ly = sk["layers"][min(max(int(layer or 0), 0), len(sk["layers"]) - 1)]
        name = (ly["name"].rsplit("(", 1)[-1].rstrip(")") + "° layer") if "(" in ly.get("name", "") \
            else f"layer {int(layer or 0) + 1}"
        field = sk["total"] if view == "thickness" else ly["share"]
        segs = segment_arrays(grid, field)
        if not segs:
            return empty_figure("No skin maps on the result grid")
        ys, xs, Z = resample_segments(segs)
        unit, label = ("in", "thickness") if view == "thickness" else ("%", f"{name} share")
        fig.add_trace(go.Heatmap(
            x=ys, y=xs, z=Z.T.astype(np.float32), zmin=0, zmax=zmax if view == "thickness" else 100, colorscale="Blues",
            showscale=c == 1, hoverongaps=False, name=surf,
            colorbar=dict(title=dict(text=f"{label} ({unit})", side="right"), thickness=14, outlinewidth=0),
            hovertemplate=f"y = %{{x:.1f}} in<br>x = %{{y:.1f}} in<br>{label} = %{{z:.4g}} {unit}<extra>{surf}</extra>"),
            row=1, col=c)
        sx, sy = _strokes(segment_arrays(grid, ly["angle"]), segs)
        fig.add_trace(go.Scatter(x=sy, y=sx, mode="lines", line=dict(color=INK, width=1.2), hoverinfo="skip",
                                 name=f"fibre path, {name}", showlegend=c == 1), row=1, col=c)
        ol = outline_from_grid(segs)
        fig.add_trace(go.Scatter(x=ol[:, 1], y=ol[:, 0], mode="lines", line=dict(color=INK, width=2),
                                 hoverinfo="skip", showlegend=False), row=1, col=c)
    what = "total thickness" if view == "thickness" else f"share of {name}"
    layout(fig, f"Skins: {what}, fibre path of {name}", margin=dict(l=60, r=20, t=70, b=50))
    plan_axes(fig, row=1, col=1)
    if len(surfaces) > 1:
        plan_axes(fig, row=1, col=2)
    fig.update_layout(annotations=list(fig.layout.annotations) + [dict(
        text="strokes: the layer's fibre direction", x=1, y=-0.12, xref="paper", yref="paper",
        xanchor="right", showarrow=False, font=dict(size=11, color=MUTED))])
    return fig
