"""What every stage kind looks like: a name, a parameter model, and a builder.

A stage class carries ``name`` (stable snake-case), ``Params`` (pydantic, unknown keys
forbidden, descriptions with units), the fields it ``reads`` and ``writes``, and
``build(ctx)`` returning the callable the assembled step runs once per step.  Compiled
numba functions are passed to the core kernels as arguments, which keeps numba's
on-disk cache effective (DESIGN §3).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, ClassVar, NamedTuple

import numpy as np

from mpsframe.config.strict import Strict
from mpsframe.core.kernels import PLUGIN


class StageParams(Strict):
    """Base of every stage's parameters: unknown keys are errors, and inf or nan too."""


@dataclass(frozen=True)
class BuildContext:
    """Scene constants a stage may close over (SI units).

    ``re_n``, ``re_grad``, ``re_lap``: influence radii (m) of number density, gradient
    and Laplacian; ``n0*``: lattice number densities at those radii (eq. 5);
    ``lam``: lambda of eq. (7) at ``re_lap`` (m^2); ``kernel``: the compiled
    ``W(r, re)`` (None while the kernel itself is being built); ``kernel_id``: its id
    for the core operators (:mod:`mpsframe.core.kernels`).
    """

    dim: int
    l0: float
    rho: float
    nu: float
    gravity: np.ndarray
    re_n: float
    re_grad: float
    re_lap: float
    kernel: Callable | None = None
    kernel_id: int = PLUGIN
    n0: float = float("nan")
    n0_grad: float = float("nan")
    n0_lap: float = float("nan")
    lam: float = float("nan")


class Stage:
    """Base class of all stages (see the module docstring)."""

    kind: ClassVar[str]
    name: ClassVar[str]
    Params: ClassVar[type[StageParams]] = StageParams
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    #: solvers only: True when the method needs a symmetric matrix (CG and its kin)
    requires_symmetric: ClassVar[bool] = False
    #: solvers only: True when the solve also takes the unknowns' positions (m), one row
    #: per unknown: ``solve(A, b, x0, positions)`` (a geometric multigrid needs them)
    uses_positions: ClassVar[bool] = False

    def __init__(self, params: StageParams | None = None):
        self.params = params if params is not None else self.Params()

    def build(self, ctx: BuildContext) -> Any:
        raise NotImplementedError

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        """Solvers only: bytes one solve allocates besides the matrix, for ``rows`` unknowns
        and ``nnz`` non-zeros (vectors, preconditioner); ``mpsframe check`` adds it to its
        memory estimate.  0 unless a stage says otherwise."""
        return 0

    def scene_problem(self, config) -> str | None:
        """Why this stage cannot serve the validated scene ``config`` (None: it can)."""
        return None

    def fields_read(self) -> tuple[str, ...]:
        """Fields read by this configured instance (may depend on its params)."""
        return self.reads


VECTOR_ENTRY_BYTES = 8  # float64


def vector_bytes(count: int, rows: int) -> int:
    """Bytes of ``count`` float64 vectors of ``rows`` entries (a solver's work vectors)."""
    return count * rows * VECTOR_ENTRY_BYTES


class SolveResult(NamedTuple):
    x: np.ndarray
    iterations: int
    residual: float  # relative residual |b - A x| / |b|
    converged: bool
    threads: int | None = None  # the numba threads the solve ran on (None: the stage does not say)
