"""Trade matrices: many sizing cases of one wing, in parallel processes, as a table.

A matrix file (JSON)::

    {"name": "...", "design": "business-jet" | {a wing design},
     "order": 8, "nt": [3, 3], "load_factors": [2.5, -1.0], "processes": 2,
     "aero_loads": "rigid" | "elastic", "alpha_cases": [4.0], "lift_factor": 2.5,
     "defaults": {...SizingOptions fields...},
     "cases": [{"case": "1a", "family": "UD", "n_layers": 1, "ply_percent": [60, 30, 10],
                "constraints": ["strain"]}, ...]}

`constraints` switches the optional constraint groups: "strain", "flutter" (the
frequency-separation surrogate), "flutter_speed" (the p-k flutter speed V_f >= m V_D,
`engine.sizing.flutter_speed`; its settings in `defaults` or as the keys
`flutter_margin`, `dive_speed_ft_s`), "ply_percent"
(bounds from `ply_percent_bounds`, default [0.1, 0.6]), "buckling", "curvature",
"ply_drop", "lift" (with `alpha_cases` and `lift_factor`: the fixed-alpha cases must
lift n W / 2; `lift_factor` alone also switches it on).  The rows' `max_flutter_speed`
(g = 1 - V_f / (m V_D)) and `flutter_speed_ft_s` (V_f) are the independent re-analysis'
(with the constraint, or with `verify_flutter_speed` in `defaults`; empty otherwise).  `aero_loads` chooses rigid
(fixed) or elastic (coupled, solved at every design) lattice loads for the trimmed
`load_factors` and the `alpha_cases`.  `spars` / `ribs` objects override the design's substructure (e.g.
{"count": 3} puts three evenly spaced spars instead of the design's).  The preset `henson-table-6-3` is the dissertation's Table 6-3: six laminate
configurations (UD, UDrot, VAT; one layer at 60/30/10 or four layers with +-45 linked)
times three constraint sets (a: strain; b: + flutter; c: + ply percentages).

The table (:func:`run_matrix`, a :class:`TradeTable`: the rows and their
:func:`metadata`): per case the spar and rib counts and the weights of the skins
(``weight_total_lb``: both skins, what the sizing minimises), spars, ribs and core and
their sum, the structural weight of the sized design (``weight_structure_lb``: what
``engine.run`` reports for it); the constraint maxima; the angle of attack of every
aerodynamic case as a numeric column of its own (:func:`alpha_column`); and, in the JSON
only, the sized design file (``design``, named after its row).  :func:`header` gives each
column's header with its unit once, the same on the app's screen and in the CSV;
:func:`to_csv` writes a header block (matrix, design, Ritz order, loads, spars, ribs,
engine version, matrix hash, date) above the table, :func:`to_json` the same as
``meta``; :func:`file_stem` names the files after the design, the matrix, the date and
the hash; :func:`matrix_hash` is what an identical matrix shares (the app's cache key).
"""
from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import io
import json
import math
import os
import re
import time
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path

from ..design import SpecError, from_dict
from ..design.files import design_hash
from ..design.matrix import check_matrix
from ..design.presets import load_design
from ..structures.from_design import build_model
from ..structures.weight import weight_breakdown
from ..threads import limited
from ..version import __version__
from .driver import optimize
from .options import SizingOptions
from .responses import aero_cases
from .variables import SIZED_NOTE

CONSTRAINT_SWITCHES = ("strain", "flutter", "flutter_speed", "ply_percent", "buckling", "curvature", "ply_drop",
                       "lift")
#: the table's columns, in order; the angle of attack of each aerodynamic case is a
#: column of its own (:func:`alpha_column`), after ``ALPHA_AFTER`` (:func:`columns`)
COLUMNS = ["case", "laminate", "n_layers", "n_spars", "n_ribs", "variables", "constraints", "aero_loads",
           "weight_upper_lb", "weight_lower_lb", "weight_total_lb", "weight_spars_lb", "weight_ribs_lb",
           "weight_core_lb", "weight_structure_lb", "max_strain", "max_flutter", "max_flutter_speed",
           "flutter_speed_ft_s", "max_buckling", "max_lift",
           "max_curvature", "max_linear", "min_buckling_factor", "active",
           "starts", "panel_order", "iterations", "time_s", "converged", "feasible", "message"]
