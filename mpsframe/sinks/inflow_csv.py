"""``inflow_csv`` sink: what each inflow feeds, as a CSV table.

``<run_dir>/inflows.csv`` with the header ``t_s,<inflow>_q_m2ps,<inflow>_volume_m2,...``
in 2D (per unit width) or ``..._q_m3ps,..._volume_m3`` in 3D, one row per sample: the
discharge each of ``scene.inflows`` prescribes at that time and the volume that has
entered through its face since the run's start, in whole lattice layers
(mpsframe/assembly/inflows.py).  Rows are flushed as written; a resumed run appends.
Added on its own when the scene has inflows; usage: ``outputs: [{type: inflow_csv,
every_s: 0.05}]``.
"""
from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from mpsframe.sinks.base import Frame, RunInfo, SinkParams
from mpsframe.sinks.csv_series import CsvSeriesSink
from mpsframe.sinks.registry import SINKS


def inflow_columns(inflow_names, dim: int) -> list[str]:
    """The CSV columns after ``t_s``: ``<inflow>_q_m2ps, <inflow>_volume_m2,
    <inflow>_depth_m`` per inflow (``m3ps``, ``m3`` in 3D)."""
    rate, volume = ("m2ps", "m2") if dim == 2 else ("m3ps", "m3")
    return [c for name in inflow_names for c in (f"{name}_q_{rate}", f"{name}_volume_{volume}", f"{name}_depth_m")]


class InflowCsvParams(SinkParams):
    """Keys of the ``inflow_csv`` sink (plus the schedule)."""

    file: str = Field("inflows.csv", min_length=1, description="file name, relative to the run directory")
    digits: int = Field(6, ge=3, le=17, description="significant digits of each value")


@SINKS.register
class InflowCsv(CsvSeriesSink):
    """Discharge prescribed (m²/s in 2D, m³/s in 3D), volume entered (m², m³) and the
    depth it enters through (m) of each inflow against simulated time (s)."""

    name: ClassVar[str] = "inflow_csv"
    Params: ClassVar[type] = InflowCsvParams
    wants: ClassVar[frozenset[str]] = frozenset({"inflows"})

    def columns(self, run: RunInfo) -> list[str]:
        return inflow_columns(run.inflow_names, run.dim)

    def values(self, frame: Frame) -> list[float]:
        return [float(v) for v in frame.fields["inflows"].ravel()] if "inflows" in frame.fields else []
