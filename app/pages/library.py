"""Library page: the design library (:mod:`app.library`) — list, search, open in Design,
compare and delete saved designs.

The table (a ``dash_table.DataTable``, sortable, rows tickable) shows the newest version
of each named design, newest first (at most :data:`LIST_LIMIT`): name, kind (design /
sized), version, tags, created (UTC), total weight (lb), first natural frequency (Hz),
governing margin (failing below 0, in red) and its kind, notes, and an "Open in Design"
link (``/design?library=<id>&version=<n>``: the Design page loads it).  The search box
keeps the designs whose name, notes or tags contain the text, ignoring case.  Ticking rows:

* one — "Open in Design", "Delete" (after a confirmation, ``dcc.ConfirmDialog``: the
  design and all its versions) and its versions below the table, each with its own Open
  link and a Compare link against the newest version;
* two — "Compare the ticked designs" links to
  ``/compare?baseline=library:<id>:<v>&candidate=library:<id>:<v>`` (the first ticked is
  the baseline; "Swap" exchanges them).

An empty library says how to save a design; a database that cannot be used shows the
error in red with what to check.

Stable ids: ``lib-search``, ``lib-count``, ``lib-error``, ``lib-message``, ``lib-table-wrap``
(``lib-table``), ``lib-empty``, ``lib-open-link``, ``lib-delete``, ``lib-compare-link``,
``lib-compare-text``, ``lib-swap``, ``lib-versions`` (``lib-versions-card``,
``lib-versions-table``), ``lib-confirm``.

Every value from the browser is checked (:mod:`app.validate`): the search text (at most
200 characters) and the ticked design ids (whole numbers, looked up in the library: names
and versions never come from the browser).
"""
from __future__ import annotations

import logging
from typing import Any

import dash
from dash import Input, Output, State, callback, ctx, dash_table, dcc, html, no_update

from app import validate
from app.library.store import SEARCH_MAX_CHARS, Entry, LibraryError, LibraryUnavailable, default_library

log = logging.getLogger(__name__)

#: the most designs the table lists (the newest ones; search to find older ones)
LIST_LIMIT = 200

EMPTY_TEXT = ("The library is empty. Save a design from the Design page (the “Save to library” box "
              "under the inputs) or a sized result from the Optimise page (“Save to library” under the "
              "result); it then appears here.")


def layout(**_query) -> html.Div:
    return html.Div(className="page library-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Design library"),
            html.P(className="lead", children=(
                "Saved designs and sized results, each with its versions, notes, tags and a results "
                "summary. Open one in the Design page, tick two to compare them, or delete one.")),
        ]),
        dcc.Store(id="lib-refresh", data=0),
        dcc.Store(id="lib-pending", data=None),
        dcc.Store(id="lib-order", data=[]),
        dcc.ConfirmDialog(id="lib-confirm", message=""),
        html.Div(className="card", children=[
            html.Label(className="field", children=[
                html.Span("Search name, notes and tags", className="field-label"),
                dcc.Input(id="lib-search", type="search", debounce=0.3, maxLength=SEARCH_MAX_CHARS,
                          placeholder="e.g. steered, baseline", style={"width": "100%", "maxWidth": "28rem"}),
            ]),
            html.Div(id="lib-count", className="hint"),
            html.Div(id="lib-error", className="alert", role="alert", hidden=True),
            html.Div(id="lib-message", className="notice", role="status", hidden=True),
            html.Div(id="lib-actions", className="actions", children=[
                dcc.Link("Open in Design", id="lib-open-link", href="/design", className="button",
                         style={"display": "none"}),
                html.Button("Delete", id="lib-delete", n_clicks=0, className="button", disabled=True),
                dcc.Link("Compare the ticked designs", id="lib-compare-link", href="/compare",
                         className="button button-primary", style={"display": "none"}),
                html.Button("Swap baseline and candidate", id="lib-swap", n_clicks=0, className="button",
                            style={"display": "none"}),
                html.Span(id="lib-compare-text", className="hint", children="Tick two designs to compare them."),
            ]),
            # the ticked design's versions, above the (long) table so that they are seen
            html.Div(id="lib-versions"),
            html.P(id="lib-empty", className="hint", hidden=True),
            html.Div(id="lib-table-wrap", style={"display": "none"}, children=table([])),
        ]),
    ])


