"""``make_report``: figures (PNG) and gauge metrics (CSV, markdown) of one run directory.

Reads only the run directory and the packaged reference data (mpsframe/data).  A partial
record (stopped, failed, killed, or short of end_time) is reported as far as it goes and
is tagged PARTIAL in the printed log, every figure title and metrics.md.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterable

from mpsframe import references
from mpsframe.assembly.rundir import REPORT_DIR
from mpsframe.atomic_files import os_error_reason
from mpsframe.report import front
from mpsframe.report.discharge_section import discharge_markdown, discharge_section
from mpsframe.report.document import ReportDocument, ReportResult
from mpsframe.report.front_section import body_front_markdown, front_section
from mpsframe.report.gauge_section import arrival_thresholds_markdown, clock_markdown, gauge_section
from mpsframe.report.metrics import metrics_markdown
from mpsframe.report.pressure_section import pressure_markdown, pressure_section
from mpsframe.report.rundir import ReportError, open_run_dir
from mpsframe.report.snapshot_section import (centreline_section, estimate_l0, free_surface_section,
                                              speed_map_section)
from mpsframe.report.velocity_section import velocity_markdown, velocity_section

__all__ = ["ReportResult", "make_report"]


def make_report(run_dir: str | Path, out_dir: str | Path | None = None,
                log: Callable[[str], None] = print, overrides: Iterable[str] = ()) -> ReportResult:
    """Write the report of ``run_dir`` into ``out_dir`` (default RUN_DIR/report/);
    ``overrides`` (``report.key=value``) change what is drawn and judged, not the run."""
    run = open_run_dir(run_dir, overrides)
    out = Path(out_dir) if out_dir is not None else run.path / REPORT_DIR
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"the report's folder {out} cannot be created ({os_error_reason(exc)}); give --out a "
                          "folder you can write to.") from None
    try:
        return _write_report(run, out, log)
    except OSError as exc:  # a full disk, a folder made read-only meanwhile
        raise ReportError(f"writing the report into {out} failed ({os_error_reason(exc)}); the files written "
                          "before it are left there.") from None


def _write_report(run, out: Path, log: Callable[[str], None]) -> ReportResult:
    rep = ReportDocument(run, out, log)
    rep.log(("PARTIAL record (the report covers only the simulated part): " if run.status.partial
             else "Complete record: ") + run.status.note)
    for n in run.notes:
        rep.log(f"note: {n}")
    gauge_section(rep)
    velocity_section(rep)
    discharge_section(rep)
    pressure_section(rep)
    if run.snapshots and run.dimension == 2:
        free_surface_section(rep)
    elif run.snapshots:
        l0 = run.l0 or estimate_l0(rep)
        centreline_section(rep, l0)
        speed_map_section(rep, l0)
    if run.report.front is not None:
        front_section(rep)
    write_markdown(rep)
    return rep.result


def write_markdown(rep: ReportDocument) -> None:
    run, cfg = rep.run, rep.run.report
    st = run.status
    lines = [f"# Report: {run.name} ({run.dimension}D)", "", f"Run directory: `{run.path}`", ""]
    if st.partial:
        lines += [f"> **PARTIAL record:** {st.note} Metrics and figures cover only the simulated part.", ""]
    else:
        lines += [f"Complete record: {st.note}", ""]
    lines += [f"Notes: {n}" for n in run.notes] + ([""] if run.notes else [])
    if rep.result.metrics:
        lines += ["## Gauge metrics", "", metrics_markdown(rep.result.metrics),
                  f"Arrival: first time h departs from h(0) by more than {cfg.gauge_threshold_m:g} m"
                  + (f" for at least {cfg.arrival_persist_s:g} s" if cfg.arrival_persist_s else "")
                  + " (the simulated arrival counts the same direction, rise or fall, as the measured one)"
                  + f"; h(0) is a record's first sample if it starts by t = {cfg.initial_window_s:g} s, "
                  "else the simulated h(0). Arrival ok: |error| ≤ "
                  f"{cfg.arrival_tolerance_s:g} s. Peak: maximum depth over the overlap of both records. "
                  "nRMS: RMS of (simulated − measured) at the measured times in the overlap, "
                  "divided by the measured peak. Errors are simulated − measured."
                  + (f" All metrics over t ≤ {cfg.metrics_until_s:g} s only (report.metrics_until_s)."
                     if cfg.metrics_until_s is not None else ""), ""]
    if rep.result.arrival_at_threshold:
        lines += arrival_thresholds_markdown(rep)
    if rep.result.clock is not None:
        lines += clock_markdown(rep)
    lines += velocity_markdown(rep)
    lines += discharge_markdown(rep)
    lines += pressure_markdown(rep)
    if rep.shallow_water is not None:
        label, rows = rep.shallow_water
        lines += ["## Shallow-water reference", "",
                  f"The depth-averaged model of this scene ({label}; mpsframe/report/shallow_water.py), "
                  "judged like the run:", "", metrics_markdown(rows), ""]
    if rep.front is not None:
        lines += ["## Surge front", "", front.front_markdown(rep.front), ""]
    if rep.result.body_fronts:
        lines += body_front_markdown(rep)
    if rep.wall_height is not None:
        lines += ["## Residual height at the back wall", "", front.front_markdown(rep.wall_height), ""]
    if rep.captions:
        lines += ["## Figures", ""] + [f"- `{name}` — {cap}" for name, cap in rep.captions] + [""]
    if rep.datasets:
        lines += ["## Measured data", ""]
        lines += [f"[{i + 1}] {references.citation(d)}" + "  " for i, d in enumerate(rep.datasets)] + [""]
        if any(d in references.LEADING_ZEROS_NOT_RECORDED for d in rep.datasets) and cfg.drop_leading_zeros:
            lines += ["Leading zeros of the Soares-Frazão & Zech (2007) records (before the front; the "
                      "bed held a 0.02 m layer) mean 'not recorded' and were dropped.", ""]
    path = rep.out / "metrics.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    rep.wrote(path)
