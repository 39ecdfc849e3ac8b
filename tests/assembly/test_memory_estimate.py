"""`mpsframe check`'s memory estimate against what one step really allocates: the
neighbour lists (fluid rows, plus the stages' shorter list in 3D; the estimate is an
upper bound) and the PPE matrix's non-zeros."""
from __future__ import annotations

from pathlib import Path

import pytest

from mpsframe.assembly.inspect import memory_estimate
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


@pytest.mark.parametrize("config, overrides", [
    ("collapse2d.yaml", []),
    ("bend90.yaml", ["numerics.l0=0.1"]),
])
def test_estimate_bounds_what_one_step_allocates(config, overrides):
    sim = build_simulation(resolve_file(CONFIGS / config, overrides))
    mem = memory_estimate(sim)
    sim.step(sim.choose_dt())
    lists = sim.nbrs.index.nbytes + sim.nbrs.start.nbytes
    if sim.near is not sim.nbrs:
        lists += sim.near.index.nbytes + sim.near.start.nbytes
    # an upper bound: the estimate takes the skin of the fastest flow the domain height
    # allows (sqrt(2 g H)), the step here starts at rest; not an absurd one
    assert 1.0 <= mem["neighbour_list"] / lists < 3.0, (mem["neighbour_list"], lists)
    nnz = sim.solver_stats.nonzeros_last
    # an upper bound too: every fluid particle counted as an unknown with a full
    # neighbourhood; surface particles (P = 0) and thin layers have fewer
    assert 1.0 <= mem["ppe_nnz"] / nnz < 2.5, (mem["ppe_nnz"], nnz)
