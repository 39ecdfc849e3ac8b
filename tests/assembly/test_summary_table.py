"""The end-of-run table (mpsframe/assembly/inspect.py:summary_table) on a run whose
open outlet removed fluid: the start counts and what remains are both named."""
from __future__ import annotations

from mpsframe.assembly.inspect import summary_table


def _summary(total):
    return {"status": "completed", "message": "reached end_time = 1 s", "steps": 10, "t_reached": 1.0,
            "end_time": 1.0, "wall_time_s": 2.0, "startup_s": 0.5, "compile_time_s": 0.1, "first_step_s": 0.2,
            "particles": {"fluid": 100, "wall": 50, "dummy": 0}, "particles_total": total,
            "phase_time_s": {}, "loop_wall_s": 1.0, "solver": {}, "sinks": {}, "run_dir": "r"}


def test_removed_fluid_is_named():
    text = summary_table(_summary(140))
    assert "(total 150 at the start; 10 fluid left through the open outlet, 140 remain)" in text


def test_nothing_removed():
    text = summary_table(_summary(150))
    assert "(total 150 at the start)" in text and "outlet" not in text
