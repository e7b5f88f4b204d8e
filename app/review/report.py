"""The review report: one self-contained HTML file (opens offline: plotly's JS is inlined
once, no ``src`` or ``href`` points at the network) of one wing design, or of a baseline
and a candidate with their comparison, and its PDF through headless Chromium.

Per design (:class:`Subject`) the report has the sections (``data-section`` names)

* ``design-file`` — the design file, pretty-printed JSON;
* ``planform`` — the plan view (outline, spars, ribs, skin panels, tow paths) and the
  planform and substructure numbers (in, in², deg);
* ``weights`` — the weight breakdown (lb, half wing), figure and table;
* ``modes`` — the natural frequencies (Hz) with the engine's mode labels, and mode 1 in 3D;
* ``margins`` — the governing margin (–, allowable / actual − 1; kind, case, where), the
  lowest strain and buckling margins per load case, and the margin maps (strain margin of
  the critical layer, panel buckling margins of both skins) of the critical case;
* ``deflection`` — tip deflection (in) and twist (deg) per load case, the static
  deflection map of the first case;
* ``lift`` — the lift distribution (rigid and elastic) and its numbers (CL, angles in deg,
  lift in lbf), or why there is none;
* ``flutter`` — V-g of the flutter sweep and the flutter / divergence speeds (ft/s), when
  the result has one;
* ``sizing`` — the sizing label, verdict, active constraints, options and the iteration
  history (weight in lb, max constraint values g, time in s) with its figure, when the
  design is a sized result with sizing information;

then ``verification`` (the verification results given, when given) and ``comparison``
(the differences table and the overlaid figures, when given).  The title names the
design(s); the header gives the generation time (UTC) and the engine version
(:func:`app.cache.engine_tag`).  Figure downloads (the modebar camera) are named after
the design (``<design-slug>-<figure>.svg``).

The figures are :mod:`app.wing_figures`' builders and :mod:`app.review.figures`' overlays
(no physics and no figure code of their own here, except the small sizing-history plot).
"""
from __future__ import annotations

import datetime as _dt
import html
import json
import os
import re
import shutil
import subprocess
import tempfile
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import plotly.graph_objects as go
import plotly.io as pio

from app import cache as _cache
from app.review import figures as review_figures
from app.review.compare import Comparison, _num, fmt_difference, fmt_percent, fmt_value, governing_where, skin_of
from app.wing_figures import flutter as wf_flutter
from app.wing_figures import lift as wf_lift
from app.wing_figures import margins as wf_margins
from app.wing_figures import modes as wf_modes
from app.wing_figures import planform as wf_planform
from app.wing_figures import static as wf_static
from app.wing_figures import weight as wf_weight
from app.wing_figures.style import graph_config

__all__ = ["Subject", "SECTIONS", "PdfUnavailable", "PDF_NEEDS_CHROMIUM", "build_report", "write_report",
           "chromium_path", "write_pdf", "html_to_pdf", "pdf_bytes", "slugify", "report_filename"]

#: the per-design sections (data-section name -> heading), in order
SECTIONS = {
    "design-file": "Design file", "planform": "Planform and substructure", "weights": "Weights",
    "modes": "Natural frequencies and mode labels", "margins": "Governing margins and margin maps",
    "deflection": "Tip deflection per load case", "lift": "Lift distribution", "flutter": "Flutter",
    "sizing": "Sizing history and active constraints",
}
#: the sections of the whole report
REPORT_SECTIONS = {"verification": "Verification results", "comparison": "Comparison"}
PDF_NEEDS_CHROMIUM = ("PDF needs Chromium: no chromium (or chromium-browser / google-chrome) on the PATH; "
                      "install it (Debian: apt-get install chromium) or download the HTML report and print it")
PDF_TIMEOUT_S = 60
_CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


class PdfUnavailable(RuntimeError):
    """The PDF could not be written (no Chromium, or Chromium failed); the message says why."""


@dataclass
class Subject:
    """One design of the report: its name, the wing design file, its engine result
    (``app.cache.cached_run(design)``), where it came from (``source``, e.g. "preset
    henson-tow-steered-wing") and, for a sized result, its sizing information
    (``sizing``: any of ``label`` (text), ``options`` (dict), ``history`` (the
    optimiser's records: ``iteration``, ``weight`` in lb, ``max_constraint`` {type: g},
    ``time_s``), ``active`` (constraint names), ``converged``, ``feasible``,
    ``message``, ``iterations``, ``weight`` (lb), ``seconds``, at the top or, as the
    library keeps them, under ``result`` with ``weight_lb``)."""

    name: str
    design: Mapping
    result: Mapping
    source: str = ""
    sizing: Mapping | None = None


# ----------------------------------------------------------------------------- helpers

def slugify(text: str, max_len: int = 60) -> str:
    """A file-name-safe form of ``text``: ASCII letters, digits and single dashes
    ("Henson tow-steered wing (4.4)" -> "henson-tow-steered-wing-4-4"); "design" if empty."""
    t = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode()
    t = re.sub(r"[^A-Za-z0-9]+", "-", t).strip("-").lower()
    return t[:max_len].strip("-") or "design"


def report_filename(baseline: str, candidate: str | None = None, date: _dt.date | None = None,
                    ext: str = "html") -> str:
    """``<baseline>_vs_<candidate>_<YYYY-MM-DD>.<ext>`` (slugified names), or
    ``<baseline>_<YYYY-MM-DD>.<ext>`` for a single-design report."""
    day = (date or _dt.datetime.now(_dt.timezone.utc).date()).isoformat()
    stem = slugify(baseline) + (f"_vs_{slugify(candidate)}" if candidate else "")
    return f"{stem}_{day}.{ext}"


def _esc(v: Any) -> str:
    return html.escape(str(v), quote=True)


def _fmt(v: Any, digits: int = 5) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "yes" if v else "no"
    n = _num(v)
    return "—" if n is None else f"{n:.{digits}g}"


def _table(head: Sequence[str], rows: Sequence[Sequence[Any]], cls: str = "") -> str:
    """An HTML table (cells escaped; numbers formatted to 5 significant digits)."""
    th = "".join(f"<th>{_esc(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{_esc(_fmt(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="{_esc(cls)}"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>'


def _kv(pairs: Sequence[tuple[str, Any, str]]) -> str:
    """A two-column table of (quantity, value, unit)."""
    return _table(("quantity", "value", "unit"), [(k, v, u) for k, v, u in pairs], "kv")


class _Figures:
    """Figures to HTML: plotly's JS inlined with the first one only, each figure's modebar
    download named ``<prefix>-<what>``."""

    def __init__(self) -> None:
        self.count = 0

    def html(self, fig: go.Figure | dict, prefix: str, what: str, height: int = 460) -> str:
        if isinstance(fig, dict):
            fig = go.Figure(fig)
        out = pio.to_html(fig, include_plotlyjs=self.count == 0, full_html=False,
                          config=graph_config(f"{prefix}-{what}"), default_width="100%",
                          default_height=f"{height}px", validate=False)
        self.count += 1
        return f'<div class="figure" data-figure="{_esc(what)}">{out}</div>'


def _try(build: Callable[[], str], what: str) -> str:
    """A section part, or a note saying it could not be drawn (a view, not the result)."""
    try:
        return build()
    except Exception as exc:  # noqa: BLE001 - one figure must not cost the whole report
        return f'<p class="note">{_esc(what)} could not be drawn: {_esc(type(exc).__name__)}: {_esc(exc)}</p>'


# ---------------------------------------------------------------------- the sections

def _design_file(s: Subject, figs: _Figures, prefix: str) -> str:
    text = json.dumps(s.design, indent=2, ensure_ascii=False, default=str)
    return (f'<p class="note">The design file as the engine ran it (units: in, lbf, psi, lb/in³, deg); '
            f'engine hash {_esc(s.result.get("hash", "—"))}.</p><pre class="json">{_esc(text)}</pre>')


def _planform(s: Subject, figs: _Figures, prefix: str) -> str:
    from engine.geometry.planform import Planform

    d, r = s.design, s.result
    pf = Planform.from_dict(dict(d["planform"]))
    st = d.get("structure") or {}
    pairs = [("semispan", pf.semispan, "in"), ("root chord", pf.root_chord, "in"),
             ("tip chord", pf.tip_chord, "in"), ("taper ratio", pf.taper, "–"),
             ("LE sweep per segment", ", ".join(f"{v:.4g}" for v in pf.sweep_le), "deg"),
             ("area (half wing)", pf.area, "in²"), ("mean aerodynamic chord", pf.mac, "in"),
             ("aspect ratio", pf.aspect_ratio, "–"),
             ("structure", st.get("kind", "—"), ""), ("Ritz order", r.get("order"), "–"),
             ("degrees of freedom (free)", r.get("dof_free"), "–")]
    for what in ("spars", "ribs"):
        if st.get(what):
            part = st[what]
            pairs.append((f"{what}: count", part.get("count"), "–"))
            cap = part.get("cap") or {}
            if cap:
                pairs.append((f"{what}: cap width × thickness",
                              f"{_fmt(cap.get('width'))} × {_fmt(cap.get('thickness'))}", "in"))
            if (part.get("web") or {}).get("thickness") is not None:
                pairs.append((f"{what}: web thickness", part["web"]["thickness"], "in"))
    for surf in ("upper", "lower"):
        sk = skin_of(d, surf)
        if sk:
            pairs.append((f"{surf} skin path θ0 / θ1", f"{_fmt(sk.get('theta0'))} / {_fmt(sk.get('theta1'))}", "deg"))
            layers = sk.get("layers") or []
            if layers and all(_num(ly.get("thickness")) is not None for ly in layers):
                pairs.append((f"{surf} skin layers φ (thickness)",
                              ", ".join(f"{_fmt(ly.get('phi'))}° ({_fmt(ly.get('thickness'))} in)" for ly in layers),
                              "deg (in)"))
            elif layers:
                pairs.append((f"{surf} skin layers φ", ", ".join(f"{_fmt(ly.get('phi'))}°" for ly in layers),
                              "deg (thickness laws: see the design file)"))
    return (_try(lambda: figs.html(wf_planform.planform_figure(d), prefix, "planform", 520), "The plan view")
            + _kv(pairs))


def _weights(s: Subject, figs: _Figures, prefix: str) -> str:
    w = s.result.get("weight") or {}
    rows = [(item.get("name", ""), item.get("weight"), "lb") for item in w.get("skin_layers") or []]
    rows += [(label, w.get(k), "lb") for k, label in (("skins", "skins (all layers)"), ("spars", "spars"),
                                                       ("ribs", "ribs"), ("core", "core"), ("solid", "solid plate"),
                                                       ("total", "total"))
             if k == "total" or (_num(w.get(k)) or 0) > 0]
    return (_try(lambda: figs.html(wf_weight.weight_figure(s.result), prefix, "weight"), "The weight figure")
            + '<p class="note">Half wing.</p>' + _kv(rows))


def _modes(s: Subject, figs: _Figures, prefix: str) -> str:
    m = s.result.get("modes") or {}
    freqs = m.get("frequencies_hz") or []
    if not freqs:
        return '<p class="note">No vibration modes in this result (the design does not request "modes").</p>'
    labels = list(m.get("labels") or []) + [""] * len(freqs)
    part = list(m.get("participation") or []) + [{}] * len(freqs)
    rows = [(i + 1, f, labels[i] or "—", _num((part[i] or {}).get("bending")), _num((part[i] or {}).get("torsion")),
             _num((part[i] or {}).get("chordwise"))) for i, f in enumerate(freqs)]
    table = _table(("mode", "frequency (Hz)", "label", "bending share (–)", "torsion share (–)",
                    "chordwise share (–)"), rows)
    return table + _try(lambda: figs.html(wf_modes.mode_figure(s.result, 0, "3d"), prefix, "mode-1", 520), "Mode 1")


def _margins(s: Subject, figs: _Figures, prefix: str) -> str:
    r = s.result
    mg = r.get("margins") or {}
    cases = mg.get("cases") or []
    if not cases:
        return f'<p class="note">{_esc(wf_margins.no_margins_text(r))}.</p>'
    gov = mg.get("governing") or {}
    head = _kv([("governing margin", gov.get("margin"), "– (allowable / actual − 1; below 0 fails)"),
                ("governing kind", gov.get("kind", "—"), ""), ("where", governing_where(gov) or "—", "")])
    rows = [(c.get("name", ""), (c.get("strain") or {}).get("min_margin"), (c.get("buckling") or {}).get("min_margin"))
            for c in cases]
    table = _table(("load case", "lowest strain margin (–)", "lowest buckling margin (–)"), rows)
    ci = wf_margins.critical_case(r)
    li = wf_margins.critical_layer(cases[ci])
    maps = _try(lambda: figs.html(wf_margins.strain_margin_figure(r, ci, li), prefix, "strain-margin", 500),
                "The strain margin map")
    for surf in ("upper", "lower"):
        maps += _try(lambda surf=surf: figs.html(wf_margins.buckling_figure(r, ci, surf), prefix,
                                                 f"buckling-margin-{surf}", 500), f"The {surf} buckling map")
    note = (f'<p class="note">Maps of the critical case {_esc(cases[ci].get("name", ""))}; '
            f'{_esc(mg.get("notes", ""))}</p>')
    return head + table + note + maps


def _deflection(s: Subject, figs: _Figures, prefix: str) -> str:
    r = s.result
    cases = (r.get("static") or {}).get("cases") or []
    ae = r.get("aeroelastic") or {}
    if not cases and not ae:
        return '<p class="note">No static load cases and no aeroelastic result.</p>'
    rows = []
    for c in cases:
        tip = c.get("tip") or {}
        rows.append((c.get("name", ""), tip.get("w_le"), tip.get("w_te"), tip.get("twist_deg")))
    if ae:
        te = ae.get("tip_elastic") or {}
        rows.append(("aeroelastic (elastic trim)", te.get("w_le"), te.get("w_te"), ae.get("tip_twist_deg")))
    out = _table(("load case", "tip w at the LE (in)", "tip w at the TE (in)", "tip twist (deg)"), rows)
    if cases:
        out += _try(lambda: figs.html(wf_static.static_figure(r, 0), prefix, "static-deflection", 480),
                    "The static deflection")
    return out


def _lift(s: Subject, figs: _Figures, prefix: str) -> str:
    r = s.result
    summ = wf_lift.lift_summary(r)
    if summ is None:
        return ('<p class="note">No lift distribution: the design has no aeroelastic analysis (no "aeroelastic" '
                'in its analyses, or no flight condition).</p>')
    aero = r.get("aero") or {}
    pairs = [("CL (elastic)", summ.get("CL"), "–"), ("CL (rigid)", summ.get("CL_rigid"), "–"),
             ("angle of attack (rigid)", summ.get("alpha_rigid"), "deg"),
             ("angle of attack (elastic)", summ.get("alpha_elastic"), "deg"),
             ("lift (elastic, half wing)", aero.get("lift"), "lbf"), ("CDi (elastic)", aero.get("CDi"), "–"),
             ("span efficiency e (elastic)", aero.get("e"), "–"),
             ("root bending moment (elastic)", aero.get("root_bending"), "lbf·in"),
             ("tip deflection", summ.get("tip_deflection"), "in"), ("tip twist", summ.get("tip_twist_deg"), "deg"),
             ("iterations", summ.get("iterations"), "–"), ("converged", summ.get("converged"), "")]
    warn = "".join(f'<p class="note warn">{_esc(w)}</p>' for w in summ.get("warnings") or [])
    return _try(lambda: figs.html(wf_lift.lift_figure(r), prefix, "lift", 520), "The lift figure") + _kv(pairs) + warn


def _flutter(s: Subject, figs: _Figures, prefix: str) -> str:
    summ = wf_flutter.flutter_summary(s.result)
    if summ is None:
        return ""
    pairs = [("flutter speed", summ.get("speed_ft_s"), "ft/s"), ("flutter speed (EAS)", summ.get("eas_kt"), "kt"),
             ("flutter frequency", summ.get("frequency_hz"), "Hz"), ("unstable branch", summ.get("branch") or "—", ""),
             ("divergence speed", summ.get("divergence_speed_ft_s"), "ft/s"), ("Mach", summ.get("mach"), "–"),
             ("note", summ.get("note") or "—", "")]
    return _kv(pairs) + _try(lambda: figs.html(wf_flutter.vg_figure(s.result), prefix, "flutter-vg", 480), "V-g")


def _history_figure(rows: Sequence[Mapping], name: str) -> go.Figure:
    from app.wing_figures.style import ACCENT, layout

    fig = go.Figure(go.Scatter(x=[r["iteration"] for r in rows], y=[r["weight"] for r in rows],
                               mode="lines+markers", line=dict(color=ACCENT), name="weight",
                               hovertemplate="iteration %{x}<br>%{y:.5g} lb<extra></extra>"))
    layout(fig, f"Sizing history of {name}: weight (lb) per iteration")
    fig.update_xaxes(title_text="iteration", rangemode="tozero", showline=True, linecolor="#c5ccd3")
    fig.update_yaxes(title_text="weight (lb)", gridcolor="#eef1f4", showline=True, linecolor="#c5ccd3")
    return fig


def _history_rows(history: Sequence) -> list[dict]:
    rows = []
    for rec in history or []:
        if not isinstance(rec, Mapping):
            continue
        mc = rec.get("max_constraint") or {k.removeprefix("max_"): v for k, v in rec.items() if k.startswith("max_")}
        rows.append({"iteration": rec.get("iteration"), "weight": _num(rec.get("weight", rec.get("weight_lb"))),
                     "max": {k: _num(v) for k, v in (mc or {}).items()}, "time_s": _num(rec.get("time_s"))})
    return [r for r in rows if r["iteration"] is not None and r["weight"] is not None]


def _sizing(s: Subject, figs: _Figures, prefix: str) -> str:
    if not s.sizing:
        return ""
    # the library's sizing record keeps the run's verdict under "result" (weight_lb, ...)
    inner = s.sizing.get("result") if isinstance(s.sizing.get("result"), Mapping) else {}
    z = {**inner, **s.sizing}
    if z.get("weight") is None and z.get("weight_lb") is not None:
        z["weight"] = z["weight_lb"]
    parts = []
    if z.get("label"):
        parts.append(f'<p>{_esc(z["label"])}</p>')
    verdict = None
    if "converged" in z:
        verdict = "converged" if z.get("converged") else ("infeasible" if not z.get("feasible", True)
                                                           else "NOT converged")
    pairs = [(k, v, u) for k, v, u in (
        ("verdict", verdict, ""), ("optimiser message", z.get("message"), ""),
        ("iterations", z.get("iterations"), "–"), ("sized skin weight", z.get("weight"), "lb"),
        ("run time", z.get("seconds"), "s"),
        ("active constraints", ", ".join(map(str, z.get("active") or [])) or "none" if "active" in z else None, ""))
        if v is not None]
    cons = (z.get("constraints") or {}).get("max") or {}
    pairs += [(f"max constraint g: {k}", v, "– (g ≤ 0 satisfied)") for k, v in cons.items() if _num(v) is not None]
    if pairs:
        parts.append(_kv(pairs))
    opts = z.get("options")
    if isinstance(opts, Mapping) and opts:
        parts.append("<h4>Sizing options</h4>" + _table(("option", "value"), [
            (k, json.dumps(v, default=str) if isinstance(v, (list, dict, tuple)) else v) for k, v in opts.items()]))
    rows = _history_rows(z.get("history") or [])
    if rows:
        kinds = sorted({k for r in rows for k in r["max"]})
        parts.append(_try(lambda: figs.html(_history_figure(rows, s.name), prefix, "sizing-history", 360),
                          "The sizing history"))
        parts.append(_table(["iteration", "weight (lb)"] + [f"max g {k} (–)" for k in kinds] + ["time (s)"],
                            [[r["iteration"], r["weight"]] + [r["max"].get(k) for k in kinds] + [r["time_s"]]
                             for r in rows]))
    if not parts:
        return '<p class="note">This sized design carries no sizing information.</p>'
    return "".join(parts)


_SECTION_BUILDERS = {"design-file": _design_file, "planform": _planform, "weights": _weights, "modes": _modes,
                     "margins": _margins, "deflection": _deflection, "lift": _lift, "flutter": _flutter,
                     "sizing": _sizing}


def _generic(obj: Any, depth: int = 0) -> str:
    """Verification results of any shape: dicts as (key, value) tables, lists of dicts as
    tables, long number lists summarised."""
    if isinstance(obj, Mapping):
        scalars = [(k, v) for k, v in obj.items() if not isinstance(v, (Mapping, list, tuple))]
        nested = [(k, v) for k, v in obj.items() if isinstance(v, (Mapping, list, tuple))]
        out = _table(("item", "value"), scalars) if scalars else ""
        for k, v in nested:
            if depth >= 3:
                out += f"<p>{_esc(k)}: {_esc(json.dumps(v, default=str)[:300])}</p>"
            else:
                out += f"<h4>{_esc(k)}</h4>" + _generic(v, depth + 1)
        return out
    if isinstance(obj, (list, tuple)):
        if obj and all(isinstance(x, Mapping) for x in obj):
            cols = []
            for x in obj:
                cols += [k for k, v in x.items() if k not in cols and not isinstance(v, (Mapping, list, tuple))]
            return _table(cols, [[x.get(c) for c in cols] for x in obj[:200]])
        if len(obj) > 20:
            nums = [_num(x) for x in obj]
            nums = [x for x in nums if x is not None]
            span = f", {min(nums):.5g} … {max(nums):.5g}" if nums else ""
            return f"<p>{len(obj)} values{_esc(span)}</p>"
        return f"<p>{_esc(', '.join(_fmt(x) for x in obj))}</p>"
    return f"<p>{_esc(_fmt(obj))}</p>"


def _comparison(c: Comparison, base: Subject, cand: Subject, figs: _Figures) -> str:
    prefix = f"{slugify(c.baseline_name)}-vs-{slugify(c.candidate_name)}"
    notes = "".join(f'<li>{_esc(n)}</li>' for n in c.notes)
    head = ("<tr><th>section</th><th>quantity</th><th>unit</th>"
            f"<th>baseline: {_esc(c.baseline_name)}</th><th>candidate: {_esc(c.candidate_name)}</th>"
            "<th>difference (candidate − baseline)</th><th>difference (%)</th><th>note</th></tr>")
    body = []
    for r in c.rows:
        cls = {"better": "better", "worse": "worse"}.get(r.verdict or "", "")
        body.append(f'<tr class="{cls}"><td>{_esc(r.section)}</td><td>{_esc(r.quantity)}</td><td>{_esc(r.unit)}</td>'
                    f"<td>{_esc(fmt_value(r.baseline))}</td><td>{_esc(fmt_value(r.candidate))}</td>"
                    f"<td>{_esc(fmt_difference(r.difference))}</td><td>{_esc(fmt_percent(r.difference_pct))}</td>"
                    f"<td>{_esc(r.note)}</td></tr>")
    table = f'<table class="comparison"><thead>{head}</thead><tbody>{"".join(body)}</tbody></table>'
    legend = ('<p class="note">Green: the candidate is better (weight and drag lower; margins, flutter and '
              'divergence speeds higher); red: worse. % is of |baseline|; — where the baseline is 0.</p>')
    figures = (_try(lambda: figs.html(review_figures.weights_figure(c), prefix, "weights", 440), "The weights")
               + _try(lambda: figs.html(review_figures.lift_overlay_figure(c, base.result, cand.result), prefix,
                                        "lift", 460), "The lift overlay")
               + _try(lambda: figs.html(review_figures.frequencies_figure(c), prefix, "frequencies", 460),
                      "The frequencies"))
    return f"<ul>{notes}</ul>{legend}{table}{figures}"


_CSS = """
body{font-family:Inter,"Segoe UI","Helvetica Neue",Arial,sans-serif;color:#1f2933;margin:0 auto;max-width:1180px;
padding:24px 32px;font-size:14px;line-height:1.45}
h1{font-size:24px;margin:0 0 4px}h2{font-size:19px;border-bottom:2px solid #1d5f8a;padding-bottom:4px;margin-top:36px}
h3{font-size:16px;margin:22px 0 8px;color:#17324a}h4{font-size:14px;margin:14px 0 6px}
.meta{color:#6b7785;margin:0 0 16px}.note{color:#6b7785}.warn{color:#7a4b00}
table{border-collapse:collapse;margin:8px 0 14px;font-size:13px}th,td{border:1px solid #d5dae0;padding:3px 8px;
text-align:left;vertical-align:top}th{background:#f1f4f7}td{font-variant-numeric:tabular-nums}
tr.better td{background:#e6f4ea}tr.worse td{background:#fbe4e4}
pre.json{background:#f6f8fa;border:1px solid #d5dae0;padding:10px;font-size:12px;max-height:520px;overflow:auto;
white-space:pre-wrap}
.figure{margin:10px 0 18px;border:1px solid #eef1f4}nav ul{columns:2}
@media print{pre.json{max-height:none}.figure{page-break-inside:avoid}section{page-break-before:auto}}
"""


def build_report(subjects: Sequence[Subject], *, comparison: Comparison | None = None,
                 verification: Mapping | None = None, generated: _dt.datetime | None = None) -> str:
    """The report of one design (``subjects`` = [it]) or of a baseline and a candidate
    (``subjects`` = [baseline, candidate], with their ``comparison``), as one HTML text."""
    subjects = list(subjects)
    if not 1 <= len(subjects) <= 2:
        raise ValueError(f"a report covers one design or two (a baseline and a candidate), got {len(subjects)}")
    if comparison is not None and len(subjects) != 2:
        raise ValueError("a comparison needs the baseline and the candidate as subjects")
    when = (generated or _dt.datetime.now(_dt.timezone.utc)).astimezone(_dt.timezone.utc)
    title = (f"Review report: {subjects[0].name}" if len(subjects) == 1
             else f"Review report: {subjects[0].name} vs {subjects[1].name}")
    figs = _Figures()
    toc, body = [], []
    if comparison is not None:
        toc.append('<li><a href="#comparison">Comparison</a></li>')
        body.append(f'<section id="comparison" class="report-section" data-section="comparison">'
                    f'<h2>Comparison: {_esc(comparison.candidate_name)} against {_esc(comparison.baseline_name)}</h2>'
                    f'{_comparison(comparison, subjects[0], subjects[1], figs)}</section>')
    roles = ["baseline", "candidate"] if len(subjects) == 2 else [""]
    for i, (s, role) in enumerate(zip(subjects, roles)):
        prefix = slugify(s.name)
        who = f"{role.capitalize()}: {s.name}" if role else s.name
        body.append(f'<h2 class="subject">{_esc(who)}</h2>'
                    f'<p class="meta">{_esc(s.source or "")}</p>')
        for key, heading in SECTIONS.items():
            shown = figs.count
            try:
                html_part = _SECTION_BUILDERS[key](s, figs, prefix)
            except Exception as exc:  # noqa: BLE001 - one section must not cost the whole report
                if shown == 0:
                    figs.count = 0  # the figure that carried plotly's JS is not in the report
                html_part = (f'<p class="note">{_esc(heading)} could not be written: '
                             f'{_esc(type(exc).__name__)}: {_esc(exc)}</p>')
            if not html_part:
                continue
            sid = f"{key}-{i}"
            toc.append(f'<li><a href="#{sid}">{_esc(who)}: {_esc(heading)}</a></li>')
            body.append(f'<section id="{sid}" class="report-section" data-section="{key}" data-subject="{i}">'
                        f"<h3>{_esc(heading)}</h3>{html_part}</section>")
    if verification:
        toc.append('<li><a href="#verification">Verification results</a></li>')
        body.append('<section id="verification" class="report-section" data-section="verification">'
                    f'<h2>Verification results</h2>{_generic(verification)}</section>')
    meta = (f"Generated {when.strftime('%Y-%m-%d %H:%M:%S')} UTC by steerwing, engine {_esc(_cache.engine_tag())}. "
            "Units: in, lbf, psi, lb, Hz, deg; margins dimensionless (allowable / actual − 1).")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{_esc(title)}</title><style>{_CSS}</style></head><body>"
            f"<header><h1>{_esc(title)}</h1><p class=\"meta\" id=\"report-meta\">{meta}</p></header>"
            f"<nav><h3>Contents</h3><ul>{''.join(toc)}</ul></nav>{''.join(body)}</body></html>\n")


def write_report(path: str | os.PathLike, subjects: Sequence[Subject], **kw) -> Path:
    """:func:`build_report` written to ``path`` (UTF-8); returns the path."""
    p = Path(path)
    p.write_text(build_report(subjects, **kw), encoding="utf-8")
    return p


# ------------------------------------------------------------------------------ PDF

def chromium_path() -> str | None:
    """The Chromium the PDF is printed with (``STEERWING_CHROMIUM``, else the first of
    chromium / chromium-browser / google-chrome / chrome on the PATH), or None."""
    explicit = os.environ.get("STEERWING_CHROMIUM", "").strip()
    if explicit:
        return explicit if os.path.isfile(explicit) and os.access(explicit, os.X_OK) else None
    for name in _CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def write_pdf(html_path: str | os.PathLike, pdf_path: str | os.PathLike, timeout: float = PDF_TIMEOUT_S) -> Path:
    """Print the HTML report ``html_path`` to ``pdf_path`` with headless Chromium
    (``--headless=new --no-sandbox --disable-gpu --print-to-pdf``, at most ``timeout`` s);
    :class:`PdfUnavailable` (its message says why) without Chromium or when it fails."""
    exe = chromium_path()
    if exe is None:
        raise PdfUnavailable(PDF_NEEDS_CHROMIUM)
    src, out = Path(html_path).resolve(), Path(pdf_path).resolve()
    if not src.is_file():
        raise FileNotFoundError(f"no HTML report at {src}")
    out.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="steerwing-pdf-") as profile:
        cmd = [exe, "--headless=new", "--no-sandbox", "--disable-gpu", f"--user-data-dir={profile}",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--no-first-run", "--disable-extensions", "--disable-dev-shm-usage", "--no-pdf-header-footer",
               "--run-all-compositor-stages-before-draw",
               f"--print-to-pdf={out}", src.as_uri()]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)
        except subprocess.TimeoutExpired:
            raise PdfUnavailable(f"Chromium did not print the PDF within {timeout:g} s") from None
    if not out.is_file() or out.stat().st_size == 0:
        tail = (proc.stderr or proc.stdout or "").strip().splitlines()[-3:]
        raise PdfUnavailable(f"Chromium (exit {proc.returncode}) wrote no PDF: {' | '.join(tail) or 'no output'}")
    return out


def html_to_pdf(text: str, timeout: float = PDF_TIMEOUT_S) -> bytes:
    """The PDF (bytes) of an HTML report text, through a temporary file and :func:`write_pdf`
    (:class:`PdfUnavailable` as there)."""
    with tempfile.TemporaryDirectory(prefix="steerwing-report-") as tmp:
        src = Path(tmp) / "report.html"
        src.write_text(text, encoding="utf-8")
        return write_pdf(src, Path(tmp) / "report.pdf", timeout=timeout).read_bytes()


def pdf_bytes(subjects: Sequence[Subject], timeout: float = PDF_TIMEOUT_S, **kw) -> bytes:
    """The PDF of :func:`build_report` (bytes); :class:`PdfUnavailable` as :func:`write_pdf`."""
    return html_to_pdf(build_report(subjects, **kw), timeout=timeout)
