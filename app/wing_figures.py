"""Pure figure builders of the wing design page (no callbacks, no physics).

The figures draw what the engine returned (mode shapes, static deflections, weights on
the result's ``grid``) plus geometry from ``engine.geometry`` (outline, spar and rib
lines, skin panels) and the tow paths of the skins' reference path law.

Plan views put the span across the page: the horizontal axis is the wing's y
(outboard, in), the vertical axis its x (aft, in) pointing down, so the leading edge
is at the top as in a top view of the right wing.  Equal aspect.

Tow paths (geometry of the path law, not physics): the reference path of a skin turns
as ``theta(y) = theta0 + (theta1 - theta0) y / s``, measured from +y towards the
leading edge (-x), so a path obeys ``dx/dy = -tan(theta(y))`` (DESIGN.md conventions).
Since theta depends on y only, all paths are x-translates of one curve
``x = x0 + X(y)``; they are drawn at an even spacing in x0 over the whole planform
and clipped to it.
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
import plotly.graph_objects as go

from app.figures import FONT, INK, MUTED, empty_figure

__all__ = [
    "GRAPH_CONFIG", "graph_config", "planform_figure", "tow_path_curves", "mode_figure",
    "weight_figure", "static_figure", "resample_segments", "empty_figure",
]

ACCENT = "#1d5f8a"
SPAR = "#17324a"
RIB = "#8a5a2b"
PATH_UPPER = "#1a8f5a"
PATH_LOWER = "#c2571a"
PANEL_A = "rgba(29, 95, 138, 0.10)"
PANEL_B = "rgba(29, 95, 138, 0.20)"
CORE_FILL = "rgba(212, 160, 23, 0.18)"
SOLID_FILL = "rgba(107, 119, 133, 0.18)"
MODE_SCALE = "RdBu_r"
#: plan-view resampling of fields (points along y and x)
RESAMPLE = (133, 81)


def graph_config(filename: str) -> dict:
    """Plotly config: the modebar's camera saves an SVG named ``filename``; no logo.
    (The page adds a PNG button next to each figure.)"""
    return {"displaylogo": False,
            "toImageButtonOptions": {"format": "svg", "filename": filename},
            "modeBarButtonsToRemove": ["lasso2d", "select2d"]}


GRAPH_CONFIG = graph_config("steerwing")


def _layout(fig: go.Figure, title: str | None, *, legend: bool = False,
            margin: dict | None = None) -> go.Figure:
    fig.update_layout(
        title=dict(text=title or "", x=0.0, xref="paper", xanchor="left", y=1.0, yref="paper",
                   yanchor="bottom", pad=dict(b=12), font=dict(size=14, color=INK)),
        font=dict(family=FONT, size=12, color=INK),
        margin=margin or dict(l=64, r=24, t=72 if title else 28, b=56),
        paper_bgcolor="white", plot_bgcolor="white",
        showlegend=legend,
        hoverlabel=dict(font=dict(family=FONT)),
        uirevision="design",  # keep zoom / camera across updates
    )
    return fig


def _plan_axes(fig: go.Figure, *, row=None, col=None) -> None:
    """Span across (wing y), chord down (wing x aft), equal aspect, units."""
    fig.update_xaxes(title_text="y, spanwise (in)", showgrid=True, gridcolor="#eef1f4",
                     zeroline=False, ticks="outside", showline=True, linecolor="#c5ccd3",
                     constrain="domain")
    fig.update_yaxes(title_text="x, aft (in)", showgrid=True, gridcolor="#eef1f4",
                     zeroline=False, ticks="outside", showline=True, linecolor="#c5ccd3",
                     autorange="reversed", scaleanchor="x", scaleratio=1, constrain="domain")


def _planform_objects(design: Mapping):
    """(Planform, Spars | None, Ribs | None) of a wing design (geometry only)."""
    from engine.geometry.planform import Planform
    from engine.geometry.substructure import Ribs, Spars

    pf = Planform.from_dict(dict(design["planform"]))
    st = design.get("structure") or {}
    spars = ribs = None
    if st.get("spars"):
        s = st["spars"]
        spars = Spars(int(s["count"]), s.get("positions"))
    if st.get("ribs"):
        r = st["ribs"]
        ribs = Ribs(int(r["count"]), r.get("positions"))
    return pf, spars, ribs


def _nan_join(lines: Sequence[np.ndarray]) -> tuple[list, list]:
    """Polylines [x, y] -> plotly (horizontal = wing y, vertical = wing x) with gaps."""
    h, v = [], []
    for ln in lines:
        ln = np.asarray(ln, float)
        h += ln[:, 1].tolist() + [None]
        v += ln[:, 0].tolist() + [None]
    return h, v


# ------------------------------------------------------------------ tow paths

def tow_path_curves(planform, theta0: float, theta1: float, n_paths: int = 14,
                    n_samples: int = 97) -> list[dict]:
    """Tow paths of the law theta(y) = theta0 + (theta1 - theta0) y / s (deg, from +y
    towards the LE), clipped to the planform.

    Returns a list of ``{"x", "y", "theta"}`` arrays (in, in, deg), one per visible piece
    of a path; the paths are the curves ``x = x0 + X(y)``, ``X' = -tan(theta)``, ``X(0) = 0``
    for ``n_paths`` evenly spaced offsets ``x0`` covering the planform.
    """
    s = planform.semispan
    y = np.linspace(0.0, s, n_samples)
    th = np.radians(theta0 + (theta1 - theta0) * y / s)
    slope = -np.tan(th)
    X = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * np.diff(y))])
    xle, xte = planform.x_le(y), planform.x_te(y)
    lo, hi = float(np.min(xle - X)), float(np.max(xte - X))
    spacing = float(np.mean(planform.chord(y))) / max(n_paths - 2, 1)
    if not (math.isfinite(lo) and math.isfinite(hi) and spacing > 0):
        return []
    # offsets on a grid anchored at the root LE, so paths do not jump as the planform changes
    k0, k1 = math.ceil(lo / spacing - 1e-9), math.floor(hi / spacing + 1e-9)
    theta_deg = np.degrees(th)
    out = []
    for k in range(k0, k1 + 1):
        x = k * spacing + X
        g = np.minimum(x - xle, xte - x)  # >= 0 inside the planform
        inside = g >= -1e-9
        if not inside.any():
            continue
        # runs of inside samples, extended to the interpolated edge crossings
        idx = np.flatnonzero(inside)
        breaks = np.flatnonzero(np.diff(idx) > 1)
        starts = np.concatenate([[idx[0]], idx[breaks + 1]])
        ends = np.concatenate([idx[breaks], [idx[-1]]])
        for a, b in zip(starts, ends):
            ys, xs, ts = list(y[a:b + 1]), list(x[a:b + 1]), list(theta_deg[a:b + 1])
            for i_in, i_out, front in ((a, a - 1, True), (b, b + 1, False)):
                if 0 <= i_out < len(y) and g[i_in] != g[i_out]:
                    t = g[i_in] / (g[i_in] - g[i_out])
                    yc = y[i_in] + t * (y[i_out] - y[i_in])
                    xc = x[i_in] + t * (x[i_out] - x[i_in])
                    tc = theta_deg[i_in] + t * (theta_deg[i_out] - theta_deg[i_in])
                    if front:
                        ys.insert(0, yc)
                        xs.insert(0, xc)
                        ts.insert(0, tc)
                    else:
                        ys.append(yc)
                        xs.append(xc)
                        ts.append(tc)
            if len(ys) >= 2:
                out.append({"x": np.array(xs), "y": np.array(ys), "theta": np.array(ts)})
    return out


def _skin_path(design: Mapping, which: str):
    skins = (design.get("structure") or {}).get("skins") or {}
    skin = skins.get(which)
    if which == "lower" and (skin is None or skin == "upper"):
        return None
    if not isinstance(skin, Mapping):
        return None
    return float(skin.get("theta0", 0.0)), float(skin.get("theta1", skin.get("theta0", 0.0)))


# ------------------------------------------------------------------ planform

def planform_figure(design: Mapping) -> go.Figure:
    """Plan view: outline, skin panels (light fill), spars, ribs and the skins' tow paths."""
    from engine.geometry.substructure import rib_lines, skin_panels, spar_lines

    pf, spars, ribs = _planform_objects(design)
    kind = (design.get("structure") or {}).get("kind", "builtup")
    fig = go.Figure()
    outline = pf.outline()
    closed = np.vstack([outline, outline[:1]])

    if kind == "builtup" and spars is not None and spars.count:
        from engine.geometry.substructure import Ribs

        panels = skin_panels(pf, spars, ribs if ribs is not None else Ribs(0))
        for parity, fill, label in ((0, PANEL_A, "skin panels"), (1, PANEL_B, None)):
            sel = [p for p in panels if (p.i + p.j) % 2 == parity]
            if not sel:
                continue
            h, v = _nan_join([np.vstack([p.corners, p.corners[:1]]) for p in sel])
            fig.add_trace(go.Scatter(x=h, y=v, mode="lines", fill="toself", fillcolor=fill,
                                     line=dict(width=0), hoverinfo="skip", name="skin panels",
                                     legendgroup="panels", showlegend=label is not None))
        cx = [float(p.corners[:, 0].mean()) for p in panels]
        cy = [float(p.corners[:, 1].mean()) for p in panels]
        info = [[p.i + 1, p.j + 1, p.area] for p in panels]
        fig.add_trace(go.Scatter(
            x=cy, y=cx, mode="markers", marker=dict(size=10, opacity=0), customdata=info,
            name="skin panels", legendgroup="panels", showlegend=False,
            hovertemplate=("skin panel: chordwise bay %{customdata[0]}, rib bay "
                           "%{customdata[1]}<br>area %{customdata[2]:.1f} in²<extra></extra>")))
    else:
        fill = CORE_FILL if kind == "core" else SOLID_FILL
        fig.add_trace(go.Scatter(x=closed[:, 1], y=closed[:, 0], mode="lines", fill="toself",
                                 fillcolor=fill, line=dict(width=0), hoverinfo="skip",
                                 name="full-depth core" if kind == "core" else "solid plate"))

    # tow paths of the skins' reference (0-degree layer) direction
    paths = [("upper", PATH_UPPER, "solid")]
    if _skin_path(design, "lower") is not None:
        paths.append(("lower", PATH_LOWER, "dash"))
    for which, colour, dash in paths:
        law = _skin_path(design, which)
        if law is None:
            continue
        curves = tow_path_curves(pf, *law)
        h, v, th = [], [], []
        for c in curves:  # to 0.01 in and 0.01 deg: a third of the JSON, nothing visible lost
            h += np.round(c["y"], 2).tolist() + [None]
            v += np.round(c["x"], 2).tolist() + [None]
            th += np.round(c["theta"], 2).tolist() + [None]
        if h:
            fig.add_trace(go.Scatter(
                x=h, y=v, customdata=th, mode="lines",
                line=dict(color=colour, width=1.2, dash=dash),
                name=f"{which} skin tow paths (θ {law[0]:g}° → {law[1]:g}°)",
                hovertemplate=(f"{which} skin tow path<br>y = %{{x:.1f}} in, x = %{{y:.1f}} in"
                               "<br>θ = %{customdata:.2f}°<extra></extra>")))

    if ribs is not None and ribs.count:
        lines = rib_lines(pf, ribs)
        h, v = _nan_join(lines)
        text = []
        for k, (ln, eta) in enumerate(zip(lines, ribs.fractions)):
            text += [f"rib {k + 1}: y = {ln[0, 1]:.1f} in (η = {eta:.3f})"] * len(ln) + [None]
        fig.add_trace(go.Scatter(x=h, y=v, mode="lines", text=text, name=f"ribs ({ribs.count})",
                                 line=dict(color=RIB, width=1.6),
                                 hovertemplate="%{text}<extra></extra>"))
    if spars is not None and spars.count:
        lines = spar_lines(pf, spars)
        h, v = _nan_join(lines)
        text = []
        for k, (ln, f) in enumerate(zip(lines, spars.fractions)):
            text += [f"spar {k + 1}: {f:.3f} chord"] * len(ln) + [None]
        fig.add_trace(go.Scatter(x=h, y=v, mode="lines", text=text, name=f"spars ({spars.count})",
                                 line=dict(color=SPAR, width=2.2),
                                 hovertemplate="%{text}<extra></extra>"))

    corner_text = ["root LE", "root TE"] + [""] * (len(outline) - 3) + ["tip LE"]
    fig.add_trace(go.Scatter(
        x=closed[:, 1], y=closed[:, 0], mode="lines", line=dict(color=INK, width=2.4),
        name="outline", showlegend=False, customdata=corner_text + [corner_text[0]],
        hovertemplate="%{customdata}<br>y = %{x:.1f} in, x = %{y:.1f} in<extra></extra>"))
    title = (f"Planform: semispan {pf.semispan:.4g} in, area {pf.area:,.0f} in² (half wing), "
             f"aspect ratio {pf.aspect_ratio:.2f}")
    _layout(fig, title, legend=True, margin=dict(l=64, r=24, t=64, b=96))
    fig.update_layout(legend=dict(orientation="h", x=0, xanchor="left", y=-0.16, yanchor="top",
                                  font=dict(size=11), bgcolor="rgba(255,255,255,0)"))
    _plan_axes(fig)
    return fig


