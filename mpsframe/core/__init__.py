"""Numerical core: numba kernels over structure-of-arrays particle state.

Imports numpy and numba only — nothing of mpsframe above it (DESIGN §1).  Kernels
return status codes; the Python layers above raise.
"""
import numba

from mpsframe.core import cache_saves, cache_stamps

# Start numba's threading layer before any kernel is loaded from numba's cache.  A cached
# kernel without parallel=True that calls one with it (build_neighbour_list, the Krylov
# solvers) needs the layer's scheduling symbols, and numba loads them only when a parallel
# kernel runs or is compiled: loaded first in a process, such a kernel stopped it with
# "LLVM ERROR: Symbol not found: allocate_sched" or a segmentation fault (numba/numba#4807,
# #10184).  Starting the layer takes about 50 ms, which a run paid at its first parallel
# kernel before.
numba.get_num_threads()

# A cached kernel is stale when an mpsframe file it imports has changed, not only its own
# (numba looks at its own file only: mpsframe.core.cache_stamps).  Installed before any
# kernel below is declared.  And two processes saving one kernel's code at once (test
# workers, a run and its compile-ahead helper) cannot mix up its data files
# (mpsframe.core.cache_saves).
cache_stamps.install()
cache_saves.install()
