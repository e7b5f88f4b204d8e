"""Aerodynamics of the lifting surface: the steady vortex lattice, with Prandtl-Glauert
compressibility, trim and span loads.  Units: in, lbf, psi, deg.

``lattice``     -- strip edges, control stations and chordwise panel edges (spacing laws).
``influence``   -- horseshoe-vortex Biot-Savart velocities and the influence matrix (AIC).
``vlm``         -- ``VortexLattice``: panel geometry, boundary condition, LU solve, trim,
                   post-processing (forces, Trefftz drag, span loads).
``vlm_result``  -- ``VLMResult``, the record of one solution, and its JSON form.
"""
