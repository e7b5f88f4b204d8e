"""Compare page: a baseline and a candidate wing design side by side, and the review report.

Pick each side's source (``cmp-baseline-source`` / ``cmp-candidate-source``: a wing
preset, a design of the library, the Optimise page's last sized result of this tab, the
Design page's working design; the candidate also "none" for a one-design report) and
which one (``cmp-baseline-which`` / ``cmp-candidate-which``).  The page opens on the
refs of its query string, ``/compare?baseline=<ref>&candidate=<ref>`` with refs

* ``preset:<name>`` — an engine wing preset;
* ``library:<id>:<version>`` — a version of a design of the library (:mod:`app.library`);
* ``sized`` — the Optimise page's last finished run of this browser tab (its
  ``opt-last`` session store, which this page's layout holds too);
* ``current`` — the Design page's working design of this browser session
  (:func:`app.cache.working_design` of the session cookie).

Both designs run through :func:`app.cache.cached_run` (seconds on a cache miss, under a
loading indicator).  The page shows the differences table (``cmp-table``: quantity,
unit, baseline, candidate, difference = candidate − baseline and difference in % of
|baseline|, signed; rows green where the candidate is better and red where it is worse,
for weight and drag lower, margins, flutter and divergence speeds higher), the key
numbers side by side (``cmp-keys``), and the overlaid figures (``cmp-weights-fig``,
``cmp-lift-fig``, ``cmp-freq-fig``; :mod:`app.review.figures`).  "Download review report
(HTML)" (``cmp-report-button`` -> ``cmp-report-download``) saves the self-contained
report (:mod:`app.review.report`), "Download PDF" (``cmp-pdf-button`` ->
``cmp-pdf-download``) the same printed by headless Chromium, or says in ``cmp-pdf-note``
why it cannot (``cmp-report-busy`` says what runs meanwhile, the button disabled); file names ``<baseline>_vs_<candidate>_<date>.html`` / ``.pdf``
(slugified; ``<baseline>_<date>`` for one design).

Every choice is checked against what the page offers (:mod:`app.validate`); a source
without a design (no sized result in this tab, no working design) or a library version
that does not exist says so in ``cmp-error``; a bad ref in the query string in
``cmp-query-error`` (the pickers then show the defaults).  Other ids: ``cmp-header``, ``cmp-notes``,
``cmp-results``, ``cmp-link`` (the link to the comparison shown, its refs in the query
string).
"""
from __future__ import annotations

import datetime as _dt
import json
import logging
from dataclasses import dataclass
from urllib.parse import quote

import dash
import flask
from dash import Input, Output, State, callback, dcc, html, no_update

from app import cache, validate
from app.components import card
from app.designs.files import MAX_JSON_BYTES
from app.designs.presets import DEFAULT_PRESET, wing_presets
from app.review import figures as review_figures
from app.review import report as review_report
from app.review.compare import Comparison, compare
from app.validate import FormError
from app.wing_figures.style import graph_config
from engine.design import SpecError

log = logging.getLogger(__name__)

#: the sources a side can come from (value -> label); the candidate also has "none"
SOURCES = {"preset": "Preset", "library": "Library", "sized": "Sized result (Optimise, this tab)",
           "current": "Design page's working design"}
NONE = "none"
#: the key numbers shown side by side: (section, quantity) of the comparison rows
KEY_ROWS = (("Weight", "weight: total"), ("Weight", "weight: skins"), ("Margins", "governing margin"),
            ("Margins", "governing kind"), ("Modes", None), ("Deflection", None), ("Lift", "CL (elastic)"),
            ("Flutter", "flutter speed"))
_GREEN, _RED = "#e6f4ea", "#fbe4e4"


class RefError(ValueError):
    """A design reference the page cannot resolve; the message is for the user."""


@dataclass
class Side:
    """A resolved design reference: its name, design, where it came from (``source``), the
    ref it came from and its sizing information (a sized result)."""

    ref: str
    name: str
    design: dict
    source: str
    sizing: dict | None = None


# ------------------------------------------------------------------------ the refs

def _library():
    """``app.library.store.default_library()``, or None while the library is not there."""
    try:
        from app.library.store import default_library
    except ImportError:
        return None
    return default_library()


