"""Checks made before a run directory exists: what can be refused is refused before
anything is written (measured references, report settings, sinks' dependencies)."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from mpsframe.config import ConfigError
from mpsframe.config.report import ReportConfig

if TYPE_CHECKING:  # not imported: mpsframe report reads report_reference_problem without numba
    from mpsframe.assembly.resolve import Resolved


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
    """ConfigError unless the report section's references hold (report_reference_problem)."""
    problem = report_reference_problem(res.config.report, res.config.scene.model_dump(mode="json"))
    if problem is not None:
        raise ConfigError(f"invalid config: {problem[0]}: {problem[1]}")


def report_reference_problem(report: ReportConfig, scene: dict[str, Any]) -> tuple[str, str] | None:
    """``(key, why)`` where ``report.clock_gauge`` (if set) is not a gauge with a measured
    reference, or ``report.front`` (if set) names no packaged front (or height) or a scene
    it cannot score (a 2D column, one fluid box; mpsframe/report/front.py); else None.
    ``scene``: the scene section as plain data (``mpsframe report`` has only that)."""
    from mpsframe.references import list_references

    clock = report.clock_gauge
    referenced = [g.get("name") for g in scene.get("gauges") or [] if g.get("reference")]
    if clock is not None and clock not in referenced:
        return "report.clock_gauge", (f"{clock!r} is not a gauge with a measured reference; gauges with one: "
                                      f"{', '.join(referenced) or 'none'}.")
    front = report.front
    if front is None:
        return None
    valid = list_references("front")
    if front.reference not in valid:
        return "report.front.reference", f"unknown front {front.reference!r}; valid: {', '.join(valid)}."
    heights = list_references("height")
    if front.height_reference is not None and front.height_reference not in heights:
        return "report.front.height_reference", (f"unknown back-wall height {front.height_reference!r}; "
                                                 f"valid: {', '.join(heights)}.")
    dimension, fluid = scene.get("dimension"), scene.get("fluid") or []
    if dimension != 2 or len(fluid) != 1:
        return "report.front", (f"the surge front is scored for a 2D scene with one fluid column; this scene is "
                                f"{dimension}D with {len(fluid)} fluid boxes.")
    return None


def check_sinks_available(res: Resolved) -> None:
    """Raise SinkUnavailable (with install advice) for a sink whose dependency is missing."""
    for sink in res.sinks:
        type(sink).check_available()
