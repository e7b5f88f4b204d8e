"""The spanwise lift distribution of the aeroelastic result: c·cl/c_ref and cl (both
dimensionless) along y (in), rigid and elastic, with the elliptic distribution of the
same lift; :func:`lift_summary` gives the numbers of its caption (CL, angles of attack
in deg, tip deflection in in and twist in deg, iterations).  Lift in lbf (lbf/in per
span)."""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import plotly.graph_objects as go

from app.figures import empty_figure
from app.wing_figures.style import layout

__all__ = ["span_integral", "elliptic_reference", "lift_figure", "lift_summary"]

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
    layout(fig, title, legend=True, margin=dict(l=64, r=24, t=64, b=96))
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
