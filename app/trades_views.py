"""The Trades page's results (:mod:`app.pages.trades`): the table's columns and rows, the
weight chart, the cached matrix run and the export files.

* :func:`columns` / :func:`table_rows` — the DataTable's columns (headers from
  :func:`engine.sizing.trade.header`: one unit each, the CSV's headers) and its display
  rows: ``yes`` / ``no`` for booleans, the screen's minus sign ``−`` (U+2212, what the
  table's number format and the chart draw) in text cells too, and the first column
  ``open``: an "Open in Design" link to ``/design?d=<the row's sized design>`` (the
  mechanism of the Optimise page's "Apply to Design page", :func:`app.designs.files.encode_design`);
* :func:`weight_figure` — the rows the table shows (filtered and sorted as on screen) as
  stacked bars: the skins, coloured by laminate (hatched: not converged or infeasible),
  and the spars, ribs and core on top, so that the bar is the structural weight;
* :func:`run_cached` — a matrix through a disk cache (:func:`store` / :func:`load`:
  a JSON file per table in ``<STEERWING_CACHE_DIR>/trades``): the key
  is ``trade-matrix/<engine tag>/<matrix hash>`` (:func:`app.cache.engine_tag`,
  :func:`engine.sizing.trade.matrix_hash`), so an identical matrix, by any user or
  worker, is computed once per engine version; a matrix with a failed case
  (``error: ...``) is not stored.  :func:`cached` alone is the page's check before a
  job starts: a Run whose matrices are all in the cache is answered in the request;
  with ``STEERWING_REDIS_URL`` set, the matrix runs on the Celery workers
  (:func:`engine.cluster.run_matrix`, one task per case, README "Running on several
  machines") and the tables are kept in the shared Redis cache
  (:class:`app.cache.RedisStore`, as JSON) under the same key, so that a table that a
  worker on another machine computed is the web server's hit;
* :func:`export` — the CSV (UTF-8 with a byte-order mark, the header block above the
  table) or the JSON (with the sized designs) under :func:`engine.sizing.trade.file_stem`.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import re
import tempfile
import time
from pathlib import Path

import dash
import plotly.graph_objects as go
from dash import dcc
from dash.dash_table.Format import Format, Scheme

import engine.cluster
import engine.sizing.trade as T
from app import cache, settings
from app.components import empty_figure as _empty_figure
from app.designs import files
from app.validate import ANY, ListOf, Maybe, Obj

log = logging.getLogger(__name__)

FAMILIES = ("UD", "UDrot", "VAT")
LAMINATE_COLORS = {"UD": "#1d5f8a", "UDrot": "#e07b39", "VAT": "#2e8b57"}
SUBSTRUCTURE_COLOR = "#b8c2cc"
#: the link column (screen only: not in the CSV)
OPEN = "open"
OPEN_HEADER = "Sized design"
OPEN_TEXT = "Open in Design"
MAX_CASES = 60
#: the row store (``trade-store``): one object per case, keyed by the table's columns
ROWS = ListOf(Obj({c: ANY for c in T.COLUMNS}, extra=True), max_items=10 * MAX_CASES)
#: the metadata store (``trade-meta``): :func:`engine.sizing.trade.metadata`
META = Maybe(Obj({k: ANY for k in T.META_LABELS}, extra=True))
#: the rows the table shows (``derived_virtual_data``)
SHOWN = ListOf(Obj({}, extra=True), max_items=10 * MAX_CASES)
CACHE_PREFIX = "trade-matrix"
_SIGNED = re.compile(r"(?<![\w.])-(?=\.?\d)")


def label(column: str) -> str:
    """The header of a table column, with its unit: ``"Skin weight (lb)"``."""
    return OPEN_HEADER if column == OPEN else T.header(column)


def columns(rows=()) -> list[dict]:
    """The DataTable's columns for ``rows`` (their angle-of-attack columns included)."""
    out = [{"id": OPEN, "name": OPEN_HEADER, "type": "text", "presentation": "markdown"}]
    for c in T.columns(rows):
        col = {"id": c, "name": label(c)}
        if c in T.TEXT:
            col["type"] = "text"
        else:
            col["type"] = "numeric"
            if c not in T.INTEGER:
                col["format"] = Format(precision=4, scheme=Scheme.decimal_or_exponent)
        out.append(col)
    return out