def library_options() -> list[dict]:
    """Dropdown options of the library: the newest version of each design
    (``library:<id>:<version>``); [] without a library."""
    lib = _library()
    if lib is None:
        return []
    try:
        entries = lib.list(search="")
    except Exception:  # noqa: BLE001 - an unreachable database must not cost the page
        log.exception("could not list the library")
        return []
    out = []
    for e in entries:
        kind = "sized" if getattr(e, "kind", "") == "sized" else "design"
        out.append({"label": f"{e.name} (v{e.version}, {kind})", "value": f"library:{e.id}:{e.version}"})
    return out


def _entry_id(raw: str):
    try:
        return int(raw)
    except ValueError:
        return raw


def parse_ref(ref) -> tuple[str, tuple]:
    """``(kind, args)`` of a ref: ("preset", (name,)), ("library", (id, version)), ("sized", ()),
    ("current", ()); :class:`RefError` naming what is wrong."""
    if not isinstance(ref, str) or not ref.strip() or len(ref) > 300:
        raise RefError(f"a design reference is preset:<name>, library:<id>:<version>, sized or current, "
                       f"got {validate.short(ref)}")
    ref = ref.strip()
    if ref in ("sized", "current"):
        return ref, ()
    kind, _, rest = ref.partition(":")
    if kind == "preset":
        if rest not in wing_presets():
            raise RefError(f"no wing preset {rest!r}: choose one of {', '.join(wing_presets())}")
        return "preset", (rest,)
    if kind == "library":
        ident, _, version = rest.rpartition(":")
        if not ident or not version.isdigit():
            raise RefError(f"a library reference is library:<id>:<version>, got {ref!r}")
        return "library", (_entry_id(ident), int(version))
    raise RefError(f"unknown design reference {ref!r}: use preset:<name>, library:<id>:<version>, sized or current")


def _checked(design, where: str) -> dict:
    """A wing design dict the engine accepts, at most MAX_JSON_BYTES of JSON."""
    import engine.design

    if not isinstance(design, dict):
        raise RefError(f"the {where} is not a design file")
    try:
        text = json.dumps(design, allow_nan=False)
    except (TypeError, ValueError):
        raise RefError(f"the {where} is not a JSON design file") from None
    if len(text.encode("utf-8")) > MAX_JSON_BYTES:
        raise RefError(f"the {where} is larger than {MAX_JSON_BYTES} bytes of JSON")
    try:
        parsed = engine.design.from_dict(design)
    except SpecError as exc:
        raise RefError(f"the {where} is not a valid design: {exc}") from None
    except Exception:  # noqa: BLE001 - a forged store: never an exception's text
        raise RefError(f"the {where} could not be read as a wing design file") from None
    if getattr(parsed, "kind", None) != "wing":
        raise RefError(f"the {where} is not a wing design")
    return design


def _name(design: dict, fallback: str) -> str:
    n = design.get("name")
    n = n.strip() if isinstance(n, str) and n.strip() else fallback
    return n if len(n) <= 80 else n[:79] + "…"


def resolve(ref, sized_store=None, session_id=None) -> Side:
    """The :class:`Side` of a ref (``sized_store``: the ``opt-last`` data; ``session_id``: the
    browser session's cookie); :class:`RefError` when it cannot be resolved."""
    import engine.design.presets

    kind, args = parse_ref(ref)
    if kind == "preset":
        design = engine.design.presets.load_design(args[0])
        return Side(ref, _name(design, args[0]), design, f"preset {args[0]}")
    if kind == "library":
        lib = _library()
        if lib is None:
            raise RefError("the design library is not available in this installation")
        ident, version = args
        try:
            entry = lib.get(ident, version)
        except LookupError as exc:              # KeyError: no such design or version
            why = exc.args[0] if exc.args else f"no library design {ident} version {version}"
            raise RefError(f"{why} (library:{ident}:{version})") from None
        except ValueError as exc:               # LibraryError: a malformed id or version
            raise RefError(str(exc)) from None
        except RuntimeError as exc:             # LibraryUnavailable: the database is not reachable
            raise RefError(f"the design library is not available: {exc}") from None
        design = _checked(entry.design, f"library design {ident} v{version}")
        created = getattr(entry, "created", None)
        when = f", saved {created:%Y-%m-%d %H:%M} UTC" if isinstance(created, _dt.datetime) else ""
        sizing = dict(entry.sizing) if isinstance(getattr(entry, "sizing", None), dict) else None
        return Side(ref, f"{entry.name} v{entry.version}", design,
                    f"library design {ident}, version {version} ({entry.kind}{when})", sizing)
    if kind == "sized":
        res = sized_store.get("res") if isinstance(sized_store, dict) else None
        if not isinstance(res, dict) or not res.get("design"):
            raise RefError("no sized result in this browser tab: run a sizing on the Optimise page first")
        design = _checked(res["design"], "sized result")
        sizing = {k: v for k, v in res.items() if k != "design"}
        if isinstance(sized_store.get("label"), str):
            sizing["label"] = sized_store["label"]
        return Side(ref, _name(design, "sized wing") + " (sized)", design, "the Optimise page's last sized result",
                    sizing)
    design = cache.working_design(session_id)
    if design is None:
        raise RefError("no working design in this browser session: open the Design page first")
    design = _checked(design, "working design")
    return Side(ref, _name(design, "working design") + " (Design page)", design, "the Design page's working design")


