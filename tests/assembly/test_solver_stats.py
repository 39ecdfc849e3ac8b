"""summary.json's solver section counts the solves a numba solver ran on one thread
(SolveResult.threads; a PPE below its parallel_nonzeros, or one numba thread in all);
a scipy solver says nothing of its threads, so none are counted."""
from __future__ import annotations

import json

import pytest

from mpsframe.assembly import rundir
from mpsframe.assembly.pipeline import SolverStats
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation


@pytest.mark.parametrize("solver, alone", [("pbicgstab", 3), ("pcg", 3), ("cg", 0)])
def test_the_solves_on_one_thread_are_counted(tmp_path, mps, solver, alone):
    scene = mps.write_scene(tmp_path / "s.yaml", mps.tiny_scene_dict(
        numerics={"l0": 0.05, "dt": 0.002, "stages": {"solver": {"type": solver}}}))
    run_simulation(resolve_file(scene), rundir.create_run_dir(tmp_path / "run"), progress=False, max_steps=3)
    stats = json.loads((tmp_path / "run" / "summary.json").read_text())["solver"]
    assert stats["solves"] == 3  # the tiny tank's 30 rows: far below PARALLEL_NONZEROS
    assert stats["one_thread_solves"] == alone


def test_a_resumed_run_continues_the_count():
    stats = SolverStats.from_dict(SolverStats(4, 40, 12, 1e-9, 30, 200, 3).as_dict())
    stats.add(10, 1e-9, 30, 200, threads=1)
    stats.add(10, 1e-9, 30, 200, threads=2)
    assert (stats.solves, stats.one_thread_solves) == (6, 4)
