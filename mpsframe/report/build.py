"""``make_report``: figures (PNG) and gauge metrics (CSV, markdown) of one run directory.

Reads only the run directory and the packaged reference data (mpsframe/data).  A partial
record (stopped, failed, killed, or short of end_time) is reported as far as it goes and
is tagged PARTIAL in the printed log, every figure title and metrics.md.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from mpsframe import references
from mpsframe.config.models import Scene
from mpsframe.config.report import SpeedMapConfig
from mpsframe.report import estimators, figures, front, shallow_water
from mpsframe.report.metrics import (ClockOffset, GaugeMetrics, clock_offset, compare_gauge, metrics_markdown,
                                     write_metrics_csv)
from mpsframe.report.rundir import RunDir, SnapshotEntry, open_run_dir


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


class _Report:
    """Accumulates files, captions, citations and log lines while the report is built."""

    def __init__(self, run: RunDir, out: Path, log: Callable[[str], None]):
        self.run, self.out, self._log = run, out, log
        self.result = ReportResult(out_dir=out, partial=run.status.partial)
        self.captions: list[tuple[str, str]] = []
        self.datasets: list[str] = []
        self.shallow_water: tuple[str, list[GaugeMetrics]] | None = None  # (label, metrics per gauge)
        self.front: front.CurveComparison | None = None
        self.wall_height: front.CurveComparison | None = None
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


def make_report(run_dir: str | Path, out_dir: str | Path | None = None,
                log: Callable[[str], None] = print, overrides: Iterable[str] = ()) -> ReportResult:
    """Write the report of ``run_dir`` into ``out_dir`` (default RUN_DIR/report/);
    ``overrides`` (``report.key=value``) change what is drawn and judged, not the run."""
    run = open_run_dir(run_dir, overrides)
    out = Path(out_dir) if out_dir is not None else run.path / "report"
    out.mkdir(parents=True, exist_ok=True)
    rep = _Report(run, out, log)
    rep.log(("PARTIAL record (the report covers only the simulated part): " if run.status.partial
             else "Complete record: ") + run.status.note)
    for n in run.notes:
        rep.log(f"note: {n}")
    _gauge_part(rep)
    if run.snapshots and run.dimension == 2:
        _free_surface_part(rep)
    elif run.snapshots:
        l0 = run.l0 or _estimate_l0(rep)
        _centreline_part(rep, l0)
        _speed_map_part(rep, l0)
    if run.report.front is not None:
        _front_part(rep)
    _write_markdown(rep)
    return rep.result


# -- gauges ------------------------------------------------------------------------------

def _until(t, h, t_end):
    """The samples of a series (t in s) up to ``t_end``; all of them for None."""
    if t is None or t_end is None:
        return t, h
    keep = t <= t_end
    return t[keep], h[keep]


def _clock_part(rep: _Report, name: str, t_s, h_s, t_m, h_m) -> None:
    """The shift of the simulated clock that fits gauge ``name`` best (report.clock_gauge)."""
    if t_m is None or t_s is None or not len(t_m) or not len(t_s):
        rep.log(f"note: report.clock_gauge {name!r} has no measured record to fit; no clock check.")
        return
    try:
        off = clock_offset(t_s, h_s, t_m, h_m, 0.0, min(float(t_s[-1]), float(t_m[-1])),
                           rep.run.report.clock_max_shift_s)
    except ValueError as exc:
        rep.log(f"note: report.clock_gauge {name!r}: {exc}; no clock check.")
        return
    rep.result.clock = off
    rep.log(f"clock check at {name}: best shift {off.shift_s:+.2f} s (RMS {1e3 * off.rms_m:.1f} mm, "
            f"unshifted {1e3 * off.rms_unshifted_m:.1f} mm)")


def _clock_markdown(rep: _Report) -> list[str]:
    off, name, max_shift = rep.result.clock, rep.run.report.clock_gauge, rep.run.report.clock_max_shift_s
    shown = np.unique(np.r_[np.linspace(-max_shift, max_shift, 11), off.shift_s].round(2))
    lines = ["## Clock check", "",
             f"Shifting the simulated record at `{name}` by s (s > 0: later) fits its measured record best at "
             f"s = {off.shift_s:+.2f} s: RMS {1e3 * off.rms_m:.1f} mm against {1e3 * off.rms_unshifted_m:.1f} mm "
             f"unshifted, over {off.n_points} measured samples, shifts up to ±{max_shift:g} s. "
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


def _gauge_part(rep: _Report) -> None:
    run, cfg = rep.run, rep.run.report
    if run.gauge_t is None or not run.gauge_h:
        rep.log("note: no gauge samples; no gauge figure, metrics.csv has no rows.")
        write_metrics_csv([], rep.out / "metrics.csv")
        rep.wrote(rep.out / "metrics.csv")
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
        t_s, h_s = _until(run.gauge_t, h, cfg.metrics_until_s)
        t_m, h_m = _until(t_meas, h_meas, cfg.metrics_until_s)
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
            swe_rows.append(compare_gauge(name, *_until(t_ref, h_ref, cfg.metrics_until_s), t_m, h_m,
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


def _arrivals_by_threshold(rep: _Report) -> dict[float, list[GaugeMetrics]]:
    """{threshold (m): every gauge's metrics at it}, the metric's own threshold first."""
    return {rep.run.report.gauge_threshold_m: rep.result.metrics, **rep.result.arrival_at_threshold}


def _write_arrival_thresholds_csv(rep: _Report) -> None:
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


def _arrival_thresholds_markdown(rep: _Report) -> list[str]:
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


def _shallow_water_gauges(rep: _Report, names: list[str]):
    """(label, t, {gauge: h}) of the shallow-water model of the run's scene over the
    simulated time (report.shallow_water), or None when not asked for or not possible."""
    run, swe = rep.run, rep.run.report.shallow_water
    if swe is None:
        return None
    try:
        scene = Scene.model_validate(run.config.get("scene") or {})
        gravity = (run.config.get("physics") or {}).get("gravity") or [0.0] * (scene.dimension - 1) + [-9.8]
        friction = ((run.config.get("numerics") or {}).get("stages") or {}).get("friction") or {}
        n = swe.manning
        if n is None:  # the run's own bed friction, if it had Manning's
            n = float(friction.get("n", 0.0)) if friction.get("type") == "manning" else 0.0
        grid = shallow_water.grid_from_scene(scene, gravity, swe.cell_m)
    except (ValueError, TypeError) as exc:
        rep.log(f"note: no shallow-water reference: {exc}")
        return None
    by_name = {g.name: g.position for g in scene.gauges}
    missing = [name for name in names if name not in by_name]
    if missing:
        rep.log(f"note: no shallow-water reference: gauge {missing[0]!r} is not in the run's scene.")
        return None
    t_end = run.status.t_reached if run.status.t_reached is not None else float(run.gauge_t[-1])
    t, h = shallow_water.simulate(grid, float(np.linalg.norm(gravity)), n, t_end, [by_name[k] for k in names])
    rep.log(f"shallow-water reference: Manning n = {n:g}, cells of {swe.cell_m:g} m, 0-{t_end:g} s")
    label = f"shallow water (n = {n:g}, {swe.cell_m:g} m cells)"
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


# -- snapshots ---------------------------------------------------------------------------

def _pick(rep: _Report, times: list[float] | None, what: str) -> list[tuple[str, SnapshotEntry]]:
    """Nearest snapshot to each requested time (default: 4 spread over the record), labelled.
    Of the times beyond the end of a partial record only the first is drawn (with the last
    snapshot): the others would draw the same state again under another time."""
    snaps = rep.run.snapshots
    if not times:
        idx = sorted(set(np.linspace(0, len(snaps) - 1, min(4, len(snaps))).round().astype(int)))
        times = [snaps[i].t for i in idx]
    picked = []
    for t_req in times:
        e = rep.run.nearest_snapshot(t_req)
        t_end = rep.run.status.t_reached
        beyond = t_end is not None and t_req > t_end + 1e-9
        if beyond and any(e.path == drawn.path for _, drawn in picked):
            rep.log(f"{what}: requested t = {t_req:g} s is not drawn: the record ends at t = {t_end:.4g} s, and its "
                    f"last snapshot (t = {e.t:.4f} s) is drawn already")
            continue
        if abs(e.t - t_req) <= 1e-6 * max(1.0, abs(t_req)):
            label = f"t = {e.t:.2f} s"
        else:
            label = f"t = {e.t:.2f} s (nearest snapshot to requested {t_req:g} s" + \
                (", beyond the end of the record)" if beyond else ")")
        rep.log(f"{what}: requested t = {t_req:g} s -> snapshot t = {e.t:.4f} s (step {e.step}, {e.path.name})"
                + (" [requested time is beyond the end of the record]" if beyond else ""))
        picked.append((label, e))
    return picked


def _estimate_l0(rep: _Report) -> float:
    snap = rep.run.load_snapshot(rep.run.snapshots[0])
    l0 = estimators.estimate_l0(snap["x"], snap["type"])
    rep.log(f"note: numerics.l0 missing from the config; using l0 = {l0:.4g} m "
            "(median nearest-neighbour spacing of the first snapshot).")
    return l0


def _free_surface_part(rep: _Report) -> None:
    run = rep.run
    picked = _pick(rep, run.report.profile_times, "free surface")
    panels = [(label, run.load_snapshot(e)) for label, e in picked]
    gauges = [(str(g.get("name")), float(g["position"][0])) for g in run.gauge_specs
              if isinstance(g, dict) and g.get("position")]
    path = rep.out / "free_surface.png"
    figures.plot_free_surface_2d(path, panels, rep.title, gauges, run.report.dpi)
    rep.wrote(path, "Particles along the channel at the snapshot times (fluid blue, free-surface "
                    "particles red, walls grey; dashed: gauges) — cf. the paper's free-surface figures.")


def _centreline_part(rep: _Report, l0: float) -> None:
    run, cfg = rep.run, rep.run.report
    if cfg.centreline is None:
        rep.log("note: report.centreline not set; no centre-line water-level profile.")
        return
    radius = cfg.centreline_radius_m or 2.0 * l0
    spacing = cfg.centreline_spacing_m or l0
    profiles, rows = [], []
    for label, e in _pick(rep, cfg.profile_times, "centre line"):
        snap = run.load_snapshot(e)
        prof = estimators.centreline_profile(snap["x"], snap["type"], cfg.centreline, l0, radius, spacing,
                                             cfg.level_estimator, cfg.level_quantile)
        profiles.append((label, prof))
        for k in range(len(prof["s"])):
            rows.append([label, e.t] + [prof[c][k] for c in ("s", "x", "y", "bed", "depth", "level", "n_fluid")])
    path = rep.out / "centreline_profile.png"
    figures.plot_centreline(path, profiles, rep.title, cfg.level_estimator, cfg.dpi)
    rep.wrote(path, f"Water level along the centre line at the snapshot times ({cfg.level_estimator} "
                    f"estimator, plan radius {radius:.3g} m, station spacing {spacing:.3g} m).")
    csv_path = rep.out / "centreline_profile.csv"
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["time_label", "t_snapshot_s", "s_m", "x_m", "y_m", "bed_m", "depth_m", "level_m", "n_fluid"])
        w.writerows(rows)
    rep.wrote(csv_path)


def _speed_map_part(rep: _Report, l0: float) -> None:
    run, cfg = rep.run, rep.run.report
    sm = cfg.speed_map or SpeedMapConfig()
    t_req = sm.time if sm.time is not None else run.snapshots[-1].t
    (label, e), = _pick(rep, [t_req], "speed map")
    snap = run.load_snapshot(e)
    x, typ = snap["x"], snap["type"]
    region = sm.region or [[float(x[:, 0].min()), float(x[:, 1].min())], [float(x[:, 0].max()), float(x[:, 1].max())]]
    xe, ye, grid = estimators.surface_speed_map(x, snap["v"], typ, region, sm.cell_m or 2.0 * l0,
                                                sm.top_layer_m or 1.5 * l0)
    gauges = [(str(g.get("name")), float(g["position"][0]), float(g["position"][1])) for g in run.gauge_specs
              if isinstance(g, dict) and len(g.get("position") or []) >= 2]
    path = rep.out / "speed_map.png"
    figures.plot_speed_map(path, xe, ye, grid, label, rep.title, cfg.centreline, gauges, cfg.dpi)
    rep.wrote(path, f"Plan view of the speed of the topmost fluid particles, {label}, "
                    f"cells of {xe[1] - xe[0]:.3g} m (cf. the paper's surface-velocity figure).")


# -- surge front -------------------------------------------------------------------------

def _front_part(rep: _Report) -> None:
    """The surge front (and, if asked, the back-wall height) of every snapshot against
    ``report.front``'s measured curves (front.py)."""
    run, cfg = rep.run, rep.run.report.front
    fluid = (run.config.get("scene") or {}).get("fluid") or []
    if run.dimension != 2 or len(fluid) != 1 or not run.snapshots:
        rep.log("note: report.front is scored for a 2D run with one fluid column and snapshots; "
                f"this run is {run.dimension}D with {len(fluid)} fluid boxes and {len(run.snapshots)} "
                "snapshots, so no front was scored.")
        return
    try:
        T_meas, Z_meas = references.load_reference(cfg.reference)
        height = references.load_reference(cfg.height_reference) if cfg.height_reference else None
    except ValueError as exc:
        rep.log(f"note: report.front: {exc}; no front was scored.")
        return
    column = front.column_of(fluid[0])
    l0 = run.l0 or _estimate_l0(rep)
    g = float(np.linalg.norm((run.config.get("physics") or {}).get("gravity") or [0.0, -9.8]))
    t_s, Z, H = [], [], []
    Z_body: dict[float, list[float]] = {d: [] for d in cfg.body_depths_a}
    for e in run.snapshots:
        snap = run.load_snapshot(e)
        t_s.append(e.t)
        Z.append(front.front_position(snap["x"], snap["type"], column, l0))
        H.append(front.wall_height(snap["x"], snap["type"], column, l0))
        for d, values in Z_body.items():
            values.append(front.front_at_depth(snap["x"], snap["type"], column, l0, d * column.a))
    cmp = front.compare_front(cfg.reference, column, g, np.array(t_s), np.array(Z), T_meas, Z_meas,
                              cfg.T_min, cfg.T_max, cfg.tolerance)
    rep.front = rep.result.front = cmp
    n2 = f"n² = {column.height / column.a:g}"
    _write_curve(rep, cmp, (T_meas, Z_meas), "front", f"Surge front Z = x/a against T = n t √(g/a), {n2}",
                 "T = n t √(g/a), n² = column height / a", "Z = x / a (surge front from the back wall)",
                 "surge front of the collapsing column", "Z_nd")
    for d, values in Z_body.items():
        rep.result.body_fronts[d] = front.compare_front(cfg.reference, column, g, np.array(t_s), np.array(values),
                                                        T_meas, Z_meas, cfg.T_min, cfg.T_max, cfg.tolerance)
    if Z_body:
        _write_body_front_errors(rep)
    if height is not None:
        hc = front.compare_wall_height(cfg.height_reference, column, g, np.array(t_s), np.array(H), *height,
                                       tolerance=cfg.tolerance)
        rep.wall_height = rep.result.wall_height = hc
        _write_curve(rep, hc, height, "wall_height",
                     f"Residual height at the back wall H = h / height against τ = t √(g/a), {n2}",
                     "τ = t √(g/a)", "H = h / initial height (at the back wall)",
                     "residual height of the column at the back wall", "H_nd")


def _write_body_front_errors(rep: _Report) -> None:
    """body_front_errors.csv: the body fronts' errors at the measured points, one row per d and point."""
    path = rep.out / "body_front_errors.csv"
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["depth_a", "T_nd", "Z_measured_nd", "Z_simulated_nd", "error_rel"])
        for d, c in rep.result.body_fronts.items():
            w.writerows([d, T, Zm, Zm * (1 + e), e] for T, Zm, e in zip(c.T_meas.tolist(), c.Z_meas.tolist(),
                                                                         c.error.tolist()))
    rep.wrote(path)


