"""``pressures_csv``: the pressure at each probe (scene.probes) against simulated time,
``pressures.csv`` with columns ``t_s,<probe>_p_Pa...`` (mpsframe/core/probes.py)."""
from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from mpsframe.sinks.base import Frame, RunInfo, SinkParams
from mpsframe.sinks.csv_series import CsvSeriesSink
from mpsframe.sinks.registry import SINKS


def pressure_columns(probe_names) -> list[str]:
    """The CSV columns after ``t_s``: ``<probe>_p_Pa``."""
    return [f"{p}_p_Pa" for p in probe_names]


class PressuresCsvParams(SinkParams):
    """Keys of the ``pressures_csv`` sink (plus the schedule)."""

    file: str = Field("pressures.csv", min_length=1, description="file name, relative to the run directory")
    digits: int = Field(7, ge=3, le=17, description="significant digits of each value")


@SINKS.register
class PressuresCsv(CsvSeriesSink):
    """Pressure (Pa) at each probe against simulated time (s), one CSV row per sample."""

    name: ClassVar[str] = "pressures_csv"
    Params: ClassVar[type] = PressuresCsvParams
    wants: ClassVar[frozenset[str]] = frozenset({"pressures"})

    def columns(self, run: RunInfo) -> list[str]:
        return pressure_columns(run.probe_names)

    def values(self, frame: Frame) -> list[float]:
        return [float(p) for p in frame.fields.get("pressures", ())]
