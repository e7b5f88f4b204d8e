"""steerwing engine: pure numerics (numpy, scipy) for tow-steered composite wings.

`engine.run(design_dict) -> dict` runs a design file (see README) and returns
JSON-ready results.  The engine never imports dash, plotly, flask or the app.

Packages, from the bottom up (each imports only those below it; `make test` checks
the contract with import-linter):

* `engine.atmosphere`, `engine.threads` — the ISA standard atmosphere, BLAS thread limits;
* `engine.geometry` — airfoils, planform, spars/ribs/skin panels, OpenVSP DegenGeom;
* `engine.design` — the design files (the only code that reads user input) and presets;
* `engine.structures` — materials, laminates, fibre paths, the Ritz method, the plate,
  the wing model, its modes, weight, allowables and skin panels;
* `engine.aero` — the vortex lattice;
* `engine.aeroelastic` — the lattice's loads on the wing, the exact coupled operators
  and trim, and the iterative loop that checks them;
* `engine.analysis` — design file -> results (`run`);
* `engine.sizing` — the skin sizing and trade matrices;  `engine.fem` — CalculiX and
  Nastran models of the same designs, and the Ritz-vs-FE comparison;
* `engine.cli` — the command line.
"""
from __future__ import annotations

from .version import __version__

__all__ = ["run", "__version__"]


def run(design: dict) -> dict:
    """Validate a design dict, run its analyses, return JSON-ready results
    (`engine.analysis.run`).  Raises `engine.design.SpecError` (a ValueError) naming
    the bad field."""
    from .analysis import run as run_analysis
    return run_analysis(design)
