"""Home page: what steerwing is, and where to go."""
from __future__ import annotations

import dash
from dash import dcc, html

#: features that do not exist yet, as (name, what): shown under "Coming next" when there are any
PLANNED: list[tuple[str, str]] = []


def _page_cards():
    cards = []
    for page in dash.page_registry.values():
        if page["path"] == "/":
            continue
        cards.append(
            dcc.Link(
                [html.H3(page["name"]), html.P(page.get("description") or "")],
                href=page["relative_path"], className="card card-link",
                id=f"home-link-{page['name'].lower().replace(' ', '-')}",
            )
        )
    return cards


def layout(**_query):
    return html.Div(className="page home", children=[
        html.Section(className="hero", children=[
            html.H1("steerwing"),
            html.P(className="lead", children=(
                "Conceptual and preliminary design trades of composite wings whose skins "
                "are laid by automated fibre placement with steered tows.")),
            html.P(
                "The engine models laminated panels and built-up wings with a Ritz "
                "equivalent-plate method (Legendre polynomials, first-order shear "
                "deformation, fibre angles that vary over the planform) and answers "
                "interactively: buckling loads, natural frequencies and mode "
                "shapes, static deflections. Results are cached on disk by design, so "
                "going back to a design you have seen is instant."),
        ]),
        html.H2("Pages"),
        html.Div(className="card-grid", children=_page_cards()),
        *([html.H2("Coming next"), html.Ul(className="planned", children=[
            html.Li([html.Strong(name), " — ", text]) for name, text in PLANNED])] if PLANNED else []),
        html.H2("Conventions"),
        html.Ul(className="conventions", children=[
            html.Li("Units: inch, lbf, psi (moduli in psi), weight density lb/in³; "
                    "frequencies in Hz; angles in degrees."),
            html.Li("A panel's fibre angles are measured from its own +x axis; a steered "
                    "ply φ⟨T0|T1⟩ turns linearly from T0 at the centre to T1 at the edge."),
            html.Li("Stacks are listed bottom to top. Edge k of a panel runs from corner k "
                    "to corner k+1; S simply supported, C clamped, F free."),
            html.Li("Buckling factors λ multiply the applied load: the panel buckles "
                    "under λ × (Nx, Ny, Nxy)."),
        ]),
    ])


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/", name="Home", order=0, title="steerwing",
    description="Tow-steered composite wing design: Ritz structures, modes, buckling.",
    layout=layout,
)
