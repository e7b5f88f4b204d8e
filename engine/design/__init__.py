"""The design files: the only code that reads user input.

* `engine.design.fields` — the shared field readers and `SpecError`;
* `engine.design.plate`, `engine.design.wing`, `engine.design.flight` — the plate and wing
  design files and the wing's flight condition, validated into frozen dataclasses;
* `engine.design.files` — the kind registry: dict <-> dataclass, canonical JSON, hash,
  reading and writing files;
* `engine.design.matrix` — trade-matrix files; `engine.design.presets` — the shipped
  designs, laminates and trade matrices.

Everything below this package (geometry, the ISA atmosphere) takes validated values;
everything above it (structures, aero, aeroelastic, analysis, sizing, fem, cli, app)
takes these dataclasses.  Units: in, lbf, psi, lb/in^3, degrees.
"""
from __future__ import annotations

from .fields import MISSING, Material, SpecError
from .files import canonical_json, design_hash, from_dict, kinds, load, read_json, save, to_dict
from .plate import PlateDesign, PlateLoads, Ply, PointLoad, signed_area
from .wing import WingDesign

__all__ = [
    "SpecError", "MISSING", "Material", "Ply", "PointLoad", "PlateLoads", "PlateDesign", "WingDesign",
    "from_dict", "to_dict", "canonical_json", "design_hash", "read_json", "load", "save", "kinds",
    "signed_area",
]
