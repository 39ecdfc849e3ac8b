"""Explicit numba signatures for kernels that take the weight function as an argument.

A compiled function passed as an argument is typed by its identity, which changes
from process to process and defeats numba's on-disk cache.  Declaring the argument as
a first-class function type ``WEIGHT`` instead makes the compiled code independent of
which kernel is passed, so it is cached once and reused by every kernel choice
(built-in or plugin) — the price is an indirect call per pair, which
:func:`mpsframe.core.kernels.kernel_weight` avoids for the built-in kernels.
:func:`njit_on_first_call` defers such a compilation to the kernel's first call, so a
scene compiles only the kernels of the stages it chose.
"""
from __future__ import annotations

import functools

import numba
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


class CompiledOnFirstCall:
    """A numba kernel with an explicit signature that is compiled, or loaded from numba's
    cache, when it is first called rather than when its module is imported.

    ``njit(signature)`` compiles at import, so every kernel of an imported module was
    compiled for every scene: both PPE assemblies, both pressure gradients, the viscous
    Laplacian of a scene with nu = 0.  Behind this wrapper a scene compiles only the
    kernels its phases call (``mpsframe check`` and a run's build call none of them).
    ``py_func`` is the Python function, as on a numba dispatcher; ``dispatcher`` the
    compiled one; ``is_compiled`` says whether it has been made in this process."""

    def __init__(self, py_func, signature, options):
        functools.update_wrapper(self, py_func)
        self.py_func = py_func
        self._signature, self._options = signature, options
        self._dispatcher = None

    @property
    def is_compiled(self) -> bool:
        return self._dispatcher is not None

    @property
    def dispatcher(self):
        if self._dispatcher is None:
            self._dispatcher = numba.njit(self._signature, **self._options)(self.py_func)
        return self._dispatcher

    def __call__(self, *args):
        return self.dispatcher(*args)


#: every kernel made with :func:`njit_on_first_call`, by "module.name"
ON_FIRST_CALL: dict[str, CompiledOnFirstCall] = {}


def njit_on_first_call(signature, **options):
    """``numba.njit(signature, **options)``, compiled on the first call (:class:`CompiledOnFirstCall`).
    Only for kernels called from Python: a compiled caller needs the dispatcher itself.
    Under NUMBA_DISABLE_JIT the Python function is returned, as numba.njit does."""

    def wrap(py_func):
        if numba.config.DISABLE_JIT:
            return py_func
        kernel = CompiledOnFirstCall(py_func, signature, options)
        ON_FIRST_CALL[f"{py_func.__module__}.{py_func.__qualname__}"] = kernel
        return kernel

    return wrap
