"""The common look of the wing figures: the palette, the plotly graph config (image
export), the figure layout (title, fonts, margins in px) and the plan-view axes.

Plan views put the span across the page: the horizontal axis is the wing's y
(outboard, in), the vertical axis its x (aft, in) pointing down, so the leading edge
is at the top as in a top view of the right wing.  Equal aspect.
"""
from __future__ import annotations

import plotly.graph_objects as go

from app.figures import FONT, INK

__all__ = [
    "ACCENT", "SPAR", "RIB", "PATH_UPPER", "PATH_LOWER", "PANEL_A", "PANEL_B", "CORE_FILL",
    "SOLID_FILL", "MODE_SCALE", "GRAPH_CONFIG", "graph_config", "layout", "plan_axes",
]

#: the palette (the ink and the muted grey are :mod:`app.figures`')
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


def graph_config(filename: str) -> dict:
    """Plotly config: the modebar's camera saves an SVG named ``filename``; no logo.
    (The page adds a PNG button next to each figure.)"""
    return {"displaylogo": False,
            "toImageButtonOptions": {"format": "svg", "filename": filename},
            "modeBarButtonsToRemove": ["lasso2d", "select2d"]}


GRAPH_CONFIG = graph_config("steerwing")


def layout(fig: go.Figure, title: str | None, *, legend: bool = False,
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
    # the margins above are sized for the axes' numbers and titles: without automargin the
    # browser lays each figure out once (with it, about twice as long for a plan view)
    fig.update_xaxes(automargin=False)
    fig.update_yaxes(automargin=False)
    return fig


def plan_axes(fig: go.Figure, *, row=None, col=None) -> None:
    """Span across (wing y), chord down (wing x aft), equal aspect, units."""
    fig.update_xaxes(title_text="y, spanwise (in)", showgrid=True, gridcolor="#eef1f4",
                     zeroline=False, ticks="outside", showline=True, linecolor="#c5ccd3",
                     constrain="domain")
    fig.update_yaxes(title_text="x, aft (in)", showgrid=True, gridcolor="#eef1f4",
                     zeroline=False, ticks="outside", showline=True, linecolor="#c5ccd3",
                     autorange="reversed", scaleanchor="x", scaleratio=1, constrain="domain")