def ref_of(source, which) -> str | None:
    """The ref of a (source, which) pick: None for the candidate's "none"; FormError for a
    source the page does not offer or a missing pick."""
    source = validate.choice(source, list(SOURCES) + [NONE], "source")
    if source == NONE:
        return None
    if source in ("sized", "current"):
        return source
    if not isinstance(which, str) or not which.startswith(f"{source}:"):
        raise FormError(f"choose a {SOURCES[source].lower()} design")
    return which


def _session_id():
    try:
        return flask.request.cookies.get(cache.SESSION_COOKIE)
    except RuntimeError:  # outside a request (tests)
        return None


def load_pair(baseline_ref, candidate_ref, sized_store=None, session_id=None):
    """``(baseline Side, its result, candidate Side | None, its result | None, Comparison | None)``;
    RefError / SpecError as :func:`resolve` and the engine raise them."""
    base = resolve(baseline_ref, sized_store, session_id)
    b_res = cache.cached_run(base.design)
    if candidate_ref is None:
        return base, b_res, None, None, None
    cand = resolve(candidate_ref, sized_store, session_id)
    c_res = cache.cached_run(cand.design)
    bname, cname = base.name, cand.name
    if bname == cname:
        bname, cname = f"{bname} (baseline)", f"{cname} (candidate)"
    return base, b_res, cand, c_res, compare(base.design, b_res, cand.design, c_res, baseline_name=bname,
                                              candidate_name=cname)


def report_html(base: Side, b_res, cand: Side | None, c_res, comp: Comparison | None) -> str:
    """The review report of the pair (or of the baseline alone)."""
    subjects = [review_report.Subject(comp.baseline_name if comp else base.name, base.design, b_res, base.source,
                                      base.sizing)]
    if cand is not None:
        subjects.append(review_report.Subject(comp.candidate_name, cand.design, c_res, cand.source, cand.sizing))
    ver = {f"{s.name}: the optimiser's dense re-check": s.sizing["verification"] for s in subjects
           if isinstance(s.sizing, dict) and isinstance(s.sizing.get("verification"), dict)}
    return review_report.build_report(subjects, comparison=comp, verification=ver or None)


def file_name(base: Side, cand: Side | None, ext: str) -> str:
    return review_report.report_filename(base.name, cand.name if cand else None, ext=ext)


# ------------------------------------------------------------------------- layout

def _source_of(ref) -> tuple[str, str | None]:
    try:
        kind, _ = parse_ref(ref)
    except RefError:
        return "", None
    return kind, (ref if kind in ("preset", "library") else None)


def _picker(side: str, source: str, which: str | None) -> html.Div:
    opts = [{"label": f" {label}", "value": v} for v, label in SOURCES.items()]
    if side == "candidate":
        opts.append({"label": " none (one-design report)", "value": NONE})
    return html.Div(className="cmp-picker", children=[
        html.H3("Baseline" if side == "baseline" else "Candidate"),
        dcc.RadioItems(id=f"cmp-{side}-source", options=opts, value=source, className="radio-col"),
        dcc.Dropdown(id=f"cmp-{side}-which", options=_which_options(source), value=which, clearable=False,
                     placeholder="choose a design", style={"marginTop": "6px"}),
    ])


