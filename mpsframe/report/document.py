"""The report being built: the files, captions, citations and log lines each section
adds, and what ``make_report`` returns (:class:`ReportResult`)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from mpsframe.report import front
from mpsframe.report.metrics import ClockOffset, GaugeMetrics
from mpsframe.report.rundir import RunDir


@dataclass
class ReportResult:
    """What ``make_report`` wrote and found."""

    out_dir: Path
    partial: bool
    files: list[Path] = field(default_factory=list)
    metrics: list[GaugeMetrics] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)
    front: front.CurveComparison | None = None  # report.front's score, when asked for
    wall_height: front.CurveComparison | None = None  # report.front.height_reference's score
    # report.front.body_depths_a: {d (in units of a): the body front's score}
    body_fronts: dict[float, front.CurveComparison] = field(default_factory=dict)
    clock: ClockOffset | None = None  # report.clock_gauge's best shift, when asked for
    # report.arrival_thresholds_m: {threshold (m): the metrics of every gauge scored at it}
    arrival_at_threshold: dict[float, list[GaugeMetrics]] = field(default_factory=dict)
    # (layer, VelocityMetrics) per gauge and gauge_velocity_csv output, when a gauge has a velocity_reference
    velocity: list = field(default_factory=list)
    # DischargeMetrics per section and discharge_csv output, when the run has sections
    discharge: list = field(default_factory=list)
    # PressureMetrics per probe and pressures_csv output, when the run has probes
    pressure: list = field(default_factory=list)


class ReportDocument:
    """Accumulates files, captions, citations and log lines while the report is built."""

    def __init__(self, run: RunDir, out: Path, log: Callable[[str], None]):
        self.run, self.out, self._log = run, out, log
        self.result = ReportResult(out_dir=out, partial=run.status.partial)
        self.captions: list[tuple[str, str]] = []
        self.datasets: list[str] = []
        self.shallow_water: tuple[str, list[GaugeMetrics]] | None = None  # (label, metrics per gauge)
        self.front: front.CurveComparison | None = None
        self.wall_height: front.CurveComparison | None = None
        self.velocity: list = []  # (layer, VelocityMetrics) of the gauge-velocity section
        self.discharge: list = []  # DischargeMetrics of the discharge section
        self.pressure: list = []  # PressureMetrics of the pressure section
        # (label, t, {section: Q}) of the shallow-water reference, when it was run
        self.shallow_water_discharge: tuple | None = None
        # (label, t, {gauge: (n, D-1) m/s}) of the shallow-water reference, when it was run
        self.shallow_water_velocity: tuple | None = None
        st = run.status
        tag = f" [PARTIAL: t = {st.t_reached:.2f} s of {st.end_time:.2f} s]" if st.partial and \
            st.t_reached is not None and st.end_time is not None else (" [PARTIAL record]" if st.partial else "")
        self.title = f"{run.name} ({run.dimension}D){tag}"

    def log(self, msg: str) -> None:
        self.result.messages.append(msg)
        self._log(msg)

    def wrote(self, path: Path, caption: str | None = None) -> None:
        self.result.files.append(path)
        if caption and path.suffix == ".png":
            self.captions.append((path.name, caption))
        self.log(f"wrote {path}")

    def cite(self, dataset: str) -> int:
        if dataset not in self.datasets:
            self.datasets.append(dataset)
        return self.datasets.index(dataset) + 1