# ------------------------------------------------------------------ modes (3D)

def _segment_arrays(grid: Mapping, field) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    xs, ys = grid.get("x") or [], grid.get("y") or []
    out = []
    for X, Y, W in zip(xs, ys, field or []):
        X, Y, W = (np.asarray(a, float) for a in (X, Y, W))
        if X.shape == Y.shape == W.shape and X.ndim == 2:
            out.append((X, Y, W))
    return out


def _outline_from_grid(segs) -> np.ndarray:
    """The planform outline (x, y) traced along the result grid's boundary."""
    pts_le = np.concatenate([np.column_stack([X[:, 0], Y[:, 0]]) for X, Y, _ in segs])
    pts_te = np.concatenate([np.column_stack([X[:, -1], Y[:, -1]]) for X, Y, _ in segs])
    return np.vstack([pts_le, pts_te[::-1], pts_le[:1]])


def mode_figure(result: Mapping, index: int = 0) -> go.Figure:
    """Mode ``index`` (0-based) in 3D: w / max|w| over the planform, z exaggerated."""
    modes = result.get("modes") or {}
    shapes, freqs = modes.get("shapes") or [], modes.get("frequencies_hz") or []
    labels = modes.get("labels") or []
    if not shapes:
        return empty_figure("Vibration modes not requested")
    index = min(max(int(index or 0), 0), len(shapes) - 1)
    segs = _segment_arrays(result.get("grid") or {}, shapes[index])
    if not segs:
        return empty_figure("No mode shape on the result grid")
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
    ol = _outline_from_grid(segs)
    fig.add_trace(go.Scatter3d(x=ol[:, 0], y=ol[:, 1], z=np.zeros(len(ol)), mode="lines",
                               line=dict(color="#9aa5b1", width=3), hoverinfo="skip",
                               name="undeformed outline"))
    f = freqs[index] if index < len(freqs) else float("nan")
    label = labels[index] if index < len(labels) else ""
    title = f"Mode {index + 1}: {f:.4g} Hz" + (f" · {label}" if label else "")
    _layout(fig, title, margin=dict(l=0, r=0, t=44, b=0))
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


