"""The helper that compiles a run's later kernels beside it (assembly/compile_ahead.py):
the phases it takes, the lists it gives them, when it starts and stops, and that a run
after it loads the kernels of those phases from numba's cache instead of compiling them."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest

from mpsframe.assembly import compile_ahead
from mpsframe.assembly.inspect import compile_line
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.core.neighbours import build_neighbour_rows

STABLE_2D = {  # the shipped 2D configs' stages: numba's BiCGSTAB, the corrected Laplacian and gradient
    "numerics": {"l0": 0.05, "dt": 0.002, "re_laplacian": 2.1, "laplacian": "corrected",
                 "stages": {"gradient": {"type": "corrected", "reference": "min_dynamic"},
                            "solver": {"type": "pbicgstab"}, "collision": {"type": "pairwise", "distance": 1.0}}},
}


def test_the_helper_runs_the_step_backwards_without_the_start_measures():
    names = ["gates", "neighbours", "number_density_k", "viscosity", "predict", "collision", "pairs_at_r_star",
             "number_density", "free_surface", "ppe_source", "ppe_matrix", "ppe_solve", "pressure_gradient",
             "correct", "wall_clearance", "guards"]
    assert compile_ahead.helper_order(names) == [
        "guards", "wall_clearance", "correct", "pressure_gradient", "ppe_matrix", "ppe_solve", "ppe_source",
        "collision", "predict", "viscosity", "gates"]


def test_the_helper_coarsens_only_a_large_scene():
    assert compile_ahead.helper_l0(0.02, 3, compile_ahead.HELPER_PARTICLES) == 0.02
    l0 = compile_ahead.helper_l0(0.02, 3, 8 * compile_ahead.HELPER_PARTICLES)
    assert l0 == pytest.approx(0.04)  # 8 times the particles: twice the spacing in 3D
    assert compile_ahead.helper_l0(0.01, 2, 4 * compile_ahead.HELPER_PARTICLES) == pytest.approx(0.02)


def test_the_helpers_lists_hold_the_pairs_of_the_numba_search(tmp_path, mps):
    scene = mps.write_scene(tmp_path / "s.yaml", mps.tiny_scene_dict(**STABLE_2D))
    sim = build_simulation(resolve_file(scene))
    compile_ahead.tree_lists(sim)
    x, fluid = sim.state["x"], sim.state["type"] == 0
    for lists in (sim.nbrs, sim.near):
        start, index = build_neighbour_rows(x, lists.radius, fluid)
        assert np.array_equal(start, lists.start)  # rows of fluid particles only, as the pipeline's
        assert lists.index.dtype == index.dtype == np.int32 and lists.start.dtype == np.int64
        for i in range(sim.state.n):
            assert sorted(lists.index[lists.start[i]:lists.start[i + 1]]) == sorted(index[start[i]:start[i + 1]])
    assert sim.nbrs_at_r_star is sim.nbrs and sim.near_at_r_star is sim.near


def test_when_a_run_may_start_the_helper(monkeypatch):
    monkeypatch.delenv(compile_ahead.ENVIRONMENT_SWITCH, raising=False)
    monkeypatch.setattr(compile_ahead, "usable_cores", lambda: 2)
    assert compile_ahead.wanted(True) == (True, "")
    assert compile_ahead.wanted(True, fits=False) == (False, compile_ahead.NO_ROOM)
    assert compile_ahead.wanted(False) == (False, "run.compile_ahead is false")
    monkeypatch.setenv(compile_ahead.ENVIRONMENT_SWITCH, "0")
    assert compile_ahead.wanted(True) == (False, "MPSFRAME_COMPILE_AHEAD=0")
    monkeypatch.setenv(compile_ahead.ENVIRONMENT_SWITCH, "1")
    monkeypatch.setattr(compile_ahead, "usable_cores", lambda: 1)
    assert compile_ahead.wanted(True) == (False, "one usable core")


def test_the_helper_starts_at_the_first_compilation_and_is_stopped(tmp_path):
    watch = compile_ahead.CompileAhead(tmp_path / "config.resolved.yaml", 0.05, 2, 100)
    watch.command = [sys.executable, "-c", "import time; time.sleep(120)"]  # stands in for the helper
    assert watch.process is None  # nothing compiled yet
    numba.njit(lambda a: a + 1)(1)  # a new function: numba compiles it
    process = watch.process
    assert process is not None and process.poll() is None
    report = watch.stop()
    assert report["started"] is True and report["finished_by_itself"] is False
    assert process.poll() is not None  # ended, and reaped
    # the stand-in's own peak (a bare interpreter), not this process's (numba and the suite)
    assert 0 < report["peak_memory_mib"] < 100
    numba.njit(lambda a: a + 2)(1)
    assert watch.process is process  # the watch is gone with stop(): no second helper

    idle = compile_ahead.CompileAhead(tmp_path / "config.resolved.yaml", 0.05, 2, 100)
    assert idle.stop() == {"started": False, "why_not": "numba compiled nothing: its cache had every kernel"}


def test_a_helper_that_ended_by_itself_reports_its_exit_and_its_peak_memory(tmp_path):
    watch = compile_ahead.CompileAhead(tmp_path / "config.resolved.yaml", 0.05, 2, 100)
    # stands in for the helper: 76 MiB written, then its peak said as the helper says it
    memory_py = Path(compile_ahead.__file__).with_name("memory.py")  # alone: numpy, numba, scipy not loaded
    watch.command = [sys.executable, "-c", "import importlib.util as u; "
                     f"s = u.spec_from_file_location('memory', {str(memory_py)!r}); m = u.module_from_spec(s); "
                     f"s.loader.exec_module(m); x = b'm' * 80_000_000; print({compile_ahead.PEAK_LINE!r}, "
                     "m.resident_peak_mib())"]
    numba.njit(lambda a: a + 3)(1)
    assert watch.process.wait(timeout=120) == 0
    report = watch.stop()
    assert report["finished_by_itself"] is True and report["exit_code"] == 0
    assert 76 < report["peak_memory_mib"] < 76 + 40  # its own: a bare interpreter and the bytes


def test_a_cli_run_records_why_it_started_no_helper(tiny_scene, tmp_path, mps):
    out = tmp_path / "run"
    r = mps.run_cli("run", tiny_scene, "--out", out, "--max-steps", "2")
    assert r.returncode == 0, r.stderr
    segment = json.loads((out / "summary.json").read_text())["segments"][-1]
    assert segment["compile_ahead"] == {"started": False, "why_not": "MPSFRAME_COMPILE_AHEAD=0"}  # conftest
    r = mps.run_cli("run", tiny_scene, "--out", out, "--overwrite", "--max-steps", "2",
                    "--set", "run.compile_ahead=false", env={compile_ahead.ENVIRONMENT_SWITCH: "1"})
    assert r.returncode == 0, r.stderr
    segment = json.loads((out / "summary.json").read_text())["segments"][-1]
    assert segment["compile_ahead"] == {"started": False, "why_not": "run.compile_ahead is false"}


# which top-level kernels a first step compiles, in a fresh process on the given numba cache
PROBE = r"""
import json, sys
from pathlib import Path
from numba.core import event
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file

