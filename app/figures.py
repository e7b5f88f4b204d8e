"""Pure figure builders for the app (no callbacks, no physics).

Every figure carries its units: axis titles in inches, colour bar titles with the
field's unit, and hover labels ``x = … in, y = … in, w = … <unit>``.

The engine returns fields on a grid mapped from the panel's natural coordinates
(``grid["x"]``, ``grid["y"]``: ny × nx arrays of physical coordinates).  A contour
trace needs a Cartesian grid, so an axis-aligned rectangular grid is drawn as it is
and any other (skewed, tapered) quadrilateral is resampled linearly onto a
Cartesian grid over its bounding box, blank outside the panel.
"""
from __future__ import annotations

import functools
import json
from typing import Sequence

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio

INK = "#1f2933"
MUTED = "#6b7785"
FONT = "Inter, Segoe UI, Helvetica Neue, Arial, sans-serif"

#: the app's plotly template: layout defaults only.  plotly.py's default template ("plotly")
#: carries about 7 kB of per-trace-type defaults in every figure, which the browser parses
#: and applies on every redraw; the figures set their own colours and styles.
TEMPLATE = go.layout.Template(layout=dict(
    colorway=pio.templates["plotly"].layout.colorway,      # plotly's own trace colours
    hovermode="closest", hoverlabel=dict(align="left"),
    xaxis=dict(automargin=True, gridcolor="#eef1f4", zerolinecolor="#d5dbe1", linecolor="#c5ccd3",
               title=dict(standoff=15)),
    yaxis=dict(automargin=True, gridcolor="#eef1f4", zerolinecolor="#d5dbe1", linecolor="#c5ccd3",
               title=dict(standoff=15)),
    coloraxis=dict(colorbar=dict(outlinewidth=0)),
))
pio.templates["steerwing"] = TEMPLATE
pio.templates.default = "steerwing"
RESAMPLE_POINTS = 81  # per direction, for non-rectangular panels

MODE_LABEL = "w / max|w|"


def _base_layout(fig: go.Figure, title: str | None) -> go.Figure:
    fig.update_layout(
        # the title sits just above the plot area, below the mode bar (top right)
        title=dict(text=title or "", x=0.0, xref="paper", xanchor="left", y=1.0, yref="paper",
                   yanchor="bottom", pad=dict(b=10), font=dict(size=14, color=INK)),
        font=dict(family=FONT, size=12, color=INK),
        margin=dict(l=60, r=20, t=66 if title else 28, b=50),
        paper_bgcolor="white",
        plot_bgcolor="white",
        showlegend=False,
        hoverlabel=dict(font=dict(family=FONT)),
    )
    return fig


def empty_figure(message: str = "No result yet") -> go.Figure:
    """A blank figure with a centred message (placeholder for a missing result)."""
    fig = go.Figure()
    fig.update_xaxes(visible=False)
    fig.update_yaxes(visible=False)
    fig.add_annotation(text=message, showarrow=False, x=0.5, y=0.5, xref="paper",
                       yref="paper", font=dict(size=13, color=MUTED))
    return _base_layout(fig, None)


@functools.lru_cache(maxsize=32)
def _empty_json(message: str) -> str:
    return empty_figure(message).to_json()


def empty_figure_dict(message: str = "No result yet") -> dict:
    """:func:`empty_figure` as the dict Dash sends (built once per message: a page with ten
    placeholders would otherwise spend 0.2 s building the same blank figure)."""
    return json.loads(_empty_json(message))


def panel_outline(corners: Sequence[Sequence[float]]) -> go.Scatter:
    """The closed outline of a quadrilateral panel, with its corners numbered."""
    pts = np.asarray(corners, dtype=float)
    closed = np.vstack([pts, pts[:1]])
    return go.Scatter(
        x=closed[:, 0], y=closed[:, 1], mode="lines+markers+text",
        line=dict(color=INK, width=2), marker=dict(size=5, color=INK),
        text=[str(i + 1) for i in range(len(pts))] + [""], textposition="top left",
        textfont=dict(size=10, color=MUTED), hoverinfo="skip", name="panel outline",
        cliponaxis=False,
    )


def _axis_aligned(x: np.ndarray, y: np.ndarray):
    """1-D axes if (x, y) is a Cartesian tensor grid, else None."""
    tol = 1e-9 * max(1.0, float(np.ptp(x)), float(np.ptp(y)))
    if np.allclose(x, x[:1, :], atol=tol) and np.allclose(y, y[:, :1], atol=tol):
        return x[0, :], y[:, 0], False
    if np.allclose(x, x[:, :1], atol=tol) and np.allclose(y, y[:1, :], atol=tol):
        return x[:, 0], y[0, :], True  # transposed layout: z must be transposed too
    return None


def _resample(x: np.ndarray, y: np.ndarray, z: np.ndarray, n: int):
    """Linear interpolation of scattered (x, y, z) onto an n × n Cartesian grid."""
    from scipy.interpolate import griddata  # scipy ships with the engine

    xs = np.linspace(np.nanmin(x), np.nanmax(x), n)
    ys = np.linspace(np.nanmin(y), np.nanmax(y), n)
    gx, gy = np.meshgrid(xs, ys)
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(z)
    zi = griddata((x[ok], y[ok]), z[ok], (gx, gy), method="linear")
    return xs, ys, zi