ALPHA_AFTER = "min_buckling_factor"
UNITS = {"weight_upper_lb": "lb", "weight_lower_lb": "lb", "weight_total_lb": "lb", "weight_spars_lb": "lb",
         "weight_ribs_lb": "lb", "weight_core_lb": "lb", "weight_structure_lb": "lb", "time_s": "s", "flutter_speed_ft_s": "ft/s"}
#: the header text of each column (the unit follows in parentheses, :func:`header`): the
#: same on screen and in the CSV
LABELS = {
    "case": "Case", "laminate": "Laminate", "n_layers": "Layers", "n_spars": "Spars", "n_ribs": "Ribs",
    "variables": "Variables", "constraints": "Constraints", "aero_loads": "Aero loads",
    "weight_upper_lb": "Upper skin weight", "weight_lower_lb": "Lower skin weight",
    "weight_total_lb": "Skin weight", "weight_spars_lb": "Spar weight", "weight_ribs_lb": "Rib weight",
    "weight_core_lb": "Core weight", "weight_structure_lb": "Structural weight",
    "max_strain": "max g strain", "max_flutter": "max g flutter",
    "max_flutter_speed": "max g flutter speed", "flutter_speed_ft_s": "Flutter speed V_f",
    "max_buckling": "max g buckling", "max_lift": "max g lift",
    "max_curvature": "max g curvature", "max_linear": "max g linear",
    "min_buckling_factor": "Min buckling factor",
    "active": "Active", "starts": "Starts (θ0: weight lb, angles deg)", "panel_order": "Panel order",
    "iterations": "Iterations", "time_s": "Time", "converged": "Converged",
    "feasible": "Feasible", "message": "Message",
}
#: the text columns (every other column, the angles of attack included, is a number)
TEXT = {"case", "laminate", "constraints", "aero_loads", "active", "starts", "converged", "feasible", "message"}
#: the whole-number columns
INTEGER = {"n_layers", "n_spars", "n_ribs", "variables", "panel_order", "iterations"}
#: the minus sign of the screen (numbers and signed values in text); the CSV and JSON
#: keep ASCII "-", which spreadsheets and programs read as a number
MINUS = "\u2212"
#: the keys of the metadata block (:func:`metadata`) and their labels in the CSV
META_LABELS = {"matrix": "Matrix", "matrix_title": "Matrix title", "design": "Design",
               "design_name": "Design name", "order": "Ritz order", "thickness_order": "Thickness order",
               "loads": "Loads", "spars": "Spars", "ribs": "Ribs", "cases": "Cases",
               "engine": "Engine", "engine_tag": "Engine tag", "matrix_hash": "Matrix hash",
               "computed": "Computed (UTC)"}
#: the encoding of the CSV file: UTF-8 with a byte-order mark, so that a spreadsheet
#: (Excel) reads the headers' α, θ and − as UTF-8
CSV_ENCODING = "utf-8-sig"
_NUM_TAG = r"[pm][0-9_]+(?:e[pm][0-9]+)?"
_ALPHA = re.compile(rf"alpha_(?:at_(?P<n>{_NUM_TAG})g|fixed_(?P<a>{_NUM_TAG}))_deg")


def _tag(v: float) -> str:
    """A signed number as identifier text: +2.5 -> ``p2_5``, -1 -> ``m1``."""
    return f"{float(v):+g}".replace("+", "p").replace("-", "m").replace(".", "_")


def _untag(s: str) -> float:
    return float(s.replace("p", "+").replace("m", "-").replace("_", "."))


