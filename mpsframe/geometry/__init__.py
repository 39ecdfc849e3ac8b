"""Solid primitives as signed distance functions, and the particle lattice they cut."""
