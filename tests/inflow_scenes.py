"""Channels fed by an inflow, built in code, for the tests of ``scene.inflows``
(tests/geometry, tests/assembly, tests/physics).

Importable as ``import inflow_scenes`` (``tests/`` is on ``sys.path`` through
``tests/conftest.py``).  ``channel(dim, l0)`` is a dry, flat, frictionless channel
``length`` m long (and ``width`` m wide in 3D, between side walls) with an open outlet at
its downstream end; water enters at x = 0 over a face ``depth`` m deep at ``velocity``
m/s (or through ``discharge``), with the stable sets of the shipped configs; ``pool``
closes such a channel and fills it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


def channel(dim: int, l0: float, *, velocity: float | None = 0.5, discharge=None, depth: float = 0.1,
            width: float = 0.2, length: float = 2.0, end_time: float = 1.0, sections=(0.5, 1.0)) -> dict[str, Any]:
    rate = {"velocity": velocity} if discharge is None else {"discharge": discharge}
    if dim == 2:
        scene = {
            "name": "channel2d", "dimension": 2,
            "domain": {"min": [-0.1, 0.0], "max": [length, 0.6], "remove_outside": True},
            "solids": [{"type": "box", "min": [-1.0, -1.0], "max": [length + 1.0, 0.0]}],
            "inflows": [{"name": "inlet", "direction": "+x", "at": 0.0, "min": [0.0], "max": [depth], **rate}],
            "sections": [{"name": f"x{x:g}", "position": [x]} for x in sections],
        }
    else:
        walls = [{"type": "box", "min": [-1.0, -1.0, -1.0], "max": [length + 1.0, width + 1.0, 0.0]},
                 {"type": "box", "min": [-1.0, -1.0, -1.0], "max": [length + 1.0, 0.0, 1.0]},
                 {"type": "box", "min": [-1.0, width, -1.0], "max": [length + 1.0, width + 1.0, 1.0]}]
        scene = {
            "name": "channel3d", "dimension": 3,
            "domain": {"min": [-0.1, 0.0, 0.0], "max": [length, width, 0.6], "remove_outside": True},
            "solids": walls,
            "inflows": [{"name": "inlet", "direction": "+x", "at": 0.0, "min": [0.0, 0.0], "max": [width, depth],
                         **rate}],
            "sections": [{"name": f"x{x:g}", "start": [x, 0.0], "end": [x, width]} for x in sections],
        }
    return {
        "scene": scene,
        "physics": {"gravity": [0.0] * (dim - 1) + [-9.8]},
        "numerics": {"l0": l0, "dt": 0.004, "courant": 0.3, "re_laplacian": 2.1,
                     "laplacian": "corrected" if dim == 2 else "corrected_limited",
                     "stages": {"gradient": {"type": "corrected", "reference": "min_dynamic"},
                                "solver": {"type": "pbicgstab"}, "collision": {"type": "pairwise", "distance": 1.0}}},
        "run": {"end_time": end_time, "gauge_interval": 0.02, "progress": False},
    }


def pool(l0: float, *, discharge: float = 0.005, depth: float = 0.1, end_time: float = 0.6) -> dict[str, Any]:
    """The 2D ``channel`` 0.6 m long, closed at its end and filled ``depth`` m deep at the
    start, fed through a 0.2 m face with entry 'critical' (h_c of 0.005 m^2/s: 0.011 m)."""
    data = channel(2, l0, velocity=None, discharge=discharge, depth=0.2, length=0.6, end_time=end_time,
                   sections=(0.3,))
    scene = data["scene"]
    scene["inflows"][0]["entry"] = "critical"
    scene["domain"].update(remove_outside=False, max=[0.7, scene["domain"]["max"][1]])
    scene["solids"].append({"type": "box", "min": [0.6, -1.0], "max": [1.0, 1.0]})  # the closed end
    scene["fluid"] = [{"type": "box", "min": [0.0, 0.0], "max": [0.6, depth]}]
    return data


def write(path: Path, data: dict[str, Any]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path
