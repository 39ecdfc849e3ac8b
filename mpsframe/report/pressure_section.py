"""The report's pressure section: the pressure at every probe of the run's
``pressures_csv`` outputs against the measured one where the probe names a reference —
pressures.png, pressure_metrics.csv and a section of metrics.md.

Metrics per probe: the peak and its time; the rise, the first time the pressure exceeds a
tenth of the measured peak (of the simulated one without a reference), against the
measured rise; the mean over the overlap; and the normalised RMS error, the RMS of
(simulated − measured) at the measured times in the overlap over the measured peak, as
for the gauges.  Neither SPEC nor the paper scores a pressure: these are mpsframe's."""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from mpsframe import references
from mpsframe.report import figures
from mpsframe.report.document import ReportDocument
from mpsframe.report.gauge_section import until

#: the rise: the first time the pressure exceeds this part of the (measured) peak
RISE_FRACTION = 0.1


def running_mean(t: np.ndarray, p: np.ndarray, window_s: float) -> np.ndarray:
    """The mean of ``p`` over the samples within ``window_s / 2`` (s) of each time, nan
    samples left out (``report.pressure_mean_s``)."""
    ok = np.isfinite(p)
    tc, pc = t[ok], p[ok]
    c = np.concatenate([[0.0], np.cumsum(pc)])
    lo = np.searchsorted(tc, t - 0.5 * window_s, side="left")
    hi = np.searchsorted(tc, t + 0.5 * window_s, side="right")
    n = hi - lo
    out = np.full(len(t), np.nan)
    out[n > 0] = (c[hi] - c[lo])[n > 0] / n[n > 0]
    return out


@dataclass(frozen=True)
class PressureMetrics:
    """One probe's record (Pa, s); the measured values are nan without a reference."""

    probe: str
    file: str
    samples: int
    peak: float
    t_peak: float
    rise: float
    mean: float
    measured_peak: float = math.nan
    t_measured_peak: float = math.nan
    measured_rise: float = math.nan
    measured_mean: float = math.nan
    nrms: float = math.nan

    @property
    def rise_error(self) -> float:
        return self.rise - self.measured_rise


def _first_above(t: np.ndarray, p: np.ndarray, level: float) -> float:
    above = np.flatnonzero(p > level)
    return float(t[above[0]]) if above.size else math.nan


def pressure_metrics(probe: str, file: str, t: np.ndarray, p: np.ndarray,
                     measured: tuple[np.ndarray, np.ndarray] | None = None) -> PressureMetrics:
    """The metrics of one probe's series ``p`` (Pa) at times ``t`` (s), against the
    measured ``(t_s, p_Pa)`` where given (scored over the two records' overlap)."""
    ok = np.isfinite(p)
    t, p = t[ok], p[ok]
    if not len(p):
        return PressureMetrics(probe, file, 0, math.nan, math.nan, math.nan, math.nan)
    if measured is None or not len(measured[0]):
        k = int(np.argmax(p))
        return PressureMetrics(probe, file, len(p), float(p[k]), float(t[k]),
                               _first_above(t, p, RISE_FRACTION * p[k]), float(p.mean()))
    tm, pm = measured
    overlap = (tm >= t[0]) & (tm <= t[-1])
    tm, pm = tm[overlap], pm[overlap]
    if not len(tm):
        k = int(np.argmax(p))
        return PressureMetrics(probe, file, len(p), float(p[k]), float(t[k]), math.nan, float(p.mean()))
    inside = (t >= tm[0]) & (t <= tm[-1])
    ts, ps = (t[inside], p[inside]) if inside.any() else (t, p)
    k, km = int(np.argmax(ps)), int(np.argmax(pm))
    level = RISE_FRACTION * pm[km]
    sim_at = np.interp(tm, t, p)
    return PressureMetrics(
        probe, file, len(p), float(ps[k]), float(ts[k]), _first_above(t, p, level), float(ps.mean()),
        measured_peak=float(pm[km]), t_measured_peak=float(tm[km]), measured_rise=_first_above(tm, pm, level),
        measured_mean=float(pm.mean()), nrms=float(np.sqrt(np.mean((sim_at - pm) ** 2)) / pm[km]))


