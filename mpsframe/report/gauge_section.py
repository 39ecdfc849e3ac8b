"""The report's gauge section: h(t) at every gauge against its measured record
(gauges.png), the metrics (metrics.csv), arrivals at other thresholds, the clock check
at ``report.clock_gauge``, and the shallow-water model of the scene beside the run."""
from __future__ import annotations

import csv

import numpy as np

from mpsframe import references
from mpsframe.geometry.sections import SectionGeometry
from mpsframe.report import figures, shallow_water
from mpsframe.report.document import ReportDocument
from mpsframe.report.inflow_faces import fed_faces
from mpsframe.report.metrics import GaugeMetrics, clock_offset, compare_gauge, write_metrics_csv


def until(t, h, t_end):
    """The samples of a series (t in s; h its values, any shape after the first axis) up
    to ``t_end``; all of them for None (report.metrics_until_s)."""
    if t is None or t_end is None:
        return t, h
    keep = t <= t_end
    return t[keep], h[keep]


def _clock_part(rep: ReportDocument, name: str, t_s, h_s, t_m, h_m) -> None:
    """The shift of the simulated clock that fits gauge ``name`` best (report.clock_gauge)."""
    if t_m is None or t_s is None or not len(t_m) or not len(t_s):
        rep.log(f"note: report.clock_gauge {name!r} has no measured record to fit; no clock check.")
        return
    until = min(float(t_s[-1]), float(t_m[-1]), rep.run.report.clock_until_s or float("inf"))
    try:
        off = clock_offset(t_s, h_s, t_m, h_m, 0.0, until, rep.run.report.clock_max_shift_s)
    except ValueError as exc:
        rep.log(f"note: report.clock_gauge {name!r}: {exc}; no clock check.")
        return
    rep.result.clock = off
    rep.log(f"clock check at {name}: best shift {off.shift_s:+.2f} s (RMS {1e3 * off.rms_m:.1f} mm, "
            f"unshifted {1e3 * off.rms_unshifted_m:.1f} mm)")


def clock_markdown(rep: ReportDocument) -> list[str]:
    off, name, max_shift = rep.result.clock, rep.run.report.clock_gauge, rep.run.report.clock_max_shift_s
    shown = np.unique(np.r_[np.linspace(-max_shift, max_shift, 11), off.shift_s].round(2))
    lines = ["## Clock check", "",
             f"Shifting the simulated record at `{name}` by s (s > 0: later) fits its measured record best at "
             f"s = {off.shift_s:+.2f} s: RMS {1e3 * off.rms_m:.1f} mm against {1e3 * off.rms_unshifted_m:.1f} mm "
             f"unshifted, over {off.n_points} measured samples"
             + (f" up to t = {rep.run.report.clock_until_s:g} s (report.clock_until_s)"
                if rep.run.report.clock_until_s is not None else "")
             + f", shifts up to ±{max_shift:g} s. "
             "A gauge that records the release itself puts the model's release and the record's clock side by "
             "side; the arrival errors below, with that shift taken off, are then the fronts' own. A diagnosis: "
             "the metrics above are unshifted.", "",
             "| shift s (s) | " + " | ".join(f"{x:+.2f}" for x in shown) + " |",
             "|---|" + "---|" * len(shown),
             "| RMS (mm) | " + " | ".join(f"{1e3 * off.rms_at(x):.1f}" for x in shown) + " |", "",
             "| gauge | arrival error (s) | with the shift (s) |", "|---|---|---|"]
    for m in rep.result.metrics:
        if m.arrival_error_s is not None:
            lines.append(f"| {m.gauge} | {m.arrival_error_s:+.2f} | {m.arrival_error_s - off.shift_s:+.2f} |")
    return lines + [""]


