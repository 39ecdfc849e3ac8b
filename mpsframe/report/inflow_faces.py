"""The inflow faces a run fed through, rebuilt from its resolved config: the lattice
buffers of ``scene.inflows`` at the run's l0 (mpsframe/geometry/inflow.py), so that the
report's prescribed rates and the shallow-water model's sources use the face area the
particles entered through (M l0^(D-1), which a ``velocity`` inflow's discharge is
proportional to), not the geometric one."""
from __future__ import annotations

from mpsframe.config.models import Scene, downward_g
from mpsframe.geometry.inflow import InflowBuffer, build_inflow_buffers


def fed_faces(config: dict) -> tuple[Scene, list[InflowBuffer]]:
    """(the validated scene, one buffer per inflow) of a run's resolved ``config``."""
    scene = Scene.model_validate(config.get("scene") or {})
    if not scene.inflows:
        return scene, []
    num = config.get("numerics") or {}
    l0 = float(num["l0"])
    gravity = (config.get("physics") or {}).get("gravity") or [-9.81]
    return scene, build_inflow_buffers(scene, l0, int(num.get("wall_layers") or 1), int(num.get("dummy_layers") or 0),
                                       float(num.get("wall_clearance", 0.3)) * l0, downward_g(gravity))
