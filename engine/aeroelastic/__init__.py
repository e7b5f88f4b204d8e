"""Static aero-structural coupling of the Ritz wing and the vortex lattice.

* `loads` — the lattice of a flight condition, its trimmed or fixed-alpha solution,
  the panel forces on the wing, the JSON summary;
* `operators` — the exact linear coupled operators F = B a + A q, closed-form trim and
  exact design sensitivities (used by the analysis and by the sizing);
* `loop` — the iterative loop (relaxation, Aitken) that checks the operators.
"""