def screen_text(text: str) -> str:
    """Text with its signed numbers' ``-`` as the screen's ``−``: ``"-45: 23.8 lb
    (-35.6/-44.6)"`` -> ``"−45: 23.8 lb (−35.6/−44.6)"`` (hyphens in words and labels such
    as ``UD-1L`` stay)."""
    return _SIGNED.sub(T.MINUS, text)


def design_href(design) -> str | None:
    """``/design?d=<token>`` of a sized design (the Optimise page's link), None when there
    is none or the link would be too long."""
    if not isinstance(design, dict):
        return None
    try:
        token = files.encode_design(design)
    except (TypeError, ValueError):
        return None
    if len(token) > files.MAX_TOKEN_CHARS:
        return None
    try:
        path = dash.get_relative_path("/design")
    except Exception:  # noqa: BLE001 - no app (unit tests): the root path
        path = "/design"
    return f"{path}?d={token}"


def table_rows(rows: list[dict]) -> list[dict]:
    """The display rows of stored rows (see the module)."""
    rows = [r for r in rows or [] if isinstance(r, dict)]
    cols = T.columns(rows)
    out = []
    for r in rows:
        row = {}
        for c in cols:
            v = r.get(c)
            if isinstance(v, bool):
                v = "yes" if v else "no"
            elif isinstance(v, str):
                v = screen_text(v)
            elif isinstance(v, float) and not math.isfinite(v):
                v = None
            row[c] = v
        href = design_href(r.get("design"))
        row[OPEN] = f"[{OPEN_TEXT}]({href})" if href else ""
        out.append(row)
    return out


def empty_figure(text="Run a matrix to compare the weights") -> go.Figure:
    return _empty_figure(text, height=360)


