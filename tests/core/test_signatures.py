"""A scene compiles only the kernels its phases call (core/signatures.py
njit_on_first_call): importing the package, resolving a scene and building it compile
none of them, and stepping compiles those of the chosen stages and no other.  Each case
runs in a fresh process, since this one may have called any kernel already."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

PROBE = r"""
import json, sys
from pathlib import Path
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.core.signatures import ON_FIRST_CALL

def compiled():
    return sorted(k.rsplit(".", 1)[1] for k, v in ON_FIRST_CALL.items() if v.is_compiled)

sim = build_simulation(resolve_file(Path(sys.argv[1]), []))
built = compiled()
sim.measure_start()
for _ in range(2):
    sim.step(0.002)
print(json.dumps({"built": built, "stepped": compiled(), "known": sorted(k.rsplit(".", 1)[1] for k in ON_FIRST_CALL)}))
"""

ALL = {"compute_number_density", "compute_laplacian_vector", "compute_divergence", "compute_asymmetry",
       "assemble_ppe", "assemble_ppe_corrected", "pairwise_pressure_gradient", "corrected_gradient"}

CASES = {
    # the package defaults (the paper's stages): eq. 4 gradient, plain eq. 6 Laplacian,
    # mixed source (eq. 13, its divergence), asymmetry detector (eqs. 15-16), viscosity
    "paper": ({}, {"compute_number_density", "compute_laplacian_vector", "compute_divergence",
                   "compute_asymmetry", "assemble_ppe", "pairwise_pressure_gradient"}),
    # the stable set's Laplacian and gradient, the density source and detector, no viscosity
    "stable_inviscid": (
        {"physics": {"nu": 0.0},
         "numerics": {"l0": 0.05, "dt": 0.002, "re_laplacian": 2.1, "laplacian": "corrected",
                      "stages": {"gradient": {"type": "corrected"}, "solver": {"type": "bicgstab"},
                                 "ppe_source": {"type": "density"}, "free_surface": {"type": "number_density"}}}},
        {"compute_number_density", "assemble_ppe_corrected", "corrected_gradient"}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_scene_compiles_the_kernels_of_its_stages_only(case, tmp_path, mps):
    changes, expected = CASES[case]
    scene = mps.write_scene(tmp_path / f"{case}.yaml", mps.tiny_scene_dict(**changes))
    r = subprocess.run([sys.executable, "-c", PROBE, str(scene)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    seen = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(seen["known"]) == ALL  # a kernel made lazy (or eager again) is named here
    assert seen["built"] == []  # `mpsframe check` builds the scene: it compiles none of them
    assert set(seen["stepped"]) == expected
