"""Small layout pieces shared by the pages (no physics)."""
from __future__ import annotations

import plotly.graph_objects as go
from dash import html


def field(label: str, unit: str, control) -> html.Label:
    """A labelled input with its unit."""
    return html.Label(className="field", children=[
        html.Span(className="field-label", children=[label, html.Span(unit, className="unit")]),
        control,
    ])


def card(title: str, *children, class_name: str = "", **kw) -> html.Section:
    """A titled card section."""
    return html.Section(className=f"card {class_name}".strip(), **kw,
                        children=[html.H3(title, className="card-title"), *children])


def empty_figure(text: str, height: int = 300) -> go.Figure:
    """A blank figure carrying a hint where results will appear."""
    fig = go.Figure()
    fig.update_layout(template="plotly_white", margin=dict(l=60, r=20, t=30, b=50), height=height,
                      xaxis=dict(visible=False), yaxis=dict(visible=False),
                      annotations=[dict(text=text, showarrow=False, font=dict(color="#7b8794"))])
    return fig


#: the form controls whose value a browser session keeps (Dash persistence)
_PERSISTED = ("Input", "Dropdown", "Checklist", "RadioItems", "Slider", "Textarea")


def each_component(tree, visit) -> None:
    """Call ``visit(c)`` for every Dash component in ``tree`` (a component or a list of
    them), parents before their children."""
    if isinstance(tree, (list, tuple)):
        for x in tree:
            each_component(x, visit)
        return
    if not hasattr(tree, "_type"):
        return
    visit(tree)
    each_component(getattr(tree, "children", None), visit)


def persisted(component, *, skip: tuple[str, ...] = ()):
    """``component`` with every form control in it (inputs, dropdowns, checklists, radio
    items, sliders, text areas with a string id, except the ids in ``skip``) keeping what the
    user entered for the browser session: leave the page, or reload it, and the form comes back
    as it was left (Dash ``persistence``, kept in the tab's sessionStorage)."""
    def keep(c):
        cid = getattr(c, "id", None)
        if c._type in _PERSISTED and c._namespace == "dash_core_components" and isinstance(cid, str) \
                and cid not in skip:
            c.persistence = True
            c.persistence_type = "session"
    each_component(component, keep)
    return component
