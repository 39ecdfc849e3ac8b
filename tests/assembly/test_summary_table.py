"""The end-of-run table (mpsframe/assembly/inspect.py:summary_table) on a run whose
open outlet removed fluid, or whose inflows brought it: the start counts, what came
and went, and what remains are named, and the rows a critical entry used; the phase
times with the first (compiling) step apart."""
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


def test_fluid_that_entered_through_an_inflow_is_named():
    summary = _summary(170)
    summary.update(injected_particles=30, removed_particles=10)
    summary["particles"]["inflow_buffer"] = 5
    text = summary_table(summary)
    assert "dummy 0, inflow buffer 5 (total 155 at the start; 30 fluid entered through the inflows, " \
           "10 fluid left through the open outlet, 170 remain)" in text


def test_several_inflows_are_named_with_what_each_let_in():
    summary = _summary(190)
    summary.update(injected_particles=40, inflow_particles={"main": 28, "side": 12})
    assert "  inflows       entered through 'main' 28, 'side' 12" in summary_table(summary)
    summary.update(injected_particles=28, inflow_particles={"main": 28})
    assert "entered through 'main'" not in summary_table(summary)  # one inflow: the particles line says it


def test_the_rows_a_critical_entry_used_are_named():
    summary = _summary(190)
    summary.update(injected_particles=40, inflow_entry_rows={"main": [3, 6], "side": [4, 4]})
    text = summary_table(summary)
    assert "  inflows       'main' entered through its lowest 3 to 6 rows" in text
    assert "  inflows       'side' entered through its lowest 4 rows" in text


def test_nothing_removed():
    text = summary_table(_summary(150))
    assert "(total 150 at the start)" in text and "outlet" not in text


def test_the_step_range_is_shown_when_recorded():
    summary = _summary(150)
    assert "dt " not in summary_table(summary)  # a summary written before the range was recorded
    summary["dt_s"] = {"min": 0.00125, "max": 0.002}
    assert "steps         10, t = 1 s of end_time 1 s; dt 0.00125 to 0.002 s" in summary_table(summary)


def test_the_peak_memory_is_shown_when_recorded():
    summary = _summary(150)
    assert "memory " not in summary_table(summary)  # a summary written before it was recorded
    summary["peak_memory_mib"] = 612.4
    assert "  memory        peak 612 MiB resident" in summary_table(summary)


def test_the_phases_keep_the_first_step_apart():
    summary = _summary(150)
    # a first run: the first step compiled for 30 s, the next 99 steps ran 2 s of neighbours and 6 s of solve
    summary.update(phase_time_s={"neighbours": 20.0, "ppe_solve": 16.0}, loop_wall_s=40.0, output_prepare_s=0.0,
                   first_step_phase_s={"neighbours": 18.0, "ppe_solve": 10.0},
                   segments=[{"first_step_s": 30.0}])
    text = summary_table(summary)
    assert "after the first step + the first step" in text
    assert "    neighbours                  2.000   20.0%  + 18.000" in text
    assert "    ppe_solve                   6.000   60.0%  + 10.000" in text
    # a summary written before the first step was kept apart: the totals, as they were shown
    del summary["first_step_phase_s"]
    assert "    neighbours                 20.000   50.0%" in summary_table(summary)


def test_a_helper_that_compiled_ahead_is_named():
    summary = _summary(150)
    assert "compiling" not in summary_table(summary)
    summary["segments"] = [{"compile_ahead": {"started": False, "why_not": "MPSFRAME_COMPILE_AHEAD=0"}}]
    assert "compiling" not in summary_table(summary)
    summary["segments"] = [{"compile_ahead": {"started": True, "finished_by_itself": False, "exit_code": None,
                                              "ran_s": 27.34}}]
    assert "  compiling     a helper process compiled the later phases' kernels beside the run for 27.3 s" \
        in summary_table(summary)
    assert "resident" not in summary_table(summary).split("  compiling")[1].splitlines()[0]
    summary["segments"][0]["compile_ahead"]["peak_memory_mib"] = 463.4
    assert "(run.compile_ahead; numba's cache was missing kernels), peak 463 MiB resident" in summary_table(summary)


def test_the_solves_on_one_thread_are_named():
    summary = _summary(150)
    summary["solver"] = {"solves": 10, "iterations_mean": 5.0, "iterations_max": 7, "relative_residual_max": 1e-9,
                         "one_thread_solves": 0}
    assert "  solver        10 solves, iterations mean 5.0" in summary_table(summary)
    summary["solver"]["one_thread_solves"] = 8
    assert "  solver        10 solves (8 on one numba thread), iterations mean 5.0" in summary_table(summary)
