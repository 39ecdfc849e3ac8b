"""Numerical core: numba kernels over structure-of-arrays particle state.

Imports numpy and numba only — nothing of mpsframe above it (DESIGN §1).  Kernels
return status codes; the Python layers above raise.
"""
