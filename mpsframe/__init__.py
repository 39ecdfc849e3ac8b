"""mpsframe: a config-driven modified-MPS particle simulator for free-surface flow."""
import os

# numba's OpenMP threads spin after each parallel loop unless told otherwise, and on a
# 2-core machine the spinning thread slows the serial code between loops: the multigrid
# PPE solve of Case A at l0 = 0.02 m took 105 ms per step spinning and 50 ms passive,
# the Jacobi solve 140 and 145 ms (docs/performance.md).  Set before numba starts its
# threads; a value the user has set is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"
