"""Margins on the planform (margin = allowable / actual − 1, dimensionless; below 0
fails): the strain margin of one skin layer (a plan-view heatmap, x and y in in) and the
panel buckling margins of one skin (each panel coloured by its margin, running loads N
in lbf/in in the hover), and the critical margin case and layer.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import plotly.graph_objects as go

from app.figures import INK, MUTED, empty_figure
from app.wing_figures.result_grid import outline_from_grid, resample_segments, segment_arrays, zero_contour
from app.wing_figures.style import layout, plan_axes

__all__ = [
    "MARGIN_RANGE", "NO_BUCKLING", "MARGIN_SCALE", "margin_colour", "BUCKLING_BANDS", "buckling_band",
    "band_colour", "critical_case",
    "critical_layer", "strain_margin_figure", "buckling_figure",
]

#: margin colour range (clamped) and the diverging scale: red below 0 (a sharp step at
#: 0 so negative margins stand out), pale to deep blue-green above
MARGIN_RANGE = (-1.0, 2.0)
NO_BUCKLING = "#d5dae0"
_M0 = (0.0 - MARGIN_RANGE[0]) / (MARGIN_RANGE[1] - MARGIN_RANGE[0])
MARGIN_SCALE = [
    [0.0, "#7f0000"], [_M0 * 0.5, "#c62828"], [_M0 - 1e-6, "#f4a3a3"],
    [_M0, "#eef6ee"], [_M0 + (1 - _M0) * 0.35, "#8cc9a8"], [1.0, "#1d5f8a"],
]


def _hex_rgb(h: str) -> tuple[int, int, int]:
    h = h.lstrip("#")
    return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)


def margin_colour(margin) -> str:
    """The fill colour of a margin on :data:`MARGIN_SCALE` (clamped to
    :data:`MARGIN_RANGE`); ``None`` (no compression: no buckling) is grey."""
    if margin is None or not math.isfinite(float(margin)):
        return NO_BUCKLING
    lo, hi = MARGIN_RANGE
    t = (min(max(float(margin), lo), hi) - lo) / (hi - lo)
    for (t0, c0), (t1, c1) in zip(MARGIN_SCALE, MARGIN_SCALE[1:]):
        if t <= t1:
            u = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
            a, b = _hex_rgb(c0), _hex_rgb(c1)
            return "#%02x%02x%02x" % tuple(round(x + u * (y - x)) for x, y in zip(a, b))
    return MARGIN_SCALE[-1][1]


#: the bands of the panel-buckling map: finer near zero, where a panel passes or fails
BUCKLING_BANDS = (-1.0, -0.5, -0.25, -0.1, 0.0, 0.1, 0.25, 0.5, 1.0, 1.5, 2.0)


def buckling_band(margin) -> int | None:
    """The band of :data:`BUCKLING_BANDS` holding ``margin`` (clamped to
    :data:`MARGIN_RANGE`; a band holds its lower edge, so zero is never in a failing band);
    ``None`` for no margin (not in compression)."""
    if margin is None or not math.isfinite(float(margin)):
        return None
    m = float(margin)
    return sum(m >= e for e in BUCKLING_BANDS[1:-1])


def band_colour(band: int | None) -> str:
    """The fill of a band: :func:`margin_colour` of its middle (grey for ``None``)."""
    if band is None:
        return NO_BUCKLING
    return margin_colour(0.5 * (BUCKLING_BANDS[band] + BUCKLING_BANDS[band + 1]))


def _band_scale() -> list:
    """A stepped colour scale on :data:`MARGIN_RANGE` that shows the bands' fills."""
    lo, hi = MARGIN_RANGE
    scale = []
    for k in range(len(BUCKLING_BANDS) - 1):
        c = band_colour(k)
        scale += [[(BUCKLING_BANDS[k] - lo) / (hi - lo), c], [(BUCKLING_BANDS[k + 1] - lo) / (hi - lo), c]]
    return scale


def _margin_colorbar(title: str = "margin") -> dict:
    return dict(title=dict(text=title, side="top"), thickness=14, outlinewidth=0,
                tickvals=[-1, -0.5, 0, 0.5, 1, 1.5, 2],
                ticktext=["≤ −1", "−0.5", "0", "0.5", "1", "1.5", "≥ 2"])