def _num(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def _ok(v) -> bool:
    return v is True or v == "yes"


def weight_figure(rows: list[dict], filtered: bool = False) -> go.Figure:
    """Stacked bars per case in the rows' order: the skins coloured by laminate, the
    substructure (spars, ribs, core) on top; the bar's top is the structural weight.
    ``filtered``: the rows are the table's filtered ones (said in the title)."""
    rows = [r for r in rows or [] if isinstance(r, dict) and _num(r.get("weight_total_lb")) is not None]
    if not rows:
        return empty_figure("No case matches the table's filter" if filtered else "No weights yet")
    fig = go.Figure()
    cases = [str(r.get("case")) for r in rows]
    lams = [str(r.get("laminate")) for r in rows]
    for lam in [f for f in FAMILIES if f in lams] + sorted(set(lams) - set(FAMILIES)):
        sel = [r for r in rows if str(r.get("laminate")) == lam]
        fig.add_trace(go.Bar(
            name=f"{lam} skins", x=[str(r.get("case")) for r in sel], y=[_num(r["weight_total_lb"]) for r in sel],
            marker_color=LAMINATE_COLORS.get(lam, "#7b8794"),
            marker_pattern_shape=["" if _ok(r.get("converged")) and _ok(r.get("feasible")) else "/" for r in sel],
            customdata=[[r.get("n_layers"), r.get("constraints"), r.get("n_spars"), r.get("n_ribs"),
                         "converged" if _ok(r.get("converged")) else "NOT converged"] for r in sel],
            hovertemplate=("case %{x}: skins %{y:.1f} lb<br>%{customdata[0]} layer(s), %{customdata[1]}<br>"
                           "%{customdata[2]} spars, %{customdata[3]} ribs<br>%{customdata[4]}"
                           "<extra>" + lam + "</extra>")))
    sub = [(str(r.get("case")), _num(r.get("weight_structure_lb")), _num(r.get("weight_total_lb")), r)
           for r in rows]
    sub = [(c, w, s, r) for c, w, s, r in sub if w is not None]
    if sub:
        fig.add_trace(go.Bar(
            name="spars, ribs, core", x=[c for c, *_ in sub], y=[w - s for _, w, s, _ in sub],
            marker_color=SUBSTRUCTURE_COLOR,
            customdata=[[w, _num(r.get("weight_spars_lb")), _num(r.get("weight_ribs_lb")), r.get("n_spars")]
                        for _, w, _, r in sub],
            hovertemplate=("case %{x}: structure %{customdata[0]:.1f} lb<br>spars (%{customdata[3]}) "
                           "%{customdata[1]:.1f} lb, ribs %{customdata[2]:.1f} lb<extra></extra>")))
    title = "Structural weight per case: skins by laminate + spars, ribs and core"
    if filtered:
        title += f" (the table's filter: {len(rows)} case{'s' if len(rows) != 1 else ''})"
    fig.update_layout(template="plotly_white", height=360, margin=dict(l=60, r=20, t=70, b=50),
                      barmode="stack", title=dict(text=title, font=dict(size=13), x=0, xanchor="left"),
                      legend=dict(orientation="h", yanchor="bottom", y=1.0, x=0),
                      xaxis=dict(title="case", type="category", categoryorder="array", categoryarray=cases),
                      yaxis=dict(title="weight (lb)", separatethousands=True))
    return fig


# -------------------------------------------------------------------------- cache

#: at most this many tables are kept (the least recently stored go first); a table of
#: 18 rows with their sized designs is about 100 kB
TRADE_CACHE_FILES = 500


def trade_cache_dir() -> Path:
    """``<STEERWING_CACHE_DIR>/trades``: one JSON file per table (:func:`store`)."""
    return settings.load().cache_dir / "trades"


def _entry(key: str) -> Path:
    return trade_cache_dir() / (hashlib.sha256(key.encode("utf-8")).hexdigest() + ".json")


def _shared():
    """The shared Redis cache (:class:`app.cache.RedisStore`) when the app's cache is one,
    else None (the JSON files of :func:`trade_cache_dir`)."""
    store = cache.get_cache()
    return store if isinstance(store, cache.RedisStore) else None


def load(key: str):
    """The value stored under ``key`` (None: none)."""
    shared = _shared()
    if shared is not None:
        return shared.get(key)
    try:
        data = json.loads(_entry(key).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    return data.get("value") if isinstance(data, dict) and data.get("key") == key else None


def store(key: str, value) -> None:
    """Store ``value`` (JSON) under ``key``: written to a temporary file and renamed into
    place, so that every process sees the whole table or none of it.

    Why files and not a diskcache (sqlite) like :mod:`app.cache`: the rows are written
    by the background job, a process forked from the server, and sqlite connections do
    not survive a fork.  Measured: rows a job stored through :func:`app.cache.get_cache`
    (a new connection beside the inherited one) stayed invisible to the server until
    every process had closed the database, and through the inherited connection (as
    Dash's ``DiskcacheManager`` does) the server's next check still missed them in 2
    of 6 reruns.  A rename is atomic for every process.  In the shared Redis cache: one
    ``SET`` of the JSON (atomic too), expiring after :data:`app.cache.REDIS_EXPIRE_S`."""
    shared = _shared()
    if shared is not None:
        shared.set(key, json.loads(json.dumps(value, allow_nan=False, ensure_ascii=False)))
        return
    folder = trade_cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"key": key, "value": value}, allow_nan=False, ensure_ascii=False)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".json")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, _entry(key))
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    files = sorted(folder.glob("*.json"), key=lambda f: f.stat().st_mtime)
    for old in files[:-TRADE_CACHE_FILES]:
        with contextlib.suppress(OSError):
            old.unlink()


