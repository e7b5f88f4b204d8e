"""A vibration mode of the wing: in plan view (the default) the mode shape w / max|w| as a
map over the planform (x, y in in) with its nodal lines (w = 0), or in 3D as a surface with z
exaggerated; an in-plane mode (the engine's ``modes.inplane`` shape, u and v scaled to
max |(u, v)| = 1) as its deformed planform seen from above, the undeformed outline beside it.
The frequency (Hz) and the engine's label are in the title."""
from __future__ import annotations

from typing import Mapping

import numpy as np
import plotly.graph_objects as go

from app.figures import INK, MUTED, empty_figure
from app.wing_figures.result_grid import outline_from_grid, resample_segments, segment_arrays, zero_contour
from app.wing_figures.style import MODE_SCALE, layout, plan_axes

__all__ = ["mode_figure", "inplane_mode_figure", "MODE_VIEWS"]

#: how a bending or torsion mode is drawn: a plan-view map of w / max|w| with its nodal lines
#: (the default: the browser draws it in a fraction of the 3D surface's time), or the 3D surface
MODE_VIEWS = ("plan", "3d")


def _title(modes: Mapping, index: int) -> str:
    freqs, labels = modes.get("frequencies_hz") or [], modes.get("labels") or []
    f = freqs[index] if index < len(freqs) else float("nan")
    label = labels[index] if index < len(labels) else ""
    return f"Mode {index + 1}: {f:.4g} Hz" + (f" · {label}" if label else "")


def inplane_mode_figure(result: Mapping, index: int) -> go.Figure:
    """An in-plane mode from above: the result grid's lines displaced by s (u, v), with
    s = 8 % of the planform size per unit of max |(u, v)|, over the undeformed outline."""
    modes = result.get("modes") or {}
    shape = (modes.get("inplane") or [])[index]
    grid = result.get("grid") or {}
    us = segment_arrays(grid, shape["u"])
    vs = segment_arrays(grid, shape["v"])
    if not us:
        return empty_figure("No mode shape on the result grid")
    allx = np.concatenate([X.ravel() for X, _, _ in us])
    ally = np.concatenate([Y.ravel() for _, Y, _ in us])
    scale = 0.08 * max(float(np.ptp(allx)) or 1.0, float(np.ptp(ally)) or 1.0)
    fig = go.Figure()
    ol = outline_from_grid(us)
    fig.add_trace(go.Scatter(x=ol[:, 1], y=ol[:, 0], mode="lines", line=dict(color="#9aa5b1", width=2),
                             name="undeformed outline", hoverinfo="skip"))
    # every deformed grid line in one trace, lines separated by gaps (one trace draws at a
    # fraction of the cost of one trace per line)
    px, py, pm = [], [], []
    for (X, Y, U), (_, _, V) in zip(us, vs):
        Xd, Yd = X + scale * U, Y + scale * V
        mag = np.hypot(U, V)
        for lines in ((Xd, Yd, mag), (Xd.T, Yd.T, mag.T)):
            for xs, ys, ms in zip(*lines):
                px += [*ys.tolist(), None]
                py += [*xs.tolist(), None]
                pm += [*ms.tolist(), None]
    fig.add_trace(go.Scatter(
        x=px, y=py, mode="lines", line=dict(color="#1d5f8a", width=1.5), name="deformed (u, v)",
        legendgroup="deformed", customdata=pm, connectgaps=False,
        hovertemplate="y = %{x:.1f} in<br>x = %{y:.1f} in<br>|(u, v)| / max = %{customdata:.3f}"
                      "<extra></extra>"))
    layout(fig, _title(modes, index), margin=dict(l=50, r=10, t=44, b=40))
    plan_axes(fig)
    fig.update_layout(annotations=[dict(text=f"in-plane mode: u, v drawn ×{scale:.3g} in per unit of "
                                             "max |(u, v)| (w is small)", x=0, y=1.0, xref="paper", yref="paper",
                                        xanchor="left", yanchor="bottom", showarrow=False,
                                        font=dict(size=11, color=MUTED))])
    return fig