# ---------------------------------------------------------------------- views

def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _created(e: Entry) -> str:
    return e.created.strftime("%Y-%m-%d %H:%M UTC")


def _open_href(design_id: int, version: int) -> str:
    return f"/design?library={design_id}&version={version}"


def _compare_href(base: tuple[int, int], cand: tuple[int, int]) -> str:
    return f"/compare?baseline=library:{base[0]}:{base[1]}&candidate=library:{cand[0]}:{cand[1]}"


def row(e: Entry) -> dict:
    """The table row of an entry (numbers in the units of the column headings)."""
    s = e.summary or {}
    freqs = s.get("frequencies_hz") or []
    g = s.get("governing") or {}
    notes = e.notes if len(e.notes) <= 160 else e.notes[:159] + "…"
    return {"id": e.id, "ref": f"{e.id}:{e.version}", "name": e.name, "kind": e.kind, "version": e.version,
            "tags": ", ".join(e.tags), "created": _created(e),
            "total_lb": _num((s.get("weights_lb") or {}).get("total")),
            "f1_hz": _num(freqs[0] if freqs else None),
            "margin": _num(g.get("margin")), "margin_kind": g.get("kind") or "",
            "notes": notes, "open": f"[Open in Design]({_open_href(e.id, e.version)})"}


#: (column id, heading, type, number format)
COLUMNS = [("name", "Name", "text", None), ("kind", "Kind", "text", None), ("version", "Version", "numeric", None),
           ("tags", "Tags", "text", None), ("created", "Created (UTC)", "text", None),
           ("total_lb", "Total weight (lb)", "numeric", ".1f"), ("f1_hz", "1st frequency (Hz)", "numeric", ".3f"),
           ("margin", "Governing margin", "numeric", "+.3f"), ("margin_kind", "Margin kind", "text", None),
           ("notes", "Notes", "text", None), ("open", "", "text", None)]


def _columns() -> list[dict]:
    out = []
    for cid, name, kind, fmt in COLUMNS:
        col: dict = {"id": cid, "name": name, "type": kind}
        if fmt:
            col["format"] = {"specifier": fmt}
        if cid == "open":
            col["presentation"] = "markdown"
        out.append(col)
    return out


def table(entries: list[Entry]) -> dash_table.DataTable:
    """The library table of ``entries`` (the newest version of each design), rows selectable."""
    return dash_table.DataTable(
        id="lib-table", data=[row(e) for e in entries], columns=_columns(), row_selectable="multi",
        selected_rows=[], cell_selectable=False, sort_action="native", page_action="none",
        markdown_options={"link_target": "_self"},
        css=[{"selector": ".dash-cell p", "rule": "margin: 0"},
             {"selector": ".dash-cell a", "rule": "color: #1d5f8a"}],
        style_table={"overflowX": "auto"},
        style_cell={"fontFamily": 'Inter, "Segoe UI", "Helvetica Neue", Arial, sans-serif', "fontSize": "13px",
                    "padding": "4px 8px", "textAlign": "left", "whiteSpace": "normal", "height": "auto",
                    "maxWidth": "22rem"},
        style_header={"fontWeight": "600", "backgroundColor": "#f1f4f7"},
        style_data_conditional=[{"if": {"filter_query": "{margin} < 0", "column_id": "margin"},
                                 "color": "#b42318", "fontWeight": "600"}],
    )


def _unavailable(exc: Exception) -> list:
    return [html.Strong("The design library cannot be used: "), html.Span(str(exc)),
            html.Span(" Check STEERWING_DATABASE_URL and that the database server is running, then "
                      "reload the page.", className="alert-note")]


# ---------------------------------------------------------------------- callbacks

