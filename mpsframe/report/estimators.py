"""Water depth and surface speed from a particle snapshot (numpy/scipy; lengths m, speeds m/s).

Depth at a plan point (SPEC §4: must not jump by whole layers when one particle splashes):

- ``volume`` (default): every fluid particle carries the volume l0^D; the depth is that
  volume per plan area, smoothed by a hat weight w = 1 - r/R over plan radius R:
  ``h = l0^D * sum_j w_j / ∫w`` with ∫w = R (2D, a line) or pi R^2 / 3 (3D).  A lone
  splashing particle adds about l0^D / ∫w (a few mm for R = 2 l0), not a whole layer.
- ``quantile``: surface = q-quantile of fluid z within R, plus l0/2 (the surface lies half a
  spacing above the top particle centres).

The bed under a station is the top wall/dummy particle below the lowest fluid particle,
plus l0/2 (half-way to the first fluid layer); without walls there, the lowest fluid
particle minus l0/2.  Level = bed + depth (elevation, m).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

FLUID = 0


def estimate_l0(x: np.ndarray, types: np.ndarray | None = None, sample: int = 20000) -> float:
    """Median nearest-neighbour distance from (up to ``sample``) fluid particles, m."""
    pts = x if types is None else x[types == FLUID]
    if len(pts) < 2:
        pts = x
    probe = pts[np.linspace(0, len(pts) - 1, min(sample, len(pts))).astype(int)]
    d, _ = cKDTree(pts).query(probe, k=2)  # neighbours among all particles, probes subsampled
    return float(np.median(d[:, 1]))


def polyline_stations(polyline, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Stations every ``spacing`` m along a plan polyline: (arclength s (M,), points (M, 2))."""
    pts = np.asarray(polyline, dtype=float)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s_nodes = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(int(math.floor(s_nodes[-1] / spacing + 1e-9)) + 1, 2)
    s = np.linspace(0.0, s_nodes[-1], n) if s_nodes[-1] > 0 else np.zeros(1)
    xy = np.column_stack([np.interp(s, s_nodes, pts[:, 0]), np.interp(s, s_nodes, pts[:, 1])])
    return s, xy


def depth_at(x: np.ndarray, types: np.ndarray, stations: np.ndarray, l0: float, radius: float,
             estimator: str = "volume", quantile: float = 0.95) -> dict[str, np.ndarray]:
    """Bed, depth and level (m) at plan ``stations`` ((M,) in 2D, (M, 2) in 3D).

    ``x`` is (N, D) with the last column vertical.  Returns arrays ``bed``, ``depth``,
    ``level``, ``n_fluid`` (fluid particles within the radius).  NaN where undefined.
    """
    dim = x.shape[1]
    plan, z = x[:, : dim - 1], x[:, dim - 1]
    st = np.asarray(stations, dtype=float).reshape(-1, dim - 1)
    fluid = types == FLUID
    wall = ~fluid
    area = radius if dim == 2 else math.pi * radius**2 / 3.0  # ∫ hat weight over the plan
    out = {k: np.full(len(st), np.nan) for k in ("bed", "depth", "level")}
    out["n_fluid"] = np.zeros(len(st), dtype=int)
    f_idx, w_idx = np.flatnonzero(fluid), np.flatnonzero(wall)
    f_hits = cKDTree(plan[f_idx]).query_ball_point(st, radius) if f_idx.size else [[]] * len(st)
    w_hits = cKDTree(plan[w_idx]).query_ball_point(st, radius) if w_idx.size else [[]] * len(st)
    for k in range(len(st)):
        fj, wj = f_idx[f_hits[k]], w_idx[w_hits[k]]
        out["n_fluid"][k] = fj.size
        zf, zw = z[fj], z[wj]
        if fj.size:
            below = zw[zw < zf.min()]
            bed = below.max() + 0.5 * l0 if below.size else zf.min() - 0.5 * l0
            if estimator == "quantile":
                level = float(np.quantile(zf, quantile)) + 0.5 * l0
                depth = max(level - bed, 0.0)
            else:
                r = np.linalg.norm(plan[fj] - st[k], axis=1)
                depth = l0**dim * float(np.sum(1.0 - r / radius)) / area
                level = bed + depth
        elif wj.size:
            bed, depth = zw.max() + 0.5 * l0, 0.0
            level = bed
        else:
            continue
        out["bed"][k], out["depth"][k], out["level"][k] = bed, depth, level
    return out


def centreline_profile(x: np.ndarray, types: np.ndarray, polyline, l0: float, radius: float,
                       spacing: float, estimator: str = "volume", quantile: float = 0.95) -> dict[str, np.ndarray]:
    """Depth/level along a plan polyline (3D): arrays s, x, y, bed, depth, level, n_fluid."""
    s, xy = polyline_stations(polyline, spacing)
    prof = depth_at(x, types, xy, l0, radius, estimator, quantile)
    return {"s": s, "x": xy[:, 0], "y": xy[:, 1], **prof}


def surface_speed_map(x: np.ndarray, v: np.ndarray, types: np.ndarray, region, cell: float,
                      top_layer: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean speed of the topmost fluid particles per plan cell (3D).

    In each cell of the grid over ``region`` [[xmin, ymin], [xmax, ymax]], the fluid
    particles within ``top_layer`` of the cell's highest one are averaged.  Returns
    (x edges, y edges, speed (ny, nx), NaN in empty cells).
    """
    (x0, y0), (x1, y1) = region
    nx, ny = max(int(math.ceil((x1 - x0) / cell)), 1), max(int(math.ceil((y1 - y0) / cell)), 1)
    xe, ye = x0 + cell * np.arange(nx + 1), y0 + cell * np.arange(ny + 1)
    f = (types == FLUID) & (x[:, 0] >= x0) & (x[:, 0] < xe[-1]) & (x[:, 1] >= y0) & (x[:, 1] < ye[-1])
    grid = np.full((ny, nx), np.nan)
    if not np.any(f):
        return xe, ye, grid
    px, pz = x[f], x[f, 2]
    speed = np.linalg.norm(v[f], axis=1)
    ix = np.minimum(((px[:, 0] - x0) / cell).astype(int), nx - 1)
    iy = np.minimum(((px[:, 1] - y0) / cell).astype(int), ny - 1)
    cid = iy * nx + ix
    zmax = np.full(nx * ny, -np.inf)
    np.maximum.at(zmax, cid, pz)
    top = pz >= zmax[cid] - top_layer
    cnt = np.bincount(cid[top], minlength=nx * ny)
    tot = np.bincount(cid[top], weights=speed[top], minlength=nx * ny)
    with np.errstate(invalid="ignore", divide="ignore"):
        grid = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan).reshape(ny, nx)
    return xe, ye, grid
