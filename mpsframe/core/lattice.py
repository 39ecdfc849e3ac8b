"""Reference constants of the initial cubic lattice: n0 (eq. 5), lambda (eq. 7) and
the asymmetry |F|0 of a flat free-surface particle (eq. 15-16).

They are computed from the stencil of a full lattice of spacing l0 around one
particle, the standard MPS choice ("n0 from a full interior stencil at rest").
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.types import Tuple

from mpsframe.core.signatures import F1, F2, F8, WEIGHT


def stencil_offsets(dim: int, l0: float, re: float, half_space: bool = False) -> np.ndarray:
    """Lattice offsets (m) within re of the origin, origin excluded.  ``half_space``
    keeps only offsets with a non-positive last (vertical) coordinate, i.e. the
    neighbourhood of a particle on a flat free surface."""
    k = int(math.ceil(re / l0)) + 1
    rng = np.arange(-k, k + 1)
    grids = np.meshgrid(*([rng] * dim), indexing="ij")
    off = np.stack([g.ravel() for g in grids], axis=1).astype(np.float64) * l0
    r = np.sqrt((off**2).sum(axis=1))
    keep = (r > 0) & (r < re)
    if half_space:
        keep &= off[:, -1] <= 1e-12
    return off[keep]


@njit(Tuple((F8, F8, F1))(F2, WEIGHT, F8), cache=True)
def _sums(offsets, weight, re):
    n = 0.0
    r2w = 0.0
    f = np.zeros(offsets.shape[1])
    for k in range(offsets.shape[0]):
        r2 = 0.0
        for d in range(offsets.shape[1]):
            r2 += offsets[k, d] ** 2
        r = math.sqrt(r2)
        w = weight(r, re)
        n += w
        r2w += r2 * w
        for d in range(offsets.shape[1]):
            f[d] -= offsets[k, d] / r * w
    return n, r2w, f


def number_density0(dim: int, l0: float, re: float, weight) -> float:
    """n0 = sum_j W(|r_j|) over the full lattice stencil — SPEC eq. (5)."""
    return float(_sums(stencil_offsets(dim, l0, re), weight, re)[0])


def laplacian_lambda(dim: int, l0: float, re: float, weight) -> float:
    """lambda = sum r^2 W / sum W over the full stencil (m^2) — SPEC eq. (7)."""
    n, r2w, _ = _sums(stencil_offsets(dim, l0, re), weight, re)
    return float(r2w / n)


def surface_asymmetry0(dim: int, l0: float, re: float, weight, n0: float) -> float:
    """|F|0 (dimensionless) of a particle on a flat free surface of the lattice — SPEC eq. (15)."""
    _, _, f = _sums(stencil_offsets(dim, l0, re, half_space=True), weight, re)
    return float(dim / n0 * math.sqrt((f**2).sum()))