@callback(Output("lib-table", "data"), Output("lib-table", "selected_rows"),
          Output("lib-table", "selected_row_ids"), Output("lib-table-wrap", "style"),
          Output("lib-empty", "children"), Output("lib-empty", "hidden"), Output("lib-count", "children"),
          Output("lib-error", "children"), Output("lib-error", "hidden"),
          Input("lib-search", "value"), Input("lib-refresh", "data"))
def show(search, _refresh):
    """The table of the designs matching ``search`` (all when empty); the ticks are cleared."""
    hidden, shown = {"display": "none"}, {"overflowX": "auto"}
    try:
        search = validate.text(search, "the search", max_chars=SEARCH_MAX_CHARS).strip()
    except validate.FormError as exc:
        return (no_update,) * 7 + ([html.Strong("Check the search: "), html.Span(str(exc))], False)
    try:
        entries = default_library().list(search, limit=LIST_LIMIT)
    except (LibraryError, LibraryUnavailable) as exc:
        return [], [], [], hidden, None, True, "", _unavailable(exc), False
    if not entries:
        text = (f"No design matches “{search}”. Clear the search to see every design." if search
                else EMPTY_TEXT)
        return [], [], [], hidden, text, False, "", None, True
    n = len(entries)
    count = (f"{n} design{'s' if n != 1 else ''}" + (f" matching “{search}”" if search else "")
             + (f" (the newest {LIST_LIMIT}; search to find older ones)" if n == LIST_LIMIT else "")
             + ". Tick one to see its versions or delete it, two to compare them. A margin below 0 fails.")
    return [row(e) for e in entries], [], [], shown, None, True, count, None, True


def _ids(values: Any) -> list[int]:
    """Design ids from the browser (whole numbers >= 1, each once; anything else ignored)."""
    out: list[int] = []
    for v in values if isinstance(values, list) else []:
        if isinstance(v, int) and not isinstance(v, bool) and 1 <= v < 2**31 and v not in out:
            out.append(v)
    return out


def _newest(ids: list[int]) -> list[Entry]:
    """The newest version of each design id that is (still) in the library."""
    out = []
    for did in ids:
        try:
            out.append(default_library().get(did))
        except (KeyError, LibraryError):
            continue
    return out


@callback(Output("lib-compare-link", "href"), Output("lib-compare-link", "style"),
          Output("lib-compare-text", "children"), Output("lib-swap", "style"), Output("lib-order", "data"),
          Output("lib-open-link", "href"), Output("lib-open-link", "style"),
          Output("lib-delete", "disabled"), Output("lib-versions", "children"),
          Input("lib-table", "selected_row_ids"), Input("lib-swap", "n_clicks"),
          State("lib-order", "data"))
def selection(selected, _swap, order):
    """What the ticked rows allow: one — Open in Design, Delete and its versions; two — the
    Compare link (the first ticked is the baseline, kept in ``lib-order``; Swap exchanges
    them)."""
    ticked = _ids(selected)
    previous = _ids(order)
    kept = [i for i in previous if i in ticked] + [i for i in ticked if i not in previous]
    if ctx.triggered_id == "lib-swap" and len(kept) == 2:
        kept = kept[::-1]
    hidden, shown = {"display": "none"}, {}
    try:
        entries = _newest(kept)
    except LibraryUnavailable as exc:
        return ("/compare", hidden, _unavailable(exc), hidden, kept, "/design", hidden, True, None)
    open_href, open_style, no_delete, versions = "/design", hidden, True, None
    if len(entries) == 1:
        e = entries[0]
        open_href, open_style, no_delete = _open_href(e.id, e.version), shown, False
        versions = versions_card(e.id)
    if len(entries) != 2:
        text = ("Tick two designs to compare them." if len(entries) < 2
                else f"{len(entries)} designs ticked: tick exactly two to compare them.")
        return ("/compare", hidden, text, hidden, [e.id for e in entries], open_href, open_style, no_delete,
                versions)
    a, b = entries
    text = f"Baseline: {a.name} v{a.version} · candidate: {b.name} v{b.version}."
    return (_compare_href((a.id, a.version), (b.id, b.version)), shown, text, shown, [a.id, b.id],
            open_href, open_style, True, None)


