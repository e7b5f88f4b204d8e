"""The dissertation's cases, loadable by name.

* Laminates (``engine.design.presets.laminates``): named ply stacks (QI, AP, UD, VAT1..3)
  used by design files as ``"laminate": {"preset": "QI"}``.
* Designs: complete design files ``engine/design/presets/<name>.json`` (validation wings,
  VAT panels, ...).  ``design_names()`` lists them, ``load_design(name)`` returns the
  raw dict (pass it to ``engine.design.from_dict`` or ``engine.run``).
* Trade matrices: ``trades/<name>.json`` (read by `engine.design.matrix`).

This package reads only its own files; the design readers import it.
"""
from __future__ import annotations

import json
from pathlib import Path

from .laminates import DESCRIPTIONS, LAMINATES, PLY_THICKNESS, laminate
from .laminates import names as laminate_names

__all__ = [
    "LAMINATES", "DESCRIPTIONS", "PLY_THICKNESS", "laminate", "laminate_names",
    "design_names", "design_path", "load_design",
]

_HERE = Path(__file__).resolve().parent


def design_names() -> list[str]:
    """Names of the design-file presets shipped in this package (sorted)."""
    return sorted(p.stem for p in _HERE.glob("*.json"))


def design_path(name: str) -> Path:
    """Path of design preset ``name``, one of `design_names()` (a name, never a path);
    KeyError listing the known names otherwise."""
    known = design_names()
    if not isinstance(name, str) or name not in known:
        shown = repr(name)[:40] if isinstance(name, str) and "/" not in name and "\\" not in name else "that name"
        raise KeyError(f"unknown design preset {shown}; known: {', '.join(known) or '(none)'}")
    return _HERE / f"{name}.json"


def load_design(name: str) -> dict:
    """The raw design dict of preset ``name`` (not yet validated)."""
    with open(design_path(name), encoding="utf-8") as fh:
        return json.load(fh)
