"""The static deflection w (in) of a load case on the planform (a plan-view heatmap,
x and y in in), with the tip's deflection at the LE and TE (in) and twist (deg)."""
from __future__ import annotations

from typing import Mapping

import numpy as np
import plotly.graph_objects as go

from app.figures import INK, MUTED, empty_figure
from app.wing_figures.result_grid import outline_from_grid, resample_segments, segment_arrays
from app.wing_figures.style import layout, plan_axes

__all__ = ["static_figure"]


def static_figure(result: Mapping, case_index: int = 0) -> go.Figure:
    """Static deflection w (in) of load case ``case_index`` on the planform."""
    static = result.get("static") or {}
    cases = static.get("cases") or []
    if not cases:
        return empty_figure("Static analysis not requested (no load cases)")
    case_index = min(max(int(case_index or 0), 0), len(cases) - 1)
    case = cases[case_index]
    segs = segment_arrays(result.get("grid") or {}, case.get("w_grid"))
    if not segs:
        return empty_figure("No deflection on the result grid")
    ys, xs, Z = resample_segments(segs)
    finite = np.abs(Z[np.isfinite(Z)])
    zmax = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
    # a heatmap (not go.Contour): the same picture at a fraction of the browser's time
    fig = go.Figure(go.Heatmap(
        # z in float32: half the bytes, 7 significant digits
        x=ys, y=xs, z=Z.T.astype(np.float32),
        colorscale="RdBu_r", zmin=-zmax, zmax=zmax, zmid=0.0,
        zsmooth=False,
        colorbar=dict(title=dict(text="w (in)", side="top"), thickness=14, outlinewidth=0),
        hoverongaps=False, name="w",
        hovertemplate="y = %{x:.1f} in<br>x = %{y:.1f} in<br>w = %{z:.4g} in<extra></extra>"))
    ol = outline_from_grid(segs)
    fig.add_trace(go.Scatter(x=ol[:, 1], y=ol[:, 0], mode="lines", line=dict(color=INK, width=2),
                             hoverinfo="skip", name="outline"))
    tip = case.get("tip") or {}
    sub = ""
    if tip:
        nan = float("nan")
        sub = (f"<br><span style='font-size:12px;color:{MUTED}'>tip: w at the LE "
               f"{tip.get('w_le', nan):.4g} in, at the TE {tip.get('w_te', nan):.4g} in, "
               f"twist {tip.get('twist_deg', nan):.3g}°"
               "</span>")
    layout(fig, f"Static deflection: {case.get('name', f'case {case_index + 1}')}{sub}",
            margin=dict(l=64, r=24, t=84, b=56))
    plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig
