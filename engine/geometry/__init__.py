"""Wing geometry: airfoils, planforms, substructure, OpenVSP DegenGeom import.

Units: inches and degrees; axes x aft, y outboard (root at y = 0), z up.

* :mod:`.airfoil`      - ``Airfoil`` interface, ``NACA4``, ``Selig``, ``Box``,
  ``ScaledAirfoil``, ``blend``, ``airfoil_from_spec``
* :mod:`.segment`      - ``Segment`` (one trapezoid) and its design-file form
* :mod:`.planform`     - ``Planform`` (+ ``to_dict``/``from_dict``), ``TWIST_AXIS``
* :mod:`.reference_planforms` - ``henson_uniform``, ``henson_swept``, ``business_jet``
* :mod:`.substructure` - ``Member``, ``Spars``, ``Ribs``, spar/rib lines, web heights,
  cap offsets, ``skin_panels``
* :mod:`.degengeom`    - ``read_degengeom`` (the DegenGeom CSV reader), ``Component``,
  ``Plate``, ``DegenGeomError``
* :mod:`.vsp`          - ``wing_from_degengeom``, ``import_vsp``
"""
from .airfoil import NACA4, Airfoil, Blended, Box, ScaledAirfoil, Selig, airfoil_from_spec, blend, cosine_spacing
from .degengeom import Component, DegenGeomError, Plate, read_degengeom
from .planform import TWIST_AXIS, Planform
from .reference_planforms import business_jet, henson_swept, henson_uniform
from .segment import Segment
from .substructure import (
                      Member,
                      Ribs,
                      SkinPanel,
                      Spars,
                      business_jet_substructure,
                      cap_offsets,
                      henson_tow_steered_substructure,
                      rib_lines,
                      rib_stations,
                      skin_panels,
                      spar_lines,
                      spar_x,
                      web_extent,
                      web_height,
)
from .vsp import import_vsp, wing_from_degengeom

__all__ = [
    "Airfoil", "NACA4", "Selig", "Box", "ScaledAirfoil", "Blended", "blend", "airfoil_from_spec",
    "cosine_spacing",
    "Segment", "Planform", "TWIST_AXIS", "henson_uniform", "henson_swept", "business_jet",
    "Member", "Spars", "Ribs", "SkinPanel", "spar_x", "spar_lines", "rib_stations", "rib_lines",
    "web_height", "cap_offsets", "web_extent", "skin_panels", "business_jet_substructure",
    "henson_tow_steered_substructure",
    "DegenGeomError", "Component", "Plate", "read_degengeom", "wing_from_degengeom", "import_vsp",
]
