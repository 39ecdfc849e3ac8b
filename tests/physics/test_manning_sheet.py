"""Bed friction in the whole time step (the ``manning`` stage, mpsframe/core/bed_friction.py):
a sheet of water 0.05 m deep sliding at 1 m/s over a flat bed slows as Manning's law has
a uniform column slow, 1/u = 1/u0 + g n^2 t / h^(4/3), in its middle (where the waves
from its ends have not yet arrived); without the stage it keeps its speed.  This is what
the flood comparison with the shallow-water model rests on (docs/validation/inflows.md)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file

H, LENGTH, U0, L0 = 0.05, 4.0, 1.0, 0.01  # m, m, m/s, m


def _sheet(tmp_path, n: float):
    friction = {"type": "manning", "n": n} if n > 0 else {"type": "none"}
    cfg = {"scene": {"name": "sheet", "dimension": 2, "domain": {"min": [-0.1, 0.0], "max": [LENGTH + 4.0, 0.5]},
                     "fluid": [{"min": [0.0, 0.0], "max": [LENGTH, H], "velocity": [U0, 0.0]}],
                     "solids": [{"type": "tank", "min": [-0.1, 0.0], "max": [LENGTH + 4.0, 0.5]}]},
           "physics": {"gravity": [0.0, -9.8]},
           "numerics": {"l0": L0, "dt": 0.002, "courant": 0.3, "re_laplacian": 2.1, "laplacian": "corrected",
                        "stages": {"gradient": {"type": "corrected", "reference": "min_dynamic"},
                                   "solver": {"type": "pbicgstab"},
                                   "collision": {"type": "pairwise", "distance": 1.0, "walls": False},
                                   "friction": friction}},
           "run": {"end_time": 1.0, "progress": False}}
    path = tmp_path / f"sheet_{n:g}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return build_simulation(resolve_file(path))


def _middle_speeds(sim, times):
    """Mean x velocity (m/s) of the sheet's middle metre (moving with it) at ``times`` (s)."""
    out = []
    for t_out in times:
        while sim.t < t_out - 1e-12:
            sim.step(sim.choose_dt(t_out))
        fluid = sim.state["type"] == 0
        x, v = sim.state["x"][fluid], sim.state["v"][fluid]
        middle = np.abs(x[:, 0] - (0.5 * LENGTH + 0.8 * U0 * sim.t)) < 0.5
        out.append(v[middle, 0].mean())
    return np.array(out)


@pytest.mark.parametrize("n", [0.03, 0.0])
def test_a_sliding_sheet_slows_as_mannings_law_says(tmp_path, n):
    times = np.array([0.25, 0.5, 1.0])
    u = _middle_speeds(_sheet(tmp_path, n), times)
    manning = 1.0 / (1.0 / U0 + 9.8 * n**2 * times / H ** (4.0 / 3.0))  # 0.893, 0.807, 0.676 m/s at n = 0.03
    # the speed each has lost, within 2 % of Manning's (measured 0.5 %); 0.2 % of U0 lost without friction
    np.testing.assert_allclose(U0 - u, U0 - manning, rtol=0.02, atol=0.003)