def versions_card(design_id: int) -> html.Section | html.P:
    """Every version of a design, newest first, each with an Open link and (older ones) a
    Compare link against the newest."""
    try:
        versions = default_library().versions(design_id)
    except KeyError:
        return html.P("That design is no longer in the library.", className="alert")
    except (LibraryError, LibraryUnavailable) as exc:
        return html.Div(_unavailable(exc), className="alert")
    newest = versions[0]
    rows = []
    for v in versions:
        r = row(v)
        links = [dcc.Link("Open in Design", href=_open_href(v.id, v.version), className="button")]
        if v.version != newest.version:
            links.append(dcc.Link(f"Compare with v{newest.version}",
                                  href=_compare_href((v.id, v.version), (v.id, newest.version)), className="button"))
        margin = r["margin"]
        rows.append(html.Tr(className="lib-version-row", children=[
            html.Td(str(v.version)), html.Td(v.kind), html.Td(r["created"]), html.Td(r["tags"]),
            html.Td("—" if r["total_lb"] is None else f"{r['total_lb']:.1f}"),
            html.Td("—" if r["f1_hz"] is None else f"{r['f1_hz']:.3f}"),
            html.Td("—" if margin is None else f"{margin:+.3f} ({r['margin_kind']})",
                    className="margin-fail" if margin is not None and margin < 0 else ""),
            html.Td(v.notes), html.Td(links, style={"whiteSpace": "nowrap"})]))
    return html.Section(className="card", id="lib-versions-card", children=[
        html.H3(f"Versions of {newest.name} ({len(versions)})", className="card-title"),
        html.Table(id="lib-versions-table", className="results-table", children=[
            html.Thead(html.Tr([html.Th(h) for h in ("Version", "Kind", "Created (UTC)", "Tags",
                                                     "Total weight (lb)", "1st frequency (Hz)",
                                                     "Governing margin", "Notes", "")])),
            html.Tbody(rows)]),
    ])


@callback(Output("lib-confirm", "displayed"), Output("lib-confirm", "message"), Output("lib-pending", "data"),
          Input("lib-delete", "n_clicks"), State("lib-table", "selected_row_ids"), prevent_initial_call=True)
def ask_delete(n_clicks, selected):
    """Delete: the confirmation, naming the ticked design and its versions."""
    ids = _ids(selected)
    if not n_clicks or len(ids) != 1:
        return no_update, no_update, no_update
    try:
        versions = default_library().versions(ids[0])
    except (KeyError, LibraryError, LibraryUnavailable):
        return no_update, no_update, no_update
    n = len(versions)
    return (True, f"Delete “{versions[0].name}” and its {n} version{'s' if n != 1 else ''} from the library? "
                  "This cannot be undone.", ids[0])


@callback(Output("lib-refresh", "data"), Output("lib-message", "children"), Output("lib-message", "hidden"),
          Output("lib-error", "children", allow_duplicate=True),
          Output("lib-error", "hidden", allow_duplicate=True),
          Input("lib-confirm", "submit_n_clicks"), State("lib-pending", "data"), State("lib-refresh", "data"),
          prevent_initial_call=True)
def delete(submitted, pending, refresh):
    """The confirmed delete: the design and all its versions; the table is listed again."""
    ids = _ids([pending])
    if not submitted or not ids:
        return no_update, no_update, no_update, no_update, no_update
    bump = (refresh if isinstance(refresh, int) and not isinstance(refresh, bool) else 0) + 1
    try:
        name = default_library().get(ids[0]).name
        default_library().delete(ids[0])
    except KeyError:
        return bump, "That design was already deleted.", False, no_update, no_update
    except (LibraryError, LibraryUnavailable) as exc:
        return no_update, no_update, no_update, _unavailable(exc), False
    return bump, [html.Strong("Deleted: "), html.Span(f"“{name}” and all its versions.")], False, None, True


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/library", name="Library", order=45, title="steerwing · library",
    description="Saved designs and sized results with versions, notes and tags: open, compare, delete.",
    layout=layout,
)