# ------------------------------------------------------------------ weight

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
    _layout(fig, title, margin=dict(l=64, r=24, t=84, b=80))
    fig.update_yaxes(title_text="weight (lb)", gridcolor="#eef1f4", zeroline=True,
                     zerolinecolor="#c5ccd3", rangemode="tozero",
                     range=[0, 1.15 * max(vals)] if vals else None)
    fig.update_xaxes(tickangle=-35, showline=True, linecolor="#c5ccd3")
    fig.update_layout(bargap=0.25)
    return fig


# ------------------------------------------------------------------ static

def _mapped_interp(X, Y, W, gx, gy):
    """Bilinear interpolation in the grid's own (chord fraction, row) coordinates, for
    grids whose rows are stations of constant y with x increasing along them (the
    engine's wing grid); NaN outside.  None if the grid is not of that form."""
    yr = Y[:, 0]
    tol = 1e-9 * max(1.0, float(np.ptp(Y)), float(np.ptp(X)))
    if (np.ptp(Y, axis=1).max() > tol or np.any(np.diff(yr) <= 0)
            or np.any(np.diff(X, axis=1) <= 0)):
        return None
    width = X[:, -1] - X[:, 0]
    S = (X - X[:, :1]) / width[:, None]
    if np.ptp(S, axis=0).max() > 1e-9:
        return None
    s_ax = S[0]
    i = np.clip(np.searchsorted(yr, gy, side="right") - 1, 0, len(yr) - 2)
    t = (gy - yr[i]) / (yr[i + 1] - yr[i])
    xl = (1 - t) * X[i, 0] + t * X[i + 1, 0]
    xr = (1 - t) * X[i, -1] + t * X[i + 1, -1]
    s = (gx - xl) / (xr - xl)
    j = np.clip(np.searchsorted(s_ax, s, side="right") - 1, 0, len(s_ax) - 2)
    u = (s - s_ax[j]) / (s_ax[j + 1] - s_ax[j])
    w = ((1 - t) * ((1 - u) * W[i, j] + u * W[i, j + 1])
         + t * ((1 - u) * W[i + 1, j] + u * W[i + 1, j + 1]))
    eps = 1e-9
    inside = (t >= -eps) & (t <= 1 + eps) & (s >= -eps) & (s <= 1 + eps)
    return np.where(inside, w, np.nan)


