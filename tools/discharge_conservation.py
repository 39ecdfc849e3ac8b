"""Does a run's discharge add up?  For each section of a finished or stopped run: the
volume through it (the trapezoid integral of discharge.csv) against the change of the
fluid volume on its downstream side in the snapshots, counted with the window's
smoothed step (mpsframe/core/sections.py: Q is the rate of change of exactly that),
plus the fluid removed at an open boundary downstream.  Prints a table per snapshot
and writes JSON.

"Downstream side" is the fluid beside the section's segment; ``--full-plane NAME``
counts all the fluid past the section's plane instead, for a section whose water turns
past the segment's end after crossing (a bend downstream).  The removed fluid counts as
past every section (true of an outlet downstream of all of them).

    python tools/discharge_conservation.py RUN_DIR --full-plane gate before_bend --out cons.json
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from mpsframe.config.models import Scene
from mpsframe.geometry.sections import SectionGeometry, share_past
from mpsframe.report.rundir import open_run_dir
from study_output import finish  # tools/study_output.py (tools run as scripts)


def volume_past(x, ptype, geo: SectionGeometry, k: int, w: float, l0: float, full_plane: bool) -> float:
    """Fluid volume (m^D, m^2 per unit width in 2D) on the downstream side of section k."""
    fluid = ptype == 0
    p = x[fluid, :-1] - geo.origin[k]
    n = geo.normal[k]
    share = share_past(p @ n, w)
    if p.shape[1] == 2 and not full_plane:
        along = -n[1] * p[:, 0] + n[0] * p[:, 1]
        share = np.where((along >= 0) & (along <= geo.length[k]), share, 0.0)
    return float(share.sum()) * l0 ** x.shape[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--full-plane", nargs="*", default=[], help="sections counted over their whole plane")
    ap.add_argument("--out", default="discharge_conservation.json")
    args = ap.parse_args(argv)
    run = args.run_dir
    record = open_run_dir(run)  # the discharge file and the snapshot folder the run's outputs name
    cfg = record.config
    scene = Scene.model_validate(cfg["scene"])
    l0 = float(cfg["numerics"]["l0"])
    w = scene.section_window * l0
    geo = SectionGeometry(scene)
    names = [s.name for s in scene.sections]
    if not record.discharges or not record.snapshots:
        raise SystemExit(f"{run}: needs a discharge series and snapshots ({'; '.join(record.notes)})")
    series = record.discharges[0]
    t = series.t
    through = {n: np.concatenate([[0.0], np.cumsum(0.5 * (series.q[n][1:] + series.q[n][:-1]) * np.diff(t))])
               for n in names}
    rows, start, n_fluid_0 = [], None, None
    print(f"{'t (s)':>6} " + " ".join(f"{n + ' through / past':>30}" for n in names) + f" {'removed':>9}")
    for entry in record.snapshots:
        with np.load(entry.path) as z:
            x, ptype = z["x"], z["type"]
        ts = float(entry.t)
        past = [volume_past(x, ptype, geo, k, w, l0, n in args.full_plane) for k, n in enumerate(names)]
        if start is None:
            start, n_fluid_0 = past, int(np.count_nonzero(ptype == 0))
        removed = (n_fluid_0 - int(np.count_nonzero(ptype == 0))) * l0 ** x.shape[1]
        k_t = int(np.argmin(np.abs(t - ts)))
        row = {"t_s": ts, "removed": removed, "sections": {}}
        for k, n in enumerate(names):
            row["sections"][n] = {"through": float(through[n][k_t]), "past": past[k] - start[k] + removed}
        rows.append(row)
        print(f"{ts:6.2f} " + " ".join(f"{row['sections'][n]['through']:14.5g} / {row['sections'][n]['past']:<13.5g}"
                                       for n in names) + f" {removed:9.4g}")
    last = rows[-1]["sections"]
    for n in names:
        v = last[n]
        if v["past"]:
            print(f"{n}: {v['through'] / v['past'] - 1:+.2%} at t = {rows[-1]['t_s']:g} s")
    return finish([], args.out, {"run_dir": str(run), "full_plane": args.full_plane, "rows": rows})


if __name__ == "__main__":
    raise SystemExit(main())
