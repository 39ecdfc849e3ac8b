"""The sink registry: built-in outputs plus third-party ones (entry point group
``mpsframe.sink``)."""
from __future__ import annotations

from mpsframe.registry import Registry
from mpsframe.sinks.base import Sink, SinkParams


def _check_sink(impl) -> None:
    if not (isinstance(impl, type) and issubclass(impl, Sink)):
        raise TypeError(f"sink {impl!r} must subclass mpsframe.sinks.base.Sink")
    if not issubclass(impl.Params, SinkParams):
        raise TypeError(f"sink '{impl.name}': Params must subclass SinkParams")


# Modules listed here must import without their optional dependencies.
BUILTIN_SINK_MODULES = (
    "mpsframe.sinks.gauges_csv",
    "mpsframe.sinks.gauge_velocity_csv",
    "mpsframe.sinks.discharge_csv",
    "mpsframe.sinks.pressures_csv",
    "mpsframe.sinks.inflow_csv",
    "mpsframe.sinks.snapshots_npz",
    "mpsframe.sinks.ros2",
    "mpsframe.sinks.mcap_sink",
    "mpsframe.sinks.rerun_sink",
    "mpsframe.sinks.vtk",
)

SINKS: Registry[type[Sink]] = Registry("sink", BUILTIN_SINK_MODULES, check=_check_sink)