def resample_segments(segs, n: tuple[int, int] = RESAMPLE):
    """A field given per segment on mapped ny × nx grids -> ``(ys, xs, Z)`` on one
    Cartesian grid over the planform's bounding box (Z[i, j] at y = ys[i], x = xs[j]),
    bilinear in each segment's grid coordinates, NaN outside the planform."""
    allx = np.concatenate([X.ravel() for X, _, _ in segs])
    ally = np.concatenate([Y.ravel() for _, Y, _ in segs])
    ys = np.linspace(ally.min(), ally.max(), n[0])
    xs = np.linspace(allx.min(), allx.max(), n[1])
    gx, gy = np.meshgrid(xs, ys)
    Z = np.full(gx.shape, np.nan)
    for X, Y, W in segs:
        zi = _mapped_interp(X, Y, W, gx, gy)
        if zi is None:  # any other grid: linear on a triangulation of its points
            from scipy.interpolate import griddata

            ok = np.isfinite(X) & np.isfinite(Y) & np.isfinite(W)
            zi = griddata((X[ok], Y[ok]), W[ok], (gx, gy), method="linear")
        Z = np.where(np.isnan(Z), zi, Z)
    return ys, xs, Z


def static_figure(result: Mapping, case_index: int = 0) -> go.Figure:
    """Static deflection w (in) of load case ``case_index`` on the planform."""
    static = result.get("static") or {}
    cases = static.get("cases") or []
    if not cases:
        return empty_figure("Static analysis not requested (no load cases)")
    case_index = min(max(int(case_index or 0), 0), len(cases) - 1)
    case = cases[case_index]
    segs = _segment_arrays(result.get("grid") or {}, case.get("w_grid"))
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
    ol = _outline_from_grid(segs)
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
    _layout(fig, f"Static deflection: {case.get('name', f'case {case_index + 1}')}{sub}",
            margin=dict(l=64, r=24, t=84, b=56))
    _plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig


# ------------------------------------------------------------------ lift distribution

LIFT_CCL = "#1d5f8a"
LIFT_CL = "#1a8f5a"
ELLIPTIC = "#8892a0"


def _semispan_of(result: Mapping, y) -> float:
    """The semispan (in): the largest y of the result grid, else the last span station."""
    ys = [np.max(np.asarray(Y, float)) for Y in ((result.get("grid") or {}).get("y") or [])]
    ymax = float(np.max(np.asarray(y, float))) if len(y) else 1.0
    return max(ys) if ys and max(ys) >= ymax else ymax


def span_integral(y, f, semispan: float) -> float:
    """∫₀ˢ f dy of values at span stations ``y`` (strip centres, increasing), by the
    trapezoidal rule with f(0) = f(y₀) (symmetry) and f(s) = 0 (the tip)."""
    y, f = np.asarray(y, float), np.asarray(f, float)
    yy = np.concatenate([[0.0], y, [semispan]])
    ff = np.concatenate([[f[0]], f, [0.0]])
    return float(np.sum(0.5 * (ff[1:] + ff[:-1]) * np.diff(yy)))


def elliptic_reference(y, ccl, semispan: float):
    """The elliptic c·cl/c_ref ``ccl0 sqrt(1 - (y/s)²)`` at ``y`` whose integral over the
    semispan equals that of ``ccl`` (a reference curve: ∫ = ccl0 π s / 4)."""
    y = np.asarray(y, float)
    ccl0 = span_integral(y, ccl, semispan) * 4.0 / (math.pi * semispan)
    return ccl0 * np.sqrt(np.clip(1.0 - (y / semispan) ** 2, 0.0, None))


