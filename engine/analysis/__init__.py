"""Design file -> results: validate a design dict and run its analyses.

`run(design)` dispatches on the design's kind: `engine.analysis.plate` (buckling, modes,
static) or `engine.analysis.wing` (weight, modes, static, aero, aeroelastic, margins),
inside a BLAS thread limit, and stamps the results with the design hash and the engine
version.
"""
from __future__ import annotations

from ..design import SpecError, design_hash, from_dict, kinds
from ..threads import limited
from ..version import __version__
from .plate import analyze as analyze_plate
from .wing import analyze as analyze_wing

__all__ = ["run", "analyze_plate", "analyze_wing"]


def run(design: dict) -> dict:
    """Validate a design dict, run its analyses, return JSON-ready results.

    Raises `engine.design.SpecError` (a ValueError) naming the bad field.
    """
    d = from_dict(design)
    if d.kind == "plate":
        with limited():
            out = analyze_plate(d)
    elif d.kind == "wing":
        with limited():
            out = analyze_wing(d)
    else:  # pragma: no cover - the reader rejects unknown kinds
        raise SpecError("kind", d.kind, f"known kinds: {', '.join(kinds())}")
    out["hash"] = design_hash(d)
    out["engine_version"] = __version__
    return out
