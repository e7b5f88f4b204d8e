"""The results summary a library entry keeps: a few numbers of an engine result
(``engine.run(design)``), small JSON with the unit in every key name.

=========================  ====================================================
key                        meaning
=========================  ====================================================
``weights_lb``             ``{skins, spars, ribs, core, solid, total}`` (lb)
``frequencies_hz``         the first :data:`N_MODES` natural frequencies (Hz)
``mode_labels``            their labels ("1st bending", ...)
``governing``              the lowest margin of safety over every load case, skin,
                           layer, strain and panel buckling: ``{margin, kind, case,
                           surface, where, x_in, y_in}`` (margin dimensionless,
                           failing below 0), or None without margins
``tip_deflection_in``      the largest tip deflection (leading or trailing edge,
                           in, signed) over the static load cases, or None
``tip_deflection_case``    the load case it is under
``tip_twist_deg``          the tip twist (deg) under that case
``flutter_speed_ft_s``     the flutter speed (ft/s, true airspeed) when the design
                           asks for the flutter sweep and a branch crosses g = 0,
                           else None
``flutter_eas_kt``         the same as equivalent airspeed (kt), or None
``n_load_cases``           the number of static load cases
``design_hash``            the engine's hash of the design
``engine_version``         the engine version that computed it
=========================  ====================================================
"""
from __future__ import annotations

import math
from typing import Any

__all__ = ["N_MODES", "summarise", "governing_where"]

#: how many natural frequencies the summary keeps
N_MODES = 6
_WEIGHT_KEYS = ("skins", "spars", "ribs", "core", "solid", "total")


def _num(v: Any) -> float | None:
    """A finite float, else None (the summary is strict JSON)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def governing_where(g: dict) -> str:
    """Where the governing margin is, in words: "lower skin, panel (2, 0), x = 47.0 in,
    y = 10.7 in" or "upper skin, layer 1, ..."."""
    if g.get("kind") == "strain" and g.get("layer") is not None:
        at = f"layer {g['layer']}"
    elif isinstance(g.get("panel"), (list, tuple)) and len(g["panel"]) == 2:
        at = f"panel ({g['panel'][0]}, {g['panel'][1]})"
    else:
        at = ""
    parts = [f"{g['surface']} skin" if g.get("surface") else "", at]
    x, y = _num(g.get("x_in")), _num(g.get("y_in"))
    if x is not None and y is not None:
        parts.append(f"x = {x:.1f} in, y = {y:.1f} in")
    return ", ".join(p for p in parts if p)


def summarise(result: dict) -> dict:
    """The summary (see the module docstring) of an engine result of a wing design."""
    weight = result.get("weight") or {}
    modes = result.get("modes") or {}
    freqs = [_num(f) for f in (modes.get("frequencies_hz") or [])[:N_MODES]]
    labels = [str(s) for s in (modes.get("labels") or [])[:N_MODES]]
    g = (result.get("margins") or {}).get("governing")
    governing = None
    if isinstance(g, dict) and _num(g.get("margin")) is not None:
        governing = {"margin": _num(g["margin"]), "kind": str(g.get("kind", "")),
                     "case": str(g.get("case", "")), "surface": g.get("surface"),
                     "where": governing_where(g), "x_in": _num(g.get("x_in")), "y_in": _num(g.get("y_in"))}
    tip, tip_case, twist = None, None, None
    cases = (result.get("static") or {}).get("cases") or []
    for case in cases:
        t = case.get("tip") or {}
        for key in ("w_le", "w_te"):
            w = _num(t.get(key))
            if w is not None and (tip is None or abs(w) > abs(tip)):
                tip, tip_case, twist = w, str(case.get("name", "")), _num(t.get("twist_deg"))
    flutter = result.get("flutter") or {}
    return {
        "weights_lb": {k: _num(weight.get(k)) for k in _WEIGHT_KEYS},
        "frequencies_hz": freqs,
        "mode_labels": labels,
        "governing": governing,
        "tip_deflection_in": tip,
        "tip_deflection_case": tip_case,
        "tip_twist_deg": twist,
        "flutter_speed_ft_s": _num(flutter.get("speed_ft_s")),
        "flutter_eas_kt": _num(flutter.get("equivalent_airspeed_kt")),
        "n_load_cases": len(cases),
        "design_hash": result.get("hash") if isinstance(result.get("hash"), str) else None,
        "engine_version": str(result.get("engine_version", "")) or None,
    }