def _which_options(source) -> list[dict]:
    if source == "preset":
        return [{"label": n, "value": f"preset:{n}"} for n in wing_presets()]
    if source == "library":
        return library_options()
    return []


def layout(baseline=None, candidate=None, **_query) -> html.Div:
    b_kind, b_which = _source_of(baseline)
    c_kind, c_which = _source_of(candidate)
    if not b_kind:
        b_kind, b_which = "preset", f"preset:{DEFAULT_PRESET}"
    if not c_kind:
        c_kind, c_which = (NONE, None) if baseline and not candidate else ("preset", None)
    bad = [f"{what}: {exc}" for what, ref in (("baseline", baseline), ("candidate", candidate)) if ref
           for exc in [_ref_problem(ref)] if exc]
    return html.Div(className="page compare-page", children=[
        html.Div(className="page-head", children=[
            html.H1("Compare: baseline against candidate"),
            html.P(className="lead", children=(
                "Two wing designs side by side: weights (lb), natural frequencies (Hz) with mode labels, "
                "governing margins (allowable / actual − 1), tip deflections (in), lift and flutter. "
                "Difference = candidate − baseline, % of |baseline|; green where the candidate is better, "
                "red where it is worse.")),
        ]),
        dcc.Store(id="opt-last", storage_type="session"),
        dcc.Download(id="cmp-report-download"),
        dcc.Download(id="cmp-pdf-download"),
        html.Div(className="panel-layout", children=[
            html.Aside(className="sidebar", children=[
                card("Designs", _picker("baseline", b_kind, b_which), _picker("candidate", c_kind, c_which)),
                card("Review report",
                     html.Button("Download review report (HTML)", id="cmp-report-button", n_clicks=0,
                                 className="button button-primary"),
                     html.Button("Download PDF", id="cmp-pdf-button", n_clicks=0, className="button",
                                 style={"marginLeft": "6px"}),
                     html.P(id="cmp-report-busy", className="hint", role="status"),
                     html.P(id="cmp-pdf-note", className="hint", role="status"),
                     html.P("One self-contained HTML file (opens offline); the PDF is printed by headless "
                            "Chromium.", className="hint")),
            ]),
            html.Div(className="results main", children=[
                html.Div(id="cmp-query-error", className="alert", role="alert", hidden=not bad,
                         children=("The link's " + "; ".join(bad) + " (the pickers show the defaults instead)")
                         if bad else None),
                html.Div(id="cmp-error", className="alert", role="alert", hidden=True),
                dcc.Loading(type="circle", children=html.Div(id="cmp-results", children=[
                    html.P("Choose a baseline and a candidate.", className="hint")])),
            ]),
        ]),
    ])


def _ref_problem(ref) -> str | None:
    try:
        parse_ref(ref)
    except RefError as exc:
        return str(exc)
    return None


# ---------------------------------------------------------------------- the views

def _row_style(verdict: str | None) -> dict:
    return {"background": _GREEN} if verdict == "better" else {"background": _RED} if verdict == "worse" else {}


def differences_table(comp: Comparison) -> html.Table:
    """The differences table: a row per quantity, green / red by better / worse."""
    head = html.Tr([html.Th(h) for h in ("Section", "Quantity", "Unit", f"Baseline: {comp.baseline_name}",
                                         f"Candidate: {comp.candidate_name}", "Difference (cand. − base.)",
                                         "Difference (%)", "Note")])
    body = []
    for r in comp.rows:
        t = r.texts()
        body.append(html.Tr(className=f"cmp-row {t['verdict']}".strip(), style=_row_style(r.verdict),
                            **{"data-verdict": t["verdict"] or "none", "data-quantity": r.quantity},
                            children=[html.Td(t[k]) for k in ("section", "quantity", "unit", "baseline",
                                                              "candidate", "difference", "difference_pct",
                                                              "note")]))
    return html.Table(id="cmp-table", className="data-table cmp-table",
                      style={"borderCollapse": "collapse", "fontSize": "13px", "width": "100%"},
                      children=[html.Thead(head), html.Tbody(body)])


