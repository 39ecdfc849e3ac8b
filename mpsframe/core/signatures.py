"""Explicit numba signatures for kernels that take the weight function as an argument.

A compiled function passed as an argument is typed by its identity, which changes
from process to process and defeats numba's on-disk cache.  Declaring the argument as
a first-class function type ``WEIGHT`` instead makes the compiled code independent of
which kernel is passed, so it is cached once and reused by every kernel choice
(built-in or plugin) — the price is an indirect call per pair, which
:func:`mpsframe.core.kernels.kernel_weight` avoids for the built-in kernels.
"""
from __future__ import annotations

from numba import types

F8 = types.float64
F1 = types.float64[:]
F2 = types.float64[:, :]
I1 = types.int8[:]
I32 = types.int32[:]
I64 = types.int64[:]
B1 = types.boolean[:]
B = types.boolean

#: signature of a kernel ``W(r, re) -> float`` (r, re in m)
KERNEL_SIGNATURE = types.float64(types.float64, types.float64)
WEIGHT = types.FunctionType(KERNEL_SIGNATURE)
#: the kernel's id for :func:`mpsframe.core.kernels.kernel_weight`, passed before ``WEIGHT``
KIND = types.int64
