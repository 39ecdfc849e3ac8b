"""Checks made before a run directory exists: what can be refused is refused before
anything is written (measured references, report settings, sinks' dependencies)."""
from __future__ import annotations

import numpy as np

from mpsframe.assembly.resolve import Resolved
from mpsframe.config import ConfigError


def load_gauge_references(res: Resolved) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Measured series named by ``scene.gauges[*].reference``; ConfigError if it, a
    ``velocity_reference`` or a probe's ``reference`` is unknown."""
    from mpsframe.references import load_gauge_reference

    refs = _load_references(res, "reference", load_gauge_reference)
    load_velocity_references(res)  # read by the report; refused here, before the run
    load_pressure_references(res)  # the same
    return refs


def load_pressure_references(res: Resolved) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Measured pressures named by ``scene.probes[*].reference``: ``(t_s, p_Pa)`` per probe;
    ConfigError if one is unknown."""
    from mpsframe.references import load_pressure_reference

    return _load_references(res, "reference", load_pressure_reference, sites="probes")


def load_velocity_references(res: Resolved) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Measured plan velocities named by ``scene.gauges[*].velocity_reference``:
    ``(t_s, uv)`` per gauge, uv (n, 2) in m/s; ConfigError if one is unknown."""
    from mpsframe.references import load_velocity_reference

    return _load_references(res, "velocity_reference", load_velocity_reference)


def _load_references(res: Resolved, key: str, load, sites: str = "gauges") -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``load(spec)`` of each gauge's (or probe's) ``key`` that is set, by name; a spec it
    refuses is a ConfigError naming ``scene.<sites>.K.<key>``."""
    refs = {}
    for k, g in enumerate(getattr(res.config.scene, sites)):
        spec = getattr(g, key)
        if spec:
            try:
                refs[g.name] = load(spec)
            except (ValueError, OSError, KeyError) as exc:
                raise ConfigError(f"invalid config: scene.{sites}.{k}.{key}: {exc}.") from None
    return refs


def check_report_references(res: Resolved) -> None:
    """ConfigError unless ``report.clock_gauge`` (if set) is a gauge with a measured
    reference, and ``report.front`` (if set) names a packaged front (and height, if any)
    and the scene is one it can score: a 2D column, one fluid box
    (mpsframe/report/front.py)."""
    from mpsframe.references import list_references

    clock = res.config.report.clock_gauge
    referenced = [g.name for g in res.config.scene.gauges if g.reference]
    if clock is not None and clock not in referenced:
        raise ConfigError(f"invalid config: report.clock_gauge: {clock!r} is not a gauge with a measured reference; "
                          f"gauges with one: {', '.join(referenced) or 'none'}.")
    front = res.config.report.front
    if front is None:
        return
    valid = list_references("front")
    if front.reference not in valid:
        raise ConfigError(f"invalid config: report.front.reference: unknown front {front.reference!r}; "
                          f"valid: {', '.join(valid)}.")
    heights = list_references("height")
    if front.height_reference is not None and front.height_reference not in heights:
        raise ConfigError(f"invalid config: report.front.height_reference: unknown back-wall height "
                          f"{front.height_reference!r}; valid: {', '.join(heights)}.")
    scene = res.config.scene
    if scene.dimension != 2 or len(scene.fluid) != 1:
        raise ConfigError(f"invalid config: report.front: the surge front is scored for a 2D scene with one fluid "
                          f"column; this scene is {scene.dimension}D with {len(scene.fluid)} fluid boxes.")


def check_sinks_available(res: Resolved) -> None:
    """Raise SinkUnavailable (with install advice) for a sink whose dependency is missing."""
    for sink in res.sinks:
        type(sink).check_available()