def mode_figure(result: Mapping, index: int = 0, view: str = "plan") -> go.Figure:
    """Mode ``index`` (0-based): w / max|w| over the planform in plan view with its nodal lines
    (``view`` "plan") or in 3D with z exaggerated (``view`` "3d"); an in-plane mode from
    above in either view."""
    modes = result.get("modes") or {}
    shapes = modes.get("shapes") or []
    if not shapes:
        return empty_figure("Vibration modes not requested")
    index = min(max(int(index or 0), 0), len(shapes) - 1)
    inplane = (modes.get("inplane") or [None] * len(shapes))
    if index < len(inplane) and inplane[index]:
        return inplane_mode_figure(result, index)
    segs = segment_arrays(result.get("grid") or {}, shapes[index])
    if not segs:
        return empty_figure("No mode shape on the result grid")
    if view != "3d":
        return plan_mode_figure(modes, index, segs)
    allx = np.concatenate([X.ravel() for X, _, _ in segs])
    ally = np.concatenate([Y.ravel() for _, Y, _ in segs])
    span_x, span_y = float(np.ptp(allx)) or 1.0, float(np.ptp(ally)) or 1.0
    scale = 0.18 * max(span_x, span_y)  # |w| = 1 drawn as 18 % of the planform size
    fig = go.Figure()
    for k, (X, Y, W) in enumerate(segs):
        text = np.vectorize(lambda w: f"{w:+.3f}")(W)
        fig.add_trace(go.Surface(
            x=X, y=Y, z=W * scale, surfacecolor=W, cmin=-1, cmax=1, colorscale=MODE_SCALE,
            showscale=k == 0, text=text, name=f"segment {k + 1}",
            colorbar=dict(title=dict(text="w / max|w|", side="right", font=dict(size=11)),
                          thickness=14, outlinewidth=0, len=0.75),
            contours=dict(z=dict(show=False)),
            lighting=dict(ambient=0.75, diffuse=0.6, specular=0.05),
            hovertemplate=("x = %{x:.1f} in<br>y = %{y:.1f} in<br>w / max|w| = %{text}"
                           "<extra></extra>")))
    ol = outline_from_grid(segs)
    fig.add_trace(go.Scatter3d(x=ol[:, 0], y=ol[:, 1], z=np.zeros(len(ol)), mode="lines",
                               line=dict(color="#9aa5b1", width=3), hoverinfo="skip",
                               name="undeformed outline"))
    layout(fig, _title(modes, index), margin=dict(l=0, r=0, t=44, b=0))
    zr = 1.15 * scale
    L = max(span_x, span_y)
    fig.update_layout(scene=dict(
        xaxis=dict(title="x, aft (in)", backgroundcolor="white", gridcolor="#e3e8ed", nticks=5),
        yaxis=dict(title="y, spanwise (in)", backgroundcolor="white", gridcolor="#e3e8ed", nticks=5),
        zaxis=dict(title="w (scaled)", range=[-zr, zr], showticklabels=False,
                   backgroundcolor="white", gridcolor="#e3e8ed"),
        aspectmode="manual",
        aspectratio=dict(x=span_x / L, y=span_y / L, z=0.4),
        # from behind the trailing edge, inboard of the root and above: the span runs
        # to the right as in the plan views
        camera=dict(eye=dict(x=1.3, y=-1.2, z=0.85), center=dict(x=0, y=0, z=-0.12),
                    up=dict(x=0, y=0, z=1)),
    ), annotations=[dict(text=f"w drawn ×{scale:.3g} in per unit of w / max|w|", x=0, y=0,
                         xref="paper", yref="paper", xanchor="left", yanchor="bottom",
                         showarrow=False, font=dict(size=11, color=MUTED))])
    return fig


def plan_mode_figure(modes: Mapping, index: int, segs) -> go.Figure:
    """Mode ``index`` from above: w / max|w| on the plan-view grid (-1 blue … +1 red) and its
    nodal lines (the w = 0 contour), over the planform outline."""
    ys, xs, Z = resample_segments(segs)
    fig = go.Figure(go.Heatmap(
        x=ys, y=xs, z=Z.T.astype(np.float32), colorscale=MODE_SCALE, zmin=-1.0, zmax=1.0, zmid=0.0,
        zsmooth=False, hoverongaps=False, name="w / max|w|",
        colorbar=dict(title=dict(text="w / max|w|", side="right", font=dict(size=11)), thickness=14,
                      outlinewidth=0, len=0.9),
        hovertemplate="y = %{x:.1f} in<br>x = %{y:.1f} in<br>w / max|w| = %{z:+.3f}<extra></extra>"))
    nx_, ny_ = zero_contour(segs)
    fig.add_trace(go.Scatter(x=ny_, y=nx_, mode="lines", line=dict(color=INK, width=1.5, dash="dot"),
                             hoverinfo="skip", name="nodal line (w = 0)", showlegend=False))
    ol = outline_from_grid(segs)
    fig.add_trace(go.Scatter(x=ol[:, 1], y=ol[:, 0], mode="lines", line=dict(color=INK, width=2),
                             hoverinfo="skip", name="outline", showlegend=False))
    sub = f"<br><span style='font-size:11px;color:{MUTED}'>dotted: nodal lines (w = 0)</span>"
    layout(fig, _title(modes, index) + sub, margin=dict(l=60, r=10, t=64, b=48))
    plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig
