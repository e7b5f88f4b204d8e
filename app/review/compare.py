"""Two wing designs side by side: :func:`compare` takes a baseline and a candidate (each a
design and its engine result, ``app.cache.cached_run(design)``) and returns a
:class:`Comparison`, rows of

    quantity, unit, baseline, candidate, difference = candidate − baseline (signed),
    difference % = 100 · difference / |baseline| (signed; None when the baseline is 0)

in sections:

* **Planform** — semispan, root and tip chord (in), LE sweep (deg), half-wing area
  (in²), aspect ratio (–); the skins' reference-path angles θ0 / θ1 (deg), spar and rib
  counts;
* **Weight** (lb, half wing; lower is better) — skins, spars, ribs, core and solid plate
  (when either design has them), total;
* **Modes** (Hz) — the baseline's first ``n_modes`` frequencies, each against the
  candidate's mode of the same engine label (first unused one) where there is one, else
  against the candidate's next unused mode in order; every row says how it was matched;
* **Margins** (–, allowable / actual − 1, higher is better) — the governing margin, its
  kind (strain / buckling) and where it is, the lowest strain and buckling margins;
* **Deflection** — per load case (matched by name) the tip deflection (in, mean of the
  LE and TE) and tip twist (deg); the aeroelastic tip deflection and twist;
* **Lift** (when either result has aero) — CL elastic and rigid, CDi, span efficiency e,
  half-wing lift (lbf), root bending moment (lbf·in), angle of attack (deg), divergence
  dynamic pressure (psi, higher is better);
* **Flutter** (when either result has a flutter sweep) — flutter speed (ft/s) and EAS
  (kt) (higher is better), flutter frequency (Hz), divergence speed (ft/s, higher is
  better).

Only numbers the engine returned are compared (no physics here).  A quantity one side
lacks has None there and no difference.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

__all__ = ["Row", "Comparison", "SECTIONS", "difference", "compare", "fmt_value", "fmt_difference",
           "fmt_percent", "planforms_equal", "skin_of", "governing_where", "DASH"]

#: the section names, in order
SECTIONS = ("Planform", "Weight", "Modes", "Margins", "Deflection", "Lift", "Flutter")
#: shown for a missing number or a percentage of a zero baseline
DASH = "—"
#: how many modes a comparison lists by default
N_MODES = 6


def _num(v: Any) -> float | None:
    """A finite float, or None (None, text, NaN, ±inf, bool)."""
    if isinstance(v, bool) or v is None:
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def difference(baseline: Any, candidate: Any) -> tuple[float | None, float | None]:
    """``(candidate − baseline, 100 · (candidate − baseline) / |baseline|)``, both signed;
    the % is None when the baseline is 0, both are None when either side is not a number."""
    b, c = _num(baseline), _num(candidate)
    if b is None or c is None:
        return None, None
    d = c - b
    return d, (None if b == 0 else 100.0 * d / abs(b))


@dataclass(frozen=True)
class Row:
    """One compared quantity.  ``baseline`` / ``candidate``: a number (in ``unit``), a text
    (e.g. the governing margin's kind) or None (that side lacks it); ``difference`` and
    ``difference_pct`` as :func:`difference`; ``better``: "lower", "higher" or None (no
    clear sense); ``note``: how the row was matched or what it means."""

    section: str
    quantity: str
    unit: str
    baseline: float | str | None
    candidate: float | str | None
    difference: float | None = None
    difference_pct: float | None = None
    better: str | None = None
    note: str = ""

    @property
    def verdict(self) -> str | None:
        """"better", "worse" or "same" for the candidate against the baseline when the row
        has a sense (``better``) and a difference, else None."""
        if self.better is None or self.difference is None:
            return None
        if self.difference == 0:
            return "same"
        lower = self.difference < 0
        return "better" if lower == (self.better == "lower") else "worse"

    def texts(self) -> dict:
        """The row as the table shows it: value texts with the unit, the signed
        difference and %, the verdict."""
        return {"section": self.section, "quantity": self.quantity, "unit": self.unit,
                "baseline": fmt_value(self.baseline), "candidate": fmt_value(self.candidate),
                "difference": fmt_difference(self.difference), "difference_pct": fmt_percent(self.difference_pct),
                "verdict": self.verdict or "", "note": self.note}


def _row(section: str, quantity: str, unit: str, b: Any, c: Any, better: str | None = None,
         note: str = "") -> Row:
    if isinstance(b, str) or isinstance(c, str):
        return Row(section, quantity, unit, b, c, None, None, None, note)
    d, p = difference(b, c)
    return Row(section, quantity, unit, _num(b), _num(c), d, p, better, note)


@dataclass
class Comparison:
    """The rows of a comparison and what a reader needs to know about it (``notes``:
    whether the planforms are the same, how the modes were matched, what one side lacks)."""

    baseline_name: str
    candidate_name: str
    rows: list[Row]
    same_planform: bool
    notes: list[str] = field(default_factory=list)
    modes_by_label: int = 0
    modes_compared: int = 0

    def section(self, name: str) -> list[Row]:
        """The rows of section ``name`` (one of :data:`SECTIONS`)."""
        return [r for r in self.rows if r.section == name]

    def row(self, quantity: str, section: str | None = None) -> Row:
        """The row of ``quantity`` (KeyError when there is none)."""
        for r in self.rows:
            if r.quantity == quantity and (section is None or r.section == section):
                return r
        raise KeyError(f"no row {quantity!r}" + (f" in {section}" if section else ""))

    def to_dict(self) -> dict:
        return {"baseline_name": self.baseline_name, "candidate_name": self.candidate_name,
                "same_planform": self.same_planform, "notes": list(self.notes),
                "modes_by_label": self.modes_by_label, "modes_compared": self.modes_compared,
                "rows": [asdict(r) for r in self.rows]}

    @classmethod
    def from_dict(cls, d: Mapping) -> "Comparison":
        return cls(str(d["baseline_name"]), str(d["candidate_name"]), [Row(**r) for r in d["rows"]],
                   bool(d["same_planform"]), list(d.get("notes") or []), int(d.get("modes_by_label", 0)),
                   int(d.get("modes_compared", 0)))


# ----------------------------------------------------------------------- formatting

def fmt_value(v: Any) -> str:
    """A number with 5 significant digits (text as is, None as —)."""
    if isinstance(v, str):
        return v
    v = _num(v)
    return DASH if v is None else f"{v:.5g}"


def fmt_difference(d: float | None) -> str:
    """A signed difference, 4 significant digits: "+1.234", "−0.5", "0"."""
    d = _num(d)
    if d is None:
        return DASH
    if d == 0:
        return "0"
    return f"{d:+.4g}".replace("-", "−")


def fmt_percent(p: float | None) -> str:
    """A signed percentage, 3 significant digits: "+12.3 %", "−0.5 %", "0 %"; — for None."""
    p = _num(p)
    if p is None:
        return DASH
    if p == 0:
        return "0 %"
    return f"{p:+.3g} %".replace("-", "−")


# ------------------------------------------------------------------------ sections

def planforms_equal(a: Mapping, b: Mapping) -> bool:
    """Whether two designs have the same planform (equal ``planform`` objects)."""
    return (a.get("planform") or {}) == (b.get("planform") or {})


def _planform_numbers(design: Mapping) -> dict:
    from engine.geometry.planform import Planform

    try:
        pf = Planform.from_dict(dict(design["planform"]))
    except Exception:  # noqa: BLE001 - a design the engine ran has one; a damaged one shows dashes
        return {}
    sweep = pf.sweep_le
    return {"semispan": pf.semispan, "root": pf.root_chord, "tip": pf.tip_chord,
            "sweep": sweep[0] if len(sweep) else None, "area": pf.area, "ar": pf.aspect_ratio}


def skin_of(design: Mapping, surface: str) -> Mapping:
    """The skin object of ``surface`` ("upper" / "lower"); a lower skin given as "upper" or left
    out is the upper one ({} without skins)."""
    skins = (design.get("structure") or {}).get("skins") or {}
    if not isinstance(skins, Mapping):
        return {}
    sk = skins.get(surface)
    if surface == "lower" and (sk is None or sk == "upper"):
        sk = skins.get("upper")
    return sk if isinstance(sk, Mapping) else {}


def _skin_angles(design: Mapping, surface: str) -> tuple[Any, Any]:
    sk = skin_of(design, surface)
    return sk.get("theta0"), sk.get("theta1")


def _count(design: Mapping, what: str) -> Any:
    return ((design.get("structure") or {}).get(what) or {}).get("count")


def _planform_rows(bd: Mapping, cd: Mapping) -> list[Row]:
    b, c = _planform_numbers(bd), _planform_numbers(cd)
    s = "Planform"
    rows = [_row(s, "semispan", "in", b.get("semispan"), c.get("semispan")),
            _row(s, "root chord", "in", b.get("root"), c.get("root")),
            _row(s, "tip chord", "in", b.get("tip"), c.get("tip")),
            _row(s, "LE sweep (first segment)", "deg", b.get("sweep"), c.get("sweep")),
            _row(s, "area (half wing)", "in²", b.get("area"), c.get("area")),
            _row(s, "aspect ratio", "–", b.get("ar"), c.get("ar"))]
    for surface in ("upper", "lower"):
        (b0, b1), (c0, c1) = _skin_angles(bd, surface), _skin_angles(cd, surface)
        if any(_num(v) is not None for v in (b0, b1, c0, c1)):
            rows += [_row(s, f"{surface} skin path θ0 (root)", "deg", b0, c0,
                          note="reference fibre path angle from +y towards the LE"),
                     _row(s, f"{surface} skin path θ1 (tip)", "deg", b1, c1,
                          note="θ0 = θ1: straight fibres; θ0 ≠ θ1: tow-steered")]
    for what in ("spars", "ribs"):
        if _count(bd, what) is not None or _count(cd, what) is not None:
            rows.append(_row(s, f"{what} (count)", "–", _count(bd, what), _count(cd, what)))
    return rows


_WEIGHT_PARTS = (("skins", "skins"), ("spars", "spars"), ("ribs", "ribs"), ("core", "core"),
                 ("solid", "solid plate"), ("total", "total"))


def _weight_rows(br: Mapping, cr: Mapping) -> list[Row]:
    bw, cw = br.get("weight") or {}, cr.get("weight") or {}
    rows = []
    for key, label in _WEIGHT_PARTS:
        b, c = _num(bw.get(key)), _num(cw.get(key))
        if key in ("core", "solid") and not ((b or 0) > 0 or (c or 0) > 0):
            continue
        rows.append(_row("Weight", f"weight: {label}", "lb", b, c, "lower", "half wing"))
    return rows


def _mode_rows(br: Mapping, cr: Mapping, n: int) -> tuple[list[Row], int, int]:
    bm, cm = br.get("modes") or {}, cr.get("modes") or {}
    bf, cf = list(bm.get("frequencies_hz") or []), list(cm.get("frequencies_hz") or [])
    bl = list(bm.get("labels") or []) + [""] * len(bf)
    cl = list(cm.get("labels") or []) + [""] * len(cf)
    used: set[int] = set()
    rows, by_label = [], 0
    count = min(n, len(bf))
    for i in range(count):
        label = bl[i] or f"mode {i + 1}"
        j = next((k for k in range(len(cf)) if k not in used and cl[k] and cl[k] == bl[i]), None)
        if j is not None:
            by_label += 1
            note = f"candidate mode {j + 1}, matched by label"
        else:
            j = next((k for k in range(len(cf)) if k not in used), None)
            note = ("the candidate has no further mode" if j is None else
                    f"candidate mode {j + 1} ({cl[j] or 'no label'}), matched by order: no unused "
                    f"candidate mode is labelled {label!r}")
        if j is not None:
            used.add(j)
        rows.append(_row("Modes", f"mode {i + 1}: {label}", "Hz", bf[i], cf[j] if j is not None else None,
                         note=note))
    return rows, by_label, count


def _margin_cases(result: Mapping) -> list:
    return ((result.get("margins") or {}).get("cases")) or []


def _lowest(result: Mapping, kind: str) -> float | None:
    ms = [_num((c.get(kind) or {}).get("min_margin")) for c in _margin_cases(result)]
    ms = [m for m in ms if m is not None]
    return min(ms) if ms else None


def governing_where(gov: Mapping | None) -> str | None:
    """Where the governing margin is: "pressure -0.5 psi, lower skin, panel (2, 2), x = 47.0 in,
    y = 10.7 in" (the load case, the skin, the layer or panel, the point in in)."""
    if not gov:
        return None
    parts = [str(gov.get("case", "")), f"{gov.get('surface', '')} skin"]
    if gov.get("layer"):
        parts.append(f"layer {gov['layer']}")
    if gov.get("panel") is not None:
        p = gov["panel"]
        parts.append(f"panel ({p[0]}, {p[1]})" if isinstance(p, (list, tuple)) and len(p) == 2 else f"panel {p}")
    x, y = _num(gov.get("x_in")), _num(gov.get("y_in"))
    if x is not None and y is not None:
        parts.append(f"x = {x:.1f} in, y = {y:.1f} in")
    return ", ".join(p for p in parts if p.strip())


def _margin_rows(br: Mapping, cr: Mapping) -> list[Row]:
    bg = (br.get("margins") or {}).get("governing") or {}
    cg = (cr.get("margins") or {}).get("governing") or {}
    if not (bg or cg or _margin_cases(br) or _margin_cases(cr)):
        return []
    s = "Margins"
    return [
        _row(s, "governing margin", "–", bg.get("margin"), cg.get("margin"), "higher",
             "allowable / actual − 1, the lowest over every case, layer and panel; below 0 fails"),
        _row(s, "governing kind", "", bg.get("kind"), cg.get("kind")),
        _row(s, "governing where", "", governing_where(bg), governing_where(cg)),
        _row(s, "lowest strain margin", "–", _lowest(br, "strain"), _lowest(cr, "strain"), "higher"),
        _row(s, "lowest buckling margin", "–", _lowest(br, "buckling"), _lowest(cr, "buckling"), "higher",
             "panel buckling factor − 1"),
    ]


def _static_cases(result: Mapping) -> dict:
    return {str(c.get("name", f"case {i + 1}")): c.get("tip") or {}
            for i, c in enumerate((result.get("static") or {}).get("cases") or [])}


def _tip_mean(tip: Mapping) -> float | None:
    le, te = _num(tip.get("w_le")), _num(tip.get("w_te"))
    return None if le is None or te is None else 0.5 * (le + te)


def _deflection_rows(br: Mapping, cr: Mapping) -> list[Row]:
    bc, cc = _static_cases(br), _static_cases(cr)
    rows, s = [], "Deflection"
    for name in list(bc) + [n for n in cc if n not in bc]:
        note = "" if name in bc and name in cc else (
            "the candidate has no load case of this name" if name in bc else "the baseline has no load case of this name")
        bt, ct = bc.get(name) or {}, cc.get(name) or {}
        rows += [_row(s, f"tip deflection, {name}", "in", _tip_mean(bt), _tip_mean(ct),
                      note=note or "mean of the LE and TE deflection at the tip"),
                 _row(s, f"tip twist, {name}", "deg", bt.get("twist_deg"), ct.get("twist_deg"), note=note)]
    ba, ca = br.get("aeroelastic") or {}, cr.get("aeroelastic") or {}
    if ba or ca:
        rows += [_row(s, "tip deflection, aeroelastic", "in", ba.get("tip_deflection"), ca.get("tip_deflection"),
                      note="elastic trim, mean of the LE and TE at the tip"),
                 _row(s, "tip twist, aeroelastic", "deg", ba.get("tip_twist_deg"), ca.get("tip_twist_deg"))]
    return rows


def _lift_rows(br: Mapping, cr: Mapping) -> list[Row]:
    be, ce = br.get("aero") or {}, cr.get("aero") or {}
    if not (be or ce):
        return []
    bri, cri = br.get("aero_rigid") or {}, cr.get("aero_rigid") or {}
    bd = (br.get("aeroelastic") or {}).get("divergence") or {}
    cd = (cr.get("aeroelastic") or {}).get("divergence") or {}
    s = "Lift"
    rows = [_row(s, "CL (elastic)", "–", be.get("CL"), ce.get("CL")),
            _row(s, "CL (rigid)", "–", bri.get("CL"), cri.get("CL")),
            _row(s, "CDi (elastic)", "–", be.get("CDi"), ce.get("CDi"), "lower", "induced drag coefficient"),
            _row(s, "span efficiency e (elastic)", "–", be.get("e"), ce.get("e"), note="as the engine's VLM gives it"),
            _row(s, "lift (elastic, half wing)", "lbf", be.get("lift"), ce.get("lift")),
            _row(s, "root bending moment (elastic)", "lbf·in", be.get("root_bending"), ce.get("root_bending")),
            _row(s, "angle of attack (elastic)", "deg", be.get("alpha_deg"), ce.get("alpha_deg"))]
    if bd or cd:
        rows.append(_row(s, "divergence dynamic pressure", "psi", bd.get("q_psi"), cd.get("q_psi"), "higher"))
    return rows


def _flutter_rows(br: Mapping, cr: Mapping) -> list[Row]:
    bf, cf = br.get("flutter") or {}, cr.get("flutter") or {}
    if not (bf.get("branches") or cf.get("branches")):
        return []
    bdv, cdv = bf.get("divergence") or {}, cf.get("divergence") or {}
    s = "Flutter"
    return [_row(s, "flutter speed", "ft/s", bf.get("speed_ft_s"), cf.get("speed_ft_s"), "higher",
                 "true airspeed; — when there is no flutter inside the sweep"),
            _row(s, "flutter speed (EAS)", "kt", bf.get("equivalent_airspeed_kt"), cf.get("equivalent_airspeed_kt"),
                 "higher"),
            _row(s, "flutter frequency", "Hz", bf.get("frequency_hz"), cf.get("frequency_hz")),
            _row(s, "divergence speed", "ft/s", bdv.get("speed_ft_s"), cdv.get("speed_ft_s"), "higher",
                 "— when there is no divergence inside the sweep")]


# ------------------------------------------------------------------------- compare

def compare(baseline_design: Mapping, baseline_result: Mapping, candidate_design: Mapping,
            candidate_result: Mapping, *, n_modes: int = N_MODES, baseline_name: str | None = None,
            candidate_name: str | None = None) -> Comparison:
    """The :class:`Comparison` of a candidate against a baseline (each a wing design and its
    engine result).  ``n_modes``: how many of the baseline's modes to list (≥ 1).
    Names default to the designs' ``name``."""
    if not isinstance(n_modes, int) or isinstance(n_modes, bool) or n_modes < 1:
        raise ValueError(f"n_modes must be a whole number ≥ 1, got {n_modes!r}")
    for what, d, r in (("baseline", baseline_design, baseline_result),
                       ("candidate", candidate_design, candidate_result)):
        if not isinstance(d, Mapping) or not isinstance(r, Mapping):
            raise TypeError(f"the {what} needs a design and its engine result (dicts)")
        if "weight" not in r:
            raise ValueError(f"the {what}'s result has no weight: not an engine result of a wing")
    bname = baseline_name or str(baseline_design.get("name") or "baseline")
    cname = candidate_name or str(candidate_design.get("name") or "candidate")
    same = planforms_equal(baseline_design, candidate_design)
    mode_rows, by_label, n_cmp = _mode_rows(baseline_result, candidate_result, n_modes)
    rows = (_planform_rows(baseline_design, candidate_design) + _weight_rows(baseline_result, candidate_result)
            + mode_rows + _margin_rows(baseline_result, candidate_result)
            + _deflection_rows(baseline_result, candidate_result) + _lift_rows(baseline_result, candidate_result)
            + _flutter_rows(baseline_result, candidate_result))
    notes = ["Same planform: the designs differ in their structure only." if same else
             "Different planforms: lift distributions are overlaid against the normalised span y / semispan."]
    if n_cmp:
        notes.append(f"Modes: {by_label} of {n_cmp} matched by label (the engine's mode labels), "
                     f"{n_cmp - by_label} by order.")
    for what, r in (("baseline", baseline_result), ("candidate", candidate_result)):
        lacks = [name for name, key in (("modes", "modes"), ("static load cases", "static"), ("margins", "margins"),
                                        ("aero", "aero"), ("flutter", "flutter")) if not r.get(key)]
        if lacks:
            notes.append(f"The {what} has no {', '.join(lacks)}.")
    return Comparison(bname, cname, rows, same, notes, by_label, n_cmp)
