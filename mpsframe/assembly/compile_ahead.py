"""Compile the late phases' numba kernels in a second process while a run compiles the early ones.

A run's first step on a machine whose numba cache is empty compiles every kernel of
its scene in turn, one core busy and the others idle: about a minute for
``configs/collapse2d.yaml`` (docs/performance.md).  ``run.compile_ahead`` starts a
helper process beside the run (``python -m mpsframe.assembly.compile_ahead``).  It
builds the same scene, at a coarser l0 where it holds more than ``HELPER_PARTICLES``
particles (numba compiles for types, not sizes; bend90 at l0 = 0.02 m becomes 42,180
particles at 0.063 m), and runs the step's phases from the last one backwards.
The run compiles from the first phase forwards, starting with the neighbour search and
the start's measures, which the helper leaves out.  Each kernel the helper has finished
is in numba's on-disk cache when the run comes to it, and is loaded from there instead
of compiled again.  The helper's results are thrown away; it changes no number of the
run (the same code, compiled the same way).  The run stops the helper after its first
step.  By then the run has every kernel it needs.

The helper is not started with one usable core, under ``NUMBA_DISABLE_JIT``, or with
``MPSFRAME_COMPILE_AHEAD=0`` in the environment (the test suite sets it: its many small
runs find the cache warm).
"""
from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba.core import config as numba_config
from numba.core import event

from mpsframe.assembly.memory import resident_peak_mib
from mpsframe.assembly.pipeline import START_MEASURES, build_simulation, list_radii
from mpsframe.assembly.resolve import resolve_file
from mpsframe.core.state import NeighbourList

#: the helper builds its scene at a coarser l0 when the run has more particles than this
HELPER_PARTICLES = 20_000
#: the helper gives up after this long (s), whatever is left
HELPER_TIME_LIMIT_S = 600.0
#: the run's phases that the helper leaves to the run: measure_start runs them first, and
#: number_density_k calls the number density's kernel again
RUN_COMPILES_THESE = START_MEASURES + ("number_density_k",)
ENVIRONMENT_SWITCH = "MPSFRAME_COMPILE_AHEAD"
#: the helper's last line on stdout: "peak_memory_mib 361.4"
PEAK_LINE = "peak_memory_mib"
#: why a run did not start it where it would not fit in memory (assembly/memory.py, helper_fits)
NO_ROOM = "this machine's memory would not hold the helper beside the run"


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def wanted(enabled: bool, fits: bool = True) -> tuple[bool, str]:
    """Whether a run may start the helper, and if not, why (for the summary).  ``fits``:
    whether the helper fits in this machine's memory beside the run (memory.helper_fits)."""
    if not enabled:
        return False, "run.compile_ahead is false"
    if os.environ.get(ENVIRONMENT_SWITCH, "1").strip() == "0":
        return False, f"{ENVIRONMENT_SWITCH}=0"
    if numba_config.DISABLE_JIT:
        return False, "NUMBA_DISABLE_JIT is set"
    if usable_cores() < 2:
        return False, "one usable core"
    if not fits:
        return False, NO_ROOM
    return True, ""


def helper_l0(l0: float, dim: int, particles: int) -> float:
    """The l0 (m) of the helper's scene: the run's, or coarser by the D-th root of the
    particles over HELPER_PARTICLES (the walls of a 3D scene thin out only as l0^-2, so
    it keeps more than that)."""
    if particles <= HELPER_PARTICLES:
        return l0
    return l0 * (particles / HELPER_PARTICLES) ** (1.0 / dim)


class CompileAhead:
    """The helper of one run, started at the run's first numba compilation (a kernel not
    in the cache): a run whose cache holds every kernel starts none."""

    def __init__(self, config_file: Path, l0: float, dim: int, particles: int):
        self.command = [sys.executable, "-m", "mpsframe.assembly.compile_ahead", str(config_file),
                        "--l0", repr(helper_l0(l0, dim, particles)), "--parent", str(os.getpid())]
        self.process: subprocess.Popen | None = None
        self.error = ""
        self.started_at = 0.0
        self._listener = _FirstCompile(self._start)
        event.register("numba:compile", self._listener)

    def _start(self) -> None:
        try:
            # its own session: a Ctrl-C at the terminal goes to the run, which stops the helper
            # its stdout: one line at its end, its peak memory (main)
            self.process = subprocess.Popen(self.command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                            stderr=subprocess.DEVNULL, start_new_session=True, text=True)
            self.started_at = time.perf_counter()
        except OSError as exc:  # the run compiles alone
            self.error = f"the helper did not start: {exc}"

    def stop(self) -> dict:
        """Stop watching, end the helper (it may be compiling: numba's cache writes whole
        files only) and say what it did, for the summary."""
        event.unregister("numba:compile", self._listener)
        if self.process is None:
            return {"started": False, "why_not": self.error or "numba compiled nothing: its cache had every kernel"}
        code = self.process.poll()
        peak = None
        if code is None:
            peak = resident_peak_mib(self.process.pid)  # while it still lives
            self.process.terminate()
        try:
            said, _ = self.process.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            said, _ = self.process.communicate()
        if peak is None:  # it ended by itself and said its peak
            peak = next((float(line.split()[1]) for line in said.splitlines() if line.startswith(PEAK_LINE)), None)
        report = {"started": True, "finished_by_itself": code is not None, "exit_code": code,
                  "ran_s": round(time.perf_counter() - self.started_at, 3)}
        if peak is not None:
            report["peak_memory_mib"] = round(peak, 1)
        return report