def cartesian_field(x, y, z, n: int = RESAMPLE_POINTS):
    """``(x1d, y1d, z2d)`` of a field given on a (possibly mapped) ny × nx grid."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    if x.shape != z.shape or y.shape != z.shape or z.ndim != 2:
        raise ValueError(f"grid x {x.shape}, y {y.shape} and field {z.shape} must be equal 2-D shapes")
    axes = _axis_aligned(x, y)
    if axes is not None:
        xs, ys, transposed = axes
        return xs, ys, (z.T if transposed else z)
    return _resample(x, y, z, n)


def field_contour(
    x, y, z, *,
    corners: Sequence[Sequence[float]] | None = None,
    title: str | None = None,
    name: str = "w",
    unit: str = "in",
    symmetric: bool = True,
    colorscale: str = "RdBu_r",
    zrange: tuple[float, float] | None = None,
    ncontours: int = 21,
    hover_format: str = ".4g",
) -> go.Figure:
    """Filled contour of a field on the panel, equal aspect, units everywhere.

    ``x``, ``y``, ``z`` are ny × nx arrays (inches, inches, ``unit``).  ``symmetric``
    centres the colour scale on zero (mode shapes, deflections of either sign);
    ``zrange`` fixes it (e.g. (-1, 1) for normalised mode shapes).
    """
    xs, ys, zz = cartesian_field(x, y, z)
    unit_txt = f" ({unit})" if unit else ""
    label = f"{name}{unit_txt}"
    contour = dict(
        x=xs, y=ys, z=zz, colorscale=colorscale, ncontours=ncontours,
        contours=dict(coloring="heatmap", showlines=True),
        line=dict(width=0.5, color="rgba(31,41,51,0.35)"),
        colorbar=dict(title=dict(text=label, side="right"), thickness=14, outlinewidth=0),
        hoverongaps=False, connectgaps=False, name=name,
        hovertemplate=(
            "x = %{x:.3f} in<br>y = %{y:.3f} in<br>"
            f"{name} = %{{z:{hover_format}}}{(' ' + unit) if unit else ''}<extra></extra>"
        ),
    )
    if zrange is not None:
        contour.update(zmin=zrange[0], zmax=zrange[1], autocontour=True)
    elif symmetric:
        finite = np.abs(zz[np.isfinite(zz)])
        zmax = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
        contour.update(zmin=-zmax, zmax=zmax, zmid=0.0)
    fig = go.Figure(go.Contour(**contour))
    if corners is not None:
        fig.add_trace(panel_outline(corners))
    fig.update_xaxes(title_text="x (in)", showgrid=False, zeroline=False, ticks="outside",
                     showline=True, linecolor="#c5ccd3", constrain="domain")
    fig.update_yaxes(title_text="y (in)", showgrid=False, zeroline=False, ticks="outside",
                     showline=True, linecolor="#c5ccd3", scaleanchor="x", scaleratio=1,
                     constrain="domain")
    return _base_layout(fig, title)


def _grid(result: dict):
    grid = result.get("grid") or {}
    return grid.get("x"), grid.get("y")


def buckling_mode_figure(result: dict, corners, index: int = 0) -> go.Figure:
    """Buckling mode ``index`` (0-based) of a plate result, or a placeholder."""
    buckling = result.get("buckling")
    if not buckling:
        return empty_figure("Buckling not requested")
    shapes, factors = buckling.get("shapes") or [], buckling.get("factors") or []
    if not shapes or not factors:
        return empty_figure("No positive buckling factor for this load")
    index = min(max(int(index), 0), len(shapes) - 1)
    x, y = _grid(result)
    lam = factors[index] if index < len(factors) else float("nan")
    return field_contour(
        x, y, shapes[index], corners=corners, name=MODE_LABEL, unit="",
        zrange=(-1.0, 1.0),
        title=f"Buckling mode {index + 1}: λ = {lam:.4g}",
    )


def vibration_mode_figure(result: dict, corners, index: int = 0) -> go.Figure:
    """Vibration mode ``index`` (0-based) of a plate result, or a placeholder."""
    modes = result.get("modes")
    if not modes:
        return empty_figure("Vibration modes not requested")
    shapes, freqs = modes.get("shapes") or [], modes.get("frequencies_hz") or []
    if not shapes:
        return empty_figure("No vibration modes")
    index = min(max(int(index), 0), len(shapes) - 1)
    x, y = _grid(result)
    f = freqs[index] if index < len(freqs) else float("nan")
    return field_contour(
        x, y, shapes[index], corners=corners, name=MODE_LABEL, unit="",
        zrange=(-1.0, 1.0),
        title=f"Vibration mode {index + 1}: f = {f:.4g} Hz",
    )


def static_deflection_figure(result: dict, corners) -> go.Figure:
    """Static transverse deflection w (in) of a plate result, or a placeholder."""
    static = result.get("static")
    if not static or static.get("w_grid") is None:
        return empty_figure("Static analysis not requested")
    x, y = _grid(result)
    peak = static.get("max_deflection") or {}
    title = "Static deflection"
    if "value" in peak:
        title += f": max |w| = {peak['value']:.4g} in"
    return field_contour(x, y, static["w_grid"], corners=corners, name="w", unit="in",
                         title=title)
