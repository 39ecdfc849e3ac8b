"""A block of water sliding down a frictionless 7.1 degree bed (tan = 1/8), the stable
stage set of configs/cadam2d.yaml, l0 = 0.02 m, 0.6 s.

Without bed friction the centre of mass accelerates at g sin(theta) along the slope.
The sloping bed's wall particles stand on the lattice as a staircase; the same block
on a flat, lattice-aligned bed under gravity tilted by theta is the reference without
a staircase.  Measured mean along-slope speed / (g sin(theta) t) at t = 0.6 s: 0.93 on
the flat bed, 0.92 on the staircase without wall collisions (``collision.walls:
false``), 0.77 with them — the step corners then act as a bed friction (README
"Validation", Case A) — and 0.87 with wall collisions along the bed's normal
(``collision.wall_normal: true``).  About 100 fluid particles; a few seconds.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file

G = 9.8
THETA = math.atan(0.5 / 4.0)  # rad
T_END = 0.6  # s


def scene(tilted_gravity: bool, collide_with_walls: bool, wall_normal: bool = False) -> dict:
    solids = [{"type": "tank", "min": [0.0, 0.0], "max": [4.0, 1.0]}]
    if tilted_gravity:  # flat bed, gravity rotated: no staircase
        gravity = [G * math.sin(THETA), -G * math.cos(THETA)]
        block = {"min": [1.5, 0.0], "max": [1.9, 0.1]}
    else:  # the bed falls from 0.5 m at x = 0 to 0 at x = 4 m
        gravity = [0.0, -G]
        solids.append({"type": "bed_profile", "points": [[0.0, 0.5], [4.0, 0.0]]})
        block = {"min": [1.5, 0.0], "max": [1.9, 0.41]}  # about 0.1 m above the bed
    return {
        "scene": {"name": "slope", "dimension": 2, "domain": {"min": [0.0, 0.0], "max": [4.0, 1.0]},
                  "fluid": [block], "solids": solids},
        "physics": {"rho": 1000.0, "nu": 1.01e-6, "gravity": gravity},
        "numerics": {"l0": 0.02, "dt": 0.002, "courant": 0.3, "re_laplacian": 2.1, "laplacian": "corrected",
                     "stages": {"gradient": {"type": "corrected", "reference": "min_dynamic"},
                                "solver": {"type": "bicgstab"},
                                "collision": {"type": "pairwise", "distance": 1.0, "walls": collide_with_walls,
                                              "wall_normal": wall_normal}}},
        "run": {"end_time": T_END, "gauge_interval": 0.1},
    }


def along_slope_speed_ratio(tmp_path, tilted_gravity: bool, collide_with_walls: bool, wall_normal: bool = False) -> float:
    """Mean fluid velocity along the slope at T_END over the frictionless g sin(theta) T_END."""
    path = tmp_path / f"slope_{tilted_gravity}_{collide_with_walls}_{wall_normal}.yaml"
    path.write_text(yaml.safe_dump(scene(tilted_gravity, collide_with_walls, wall_normal), sort_keys=False))
    sim = build_simulation(resolve_file(path))
    fluid = sim.state["type"] == 0
    while sim.t < T_END - 1e-12:
        sim.step(sim.choose_dt(T_END))
    v = sim.state["v"][fluid]
    down_slope = np.array([1.0, 0.0]) if tilted_gravity else np.array([math.cos(THETA), -math.sin(THETA)])
    return float((v @ down_slope).mean() / (G * math.sin(THETA) * T_END))


@pytest.fixture(scope="module")
def flat_bed_ratio(tmp_path_factory):
    return along_slope_speed_ratio(tmp_path_factory.mktemp("flat"), True, False)


def test_block_on_a_flat_bed_under_tilted_gravity_slides_nearly_frictionless(flat_bed_ratio):
    assert 0.88 < flat_bed_ratio <= 1.0, flat_bed_ratio


def test_staircase_bed_without_wall_collisions_slides_as_the_flat_bed(tmp_path, flat_bed_ratio):
    ratio = along_slope_speed_ratio(tmp_path, False, False)
    assert ratio <= 1.0, ratio  # no drive beyond gravity
    assert abs(ratio - flat_bed_ratio) < 0.05, (ratio, flat_bed_ratio)


@pytest.fixture(scope="module")
def staircase_with_wall_collisions_ratio(tmp_path_factory):
    return along_slope_speed_ratio(tmp_path_factory.mktemp("stairs"), False, True)


def test_wall_collisions_on_a_staircase_bed_act_as_friction(staircase_with_wall_collisions_ratio, flat_bed_ratio):
    ratio = staircase_with_wall_collisions_ratio
    assert ratio < flat_bed_ratio - 0.08, (ratio, flat_bed_ratio)


def test_wall_collisions_along_the_bed_normal_brake_less(tmp_path, staircase_with_wall_collisions_ratio):
    # measured: 0.87 along the normal, 0.77 along the pair lines, 0.93 on the flat bed;
    # the staircase still brakes a little: each bounce off it is inelastic (e = 0.2)
    ratio = along_slope_speed_ratio(tmp_path, False, True, wall_normal=True)
    assert ratio <= 1.0, ratio
    assert ratio > staircase_with_wall_collisions_ratio + 0.05, (ratio, staircase_with_wall_collisions_ratio)
