"""Named laminates, expanded into ply lists by the design file (``"laminate": {"preset": ...}``).

Each entry is a list of ply dicts in design-file form, listed bottom to top, each
``PLY_THICKNESS`` (0.0053 in) thick.  Straight plies carry ``angle`` (deg, from the
panel's +x axis); steered plies carry ``phi``, ``T0``, ``T1`` (deg), the linear tow
path phi<T0|T1> (see engine.structures.fiberpath).

=====  ==========================  ======================================
name   stack                       notes
=====  ==========================  ======================================
QI     [0/+45/-45/90]s             quasi-isotropic, 8 plies
AP     [+45/-45/+45/-45]s          angle ply, 8 plies
UD     [0]8                        unidirectional, 8 plies
VAT1   [<-45|45>, <45|-45>]2s      A,B,A,B,B,A,B,A; A = 0<-45|45>, B = 0<45|-45>
VAT2   [<0|45>, <0|-45>]2s         A = 0<0|45>, B = 0<0|-45>
VAT3   [90<0|45>, 90<0|-45>]2s     as VAT2 with the variation along y (phi = 90)
=====  ==========================  ======================================

The VAT panels are those of the dissertation's Appendix B (Henson 2017).
"""
from __future__ import annotations

import copy

PLY_THICKNESS = 0.0053  # in

__all__ = ["PLY_THICKNESS", "LAMINATES", "DESCRIPTIONS", "laminate", "names"]


def _straight(*angles: float) -> list[dict]:
    return [{"angle": float(a), "thickness": PLY_THICKNESS} for a in angles]


def _steered(phi: float, T0: float, T1: float) -> dict:
    return {"phi": float(phi), "T0": float(T0), "T1": float(T1), "thickness": PLY_THICKNESS}


def _sym(plies: list[dict]) -> list[dict]:
    """[...]s: the list followed by its mirror image."""
    return [dict(p) for p in plies] + [dict(p) for p in reversed(plies)]


def _vat(phi: float, a: tuple[float, float], b: tuple[float, float]) -> list[dict]:
    """[phi<a>, phi<b>]2s = A, B, A, B, B, A, B, A."""
    A, B = _steered(phi, *a), _steered(phi, *b)
    return _sym([A, B, A, B])


LAMINATES: dict[str, list[dict]] = {
    "QI": _sym(_straight(0, 45, -45, 90)),
    "AP": _sym(_straight(45, -45, 45, -45)),
    "UD": _straight(*[0] * 8),
    "VAT1": _vat(0, (-45, 45), (45, -45)),
    "VAT2": _vat(0, (0, 45), (0, -45)),
    "VAT3": _vat(90, (0, 45), (0, -45)),
}

DESCRIPTIONS: dict[str, str] = {
    "QI": "[0/+45/-45/90]s quasi-isotropic",
    "AP": "[+45/-45/+45/-45]s angle ply",
    "UD": "[0]8 unidirectional",
    "VAT1": "[<-45|45>, <45|-45>]2s tow-steered",
    "VAT2": "[<0|45>, <0|-45>]2s tow-steered",
    "VAT3": "[90<0|45>, 90<0|-45>]2s tow-steered",
}


def names() -> list[str]:
    """The preset names, in definition order."""
    return list(LAMINATES)


def laminate(name: str, ply_thickness: float | None = None) -> list[dict]:
    """A fresh copy of preset ``name``'s plies (bottom to top), optionally re-thicknessed (in).

    Raises KeyError for an unknown name (engine.design.plate turns it into a SpecError).
    """
    plies = copy.deepcopy(LAMINATES[name])
    if ply_thickness is not None:
        for p in plies:
            p["thickness"] = float(ply_thickness)
    return plies