def _key_values(comp: Comparison | None, base_rows, side: str) -> list:
    items = []
    rows = comp.rows if comp else base_rows
    for section, quantity in KEY_ROWS:
        picked = [r for r in rows if r.section == section and (quantity is None or r.quantity == quantity)]
        if quantity is None:
            picked = picked[:2]
        for r in picked:
            t = r.texts()
            value = t[side]
            unit = f" {r.unit}" if r.unit and r.unit != "–" and value != "—" else ""
            items.append(html.Div(className="stat", children=[
                html.Div(r.quantity, className="stat-label"), html.Div(value + unit, className="stat-value")]))
    return items


def _single_rows(design, result):
    """The rows of a one-design view: the design against itself (its own numbers)."""
    return compare(design, result, design, result).rows


def key_numbers(comp: Comparison | None, base: Side, b_res, cand: Side | None) -> html.Div:
    rows = None if comp else _single_rows(base.design, b_res)
    cols = [html.Div(className="card cmp-keys-col", children=[
        html.H3(comp.baseline_name if comp else base.name), html.P(base.source, className="hint"),
        html.Div(className="summary", children=_key_values(comp, rows, "baseline"))])]
    if cand is not None:
        cols.append(html.Div(className="card cmp-keys-col", children=[
            html.H3(comp.candidate_name), html.P(cand.source, className="hint"),
            html.Div(className="summary", children=_key_values(comp, rows, "candidate"))]))
    return html.Div(id="cmp-keys", className="two-col", children=cols)


def results_view(base: Side, b_res, cand: Side | None, c_res, comp: Comparison | None) -> list:
    """The page's results: header, notes, key numbers side by side, the table and figures."""
    href = compare_href(base.ref, cand.ref if cand is not None else None)
    header = html.Div(id="cmp-header", className="verify-header", children=[
        html.H2(f"{comp.candidate_name} against {comp.baseline_name}" if comp else f"{base.name} (one design)"),
        html.P(className="hint", children=[
            f"engine {cache.engine_tag()} · ", dcc.Link("link to this comparison", id="cmp-link", href=href),
            " (sized and current are this browser's)" if {"sized", "current"} & {base.ref, cand.ref if cand else ""}
            else ""])])
    if comp is None:
        return [header, key_numbers(None, base, b_res, None),
                html.P("Choose a candidate to compare; the report now covers this design alone.", className="hint",
                       id="cmp-notes")]
    slug = f"{review_report.slugify(comp.baseline_name)}-vs-{review_report.slugify(comp.candidate_name)}"
    figs = [("cmp-weights-fig", "Weights", review_figures.weights_figure(comp), "weights"),
            ("cmp-lift-fig", "Lift distribution", review_figures.lift_overlay_figure(comp, b_res, c_res), "lift"),
            ("cmp-freq-fig", "Frequencies", review_figures.frequencies_figure(comp), "frequencies")]
    return [header, html.Ul(id="cmp-notes", children=[html.Li(n) for n in comp.notes]),
            key_numbers(comp, base, b_res, cand),
            card("Differences", html.Div(style={"overflowX": "auto"}, children=differences_table(comp))),
            *[card(title, dcc.Graph(id=gid, figure=fig, config=graph_config(f"{slug}-{what}")),
                   class_name="figure-card") for gid, title, fig, what in figs]]


def _error(exc: Exception) -> str:
    if isinstance(exc, (RefError, FormError)):
        return str(exc)
    if isinstance(exc, SpecError):
        return f"Invalid design: {exc}"
    log.exception("compare failed")
    return f"The comparison failed: {type(exc).__name__}"


# ---------------------------------------------------------------------- callbacks

@callback(Output("cmp-baseline-which", "options"), Output("cmp-baseline-which", "value"),
          Output("cmp-baseline-which", "disabled"),
          Input("cmp-baseline-source", "value"), State("cmp-baseline-which", "value"))
def _baseline_which(source, which):
    return _which(source, which)


@callback(Output("cmp-candidate-which", "options"), Output("cmp-candidate-which", "value"),
          Output("cmp-candidate-which", "disabled"),
          Input("cmp-candidate-source", "value"), State("cmp-candidate-which", "value"))
def _candidate_which(source, which):
    return _which(source, which)