def lift_figure(result: Mapping) -> go.Figure:
    """c·cl/c_ref (top) and cl (bottom) along y, rigid (dashed) and elastic (solid), with
    the elliptic c·cl/c_ref of the elastic lift."""
    from plotly.subplots import make_subplots

    elastic, rigid = result.get("aero") or {}, result.get("aero_rigid") or {}
    if not (elastic.get("span") or {}).get("y"):
        return empty_figure("Aeroelastic analysis off: tick “Aeroelastic” under Flight condition")
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08,
                        row_heights=[0.6, 0.4])
    s = None
    for block, label, dash in ((rigid, "rigid", "dash"), (elastic, "elastic", "solid")):
        sp = block.get("span") or {}
        if not sp.get("y"):
            continue
        y = np.asarray(sp["y"], float)
        s = s or _semispan_of(result, y)
        lps = np.asarray(sp.get("lift_per_span") or [np.nan] * len(y), float)
        fig.add_trace(go.Scatter(
            x=y, y=sp["ccl_cref"], mode="lines", name=f"c·cl/c_ref, {label}",
            line=dict(color=LIFT_CCL, dash=dash, width=2.2 if label == "elastic" else 1.8),
            customdata=lps, legendgroup=label,
            hovertemplate=(f"{label}<br>y = %{{x:.1f}} in<br>c·cl/c_ref = %{{y:.4f}}"
                           "<br>lift = %{customdata:.1f} lbf/in<extra></extra>")), row=1, col=1)
        fig.add_trace(go.Scatter(
            x=y, y=sp["cl"], mode="lines", name=f"cl, {label}", legendgroup=label,
            line=dict(color=LIFT_CL, dash=dash, width=2.2 if label == "elastic" else 1.8),
            hovertemplate=f"{label}<br>y = %{{x:.1f}} in<br>cl = %{{y:.4f}}<extra></extra>"),
            row=2, col=1)
    sp = elastic["span"]
    y = np.asarray(sp["y"], float)
    ell = elliptic_reference(y, sp["ccl_cref"], s)
    yy = np.concatenate([[0.0], y, [s]])
    ee = np.concatenate([[ell[0] / max(math.sqrt(1 - (y[0] / s) ** 2), 1e-12)], ell, [0.0]])
    fig.add_trace(go.Scatter(
        x=yy, y=ee, mode="lines", name="elliptic, same lift",
        line=dict(color=ELLIPTIC, dash="dot", width=1.6),
        hovertemplate="elliptic<br>y = %{x:.1f} in<br>c·cl/c_ref = %{y:.4f}<extra></extra>"),
        row=1, col=1)
    title = (f"Lift distribution: CL {_fmt(elastic.get('CL'))}, "
             f"lift {_fmt(elastic.get('lift'), 5)} lbf (half wing)")
    _layout(fig, title, legend=True, margin=dict(l=64, r=24, t=64, b=96))
    fig.update_layout(hovermode="x unified",
                      legend=dict(orientation="h", x=0, xanchor="left", y=-0.14, yanchor="top",
                                  font=dict(size=11), bgcolor="rgba(255,255,255,0)"))
    axis = dict(showgrid=True, gridcolor="#eef1f4", zeroline=True, zerolinecolor="#c5ccd3",
                ticks="outside", showline=True, linecolor="#c5ccd3")
    fig.update_xaxes(**axis, range=[0, s * 1.01])
    fig.update_yaxes(**axis)
    fig.update_xaxes(title_text="y, spanwise (in)", row=2, col=1)
    fig.update_yaxes(title_text="c·cl / c_ref (–)", row=1, col=1)
    fig.update_yaxes(title_text="cl (–)", row=2, col=1)
    return fig


def _fmt(v, digits: int = 4) -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return "–"
    return f"{v:.{digits}g}" if math.isfinite(v) else "–"


def lift_summary(result: Mapping) -> dict | None:
    """The numbers the caption of the lift figure shows (None without an aero result)."""
    elastic, rigid = result.get("aero") or {}, result.get("aero_rigid") or {}
    ae = result.get("aeroelastic") or {}
    if not elastic:
        return None
    alpha = ae.get("alpha_deg") or {}
    return {
        "CL": elastic.get("CL"), "CL_rigid": rigid.get("CL"),
        "alpha_rigid": alpha.get("rigid", rigid.get("alpha_deg")),
        "alpha_elastic": alpha.get("elastic", elastic.get("alpha_deg")),
        "tip_deflection": ae.get("tip_deflection"), "tip_twist_deg": ae.get("tip_twist_deg"),
        "iterations": ae.get("iterations"), "converged": ae.get("converged"),
        "warnings": [w for w in (elastic.get("warning"), rigid.get("warning")) if w],
    }


