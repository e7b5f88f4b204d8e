"""Aerodynamics of the lifting surface: the steady vortex lattice (`vlm`), with
Prandtl-Glauert compressibility, trim and span loads.  Units: in, lbf, psi, deg."""
