"""The report's snapshot sections: free-surface particles along a 2D channel, and in 3D
the centre-line water level (with its CSV) and the plan map of the surface speed."""
from __future__ import annotations

import csv

import numpy as np

from mpsframe.config.report import SpeedMapConfig
from mpsframe.report import estimators, figures
from mpsframe.report.document import ReportDocument
from mpsframe.report.rundir import SnapshotEntry


def _pick(rep: ReportDocument, times: list[float] | None, what: str) -> list[tuple[str, SnapshotEntry]]:
    """Nearest snapshot to each requested time (default: 4 spread over the record), labelled.
    Of the times beyond the end of a partial record only the first is drawn (with the last
    snapshot): the others would draw the same state again under another time."""
    snaps = rep.run.snapshots
    if times is None:  # [] asks for none (it drew the 4 spread ones)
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


def estimate_l0(rep: ReportDocument) -> float:
    snap = rep.run.load_snapshot(rep.run.snapshots[0])
    l0 = estimators.estimate_l0(snap["x"], snap["type"])
    rep.log(f"note: numerics.l0 missing from the config; using l0 = {l0:.4g} m "
            "(median nearest-neighbour spacing of the first snapshot).")
    return l0


def free_surface_section(rep: ReportDocument) -> None:
    run = rep.run
    picked = _pick(rep, run.report.profile_times, "free surface")
    if not picked:
        rep.log("note: report.profile_times is empty; no free-surface figure.")
        return
    panels = [(label, run.load_snapshot(e)) for label, e in picked]
    gauges = [(str(g.get("name")), float(g["position"][0])) for g in run.gauge_specs
              if isinstance(g, dict) and g.get("position")]
    path = rep.out / "free_surface.png"
    figures.plot_free_surface_2d(path, panels, rep.title, gauges, run.report.dpi)
    rep.wrote(path, "Particles along the channel at the snapshot times (fluid blue, free-surface "
                    "particles red, walls grey; dashed: gauges) — cf. the paper's free-surface figures.")


def centreline_section(rep: ReportDocument, l0: float) -> None:
    run, cfg = rep.run, rep.run.report
    if cfg.centreline is None:
        rep.log("note: report.centreline not set; no centre-line water-level profile.")
        return
    radius = cfg.centreline_radius_m or 2.0 * l0
    spacing = cfg.centreline_spacing_m or l0
    picked = _pick(rep, cfg.profile_times, "centre line")
    if not picked:
        rep.log("note: report.profile_times is empty; no centre-line water-level profile.")
        return
    profiles, rows = [], []
    for label, e in picked:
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


def speed_map_section(rep: ReportDocument, l0: float) -> None:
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
