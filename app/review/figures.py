"""Overlaid figures of a comparison (baseline and candidate on one axis): the weight
breakdown as grouped bars (lb, half wing), both lift distributions c·cl/c_ref (–, the
elastic solid, the rigid dashed) against y (in) or, when the planforms differ, against
the normalised span η = y / semispan (–), and the frequencies (Hz) as grouped bars per
compared mode.  The numbers are the engine's (the comparison's rows and the results'
``aero`` blocks); the look is :mod:`app.wing_figures.style`'s.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np
import plotly.graph_objects as go

from app.figures import MUTED, empty_figure
from app.review.compare import Comparison
from app.wing_figures.style import layout

__all__ = ["BASELINE", "CANDIDATE", "weights_figure", "lift_overlay_figure", "frequencies_figure"]

#: the baseline's and the candidate's colours on every overlaid figure
BASELINE = "#1d5f8a"
CANDIDATE = "#c2571a"
_AXIS = dict(showgrid=True, gridcolor="#eef1f4", zeroline=True, zerolinecolor="#c5ccd3", ticks="outside",
             showline=True, linecolor="#c5ccd3")


def _legend(fig: go.Figure) -> None:
    fig.update_layout(legend=dict(orientation="h", x=0, xanchor="left", y=-0.18, yanchor="top",
                                  font=dict(size=11), bgcolor="rgba(255,255,255,0)"))


def weights_figure(comparison: Comparison) -> go.Figure:
    """Skins, spars, ribs (core, solid plate when present) and total weight (lb) of both
    designs as grouped bars; the hover gives the candidate's signed difference."""
    rows = comparison.section("Weight")
    if not rows:
        return empty_figure("No weights to compare")
    cats = [r.quantity.removeprefix("weight: ") for r in rows]
    fig = go.Figure()
    for name, colour, values in ((comparison.baseline_name, BASELINE, [r.baseline for r in rows]),
                                 (comparison.candidate_name, CANDIDATE, [r.candidate for r in rows])):
        fig.add_trace(go.Bar(
            x=cats, y=values, name=name, marker_color=colour, text=[f"{v:.1f}" if v is not None else ""
                                                                    for v in values],
            textposition="outside", cliponaxis=False, textfont=dict(size=10),
            hovertemplate=f"{name}<br>%{{x}}: %{{y:.2f}} lb<extra></extra>"))
    total = rows[-1]
    sub = ""
    if total.difference is not None:
        pct = "" if total.difference_pct is None else f" ({total.difference_pct:+.3g} %)"
        sub = (f"<br><span style='font-size:12px;color:{MUTED}'>total: candidate − baseline = "
               f"{total.difference:+.4g} lb{pct}</span>")
    layout(fig, f"Weight breakdown (lb, half wing){sub}", legend=True, margin=dict(l=64, r=24, t=84, b=96))
    fig.update_layout(barmode="group", bargap=0.25)
    fig.update_yaxes(**_AXIS, title_text="weight (lb)", rangemode="tozero")
    fig.update_xaxes(showline=True, linecolor="#c5ccd3")
    _legend(fig)
    return fig


def _semispan(result: Mapping, y: np.ndarray) -> float:
    ys = [float(np.max(np.asarray(Y, float))) for Y in ((result.get("grid") or {}).get("y") or [])]
    ymax = float(np.max(y)) if y.size else 1.0
    return max(ys) if ys and max(ys) >= ymax else ymax


def lift_overlay_figure(comparison: Comparison, baseline_result: Mapping, candidate_result: Mapping) -> go.Figure:
    """c·cl/c_ref (–) of both designs on one axis, elastic (solid) and rigid (dashed),
    against y (in) for the same planform, against η = y / semispan (–) for two planforms."""
    normalise = not comparison.same_planform
    fig = go.Figure()
    drawn = 0
    for name, colour, result in ((comparison.baseline_name, BASELINE, baseline_result),
                                 (comparison.candidate_name, CANDIDATE, candidate_result)):
        for key, label, dash in (("aero_rigid", "rigid", "dash"), ("aero", "elastic", "solid")):
            sp = (result.get(key) or {}).get("span") or {}
            if not sp.get("y"):
                continue
            y = np.asarray(sp["y"], float)
            s = _semispan(result, y)
            x = y / s if normalise else y
            lps = np.asarray(sp.get("lift_per_span") or [np.nan] * len(y), float)
            xlabel = "η = %{x:.3f}" if normalise else "y = %{x:.1f} in"
            fig.add_trace(go.Scatter(
                x=x, y=sp.get("ccl_cref"), mode="lines", name=f"{name}, {label}", customdata=lps,
                line=dict(color=colour, dash=dash, width=2.2 if label == "elastic" else 1.6),
                hovertemplate=(f"{name}, {label}<br>{xlabel}<br>c·cl/c_ref = %{{y:.4f}}"
                               "<br>lift = %{customdata:.1f} lbf/in<extra></extra>")))
            drawn += 1
    if not drawn:
        return empty_figure("Neither design has an aerodynamic result (lift distribution)")
    how = ("against the normalised span y / semispan (the planforms differ)" if normalise
           else "against y (same planform)")
    layout(fig, f"Lift distribution c·cl/c_ref, {how}", legend=True, margin=dict(l=64, r=24, t=64, b=110))
    fig.update_xaxes(**_AXIS, title_text="η = y / semispan (–)" if normalise else "y, spanwise (in)",
                     rangemode="tozero")
    fig.update_yaxes(**_AXIS, title_text="c·cl / c_ref (–)")
    _legend(fig)
    fig.update_layout(hovermode="closest")
    return fig


def frequencies_figure(comparison: Comparison) -> go.Figure:
    """The compared modes' frequencies (Hz) as grouped bars, one group per baseline mode
    (labelled with the baseline's mode label); the hover says which candidate mode it was
    matched to."""
    rows = comparison.section("Modes")
    if not rows:
        return empty_figure("No vibration modes to compare")
    cats = [r.quantity for r in rows]
    fig = go.Figure()
    fig.add_trace(go.Bar(x=cats, y=[r.baseline for r in rows], name=comparison.baseline_name,
                         marker_color=BASELINE,
                         hovertemplate=f"{comparison.baseline_name}<br>%{{x}}: %{{y:.4g}} Hz<extra></extra>"))
    fig.add_trace(go.Bar(x=cats, y=[r.candidate for r in rows], name=comparison.candidate_name,
                         marker_color=CANDIDATE, customdata=[r.note for r in rows],
                         hovertemplate=(f"{comparison.candidate_name}<br>%{{x}}: %{{y:.4g}} Hz"
                                        "<br>%{customdata}<extra></extra>")))
    layout(fig, f"Natural frequencies (Hz): {comparison.modes_by_label} of {comparison.modes_compared} modes "
                "matched by label", legend=True, margin=dict(l=64, r=24, t=64, b=130))
    fig.update_layout(barmode="group", bargap=0.25)
    fig.update_yaxes(**_AXIS, title_text="frequency (Hz)", rangemode="tozero")
    fig.update_xaxes(tickangle=-25, showline=True, linecolor="#c5ccd3")
    _legend(fig)
    fig.update_layout(legend=dict(y=-0.35))
    return fig
