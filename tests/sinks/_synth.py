"""Synthetic frames for the sink tests (deterministic in the frame index)."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mpsframe.sinks.base import Frame, RunInfo, ScheduleClock, SinkHost, freeze

DT = 0.01  # simulated time between frames, s
GAUGES = ("G4", "G10", "G13")
SECTIONS = ("gate", "outlet")
INFLOWS = ("river", "tributary")
PROBES = ("P1", "P2", "P3")


def fields(i: int, n: int, dim: int, n_gauges: int = len(GAUGES)) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(1000 + i)
    k = np.arange(n)
    return {
        "x": rng.random((n, dim)) * [2.0, 1.0, 0.5][:dim],
        "v": rng.normal(size=(n, dim)),
        "p": rng.random(n) * 1e4,
        "type": np.where(k < 0.8 * n, 0, np.where(k % 2 == 0, 1, 2)).astype(np.int8),
        "n": np.full(n, 7.5) + 0.01 * i,
        "surface": (k % 5 == 0),
        "gauges": 0.1 + 0.01 * i + 0.001 * np.arange(n_gauges),
        "gauge_velocity": velocity(i, n_gauges, dim, 1.0),
        "gauge_surface_velocity": velocity(i, n_gauges, dim, 1.5),
        "discharges": np.array([0.2 + 0.01 * i, -0.05 * i]),
        "pressures": np.array([1500.0 + 100.0 * i, 0.0, 25.5 * i]),
        # (discharge, volume, depth) per inflow
        "inflows": np.array([[0.3 + 0.01 * i, 0.003 * i, 0.2], [0.1, 0.001 * i, 0.04 + 0.02 * (i % 2)]]),
    }


def velocity(i: int, n_gauges: int, dim: int, scale: float) -> np.ndarray:
    """A (G, D-1) gauge velocity in m/s; the first gauge is dry (nan) in odd frames."""
    u = scale * (0.5 + 0.1 * i + 0.01 * np.arange(n_gauges * (dim - 1))).reshape(n_gauges, dim - 1)
    if dim == 3:
        u[:, 1] *= -0.3
    if i % 2 and n_gauges:
        u[0] = np.nan
    return u


def frame(i: int, n: int, dim: int, n_gauges: int = len(GAUGES)) -> Frame:
    return Frame(t=i * DT, step=10 * i, fields=freeze(fields(i, n, dim, n_gauges)))


def run_info(run_dir: Path, dim: int, n: int, gauges=GAUGES, refs=None, velocity_refs=None) -> RunInfo:
    return RunInfo(
        run_dir=Path(run_dir), dim=dim, n_particles=n,
        particle_counts={"fluid": int(0.8 * n), "wall": n - int(0.8 * n)},
        gauge_names=tuple(gauges), gauge_positions=tuple((0.1 * j,) * (dim - 1) for j in range(len(gauges))),
        config={"scene": {"name": "synthetic", "dim": dim}, "run": {"end_time": 1.0}, "outputs": ["test"]},
        gauge_references=refs or {}, gauge_velocity_references=velocity_refs or {}, section_names=SECTIONS,
        inflow_names=INFLOWS, probe_names=PROBES,
    )


def expected_cloud(f: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """What the PointCloud2 layout must carry for these fields (2D -> z = 0)."""
    x, v = f["x"], f["v"]
    d = x.shape[1]
    z = np.zeros(len(x))
    return {
        "x": x[:, 0], "y": x[:, 1], "z": x[:, 2] if d == 3 else z,
        "vx": v[:, 0], "vy": v[:, 1], "vz": v[:, 2] if d == 3 else z,
        "pressure": f["p"], "type": f["type"],
    }


def drive(sink, run: RunInfo, frames, summary=None, pace_s: float = 0.0) -> SinkHost:
    """Open the sink under a SinkHost, submit the frames as the solver would, close."""
    host = SinkHost(sink, ScheduleClock(sink.params))
    host.open(run)
    try:
        for fr in frames:
            host.submit(fr)
            if pace_s:
                time.sleep(pace_s)
    finally:
        host.close(summary)
    return host