def gauge_section(rep: ReportDocument) -> None:
    run, cfg = rep.run, rep.run.report
    if run.gauge_t is None or not run.gauge_h:
        rep.log("note: no gauge samples; no gauge figure, metrics.csv has no rows.")
        write_metrics_csv([], rep.out / "metrics.csv")
        rep.wrote(rep.out / "metrics.csv")
        if run.discharges:  # the shallow-water model's discharge through the sections, for the discharge section
            _shallow_water_gauges(rep, [])
        return
    specs = {str(g.get("name")): g for g in run.gauge_specs if isinstance(g, dict)}
    for missing in sorted(set(specs) - set(run.gauge_h)):
        rep.log(f"note: gauge {missing!r} is in the config but not in gauges.csv.")
    swe = _shallow_water_gauges(rep, list(run.gauge_h))
    swe_rows: list[GaugeMetrics] = []
    series: list[figures.GaugeSeries] = []
    for name, h in run.gauge_h.items():
        spec = specs.get(name, {})
        ref = spec.get("reference")
        t_meas = h_meas = info = None
        if ref:
            try:
                info, t_meas, h_meas = references.load_gauge_reference_for_report(
                    ref, drop_leading_zeros=cfg.drop_leading_zeros)
            except ValueError as exc:
                rep.log(f"note: gauge {name!r}: {exc}; compared with nothing.")
                info = None
        # the metrics' window (report.metrics_until_s); the figure shows everything
        t_s, h_s = until(run.gauge_t, h, cfg.metrics_until_s)
        t_m, h_m = until(t_meas, h_meas, cfg.metrics_until_s)
        m = compare_gauge(name, t_s, h_s, t_m, h_m, reference=info.spec if info else None,
                          threshold=cfg.gauge_threshold_m, persist_s=cfg.arrival_persist_s,
                          initial_window_s=cfg.initial_window_s, arrival_tolerance_s=cfg.arrival_tolerance_s)
        rep.result.metrics.append(m)
        for threshold in cfg.arrival_thresholds_m:
            rep.result.arrival_at_threshold.setdefault(threshold, []).append(compare_gauge(
                name, t_s, h_s, t_m, h_m, reference=info.spec if info else None, threshold=threshold,
                persist_s=cfg.arrival_persist_s, initial_window_s=cfg.initial_window_s,
                arrival_tolerance_s=cfg.arrival_tolerance_s))
        if name == cfg.clock_gauge:
            _clock_part(rep, name, t_s, h_s, t_m, h_m)
        label = None
        if info is not None:
            label = f"{info.label} [{rep.cite(info.dataset)}]"
        keep = np.isfinite(h)
        t_ref = h_ref = None
        if swe is not None:
            t_ref, h_ref = swe[1], swe[2][name]
            swe_rows.append(compare_gauge(name, *until(t_ref, h_ref, cfg.metrics_until_s), t_m, h_m,
                                          reference=info.spec if info else None, threshold=cfg.gauge_threshold_m,
                                          persist_s=cfg.arrival_persist_s, initial_window_s=cfg.initial_window_s,
                                          arrival_tolerance_s=cfg.arrival_tolerance_s))
        series.append(figures.GaugeSeries(
            name=name, t_sim=run.gauge_t[keep], h_sim=h[keep], metrics=m, t_meas=t_meas, h_meas=h_meas,
            meas_label=label, meas_nature=info.nature if info else None, where=_where(spec),
            t_ref=t_ref, h_ref=h_ref, ref_label=swe[0] if swe is not None else None))
    if swe is not None:
        rep.shallow_water = (swe[0], swe_rows)
    path = rep.out / "gauges.png"
    figures.plot_gauges(path, series, rep.title, [references.citation(d) for d in rep.datasets],
                        run.status.t_reached, run.status.end_time, run.status.partial, cfg.dpi)
    cites = "; ".join(f"[{i + 1}] {references.short_citation(d)}" for i, d in enumerate(rep.datasets))
    rep.wrote(path, "Water depth h(t) above the local bed at each gauge, this run against the "
                    "measured series" + (f" ({cites})" if cites else " (no reference configured)") +
                    "; dotted lines mark the arrival times.")
    write_metrics_csv(rep.result.metrics, rep.out / "metrics.csv")
    rep.wrote(rep.out / "metrics.csv")
    if rep.result.arrival_at_threshold:
        _write_arrival_thresholds_csv(rep)


def _arrivals_by_threshold(rep: ReportDocument) -> dict[float, list[GaugeMetrics]]:
    """{threshold (m): every gauge's metrics at it}, the metric's own threshold first."""
    return {rep.run.report.gauge_threshold_m: rep.result.metrics, **rep.result.arrival_at_threshold}


def _write_arrival_thresholds_csv(rep: ReportDocument) -> None:
    """arrival_thresholds.csv: one row per gauge and threshold (m), the metric's own first."""
    path = rep.out / "arrival_thresholds.csv"
    table = _arrivals_by_threshold(rep)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["gauge", "threshold_m", "arrival_sim_s", "arrival_meas_s", "arrival_error_s"])
        for threshold, rows in table.items():
            for m in rows:
                w.writerow([m.gauge, threshold] + ["" if v is None else v
                                                   for v in (m.arrival_sim_s, m.arrival_meas_s, m.arrival_error_s)])
    rep.wrote(path)