def _body_front_markdown(rep: _Report) -> list[str]:
    lines = ["## Front of the surge's body", "",
             "Where the water, walked out from the back wall in strips of width l0, first stands less than "
             "d a deep (particles × l0 per strip), against the same measured front. A diagnosis of how much "
             "of the front's error is the surge's thin tip; the front above is the metric.", "",
             r"| d (× a) | largest \|Z error\| | at T | points |", "|---|---|---|---|"]
    for d, c in rep.result.body_fronts.items():
        if c.largest is None:
            lines.append(f"| {d:g} | — | — | 0 |")
        else:
            lines.append(f"| {d:g} | {100 * c.largest:.1f} % | {c.T_at_largest:.2f} | {c.error.size} |")
    return lines + [""]


def _write_curve(rep: _Report, cmp: front.CurveComparison, measured: tuple[np.ndarray, np.ndarray], stem: str,
                 what: str, xlabel: str, ylabel: str, subtitle: str, column_name: str) -> None:
    """``stem``.png, ``stem``.csv and ``stem``_errors.csv of one scored column curve
    (``measured``: the whole measured series, drawn beside it)."""
    dataset, name = cmp.reference.split(":", 1)
    v, t = cmp.value_symbol, cmp.time_symbol
    label = f"{references.short_citation(dataset)}, {name} [{rep.cite(dataset)}]"
    head = (f"largest |{v} error| {100 * cmp.largest:.1f} % at {t} = {cmp.T_at_largest:.2f} over "
            f"{cmp.error.size} measured points ({'ok' if cmp.ok else 'missed'}: tolerance "
            f"{100 * cmp.tolerance:g} %)") if cmp.largest is not None else "no measured point inside the record"
    rep.log(f"{subtitle}: {head}")
    path = rep.out / f"{stem}.png"
    figures.plot_column_curve(path, cmp.T, cmp.Z, *measured, label, head, rep.title,
                              [references.citation(d) for d in rep.datasets], xlabel, ylabel, subtitle,
                              rep.run.report.dpi)
    rep.wrote(path, f"{what}, this run against {references.short_citation(dataset)}; {head}.")
    time_name = "T_nd" if t == "T" else "tau_nd"
    with open(rep.out / f"{stem}.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", time_name, column_name])
        w.writerows(zip(cmp.t_s.tolist(), cmp.T.tolist(), cmp.Z.tolist()))
    rep.wrote(rep.out / f"{stem}.csv")
    with open(rep.out / f"{stem}_errors.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([time_name, f"{v}_measured_nd", f"{v}_simulated_nd", "error_rel"])
        w.writerows(zip(cmp.T_meas.tolist(), cmp.Z_meas.tolist(), (cmp.Z_meas * (1 + cmp.error)).tolist(),
                        cmp.error.tolist()))
    rep.wrote(rep.out / f"{stem}_errors.csv")


# -- markdown ----------------------------------------------------------------------------

def _write_markdown(rep: _Report) -> None:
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
        lines += _arrival_thresholds_markdown(rep)
    if rep.result.clock is not None:
        lines += _clock_markdown(rep)
    if rep.shallow_water is not None:
        label, rows = rep.shallow_water
        lines += ["## Shallow-water reference", "",
                  f"The depth-averaged model of this scene ({label}; mpsframe/report/shallow_water.py), "
                  "judged like the run:", "", metrics_markdown(rows), ""]
    if rep.front is not None:
        lines += ["## Surge front", "", front.front_markdown(rep.front), ""]
    if rep.result.body_fronts:
        lines += _body_front_markdown(rep)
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

