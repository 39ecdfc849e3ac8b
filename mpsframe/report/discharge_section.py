"""The report's discharge section: the hydrograph of every cross-section of the run's
``discharge_csv`` outputs, with its peak and the volume it passed — discharge.png,
discharge_metrics.csv and a section of metrics.md; with ``report.shallow_water`` the
depth-averaged model's discharge through the same sections beside it, and with
``scene.inflows`` the rate each inflow was given (the hydrograph the sections route)."""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from mpsframe.report import figures
from mpsframe.report.document import ReportDocument
from mpsframe.report.gauge_section import until
from mpsframe.report.inflow_faces import fed_faces


@dataclass(frozen=True)
class DischargeMetrics:
    """One section's record: samples, the largest and smallest discharge with their times
    (s), and the net volume passed (the trapezoid integral of Q over the record)."""

    section: str
    file: str
    samples: int
    peak: float
    t_peak: float
    lowest: float
    t_lowest: float
    volume: float


def discharge_metrics(section: str, file: str, t: np.ndarray, q: np.ndarray) -> DischargeMetrics:
    ok = np.isfinite(q)
    t, q = t[ok], q[ok]
    if not len(q):
        return DischargeMetrics(section, file, 0, math.nan, math.nan, math.nan, math.nan, math.nan)
    hi, lo = int(np.argmax(q)), int(np.argmin(q))
    return DischargeMetrics(section, file, len(q), float(q[hi]), float(t[hi]), float(q[lo]), float(t[lo]),
                            float(figures.cumulative_volume(t, q)[-1]))


def prescribed_inflows(config: dict, end_time: float | None, samples: int = 2001):
    """(name, t, Q) of every inflow of a run's resolved ``config``, Q in m^3/s (m^2/s in
    2D) as the run fed it (through the face's lattice area), on ``samples`` times from 0
    to ``end_time`` (s) and at every breakpoint of a hydrograph."""
    if not (config.get("scene") or {}).get("inflows") or not end_time:
        return []
    scene, buffers = fed_faces(config)
    out = []
    for f, b in zip(scene.inflows, buffers):
        t = np.linspace(0.0, end_time, samples)
        if isinstance(f.discharge, list):
            t = np.unique(np.concatenate([t, [p[0] for p in f.discharge if 0.0 <= p[0] <= end_time]]))
        out.append((f.name, t, np.array([f.rate_at(v, b.area) for v in t])))
    return out


def units(dim: int) -> tuple[str, str]:
    """(discharge unit, volume unit): per unit width in 2D."""
    return ("m²/s", "m²") if dim == 2 else ("m³/s", "m³")


def discharge_section(rep: ReportDocument) -> None:
    run = rep.run
    if not run.discharges:
        return
    unit, volume_unit = units(run.dimension)
    series, rows = [], []
    several = len(run.discharges) > 1
    for f in run.discharges:
        for name, q in f.q.items():
            t_w, q_w = until(f.t, q, run.report.metrics_until_s)
            rows.append(discharge_metrics(name, f.file, t_w, q_w))
            series.append((name, f"{name} ({f.file})" if several else name, f.t, q))
    if rep.shallow_water_discharge is not None:
        label, t_swe, q_swe = rep.shallow_water_discharge
        for name, q in q_swe.items():
            rows.append(discharge_metrics(name, "shallow water", *until(t_swe, q, run.report.metrics_until_s)))
            series.append((name, f"{name}, {label}", t_swe, q))
    for name, t_in, q_in in prescribed_inflows(run.config, run.status.end_time):
        rows.append(discharge_metrics(f"inflow {name}", "prescribed", *until(t_in, q_in, run.report.metrics_until_s)))
        series.append((f"inflow {name}", f"inflow {name} (prescribed)", t_in, q_in))
    rep.discharge = rep.result.discharge = rows
    if not series:
        return
    path = rep.out / "discharge.png"
    figures.plot_discharges(path, series, unit, volume_unit, rep.title, run.status.end_time, run.report.dpi)
    rep.wrote(path, "Discharge through the cross-sections and the volume each passed"
                    + (" (per unit width)." if run.dimension == 2 else "."))
    path = rep.out / "discharge_metrics.csv"
    u = "m2ps" if run.dimension == 2 else "m3ps"
    v = "m2" if run.dimension == 2 else "m3"
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["section", "file", "samples", f"peak_q_{u}", "t_peak_s", f"lowest_q_{u}", "t_lowest_s",
                    f"volume_{v}"])
        for m in rows:
            w.writerow([m.section, m.file, m.samples, m.peak, m.t_peak, m.lowest, m.t_lowest, m.volume])
    rep.wrote(path)


def discharge_markdown(rep: ReportDocument) -> list[str]:
    rows = rep.discharge
    if not rows:
        return []
    unit, volume_unit = units(rep.run.dimension)
    window = rep.run.report.metrics_until_s

    def f(x, spec):
        return "—" if x is None or math.isnan(x) else format(x, spec)
    lines = ["## Discharge through the sections", "",
             f"Volume flux through each cross-section (mpsframe/core/sections.py), in {unit}"
             + (" per unit width" if rep.run.dimension == 2 else "")
             + ", positive along the section's normal; volume: the net volume passed over the record"
             + (f" to t = {window:g} s" if window is not None else "") + " (trapezoid rule).", "",
             f"| section | source | samples | peak ({unit}) at t (s) | lowest ({unit}) at t (s) | volume ({volume_unit}) |",
             "|---|---|---|---|---|---|"]
    for m in rows:
        lines.append(f"| {m.section} | {m.file} | {m.samples} | {f(m.peak, '.4g')} at {f(m.t_peak, '.2f')} | "
                     f"{f(m.lowest, '.4g')} at {f(m.t_lowest, '.2f')} | {f(m.volume, '.4g')} |")
    return lines + [""]