class _FirstCompile(event.Listener):
    """Calls ``then()`` once, when numba begins its first compilation."""

    def __init__(self, then):
        self.then = then

    def on_start(self, ev):
        then, self.then = self.then, None
        if then is not None:
            then()

    def on_end(self, ev):
        pass


# -- the helper process -------------------------------------------------------------------

def tree_lists(sim) -> None:
    """Give ``sim`` the neighbour lists of its particles where they stand (rows for fluid
    particles only, as the pipeline's), found with scipy instead of the numba search the
    run compiles itself."""
    from scipy.spatial import cKDTree  # only in the helper process

    st = sim.state
    tree = cKDTree(st["x"])
    fluid = st["type"] == 0

    def csr(radius):
        pairs = tree.query_pairs(radius, output_type="ndarray")  # i < j
        i = np.concatenate([pairs[:, 0], pairs[:, 1]])
        j = np.concatenate([pairs[:, 1], pairs[:, 0]])
        keep = fluid[i]
        i, j = i[keep], j[keep]
        by_row = np.argsort(i, kind="stable")
        start = np.zeros(st.n + 1, dtype=np.int64)
        np.cumsum(np.bincount(i, minlength=st.n), out=start[1:])
        return NeighbourList(start, j[by_row].astype(np.int32), radius)

    r_max, r_near, two = list_radii(sim.ctx)
    sim.nbrs = sim.nbrs_at_r_star = csr(r_max)
    sim.near = sim.near_at_r_star = csr(r_near) if two else sim.nbrs


def helper_order(names: list[str]) -> list[str]:
    """The step's phases from the last backwards, without those the run compiles first;
    the PPE's solve right after its matrix (it solves that system)."""
    order = [n for n in reversed(names) if n not in RUN_COMPILES_THESE and n != "ppe_matrix"]
    if "ppe_solve" in order:
        order.insert(order.index("ppe_solve"), "ppe_matrix")
    elif "ppe_matrix" in names:
        order.append("ppe_matrix")
    return order


def compile_phases(sim, parent: int | None, deadline: float) -> list[str]:
    """Run the phases of :func:`helper_order` once each on ``sim``; a phase that fails (a
    solve of the coarse scene that does not converge) has compiled its kernels all the
    same.  Returns the phases run."""
    tree_lists(sim)
    st = sim.state
    # a free surface where a fluid particle has fewer neighbours than most, so that the
    # PPE has its Dirichlet rows (any will do: the numbers are thrown away)
    fluid = st["type"] == 0
    counts = np.diff(sim.near.start)
    st["surface"][:] = fluid & (counts < 0.9 * (counts[fluid].max() if fluid.any() else 0))
    by_name = {p.name: p for p in sim.phases}
    ran = []
    dt = sim.res.config.numerics.dt
    for name in helper_order(list(by_name)):
        if time.perf_counter() > deadline or (parent is not None and os.getppid() != parent):
            break
        try:
            by_name[name].run(dt)
        except Exception:  # noqa: BLE001 - the helper only compiles; its numbers are thrown away
            pass
        ran.append(name)
    return ran


def main(argv: list[str] | None = None) -> int:
    for name in ("SIGINT", "SIGHUP"):  # Ctrl-C and a closed terminal reach the group: the run stops the helper
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_IGN)
    parser = argparse.ArgumentParser(prog="python -m mpsframe.assembly.compile_ahead")
    parser.add_argument("config")
    parser.add_argument("--l0", type=float, required=True)
    parser.add_argument("--parent", type=int, default=None)
    args = parser.parse_args(argv)
    deadline = time.perf_counter() + HELPER_TIME_LIMIT_S
    try:
        res = resolve_file(Path(args.config), [f"numerics.l0={args.l0!r}"])
        sim = build_simulation(res)
    except Exception:  # noqa: BLE001 - a scene that does not build coarser: the run compiles alone
        return 1
    compile_phases(sim, args.parent, deadline)
    peak = resident_peak_mib()
    if peak is not None:
        print(f"{PEAK_LINE} {peak:.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