depth, compiled = [0], set()
class Top(event.Listener):
    def on_start(self, ev):
        if depth[0] == 0:
            compiled.add(ev.data["dispatcher"].py_func.__qualname__)
        depth[0] += 1
    def on_end(self, ev):
        depth[0] -= 1
sim = build_simulation(resolve_file(Path(sys.argv[1])))
event.register("numba:compile", Top())
sim.measure_start()
sim.step(0.002)
print(json.dumps(sorted(compiled)))
"""

# the top-level kernels of the phases the helper takes (pipeline.py, the stages of STABLE_2D)
HELPERS_KERNELS = {"assemble_ppe_corrected", "pbicgstab_jacobi", "corrected_gradient", "pressure_velocity_change",
                   "correct", "enforce_wall_clearance", "collision_velocity_change", "predict", "add_gravity",
                   "scatter_pressure", "gather_pressure", "compute_laplacian_vector", "compute_divergence",
                   "mixed_source"}
# the neighbour search, the number density (eq. 5), the free surface (eqs. 15-16)
RUNS_KERNELS = {"build_skinned_rows", "local_skins", "compute_number_density", "compute_asymmetry"}


def test_a_run_after_the_helper_loads_the_late_phases_kernels_from_the_cache(tmp_path, mps):
    scene = mps.write_scene(tmp_path / "s.yaml", mps.tiny_scene_dict(**STABLE_2D))
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba_cache"), "NUMBA_NUM_THREADS": "1"}
    helper = subprocess.run([sys.executable, "-m", "mpsframe.assembly.compile_ahead", str(scene), "--l0", "0.05"],
                            env=env, capture_output=True, text=True, timeout=600)
    assert helper.returncode == 0, helper.stderr
    probe = subprocess.run([sys.executable, "-c", PROBE, str(scene)], env=env, capture_output=True, text=True,
                           timeout=600)
    assert probe.returncode == 0, probe.stderr
    compiled = set(json.loads(probe.stdout.strip().splitlines()[-1]))
    assert RUNS_KERNELS <= compiled  # the run's own part: the cache was empty before the helper
    assert not compiled & HELPERS_KERNELS, compiled & HELPERS_KERNELS


def test_check_says_whether_a_first_run_compiles_in_two_processes(tiny_scene, mps, monkeypatch):
    monkeypatch.setattr(compile_ahead, "usable_cores", lambda: 2)  # in this process only: the CLI's are real
    r = mps.run_cli("check", tiny_scene)  # the suite's MPSFRAME_COMPILE_AHEAD=0 (conftest)
    assert r.returncode == 0, r.stderr
    assert ("compiling  kernels missing from numba's cache are compiled by the run alone (MPSFRAME_COMPILE_AHEAD=0)"
            in r.stdout)
    monkeypatch.setenv(compile_ahead.ENVIRONMENT_SWITCH, "1")
    assert compile_line(resolve_file(tiny_scene), 200).endswith(
        "the later phases' on the same scene (run.compile_ahead)")
    many = 8 * compile_ahead.HELPER_PARTICLES  # 2D: the helper's spacing sqrt(8) times the run's 0.05 m
    assert "on the scene at l0 = 0.141 m" in compile_line(resolve_file(tiny_scene), many)


def test_a_run_starts_no_helper_where_the_two_would_not_fit_in_memory(tiny_scene, tmp_path, monkeypatch):
    from mpsframe.assembly import run as run_module
    from mpsframe.assembly.memory import MIB, RUNTIME_BASELINE_MIB, first_run_extra_mib, memory_estimate
    from mpsframe.assembly.run import run_simulation

    monkeypatch.delenv(compile_ahead.ENVIRONMENT_SWITCH, raising=False)
    monkeypatch.setattr(compile_ahead, "usable_cores", lambda: 2)
    res = resolve_file(tiny_scene)
    need = memory_estimate(build_simulation(res))["total"] / MIB + RUNTIME_BASELINE_MIB
    # room for the run's own first compilations, not for the helper's as well
    monkeypatch.setattr(run_module, "memory_for_this_run_mib", lambda: need + first_run_extra_mib(False) + 10)
    (tmp_path / "run").mkdir()
    summary = run_simulation(res, tmp_path / "run", progress=False, max_steps=1, compile_ahead=True)
    assert summary["segments"][-1]["compile_ahead"] == {"started": False, "why_not": compile_ahead.NO_ROOM}
    assert "compiled by the run alone (this machine's memory would not hold the helper" in compile_line(
        res, 200, fits=False)
