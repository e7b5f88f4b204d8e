"""Kept skins: skins of a wing design the Design page's inputs cannot show, kept verbatim.

Skins the inputs cannot show — thicknesses as Legendre coefficients (the optimiser's
sized designs, ``engine.sizing.problem.SizingProblem.sized_design``), +45 and -45
layers of different thickness, ply shares varying over the span, upper and lower skins
with different layers, layers with their own path or material, other ply angles — are
not rejected: the template keeps them verbatim (``template["sized_skins"]``, made by
:func:`keep_skins`, read by :func:`sized_skins`) and
:func:`app.designs.builder.build_design` writes them back unchanged, so the saved file,
the link and every rebuilt design carry exactly those skins while the planform,
substructure, flight and analysis inputs stay editable.  The thickness and ply inputs
(:data:`app.designs.fields.SKIN_THICKNESS_KEYS`) are then unused (the page disables
them: :func:`locked_keys`); the skins' reference paths theta0 / theta1 (deg) stay
editable unless a layer has its own path or an angle is outside the inputs' bounds.
:func:`editable_skins` gives the nearest root/tip form — each layer's thickness (in) at
mid-chord (xi = 0) of the root (eta = -1) and the tip (eta = 1), evaluated from its
Legendre series by ``engine.structures.wing.legendre_field``, the ply shares (%) those
of their span mean — for the page's "Replace with editable skins"
(:func:`replace_sized_skins`).
"""
from __future__ import annotations

import json
from typing import Any, Mapping

from app.designs.fields import ANGLE_KEYS, FIELD, PLY_PHIS, SKIN_THICKNESS_KEYS, direction, r

__all__ = [
    "keep_skins", "sized_skins", "sized_skins_summary", "locked_keys", "replace_sized_skins",
    "editable_skins",
]


def _json_copy(v: Any) -> Any:
    """A deep copy in plain JSON types (what a dcc.Store gives back)."""
    return json.loads(json.dumps(v, allow_nan=False))


def keep_skins(raw: Mapping, canon: Mapping, reason: str) -> dict:
    """``template["sized_skins"]`` of skins the inputs cannot show.

    ``raw`` is the design's own ``structure.skins`` (kept verbatim: ``upper`` and, if
    present, ``lower``; the material is the template's ``skin_material``), ``canon`` the
    engine's canonical form of it (``engine.design.to_dict``).  Besides the skins it
    records the canonical reference paths (``angles``), whether the angle inputs may
    change them (``angles_editable``), why the inputs cannot show the skins
    (``reason``) and a one-line description (``summary``).
    """
    kept: dict[str, Any] = {"upper": _json_copy(raw["upper"])}
    if "lower" in raw:
        kept["lower"] = _json_copy(raw["lower"])
    lower = canon.get("lower", "upper")
    angles = {"upper": [float(canon["upper"]["theta0"]), float(canon["upper"]["theta1"])],
              "lower": None if lower == "upper" else [float(lower["theta0"]),
                                                      float(lower["theta1"])]}
    skins = [canon["upper"]] + ([] if lower == "upper" else [lower])
    own_path = any(ly.get("theta0") is not None for sk in skins for ly in sk["layers"])
    in_bounds = all(FIELD[f"upper-{k}"].lo <= a <= FIELD[f"upper-{k}"].hi
                    for pair in angles.values() if pair for k, a in zip(("theta0", "theta1"), pair))
    kept.update({
        "angles": angles,
        "angles_editable": bool(in_bounds and not own_path),
        "angles_note": ("" if in_bounds and not own_path else
                        "a layer has its own fibre path" if own_path else
                        "a reference path angle is outside the inputs' range"),
        "reason": reason,
        "summary": _describe_skins(canon),
        "canonical": _json_copy({"upper": canon["upper"], "lower": lower}),
    })
    return kept


def _describe_skins(canon: Mapping) -> str:
    """A one-line human description of canonical skins."""
    lower = canon.get("lower", "upper")
    parts = []
    pairs = [("upper", canon["upper"]), ("lower", lower)]
    if lower == "upper" or lower == canon["upper"]:
        pairs = [("upper and lower", canon["upper"])]
    for name, sk in pairs:
        phis = ", ".join(f"{float(ly.get('phi', 0)):+g}°".replace("+0°", "0°")
                         for ly in sk["layers"])
        laws = set()
        for ly in sk["layers"]:
            t = ly["thickness"]
            if t.get("coefficients") is not None:
                m = t["coefficients"][0]
                laws.add(f"{len(m)}×{len(m[0])} Legendre coefficients")
            else:
                laws.add("root/tip")
        parts.append(f"{name}: {len(sk['layers'])} layer{'s' if len(sk['layers']) != 1 else ''} "
                     f"({phis}), {' and '.join(sorted(laws))}, "
                     f"θ {float(sk['theta0']):.4g}° → {float(sk['theta1']):.4g}°")
    return "; ".join(parts)


def sized_skins(template: Mapping | None) -> dict | None:
    """The kept skins of a template (None: the inputs set the skins)."""
    kept = (template or {}).get("sized_skins")
    return kept if isinstance(kept, Mapping) and kept.get("upper") is not None else None


def sized_skins_summary(template: Mapping | None) -> str:
    """The kept skins' description (empty without kept skins)."""
    kept = sized_skins(template)
    return "" if kept is None else str(kept.get("summary") or "")


def locked_keys(template: Mapping | None) -> tuple[str, ...]:
    """The inputs the page disables for a template: the thickness and ply inputs with
    kept skins, and the path angles too when the kept skins do not allow editing them."""
    kept = sized_skins(template)
    if kept is None:
        return ()
    return SKIN_THICKNESS_KEYS + (() if kept.get("angles_editable") else ANGLE_KEYS)


def replace_sized_skins(template: Mapping) -> tuple[dict, dict, list[str]]:
    """``(values, template, notes)`` of "Replace with editable skins": the inputs of
    :func:`editable_skins` (thicknesses, ply shares, path angles), the template without
    the kept skins (the inputs set the skins again) and what the conversion lost."""
    values = editable_skins(template)
    notes = values.pop("notes")
    return values, {k: v for k, v in template.items() if k != "sized_skins"}, notes


def _nearest_ply(phi: float) -> float:
    """The page's layer direction (0, +45, -45, 90) nearest a fibre direction (mod 180°)."""
    def gap(a, b):
        d = (a - b) % 180.0
        return min(d, 180.0 - d)
    return min(PLY_PHIS, key=lambda p: gap(float(phi), p))


def editable_skins(template: Mapping) -> dict:
    """The nearest inputs (``p0``, ``p45``, ``t-root``, ``t-tip`` and the path angles)
    of a template's kept skins, for "Replace with editable skins".

    Each layer's thickness at the root and the tip is the engine's evaluation of its
    thickness law at mid-chord: ``engine.structures.wing.legendre_field(c, 0, -1)`` and
    ``(c, 0, 1)`` with ``c`` the layer's coefficients (of the first segment; a root/tip
    law through ``engine.structures.wing.thickness_coefficients``), negative values taken as 0.
    Layers are summed per page direction (:func:`_nearest_ply`), the upper and an own
    lower skin averaged (the page's skins share the layers).  ``t-root`` / ``t-tip`` are
    the totals, the ply shares those of the span mean (root + tip); everything clipped
    to the inputs' bounds.  The dict also carries ``"notes"``: what the conversion lost.
    """
    import numpy as np

    from engine.structures.wing import legendre_field, thickness_coefficients

    kept = sized_skins(template)
    if kept is None:
        raise ValueError("the template has no kept skins")
    canon = kept["canonical"]
    skins = [canon["upper"]] + ([] if canon.get("lower", "upper") == "upper" else [canon["lower"]])
    root = {p: 0.0 for p in PLY_PHIS}
    tip = {p: 0.0 for p in PLY_PHIS}
    notes = []
    for sk in skins:
        for ly in sk["layers"]:
            t = ly["thickness"]
            if t.get("coefficients") is not None:
                c = np.array(t["coefficients"][0], float)
            else:
                c = thickness_coefficients(float(t["root"]), float(t["tip"]))
            t_r, t_t = (float(v) for v in legendre_field(c, [0.0, 0.0], [-1.0, 1.0]))
            if min(t_r, t_t) < 0:
                notes.append("a negative end thickness taken as 0")
            phi = direction(ly.get("phi", 0.0))
            p = _nearest_ply(phi)
            if phi not in PLY_PHIS:
                notes.append(f"a {phi:g}° layer counted as {p:+g}°")
            if ly.get("theta0") is not None:
                notes.append("layers with their own path take the skin's path")
            if ly.get("material") is not None:
                notes.append("layers with their own material take the skin material")
            root[p] += max(t_r, 0.0) / len(skins)
            tip[p] += max(t_t, 0.0) / len(skins)
    t_root, t_tip = sum(root.values()), sum(tip.values())
    mean = t_root + t_tip
    if mean <= 0:
        raise ValueError("the kept skins have no thickness at the root or tip")
    pct = {p: 100.0 * (root[p] + tip[p]) / mean for p in PLY_PHIS}
    p0 = round(pct[0.0], 2)
    p45 = min(round(pct[45.0] + pct[-45.0], 2), round(100.0 - p0, 2))

    def clip(key, v):
        f = FIELD[key]
        if v < f.lo or v > f.hi:
            notes.append(f"{f.label.lower()} {v:.4g} {f.unit} clipped to the input's range")
        return r(min(max(v, f.lo), f.hi), 9)

    values: dict[str, Any] = {"p0": r(p0), "p45": r(p45),
                              "t-root": clip("t-root", round(t_root, 6)),
                              "t-tip": clip("t-tip", round(t_tip, 6))}
    angles = kept["angles"]
    values.update({"upper-theta0": clip("upper-theta0", angles["upper"][0]),
                   "upper-theta1": clip("upper-theta1", angles["upper"][1])})
    lower = angles.get("lower") or angles["upper"]
    values.update({"lower-theta0": clip("lower-theta0", lower[0]),
                   "lower-theta1": clip("lower-theta1", lower[1])})
    if abs(pct[45.0] - pct[-45.0]) > 1e-6:
        notes.append("+45 and -45 layers averaged")
    if len(skins) > 1 and skins[0]["layers"] != skins[1]["layers"]:
        notes.append("upper and lower layers averaged")
    values["notes"] = list(dict.fromkeys(notes))
    return values