def alpha_column(load_factor: float | None = None, alpha_deg: float | None = None) -> str:
    """The column of an aerodynamic case's angle of attack (deg): ``alpha_at_p2_5g_deg``
    for the case trimmed at +2.5 g, ``alpha_fixed_p4_deg`` for a fixed 4 deg case."""
    if load_factor is not None:
        return f"alpha_at_{_tag(load_factor)}g_deg"
    return f"alpha_fixed_{_tag(alpha_deg)}_deg"


def is_alpha_column(column: str) -> bool:
    return isinstance(column, str) and _ALPHA.fullmatch(column) is not None


def unit(column: str) -> str | None:
    """The unit of a column (None: none)."""
    return "deg" if is_alpha_column(column) else UNITS.get(column)


def signed(v: float) -> str:
    """``+2.5`` / ``−1``: a signed number with the screen's minus sign."""
    return f"{v:+g}".replace("-", MINUS)


def header(column: str) -> str:
    """The header of a column with its unit, once: ``"Skin weight (lb)"``, ``"α at +2.5 g
    (deg)"``.  The screen's table and the CSV use it alike."""
    m = _ALPHA.fullmatch(column) if isinstance(column, str) else None
    if m and m["n"]:
        text = f"α at {signed(_untag(m['n']))} g"
    elif m:
        text = f"α of the {signed(_untag(m['a']))}° case"
    else:
        text = LABELS.get(column, str(column).replace("_", " "))
    u = unit(column)
    return f"{text} ({u})" if u else text


def columns(rows=()) -> list[str]:
    """The columns of a table: :data:`COLUMNS` with the angle-of-attack columns of the rows
    (in the order they first appear) after ``ALPHA_AFTER``."""
    alphas: list[str] = []
    for r in rows or ():
        if isinstance(r, Mapping):
            alphas += [k for k in r if is_alpha_column(k) and k not in alphas]
    i = COLUMNS.index(ALPHA_AFTER) + 1
    return COLUMNS[:i] + alphas + COLUMNS[i:]


class TradeTable(list):
    """The rows of a matrix (a list) with its :func:`metadata` as ``meta``, which
    :func:`to_csv`, :func:`to_json` and :func:`write_outputs` write along."""

    def __init__(self, rows=(), meta: dict | None = None):
        super().__init__(rows)
        self.meta = meta


def _options(matrix: dict, case: dict):
    cons = case.get("constraints", ["strain"])
    bad = [c for c in cons if c not in CONSTRAINT_SWITCHES]
    if bad:
        raise SpecError(f"cases[{case.get('case')}].constraints", bad[0], f"one of {', '.join(CONSTRAINT_SWITCHES)}")
    kw = dict(matrix.get("defaults", {}))
    kw.update(family=case.get("family", "VAT"), n_layers=int(case.get("n_layers", 4)),
              nt=tuple(matrix.get("nt", (3, 3))), load_factors=tuple(case.get("load_factors", matrix.get("load_factors", ()))),
              use_design_loads=bool(matrix.get("use_design_loads", not matrix.get("load_factors"))),
              strain="strain" in cons, flutter="flutter" in cons, buckling="buckling" in cons,
              flutter_speed="flutter_speed" in cons,
              curvature=("curvature" in cons) or case.get("family") == "VAT",
              ply_percent_bounds=tuple(matrix.get("ply_percent_bounds", (0.1, 0.6))) if "ply_percent" in cons else None)
    if "ply_percent" in case:
        kw["ply_percent"] = tuple(case["ply_percent"])
    if "ply_drop" in cons:
        kw["ply_drop"] = float(matrix.get("ply_drop_rate", 0.02))
    for key in ("aero_loads", "alpha_cases", "lift_factor", "gauge", "t_min", "strain_skins", "flutter_margin",
                "dive_speed_ft_s"):
        v = case.get(key, matrix.get(key))
        if v is not None:
            kw[key] = tuple(float(a) for a in v) if key == "alpha_cases" else (tuple(v) if key == "strain_skins" else v)
    if "starts" in case or "starts" in matrix:              # null: the design's own path only
        v = case.get("starts", matrix.get("starts"))
        kw["starts"] = None if v is None else tuple(float(a) for a in v)
    kw["start_processes"] = 1                               # the cases already run in parallel
    if "lift" in cons and kw.get("lift_factor") is None:
        raise SpecError(f"cases[{case.get('case')}].lift_factor", None, "the load factor of the lift requirement")
    return SizingOptions(**kw)


def _design(matrix: dict) -> dict:
    d = matrix.get("design", "business-jet")
    if isinstance(d, str):
        d = load_design(d)
    d = json.loads(json.dumps(d))
    if "order" in matrix:
        d["order"] = int(matrix["order"])
    for member in ("spars", "ribs"):        # substructure overrides, e.g. {"count": 3}
        if member in matrix:
            m = dict(d["structure"].get(member) or {})
            m.update(matrix[member])
            if "count" in matrix[member] and "positions" not in matrix[member]:
                m.pop("positions", None)
            d["structure"][member] = m
    return d


def _matrix_label(matrix: Mapping) -> str:
    name = matrix.get("name")
    return name if isinstance(name, str) and name.strip() else "trade matrix"


def _members(design) -> tuple[int, int]:
    """(spars, ribs) of a parsed wing design (0 for a core or solid wing)."""
    st = design.structure
    return (st.spars.count if st.spars is not None else 0), (st.ribs.count if st.ribs is not None else 0)


def _label_design(design: dict, matrix: Mapping, case, what: str) -> dict:
    """The sized design named after its row: ``"<design> · sized: <matrix>, case <case>"``,
    with notes that say how it was sized (the preset's notes would describe the
    preset's skins, and its spars before a substructure override)."""
    base = str(design.get("name", "wing")).split(" · sized: ")[0]
    base = base[:-len(" (sized)")] if base.endswith(" (sized)") else base
    return dict(design, name=f"{base} · sized: {_matrix_label(matrix)}, case {case}", notes=what)


def run_case(matrix: dict, case: dict) -> dict:
    """One row of the trade table (runs in a worker process): the sizing's weights,
    constraint maxima, angles of attack per aerodynamic case (:func:`alpha_column`),
    the structural weight of the sized design (skins, spars, ribs, core: the weight
    ``engine.run`` reports for it) with its spar and rib counts, and the sized design
    file itself (``design``, named after the row; in the JSON, not in the CSV)."""
    t0 = time.perf_counter()
    try:
        opts = _options(matrix, case)
        with limited(1):
            r = optimize(_design(matrix), opts)
            sized = from_dict(r.design)
            wb = weight_breakdown(build_model(sized))
    except Exception as exc:  # a failed case is a row that says so, not a crashed matrix
        return {"case": case.get("case"), "laminate": case.get("family"), "n_layers": case.get("n_layers"),
                "converged": False, "feasible": False, "message": f"error: {type(exc).__name__}: {exc}",
                "time_s": time.perf_counter() - t0}
    mx = r.constraints["max"]
    fv = r.constraints.get("flutter_speed_verified") or {}
    n_spars, n_ribs = _members(sized)
    aero = []
    for ac, a in zip(aero_cases(opts), r.constraints.get("aero") or []):
        aero.append({"column": alpha_column(ac.load_factor, ac.alpha_deg), "case": a["case"],
                     "alpha_deg": float(a["alpha_deg"]), "lift_lbf": float(a["lift_lbf"])})
    cons = "+".join(case.get("constraints", ["strain"]))
    verdict = "converged" if r.converged else ("infeasible" if not r.feasible else "NOT converged")
    notes = (f"{SIZED_NOTE} {__version__} in the trade matrix {_matrix_label(matrix)!r}, case {case.get('case')} "
             f"({opts.family}, {opts.n_layers} layer{'s' if opts.n_layers != 1 else ''}, {cons}; "
             f"Ritz order {sized.order}; {n_spars} spars, {n_ribs} ribs; loads: {_loads_text(matrix, case)}): "
             f"{verdict}, skins {r.weight:.2f} lb, structure {wb['total']:.2f} lb.")
    row = {"case": case.get("case"), "laminate": case.get("family"), "n_layers": case.get("n_layers"),
           "n_spars": n_spars, "n_ribs": n_ribs,
           "variables": len(r.x), "constraints": cons,
           "weight_upper_lb": float(r.weight_breakdown["upper"]), "weight_lower_lb": float(r.weight_breakdown["lower"]),
           "aero_loads": opts.aero_loads if (opts.load_factors or opts.alpha_cases) else None,
           "weight_total_lb": float(r.weight), "weight_spars_lb": wb["spars"], "weight_ribs_lb": wb["ribs"],
           "weight_core_lb": wb["core"] + wb["solid"], "weight_structure_lb": wb["total"],
           "max_strain": mx.get("strain"), "max_flutter": mx.get("flutter"),
           "max_flutter_speed": fv.get("g"), "flutter_speed_ft_s": fv.get("speed_ft_s"),
           "max_buckling": mx.get("buckling"), "max_lift": mx.get("lift"),
           "max_curvature": mx.get("curvature"), "max_linear": mx.get("linear"),
           "min_buckling_factor": r.constraints.get("buckling_min_factor")}
    row.update({a["column"]: a["alpha_deg"] for a in aero})
    row.update({"active": "+".join(r.active), "starts": _starts_text(r.starts), "panel_order": r.panel_order,
                "iterations": r.iterations, "time_s": r.seconds,
                "converged": r.converged, "feasible": r.feasible, "message": r.message,
                "angles": r.variables["angles"], "aero": aero,
                "design": _label_design(r.design, matrix, case.get("case"), notes)})
    return row


def _starts_text(starts: list) -> str | None:
    """Every start of a sizing after its short start stage: theta0 -> the weight (lb) of its
    design thickened to feasibility, and its angles theta0/theta1 (deg); `*` the chosen one."""
    if not starts:
        return None
    parts = []
    for s in starts:
        th = s["angles"].get("upper", next(iter(s["angles"].values())))
        parts.append(f"{s['theta0']:+g}: {s['weight_feasible']:.1f} lb ({th[0]:.1f}/{th[1]:.1f})"
                     + (" *" if s.get("chosen") else ""))
    return "; ".join(parts)


def _problem_key(matrix: dict, case: dict) -> str | None:
    """Cases that pose the same problem share one sizing: the options with what has no
    effect normalised away (ply-percentage bounds of a one-layer laminate, whose ply
    shares are fixed).  None when the case is invalid (it reports its own error)."""
    try:
        o = _options(matrix, case)
    except Exception:  # noqa: BLE001 - run_case reports it
        return None
    if o.n_layers == 1:
        o = replace(o, ply_percent_bounds=None)
    return repr(o)


def same_problem_row(matrix: dict, case: dict, row: dict) -> dict:
    """The row of ``case``, which poses the same problem as ``row``'s case (sized once): its
    own case name and constraints, no time of its own, the sized design relabelled."""
    out = dict(row, case=case.get("case"), time_s=0.0, constraints="+".join(case.get("constraints", ["strain"])),
               message=f"same problem as case {row['case']}: {row.get('message', '')}")
    if isinstance(row.get("design"), dict):
        out["design"] = _label_design(
            row["design"], matrix, case.get("case"),
            f"Same problem as case {row['case']} of the trade matrix {_matrix_label(matrix)!r} "
            f"(sized once): {row['design'].get('notes', '')}")
    return out