def _margin_cases(result: Mapping) -> list:
    return ((result.get("margins") or {}).get("cases")) or []


def critical_case(result: Mapping) -> int:
    """Index of the margin case with the lowest strain or buckling margin (0 if none)."""
    best, index = math.inf, 0
    for i, c in enumerate(_margin_cases(result)):
        ms = [(c.get(k) or {}).get("min_margin") for k in ("strain", "buckling")]
        ms = [float(m) for m in ms if m is not None]
        if ms and min(ms) < best:
            best, index = min(ms), i
    return index


def critical_layer(case: Mapping) -> int:
    layers = (case.get("strain") or {}).get("layers") or []
    ms = [float(layer.get("min_margin")) if layer.get("min_margin") is not None else math.inf for layer in layers]
    return int(np.argmin(ms)) if ms else 0


def _signed(v) -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return "–"
    return f"{v:+.3f}" if math.isfinite(v) else "–"


def no_margins_text(result: Mapping) -> str:
    """Why a result has no margins: a solid plate (no skin layers or panels), or no load."""
    if result.get("structure", {}).get("kind") == "solid":
        return "No margins: a solid plate has no skin layers or panels (margins are for skinned wings)"
    return "No margins (no load cases and no aero loads)"


def strain_margin_figure(result: Mapping, case_index: int = 0, layer_index: int = 0) -> go.Figure:
    """The strain margin (allowable / strain − 1) of one skin layer on the planform."""
    cases = _margin_cases(result)
    if not cases:
        return empty_figure(no_margins_text(result))
    case = cases[min(max(int(case_index or 0), 0), len(cases) - 1)]
    layers = (case.get("strain") or {}).get("layers") or []
    if not layers:
        return empty_figure("No strain margins for this case")
    layer = layers[min(max(int(layer_index or 0), 0), len(layers) - 1)]
    segs = segment_arrays(result.get("grid") or {}, layer.get("grid"))
    if not segs:
        return empty_figure("No strain margins on the result grid")
    ys, xs, Z = resample_segments(segs)
    lo, hi = MARGIN_RANGE
    zt = Z.T.astype(np.float32)
    fig = go.Figure(go.Heatmap(
        x=ys, y=xs, z=zt, colorscale=MARGIN_SCALE, zmin=lo, zmax=hi, zsmooth=False,
        colorbar=_margin_colorbar("strain margin"), hoverongaps=False, name="margin",
        hovertemplate="y = %{x:.1f} in<br>x = %{y:.1f} in<br>margin = %{z:+.3f}<extra></extra>"))
    if np.nanmin(Z) < 0 < np.nanmax(Z):  # the zero-margin line, traced on the engine's grid
        zx, zy = zero_contour(segs)
        fig.add_trace(go.Scatter(x=zy, y=zx, mode="lines", line=dict(color="#7f0000", width=2),
                                 hoverinfo="skip", name="margin = 0"))
    # the minimum on the engine's own grid points
    best = None
    for X, Y, W in segs:
        k = np.nanargmin(W)
        if best is None or W.flat[k] < best[0]:
            best = (float(W.flat[k]), float(X.flat[k]), float(Y.flat[k]))
    if best:
        fig.add_trace(go.Scatter(
            x=[best[2]], y=[best[1]], mode="markers", name="minimum",
            marker=dict(symbol="x-thin", size=14, line=dict(width=3, color=INK)),
            hovertemplate=f"minimum margin {best[0]:+.3f}<br>y = %{{x:.1f}} in, x = %{{y:.1f}} in"
                          "<extra></extra>"))
    ol = outline_from_grid(segs)
    fig.add_trace(go.Scatter(x=ol[:, 1], y=ol[:, 0], mode="lines", line=dict(color=INK, width=2),
                             hoverinfo="skip", name="outline"))
    m = layer.get("min_margin")
    neg = m is not None and float(m) < 0
    sub = (f"<br><span style='font-size:12px;color:{'#b00020' if neg else MUTED}'>"
           f"{case.get('name', '')} · colours clamped to {lo:g} … {hi:g}"
           f"{' · negative margin: fails' if neg else ''}</span>")
    layout(fig, f"Strain margin, {layer.get('name', 'layer')}: min {_signed(m)}{sub}",
            margin=dict(l=64, r=24, t=84, b=56))
    plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig


def buckling_figure(result: Mapping, case_index: int = 0, surface: str = "upper") -> go.Figure:
    """Panel buckling margins of one skin: each panel a polygon coloured by the band of
    :data:`BUCKLING_BANDS` its margin falls in (grey: not in compression, no buckling); the
    colour bar is stepped to the same bands, the hover gives each panel's exact margin."""
    cases = _margin_cases(result)
    if not cases:
        return empty_figure(no_margins_text(result))
    case = cases[min(max(int(case_index or 0), 0), len(cases) - 1)]
    panels = [p for p in ((case.get("buckling") or {}).get("panels") or [])
              if p.get("surface", "upper") == surface]
    if not panels:
        return empty_figure(f"No buckling panels on the {surface} skin")
    fig = go.Figure()
    # one filled trace per band of BUCKLING_BANDS: about ten traces, not one per panel
    # (plotly's time grows with the traces: 36 panels drew in 85 ms, banded in about 40)
    by_band: dict[int | None, list] = {}
    for p in panels:
        by_band.setdefault(buckling_band(p.get("margin")), []).append(p)
    for band, group in sorted(by_band.items(), key=lambda kv: -1 if kv[0] is None else kv[0]):
        h, v = [], []
        for p in group:
            c = np.asarray(p["corners"], float)
            h += c[:, 1].tolist() + [c[0, 1], None]
            v += c[:, 0].tolist() + [c[0, 0], None]
        fig.add_trace(go.Scatter(x=h, y=v, mode="lines", fill="toself", fillcolor=band_colour(band),
                                 line=dict(color="white", width=1), hoverinfo="skip",
                                 showlegend=False))
    cx, cy, info = [], [], []
    for p in panels:
        c = np.asarray(p["corners"], float)
        cx.append(float(c[:, 0].mean()))
        cy.append(float(c[:, 1].mean()))
        N = list(p.get("N") or [math.nan] * 3) + [math.nan] * 3
        m, f = p.get("margin"), p.get("factor")
        info.append([p.get("i", 0), p.get("j", 0),
                     "no buckling (tension)" if f is None else f"{float(f):.3f}",
                     "–" if m is None else f"{float(m):+.3f}",
                     f"{float(N[0]):.0f}", f"{float(N[1]):.0f}", f"{float(N[2]):.0f}"])
    fig.add_trace(go.Scatter(
        x=cy, y=cx, mode="markers", customdata=info, name="panels", showlegend=False,
        marker=dict(size=14, opacity=0),
        hovertemplate=("panel (i %{customdata[0]}, j %{customdata[1]})<br>factor %{customdata[2]}"
                       "<br>margin %{customdata[3]}<br>N = (%{customdata[4]}, %{customdata[5]}, "
                       "%{customdata[6]}) lbf/in<extra>Nx, Ny, Nxy</extra>")))
    # the colour bar (an invisible marker carries the scale)
    lo, hi = MARGIN_RANGE
    fig.add_trace(go.Scatter(x=[cy[0]], y=[cx[0]], mode="markers", hoverinfo="skip",
                             showlegend=False, marker=dict(
                                 size=0.1, opacity=0, color=[0], cmin=lo, cmax=hi,
                                 colorscale=_band_scale(), showscale=True,
                                 colorbar=_margin_colorbar("buckling margin"))))
    ms = [float(p["margin"]) for p in panels if p.get("margin") is not None]
    n_t = sum(p.get("margin") is None for p in panels)
    neg = sum(m < 0 for m in ms)
    m = min(ms) if ms else None
    sub = (f"<br><span style='font-size:12px;color:{'#b00020' if neg else MUTED}'>"
           f"{case.get('name', '')} · {len(panels)} panels, {neg} below 0, "
           f"{n_t} in tension (grey)</span>")
    head = (f"Buckling margin, {surface} skin: min {_signed(m)}" if m is not None
            else f"Buckling margin, {surface} skin: no panel in compression")
    layout(fig, head + sub, margin=dict(l=64, r=24, t=84, b=56))
    plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig
