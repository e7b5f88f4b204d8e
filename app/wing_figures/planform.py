"""The plan view of a wing design: outline, skin panels (light fill), spars, ribs and the
skins' tow paths (lengths in in, areas in in², angles in deg; axes as in
:mod:`app.wing_figures.style`).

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

from app.figures import INK
from app.wing_figures.style import (
    CORE_FILL,
    PANEL_A,
    PANEL_B,
    PATH_LOWER,
    PATH_UPPER,
    RIB,
    SOLID_FILL,
    SPAR,
    layout,
    plan_axes,
)

__all__ = ["tow_path_curves", "planform_figure"]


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
    layout(fig, title, legend=True, margin=dict(l=64, r=24, t=64, b=96))
    fig.update_layout(legend=dict(orientation="h", x=0, xanchor="left", y=-0.16, yanchor="top",
                                  font=dict(size=11), bgcolor="rgba(255,255,255,0)"))
    plan_axes(fig)
    return fig