def run_matrix(matrix: dict, processes: int | None = None, progress=None) -> TradeTable:
    """Every case's row, in order, as a :class:`TradeTable` (its ``meta``: the matrix's
    :func:`metadata`).  Cases that pose the same problem (`_problem_key`) are sized
    once; their rows say so.  `progress(done, total, row)` after each row."""
    matrix = check_matrix(matrix)
    meta = metadata(matrix)
    cases = matrix["cases"]
    n = processes or int(matrix.get("processes", min(2, os.cpu_count() or 1)))
    keys = [_problem_key(matrix, c) for c in cases]
    first = {}
    for i, k in enumerate(keys):
        if k is not None:
            first.setdefault(k, i)
    unique = [i for i in range(len(cases)) if keys[i] is None or first[keys[i]] == i]
    rows = [None] * len(cases)
    done = 0

    def finish(i, row):
        nonlocal done
        rows[i] = row
        done += 1
        if progress:
            progress(done, len(cases), row)
        for j in range(len(cases)):
            if j != i and keys[j] is not None and keys[j] == keys[i] and rows[j] is None:
                rows[j] = same_problem_row(matrix, cases[j], row)
                done += 1
                if progress:
                    progress(done, len(cases), rows[j])

    if n <= 1:
        for i in unique:
            finish(i, run_case(matrix, cases[i]))
        return TradeTable(rows, meta)
    with ProcessPoolExecutor(max_workers=n) as ex:
        futs = {ex.submit(run_case, matrix, cases[i]): i for i in unique}
        for f in as_completed(futs):
            finish(futs[f], f.result())
    return TradeTable(rows, meta)


def _floats(v) -> list[float]:
    """The numbers of a list (or tuple); [] for anything else (the cases report a bad
    value themselves)."""
    try:
        return [float(x) for x in v] if isinstance(v, (list, tuple)) else []
    except (TypeError, ValueError):
        return []


def _loads_text(matrix: Mapping, case: Mapping | None = None) -> str:
    """The loads of a matrix (or of one case), as :func:`_options` reads them: ``"trimmed
    at +2.5 g, -1 g (rigid vortex-lattice loads)"``, ``"the design's load cases"``."""
    case = case or {}

    def get(key, default=None):
        return case.get(key, matrix.get(key, default))
    factors, alphas = _floats(get("load_factors")), _floats(get("alpha_cases"))
    parts = []
    if bool(matrix.get("use_design_loads", not matrix.get("load_factors"))):
        parts.append("the design's load cases")
    aero = []
    if factors:
        aero.append("trimmed at " + ", ".join(f"{n:+g} g" for n in factors))
    if alphas:
        aero.append("at fixed angles of attack " + ", ".join(f"{a:g} deg" for a in alphas))
    if aero:
        parts.append(" and ".join(aero) + f" ({get('aero_loads') or 'rigid'} vortex-lattice loads)")
    lift = _floats([get("lift_factor")])
    if lift:
        parts.append(f"lift requirement L >= n W / 2 at n = {lift[0]:g}")
    return "; ".join(parts) or "none"


