"""The dissertation's named reference planforms (Henson 2017): the uniform and the
swept validation wings (section 4.1, Table 4-1) and the business-jet wing (Table 6-1).

Inches and degrees (semispans and chords in in, leading-edge sweeps in deg).
"""
from __future__ import annotations

import math

from .airfoil import NACA4, Box
from .planform import Planform

__all__ = ["henson_uniform", "henson_swept", "business_jet"]


def henson_uniform(sweep_le_deg: float | None = None) -> Planform:
    """The uniform validation planform (Henson 2017, section 4.1, Table 4-1).

    Semispan 192 in, root chord 72 in, tip chord 35 in (the text; Table 4-1 prints 36),
    a constant-depth "rounded rectangle" section of t/c 0.0833 modelled as ``Box(0.0833)``.
    Table 4-1 gives a sweep of 5.5 deg; with the 35 in tip chord that is exactly the LE
    sweep of the symmetric trapezoid whose mid-chord line is unswept
    (atan(18.5/192) = 5.504 deg), which is the default.  Pass ``sweep_le_deg=0`` for a
    straight leading edge.
    """
    s, cr, ct = 192.0, 72.0, 35.0
    lam = math.degrees(math.atan(0.5 * (cr - ct) / s)) if sweep_le_deg is None else sweep_le_deg
    box = Box(0.0833)
    return Planform.simple(s, cr, ct, lam, root_airfoil=box, tip_airfoil=box)


def henson_swept() -> Planform:
    """The swept validation planform (Henson 2017, section 4.1, Table 4-1): semispan
    192 in, chords 72/35 in, NACA 0015 root to NACA 0006 tip, sweep 30 deg.

    Table 4-1 does not name the sweep's reference line; the leading edge is assumed
    (the same table's 5.5 deg for the uniform wing is its LE sweep, see
    :func:`henson_uniform`).
    """
    return Planform.simple(192.0, 72.0, 35.0, 30.0, root_airfoil=NACA4("0015"), tip_airfoil=NACA4("0006"))


def business_jet() -> Planform:
    """The business-jet wing (Henson 2017, Table 6-1): semispan 20 ft = 240 in, chords
    6 ft / 2.25 ft = 72 / 27 in, sweep 30 deg (taken as the LE sweep, as in section 4.1),
    NACA 2208 root to NACA 1206 tip (t/c 0.08 / 0.06), no twist (none is given).
    Its substructure: :func:`engine.geometry.substructure.business_jet_substructure`."""
    return Planform.simple(240.0, 72.0, 27.0, 30.0, root_airfoil=NACA4("2208"), tip_airfoil=NACA4("1206"))
