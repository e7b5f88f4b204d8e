"""Structural mechanics of laminated plates and built-up wings (Appendices A-B).

* `materials`, `laminate`, `fiberpath` — lamina stiffness, laminates, tow paths;
* `ritz` — the Legendre Ritz method: basis, bilinear map, quadrature, assembly,
  boundary conditions (null space), solvers;
* `plate` — a quadrilateral panel, straight or tow-steered (static, modes, buckling);
* `wing` — the built-up wing as a Ritz equivalent plate; `from_design` builds it and
  its load vectors from a wing design file; `modes` labels its mode shapes; `weight`
  integrates its weight; `allowables` is the strain criterion; `panels` the batched
  buckling of its skin panels.

Units: in, lbf, psi, lb/in^3; fibre angles here from +x.
"""