def _canon(v):
    """JSON-ready ``v`` with every number a float (2 and 2.0 are the same matrix)."""
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, Mapping):
        return {str(k): _canon(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_canon(x) for x in v]
    return str(v)


#: matrix keys that do not change the rows: labels and the worker count
_NOT_IN_HASH = ("name", "notes", "processes")


def matrix_hash(matrix) -> str:
    """sha256 of the canonical matrix (or list of matrices): what the rows depend on.  The
    design enters as the hash of the design the cases size (:func:`_design`: the preset
    or design object with the matrix's order and substructure overrides, canonical,
    ``engine.design.design_hash``), every other key as sorted JSON with numbers as
    floats; the name, notes and process count do not enter.  With the engine's version
    it is the cache key of an identical matrix."""
    ms = [matrix] if isinstance(matrix, Mapping) else list(matrix)
    canon = []
    for m in ms:
        m = check_matrix(m)
        c = {k: _canon(v) for k, v in m.items() if k not in _NOT_IN_HASH + ("design", "order", "spars", "ribs")}
        try:
            c["design"] = design_hash(_design(m))
        except Exception:  # noqa: BLE001 - an invalid design: its text (every case reports the error)
            c["design"] = _canon({k: m.get(k) for k in ("design", "order", "spars", "ribs")})
        canon.append(c)
    text = json.dumps(canon, sort_keys=True, separators=(",", ":"), ensure_ascii=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def metadata(matrix, label: str | None = None, engine_tag: str | None = None,
             computed: str | None = None) -> dict:
    """What a trade table was computed from (the JSON's ``meta`` and the CSV's header
    block): the matrix (``label``, e.g. the preset's name, else the matrix's name) and its
    title, the design (preset name, else the design's name) and its name, the Ritz and
    thickness orders, the loads (text, and ``load_factors`` / ``alpha_cases`` /
    ``aero_loads`` / ``lift_factor`` / ``design_loads`` as values), the spar and rib counts,
    the number of cases, the engine version (and ``engine_tag``, the app's digest of the
    engine source), the :func:`matrix_hash` and when it was computed (UTC).  ``matrix`` may
    be a list of matrices (a sweep over spar counts: one per count)."""
    ms = [check_matrix(m) for m in ([matrix] if isinstance(matrix, Mapping) else list(matrix))]
    if not ms:
        raise SpecError("matrix", ms, "at least one trade matrix")
    m0 = ms[0]
    src = m0.get("design", "business-jet")
    counts, design_name, order, case_names = [], None, m0.get("order"), []
    for m in ms:
        try:
            d = _design(m)
            parsed = from_dict(d)
        except Exception:  # noqa: BLE001 - an invalid design: its cases say why
            continue
        design_name = design_name or parsed.name
        order = order if order is not None else parsed.order
        case_names = case_names or [c.name for c in parsed.load_cases]
        counts.append(_members(parsed))

    def listing(values):
        out = []
        for v in values:
            if v not in out:
                out.append(v)
        return ", ".join(str(v) for v in out)
    nt = m0.get("nt", (3, 3))
    lf = _floats(m0.get("load_factors"))
    loads = _loads_text(m0)
    if case_names and loads.startswith("the design's load cases"):
        loads = loads.replace("the design's load cases", f"the design's load cases ({', '.join(case_names)})", 1)
    return {
        "matrix": label or _matrix_label(m0), "matrix_title": m0.get("name"),
        "design": src if isinstance(src, str) else design_name, "design_name": design_name,
        "order": order, "thickness_order": " x ".join(str(n) for n in nt) if isinstance(nt, (list, tuple)) else nt,
        "loads": loads, "load_factors": lf,
        "alpha_cases": _floats(m0.get("alpha_cases")),
        "aero_loads": (m0.get("aero_loads") or "rigid") if (lf or m0.get("alpha_cases")) else None,
        "lift_factor": m0.get("lift_factor"),
        "design_loads": bool(m0.get("use_design_loads", not m0.get("load_factors"))),
        "spars": listing(c[0] for c in counts), "ribs": listing(c[1] for c in counts),
        "cases": sum(len(m["cases"]) for m in ms),
        "engine": f"steerwing {__version__}", "engine_tag": engine_tag,
        "matrix_hash": matrix_hash(ms), "computed": computed or _now(),
    }


def _slug(text, limit: int = 40) -> str:
    s = re.sub(r"[^A-Za-z0-9]+", "-", str(text or "")).strip("-").lower()
    return s[:limit].rstrip("-") or "x"


def file_stem(meta: Mapping | None) -> str:
    """A file name (without suffix) that says what the table is:
    ``<design>_<matrix>_<date>_<hash8>``, e.g.
    ``business-jet_henson-table-6-3_2025-01-31_3fa2b1c0`` (``trade-table`` without
    metadata)."""
    if not isinstance(meta, Mapping):
        return "trade-table"
    date = str(meta.get("computed") or "")[:10]
    if not re.fullmatch(r"\d{4}-\d{2}-\d{2}", date):
        date = _now()[:10]
    h = str(meta.get("matrix_hash") or "")
    h = h[:8] if re.fullmatch(r"[0-9a-f]{8,64}", h) else "nohash"
    return "_".join([_slug(meta.get("design"), 30), _slug(meta.get("matrix"), 40), date, h])


def _cell(v):
    """A CSV cell; text neutralised against spreadsheet formula injection (and a
    leading ``#``, which would read as a line of the header block)."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, float):
        return f"{v:.7g}"
    s = str(v)
    if s and s[0] in "=+-@#\t\r" and not _is_number(s):
        s = "'" + s
    return s


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def _meta_of(rows, meta):
    return meta if meta is not None else getattr(rows, "meta", None)


def to_csv(rows: list[dict], meta: Mapping | None = None) -> str:
    """The table as CSV text (without the byte-order mark that :data:`CSV_ENCODING`
    adds to a file): the header block, an empty line, the header row (:func:`header`:
    the screen's headers, one unit each) and a row per case.

    The header block (``meta``, else the rows' own, :class:`TradeTable`) is one line per
    :data:`META_LABELS` entry, each two cells, ``# <label>`` and the value, after a first
    line that says how many lines precede the table: a spreadsheet shows them as a
    labelled block above the table (the empty line keeps them out of the table's sort
    and filter range), a program skips the lines starting with ``#`` (or that many
    lines: ``pandas.read_csv(path, skiprows=N)``; :func:`read_csv`).  Numbers use ASCII
    ``-`` so that a spreadsheet reads them as numbers."""
    cols = columns(rows)
    meta = _meta_of(rows, meta)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if isinstance(meta, Mapping):
        keys = [k for k in META_LABELS if meta.get(k) not in (None, "")]
        n = len(keys) + 2
        w.writerow(["# steerwing trade table",
                    f"the {n} lines above the column headers describe the run (these, starting with #, "
                    f"and an empty line): skip them to read the table, e.g. pandas.read_csv(path, skiprows={n})"])
        for k in keys:
            w.writerow([f"# {META_LABELS[k]}", _cell(meta[k])])
        w.writerow([])
    w.writerow([header(c) for c in cols])
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in cols])
    return buf.getvalue()


def read_csv(text: str) -> tuple[dict, list[dict]]:
    """``(header block, rows)`` of :func:`to_csv` text (or a file's text read with
    :data:`CSV_ENCODING`): the block by label, the rows by header, all values text."""
    lines = text.lstrip("\ufeff").splitlines()
    meta = {}
    for rec in csv.reader(line for line in lines if line.startswith("#")):
        if len(rec) >= 2:
            meta[rec[0].lstrip("# ").strip()] = rec[1]
    rows = list(csv.DictReader(line for line in lines if line and not line.startswith("#")))
    return meta, rows


def _jsonable(v):
    if isinstance(v, bool) or v is None or isinstance(v, (str, int)):
        return v
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    try:  # numpy scalars
        return _jsonable(v.item())
    except AttributeError:
        return str(v)


def to_json(rows: list[dict], meta: Mapping | None = None) -> dict:
    """The table as a JSON object: ``meta`` (:func:`metadata`), ``columns``, ``headers``
    and ``units`` of the columns, and the full rows (each with its aerodynamic cases,
    ``aero``, and its sized design file, ``design``); non-finite numbers are null."""
    cols = columns(rows)
    return {"meta": _jsonable(_meta_of(rows, meta)), "columns": cols, "headers": {c: header(c) for c in cols},
            "units": {c: unit(c) for c in cols if unit(c)}, "rows": _jsonable(list(rows))}


def write_outputs(rows: list[dict], out_prefix, meta: Mapping | None = None) -> tuple[Path, Path]:
    """``<out_prefix>.csv`` (:func:`to_csv`, :data:`CSV_ENCODING`) and ``.json``
    (:func:`to_json`)."""
    p = Path(out_prefix)
    csv_path, json_path = p.with_suffix(".csv"), p.with_suffix(".json")
    csv_path.write_text(to_csv(rows, meta), encoding=CSV_ENCODING)
    json_path.write_text(json.dumps(to_json(rows, meta), indent=1, ensure_ascii=False, allow_nan=False),
                         encoding="utf-8")
    return csv_path, json_path