def arrival_thresholds_markdown(rep: ReportDocument) -> list[str]:
    cfg = rep.run.report
    table = _arrivals_by_threshold(rep)
    heads = [f"{t:g} m" + (" (the metric)" if t == cfg.gauge_threshold_m else "") for t in table]
    scale = (f" This run's particle spacing is l0 = {rep.run.l0:.4g} m, so the thresholds are "
             + ", ".join(f"{t / rep.run.l0:.2f}" for t in table) + " l0; a depth well below l0 can be one "
             "particle's reading.") if rep.run.l0 else ""
    lines = ["## Arrival at other thresholds", "",
             "Each gauge's arrival scored again by the same rule at the thresholds of "
             "report.arrival_thresholds_m: simulated / measured (error), s. A diagnosis of how much an "
             "arrival depends on its threshold; the metrics above use "
             f"{cfg.gauge_threshold_m:g} m." + scale, "",
             "| gauge | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
    for k, m in enumerate(rep.result.metrics):
        lines.append(f"| {m.gauge} | " + " | ".join(_arrival_cell(rows[k]) for rows in table.values()) + " |")
    return lines + [""]


def _arrival_cell(m: GaugeMetrics) -> str:
    """'simulated / measured (error)', s; '—' for what is not defined."""
    def show(v, f):
        return "—" if v is None else f.format(v)
    return f"{show(m.arrival_sim_s, '{:.2f}')} / {show(m.arrival_meas_s, '{:.2f}')} " \
           f"({show(m.arrival_error_s, '{:+.2f}')})"


def _shallow_water_gauges(rep: ReportDocument, names: list[str]):
    """(label, t, {gauge: h}) of the shallow-water model of the run's scene over the
    simulated time (report.shallow_water), or None when not asked for or not possible;
    sets the model's discharge through the sections too (``names`` may be empty)."""
    run, swe = rep.run, rep.run.report.shallow_water
    if swe is None:
        return None
    try:
        scene, faces = fed_faces(run.config)
        gravity = (run.config.get("physics") or {}).get("gravity") or [0.0] * (scene.dimension - 1) + [-9.8]
        friction = ((run.config.get("numerics") or {}).get("stages") or {}).get("friction") or {}
        n = swe.manning
        if n is None:  # the run's own bed friction, if it had Manning's
            n = float(friction.get("n", 0.0)) if friction.get("type") == "manning" else 0.0
        grid = shallow_water.grid_from_scene(scene, gravity, swe.cell_m, [b.area_into for b in faces] if faces else None)
    except (ValueError, TypeError) as exc:
        rep.log(f"note: no shallow-water reference: {exc}")
        return None
    by_name = {g.name: g.position for g in scene.gauges}
    missing = [name for name in names if name not in by_name]
    if missing:
        rep.log(f"note: no shallow-water reference: gauge {missing[0]!r} is not in the run's scene.")
        return None
    t_end = run.status.t_reached
    if t_end is None:  # a run directory without its summary: as far as its record goes
        records = [float(run.gauge_t[-1])] if run.gauge_t is not None and len(run.gauge_t) else []
        records += [float(d.t[-1]) for d in run.discharges if len(d.t)]
        if not records:
            return None
        t_end = max(records)
    geo = SectionGeometry(scene)
    sections = [shallow_water.section_samples(grid, geo.origin[j], geo.normal[j], geo.length[j])
                for j in range(len(scene.sections))]
    t, h, uv, *q = shallow_water.simulate(grid, float(np.linalg.norm(gravity)), n, t_end,
                                          [by_name[k] for k in names], velocity=True, sections=sections)
    rep.log(f"shallow-water reference: Manning n = {n:g}, cells of {swe.cell_m:g} m, 0-{t_end:g} s")
    label = f"shallow water (n = {n:g}, {swe.cell_m:g} m cells)"
    # its depth-averaged velocity, for the gauge-velocity section
    rep.shallow_water_velocity = (label, t, {name: uv[:, k, :scene.dimension - 1] for k, name in enumerate(names)})
    if q:  # and its discharge through the scene's sections, for the discharge section
        rep.shallow_water_discharge = (label, t, {s.name: q[0][:, j] for j, s in enumerate(scene.sections)})
    return label, t, {name: h[:, k] for k, name in enumerate(names)}


def _where(spec: dict) -> str:
    """'x = 19.5 m, bed 0.4 m' / 'x = 2.65 m, y = 1.15 m' from a gauge's config entry."""
    pos, bed = spec.get("position"), spec.get("bed")
    parts = []
    if isinstance(pos, (list, tuple)):
        parts += [f"{axis} = {float(p):g} m" for axis, p in zip("xy", pos)]
    if bed is not None:
        parts.append(f"bed {float(bed):g} m")
    return ", ".join(parts)
