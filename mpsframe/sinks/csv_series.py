"""A time series as a CSV file: the base of the gauge sinks.  One header line
``t_s,<column>...``, one row per frame, each flushed as it is written (a killed run
keeps every sample; a reader skips a cut-off last line), and a resumed run appends
after cutting the rows later than its saved state (``open_csv_series``)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, Mapping

from mpsframe.sinks.base import Frame, RunInfo, Sink, SinkParams, open_csv_series


class CsvSeriesSink(Sink):
    """Subclasses give ``columns(run)`` (after ``t_s``) and ``values(frame)`` (floats,
    nan for an empty cell); ``params.file`` and ``params.digits`` name the file and
    the significant digits."""

    path_keys: ClassVar[tuple[str, ...]] = ("file",)

    def __init__(self, params: SinkParams):
        super().__init__(params)
        self.path: Path | None = None
        self._fh = None
        self._fmt = f"{{:.{params.digits}g}}"

    def columns(self, run: RunInfo) -> list[str]:
        raise NotImplementedError

    def values(self, frame: Frame) -> list[float]:
        raise NotImplementedError

    def open(self, run: RunInfo) -> None:
        self.path = Path(run.run_dir) / self.params.file
        self.path.parent.mkdir(parents=True, exist_ok=True)
        columns = self.columns(run)
        self._n = len(columns)
        self._fh = open_csv_series(self.path, ",".join(("t_s", *columns)), 0, run.resumed_at)
        self._fh.flush()

    def write(self, frame: Frame) -> None:
        cells = [self._fmt.format(float(frame.t))] + ["" if v != v else self._fmt.format(v) for v in self.values(frame)]
        cells += [""] * (1 + self._n - len(cells))
        self._fh.write(",".join(cells) + "\n")
        self._fh.flush()

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def describe_outputs(self) -> list[str]:
        return [str(self.path)] if self.path else []