def _which(source, which):
    source = validate.or_prevent(validate.choice, source, list(SOURCES) + [NONE], "source")
    opts = _which_options(source)
    values = [o["value"] for o in opts]
    if isinstance(which, str) and which.startswith(f"{source}:") and which not in values:
        opts = opts + [{"label": which, "value": which}]    # e.g. an older library version from a link
        values.append(which)
    if not values:
        return [], None, True
    return opts, (which if which in values else values[0]), False


@callback(Output("cmp-results", "children"), Output("cmp-error", "children"), Output("cmp-error", "hidden"),
          Input("cmp-baseline-source", "value"), Input("cmp-baseline-which", "value"),
          Input("cmp-candidate-source", "value"), Input("cmp-candidate-which", "value"),
          Input("opt-last", "data"))
def _compare(b_source, b_which, c_source, c_which, sized):
    try:
        b_ref = ref_of(b_source, b_which)
        if b_ref is None:
            raise FormError("the baseline needs a design")
        c_ref = ref_of(c_source, c_which)
        pair = load_pair(b_ref, c_ref, sized, _session_id())
    except Exception as exc:  # noqa: BLE001 - shown to the user (_error logs the unexpected)
        return [html.P("No comparison.", className="hint")], _error(exc), False
    return results_view(*pair), None, True


def _pair_from_picks(b_source, b_which, c_source, c_which, sized):
    b_ref = ref_of(b_source, b_which)
    if b_ref is None:
        raise FormError("the baseline needs a design")
    return load_pair(b_ref, ref_of(c_source, c_which), sized, _session_id())


_PICKS = (State("cmp-baseline-source", "value"), State("cmp-baseline-which", "value"),
          State("cmp-candidate-source", "value"), State("cmp-candidate-which", "value"), State("opt-last", "data"))


@callback(Output("cmp-report-download", "data"), Output("cmp-pdf-note", "children"),
          Input("cmp-report-button", "n_clicks"), *_PICKS, prevent_initial_call=True,
          running=[(Output("cmp-report-button", "disabled"), True, False),
                   (Output("cmp-report-busy", "children"), "Writing the review report…", "")])
def _download_report(n_clicks, *picks):
    if not n_clicks:
        return no_update, no_update
    try:
        pair = _pair_from_picks(*picks)
        text = report_html(*pair)
    except Exception as exc:  # noqa: BLE001
        return no_update, f"No report: {_error(exc)}"
    name = file_name(pair[0], pair[2], "html")
    return dcc.send_string(text, name, type="text/html"), f"Report saved as {name}."


@callback(Output("cmp-pdf-download", "data"), Output("cmp-pdf-note", "children", allow_duplicate=True),
          Input("cmp-pdf-button", "n_clicks"), *_PICKS, prevent_initial_call=True,
          running=[(Output("cmp-pdf-button", "disabled"), True, False),
                   (Output("cmp-report-busy", "children"),
                    "Printing the PDF with headless Chromium (up to a minute)…", "")])
def _download_pdf(n_clicks, *picks):
    if not n_clicks:
        return no_update, no_update
    if review_report.chromium_path() is None:
        return no_update, review_report.PDF_NEEDS_CHROMIUM
    try:
        pair = _pair_from_picks(*picks)
        data = review_report.html_to_pdf(report_html(*pair))
    except review_report.PdfUnavailable as exc:
        return no_update, str(exc)
    except Exception as exc:  # noqa: BLE001
        return no_update, f"No PDF: {_error(exc)}"
    name = file_name(pair[0], pair[2], "pdf")
    return dcc.send_bytes(data, name, type="application/pdf"), f"PDF saved as {name}."


def compare_href(baseline_ref: str, candidate_ref: str | None = None) -> str:
    """The link to this page for two refs (``/compare?baseline=...&candidate=...``)."""
    q = f"baseline={quote(baseline_ref, safe=':')}"
    return f"/compare?{q}" + (f"&candidate={quote(candidate_ref, safe=':')}" if candidate_ref else "")


# registered after `layout` is defined: `app.main` imports this module once the app exists
dash.register_page(
    __name__, path="/compare", name="Compare", order=50, title="steerwing · compare",
    description=("Two wing designs side by side (weights, frequencies, margins, deflections, lift, flutter) "
                 "and the self-contained review report (HTML, PDF)."),
    layout=layout,
)