# ------------------------------------------------------------------ margins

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


def strain_margin_figure(result: Mapping, case_index: int = 0, layer_index: int = 0) -> go.Figure:
    """The strain margin (allowable / strain − 1) of one skin layer on the planform."""
    cases = _margin_cases(result)
    if not cases:
        return empty_figure("No margins (no load cases and no aero loads)")
    case = cases[min(max(int(case_index or 0), 0), len(cases) - 1)]
    layers = (case.get("strain") or {}).get("layers") or []
    if not layers:
        return empty_figure("No strain margins for this case")
    layer = layers[min(max(int(layer_index or 0), 0), len(layers) - 1)]
    segs = _segment_arrays(result.get("grid") or {}, layer.get("grid"))
    if not segs:
        return empty_figure("No strain margins on the result grid")
    ys, xs, Z = resample_segments(segs)
    lo, hi = MARGIN_RANGE
    zt = Z.T.astype(np.float32)
    fig = go.Figure(go.Heatmap(
        x=ys, y=xs, z=zt, colorscale=MARGIN_SCALE, zmin=lo, zmax=hi, zsmooth=False,
        colorbar=_margin_colorbar("strain margin"), hoverongaps=False, name="margin",
        hovertemplate="y = %{x:.1f} in<br>x = %{y:.1f} in<br>margin = %{z:+.3f}<extra></extra>"))
    if np.nanmin(Z) < 0 < np.nanmax(Z):  # the zero-margin line
        fig.add_trace(go.Contour(
            x=ys, y=xs, z=zt, contours=dict(start=0, end=0, size=1, coloring="none"),
            line=dict(color="#7f0000", width=2), showscale=False, hoverinfo="skip",
            name="margin = 0"))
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
    ol = _outline_from_grid(segs)
    fig.add_trace(go.Scatter(x=ol[:, 1], y=ol[:, 0], mode="lines", line=dict(color=INK, width=2),
                             hoverinfo="skip", name="outline"))
    m = layer.get("min_margin")
    neg = m is not None and float(m) < 0
    sub = (f"<br><span style='font-size:12px;color:{'#b00020' if neg else MUTED}'>"
           f"{case.get('name', '')} · colours clamped to {lo:g} … {hi:g}"
           f"{' · negative margin: fails' if neg else ''}</span>")
    _layout(fig, f"Strain margin, {layer.get('name', 'layer')}: min {_signed(m)}{sub}",
            margin=dict(l=64, r=24, t=84, b=56))
    _plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig


def buckling_figure(result: Mapping, case_index: int = 0, surface: str = "upper") -> go.Figure:
    """Panel buckling margins of one skin: each panel a polygon coloured by its margin
    (grey: not in compression, no buckling)."""
    cases = _margin_cases(result)
    if not cases:
        return empty_figure("No margins (no load cases and no aero loads)")
    case = cases[min(max(int(case_index or 0), 0), len(cases) - 1)]
    panels = [p for p in ((case.get("buckling") or {}).get("panels") or [])
              if p.get("surface", "upper") == surface]
    if not panels:
        return empty_figure(f"No buckling panels on the {surface} skin")
    fig = go.Figure()
    by_colour: dict[str, list] = {}
    for p in panels:
        by_colour.setdefault(margin_colour(p.get("margin")), []).append(p)
    for colour, group in by_colour.items():  # one filled trace per colour: few traces
        h, v = [], []
        for p in group:
            c = np.asarray(p["corners"], float)
            h += c[:, 1].tolist() + [c[0, 1], None]
            v += c[:, 0].tolist() + [c[0, 0], None]
        fig.add_trace(go.Scatter(x=h, y=v, mode="lines", fill="toself", fillcolor=colour,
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
                                 colorscale=MARGIN_SCALE, showscale=True,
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
    _layout(fig, head + sub, margin=dict(l=64, r=24, t=84, b=56))
    _plan_axes(fig)
    fig.update_xaxes(showgrid=False)
    fig.update_yaxes(showgrid=False)
    return fig