def pressure_section(rep: ReportDocument) -> None:
    run = rep.run
    if not run.pressures:
        return
    specs = {str(p.get("name")): p.get("reference") for p in (run.config.get("scene") or {}).get("probes") or []}
    measured, labels = {}, {}
    for name, spec in specs.items():
        if spec:
            measured[name] = until(*references.load_pressure_reference(spec), run.report.metrics_until_s)
            labels[name] = f"{references.short_citation(spec)} [{rep.cite(spec.partition(':')[0])}]"
    rows, panels = [], []
    several = len(run.pressures) > 1
    window = run.report.pressure_mean_s
    for f in run.pressures:
        for name, p in f.p.items():
            t_w, p_w = until(f.t, p, run.report.metrics_until_s)
            rows.append(pressure_metrics(name, f.file, t_w, p_w, measured.get(name)))
            label = f"{name} ({f.file})" if several else name
            mean = running_mean(f.t, p, window) if window else None
            if mean is not None:
                rows.append(pressure_metrics(f"{name}, {window:g} s mean", f.file, *until(f.t, mean, run.report.metrics_until_s),
                                             measured.get(name)))
            panels.append((label, f.t, p, measured.get(name), labels.get(name), mean, window))
    rep.pressure = rep.result.pressure = rows
    path = rep.out / "pressures.png"
    figures.plot_pressures(path, panels, rep.title, [references.citation(d) for d in rep.datasets],
                           run.status.end_time, run.report.dpi)
    rep.wrote(path, "Pressure at the probes (Pa), with the measured pressure where a probe names one.")
    path = rep.out / "pressure_metrics.csv"
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["probe", "file", "samples", "peak_p_Pa", "t_peak_s", "rise_s", "mean_p_Pa", "measured_peak_p_Pa",
                    "t_measured_peak_s", "measured_rise_s", "rise_error_s", "measured_mean_p_Pa", "nrms"])
        for m in rows:
            w.writerow([m.probe, m.file, m.samples, m.peak, m.t_peak, m.rise, m.mean, m.measured_peak,
                        m.t_measured_peak, m.measured_rise, m.rise_error, m.measured_mean, m.nrms])
    rep.wrote(path)


def pressure_markdown(rep: ReportDocument) -> list[str]:
    rows = rep.pressure
    if not rows:
        return []

    def f(x, spec):
        return "—" if x is None or math.isnan(x) else format(x, spec)
    window = rep.run.report.metrics_until_s
    lines = ["## Pressure at the probes", "",
             "The fluid's pressure carried hydrostatically to each probe point (mpsframe/core/probes.py), in Pa. "
             f"Rise: the first time p exceeds {RISE_FRACTION:g} of the measured peak (of the simulated one without "
             "a reference). Peak and mean over the overlap of both records; nRMS: RMS of (simulated − measured) "
             "at the measured times in the overlap, over the measured peak"
             + (f"; all over t ≤ {window:g} s" if window is not None else "") + "."
             + (f" A row '…, {rep.run.report.pressure_mean_s:g} s mean' scores the record averaged over that centred "
                "window (report.pressure_mean_s)." if rep.run.report.pressure_mean_s else ""), "",
             "| probe | samples | peak (Pa) at t (s) | measured peak at t (s) | rise (s) | measured rise (s) | "
             "rise error (s) | mean (Pa) | measured mean (Pa) | nRMS |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for m in rows:
        lines.append(f"| {m.probe} | {m.samples} | {f(m.peak, '.4g')} at {f(m.t_peak, '.3f')} | "
                     f"{f(m.measured_peak, '.4g')} at {f(m.t_measured_peak, '.3f')} | {f(m.rise, '.3f')} | "
                     f"{f(m.measured_rise, '.3f')} | {f(m.rise_error, '+.3f')} | {f(m.mean, '.4g')} | "
                     f"{f(m.measured_mean, '.4g')} | {f(m.nrms, '.3f')} |")
    return lines + [""]
