"""``gauges_csv`` sink: the gauge water depths as a CSV table.

``<run_dir>/gauges.csv`` with the header ``t_s,<gauge name>,...`` and one row per sample:
simulated time in s, then the depth in m at each gauge (SPEC §4, estimator in
mpsframe/core/gauges.py).  Every row is flushed as it is written, so a killed run keeps
all its samples (a reader skips a cut-off last line).  The run driver adds this sink
on its own, every ``run.gauge_interval``, when the scene has gauges and ``outputs``
lists none.  Usage: ``outputs: [{type: gauges_csv, every_s: 0.01}]``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, Mapping

from pydantic import Field

from mpsframe.sinks.base import Frame, RunInfo, Sink, SinkParams, open_csv_series
from mpsframe.sinks.registry import SINKS


class GaugesCsvParams(SinkParams):
    """Keys of the ``gauges_csv`` sink (plus the schedule)."""

    file: str = Field("gauges.csv", min_length=1, description="file name, relative to the run directory")
    digits: int = Field(9, ge=3, le=17, description="significant digits of each value")


@SINKS.register
class GaugesCsv(Sink):
    """Gauge depths (m) against simulated time (s), one CSV row per sample."""

    name: ClassVar[str] = "gauges_csv"
    Params: ClassVar[type] = GaugesCsvParams
    wants: ClassVar[frozenset[str]] = frozenset({"gauges"})

    def __init__(self, params: GaugesCsvParams):
        super().__init__(params)
        self.path: Path | None = None
        self._fh = None
        self._fmt = f"{{:.{params.digits}g}}"

    def open(self, run: RunInfo) -> None:
        self.path = Path(run.run_dir) / self.params.file
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._n = len(run.gauge_names)
        self._fh = open_csv_series(self.path, ",".join(("t_s", *run.gauge_names)), 0, run.resumed_at)
        self._fh.flush()

    def write(self, frame: Frame) -> None:
        h = frame.fields.get("gauges", ())
        cells = [self._fmt.format(float(frame.t))] + [self._fmt.format(float(v)) for v in h]
        cells += [""] * (1 + self._n - len(cells))
        self._fh.write(",".join(cells) + "\n")
        self._fh.flush()

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def describe_outputs(self) -> list[str]:
        return [str(self.path)] if self.path else []