def plain(v):
    """``v`` in plain JSON types (numpy scalars as numbers, non-finite numbers as None)."""
    if isinstance(v, bool) or v is None or isinstance(v, (str, int)):
        return v
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    try:  # numpy scalars
        return plain(v.item())
    except AttributeError:
        return str(v)


def cache_key(matrix: dict) -> str:
    """``trade-matrix/<engine tag>/<matrix hash>``."""
    return f"{CACHE_PREFIX}/{cache.engine_tag()}/{T.matrix_hash(matrix)}"


def cached(matrix: dict) -> tuple[list[dict], dict] | None:
    """``(rows, info)`` of an identical matrix from the cache (see :func:`run_cached`), or
    None (not there, or the cache cannot be read)."""
    try:
        key = cache_key(matrix)
        hit = load(key)
    except Exception:  # noqa: BLE001 - an unreadable cache (or matrix) is a miss
        log.exception("could not read a trade matrix from the cache")
        return None
    if isinstance(hit, dict) and isinstance(hit.get("rows"), list):
        return [dict(r) for r in hit["rows"]], {"from_cache": True, "computed": hit.get("computed"),
                                                "seconds": hit.get("seconds")}
    return None


def run_cached(matrix: dict, processes: int, progress=None) -> tuple[list[dict], dict]:
    """``(rows, info)`` of a matrix: from the cache when an identical matrix was run by
    this engine (``info["from_cache"]``), else computed by
    :func:`engine.sizing.trade.run_matrix` (``progress`` after each row) and stored.
    ``info``: ``from_cache``, ``computed`` (UTC, when the rows were computed) and
    ``seconds`` (the computation's, not the cache read's).

    With ``STEERWING_REDIS_URL`` set the cases run on the Celery workers of that Redis
    (:func:`engine.cluster.run_matrix`; ``processes`` does not apply: the workers' count
    does) and ``info["workers"]`` names the workers that consumed the cases."""
    hit = cached(matrix)
    if hit is not None:
        return hit
    key = cache_key(matrix)
    t0 = time.perf_counter()
    redis_url = settings.load().redis_url
    ran: dict = {}
    if redis_url:
        table = engine.cluster.run_matrix(matrix, redis_url, progress=progress, info=ran)
    else:
        table = T.run_matrix(matrix, processes=processes, progress=progress)
    rows = [plain(dict(r)) for r in table]
    info = {"from_cache": False, "computed": (table.meta or {}).get("computed"),
            "seconds": time.perf_counter() - t0}
    if ran.get("workers"):
        info["workers"] = ran["workers"]
    if not any(str(r.get("message") or "").startswith("error:") for r in rows):
        try:
            store(key, {"rows": rows, "computed": info["computed"], "seconds": info["seconds"]})
        except Exception:  # noqa: BLE001 - a full or read-only disk must not cost the rows
            log.exception("could not store %s in the cache", key)
    return rows, info


def metadata(matrices: list[dict], label: str, computed: str | None = None) -> dict:
    """The table's :func:`engine.sizing.trade.metadata`, with the app's engine tag."""
    return T.metadata(matrices, label=label, engine_tag=cache.engine_tag(), computed=computed)


# ------------------------------------------------------------------------- export

def export(rows: list[dict], meta: dict | None, kind: str = "csv") -> dict:
    """The ``dcc.Download`` data of the table as CSV or JSON, named after its metadata."""
    stem = T.file_stem(meta)
    if kind == "json":
        text = json.dumps(T.to_json(rows, meta), indent=1, ensure_ascii=False, allow_nan=False, default=str)
        return dcc.send_string(text, f"{stem}.json", type="application/json")
    return dcc.send_string("\ufeff" + T.to_csv(rows, meta), f"{stem}.csv", type="text/csv")
