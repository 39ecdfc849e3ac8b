"""The lattice buffer behind an inflow face (``scene.inflows``).

Upstream of the face stand ``layers`` lattice layers of wall particles, each the same
cross-section of M points (the face's lattice centres outside every solid).  The
buffer moves as one piston along the inflow's normal; the distance it has travelled,
``travelled`` (m, the volume entered divided by the face's lattice area M l0^(D-1)),
fixes where its layers stand:

    s_k = face - (k + 1/2) l0 + phase,   phase = ((travelled + l0/2) mod l0) - l0/2,

k = 0 .. layers - 1, with s the coordinate along the normal.  The front layer's own
surface is l0/2 ahead of it, at ``face + phase``: the wall surface the fluid sees, as a
solid surface lies l0/2 beyond its first wall layer.  When ``travelled`` passes a
multiple of l0 (less l0/2) the front layer crosses the face: it becomes fluid and a
new layer is added at the back (mpsframe/assembly/inflows.py).  So every particle
that enters carries l0^D of volume, and the volume entered is exact to one layer.

With ``entry: critical`` only the layer's lowest rows enter: as many as the critical
depth h_c = (q^2/g)^(1/3) of the discharge q per unit width fills (at least one), or,
where the water standing just downstream of the face is deeper, as many as it fills
(``standing_rows``): the water then enters below the surface it meets, at Q over that
area, as a subcritical inflow boundary takes its depth from downstream.  The rows above
stay walls and go round to the back of the buffer.  The piston moves at Q over the
entering rows' area, step by step in the run (mpsframe/assembly/inflows.py); where
those rows follow the rate alone, ``travelled`` is the integral of Q / A(Q), A constant
between the times the hydrograph crosses a row's threshold q_k = sqrt(g (k l0)^3)
(``travelled_by``, which places the buffer at the start).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mpsframe.config.models import Inflow, Scene
from mpsframe.geometry.sdf import scene_distance

TIE = 1e-7  # in units of l0, as in geometry/lattice.py


@dataclass(frozen=True)
class InflowBuffer:
    """One inflow's buffer geometry; positions in m."""

    number: int  # 1 + index in scene.inflows: the value of the "inflow" field of its particles
    name: str
    axis: int  # the axis the water enters along
    sign: float  # +1 along +axis, -1 along -axis
    face: float  # s of the face, s = sign * x[axis] (m)
    across: np.ndarray  # (M, D) one layer's points, with x[axis] = 0
    layers: int
    wall_layers: int  # the first this many layers are wall particles, the rest dummies
    l0: float
    critical: bool = False  # entry 'critical': only the rows the critical depth fills enter
    gravity: float = 0.0  # |g| (m/s^2), for the critical depth

    @property
    def rows(self) -> np.ndarray:
        """(M,) row of each point of a layer, 0 for the face's lowest."""
        return self.row_of(self.across)

    def row_of(self, p: np.ndarray) -> np.ndarray:
        """Row (0 = the face's lowest) of points (N, D) standing on the buffer's lattice."""
        up = self.across.shape[1] - 1
        return np.rint((p[:, up] - self.across[:, up].min()) / self.l0).astype(np.int64)

    @property
    def row_count(self) -> int:
        """Rows of lattice points on the face."""
        return int(self.rows.max()) + 1 if self.per_layer else 0

    def entry_rows(self, rate, standing: int = 0):
        """Rows, from the lowest, that the water enters through at discharge ``rate`` (m^2/s
        in 2D, m^3/s in 3D; a number or an array): all for entry 'face'; for 'critical' the
        ceiling of h_c / l0 (at least 1), q = rate over the lowest row's width, or the
        ``standing`` rows the water downstream fills if more."""
        top = self.row_count
        if not self.critical or not top:
            return top if np.ndim(rate) == 0 else np.full(np.shape(rate), top)
        h_c = ((np.asarray(rate, float) / self._bottom_width()) ** 2 / self.gravity) ** (1.0 / 3.0)
        rows = np.clip(np.maximum(np.ceil(h_c / self.l0 - TIE), standing), 1, top).astype(np.int64)
        return int(rows) if rows.ndim == 0 else rows

    def entry_area(self, rate, standing: int = 0):
        """Area (m^2 in 3D, m in 2D) the water enters through at discharge ``rate`` (a
        number or an array), with ``standing`` rows filled downstream (``entry_rows``)."""
        below = np.concatenate(([0], np.cumsum(np.bincount(self.rows, minlength=self.row_count))))
        area = below[self.entry_rows(rate, standing)] * self.l0 ** (self.across.shape[1] - 1)
        return float(area) if np.ndim(area) == 0 else area

    def entry_speed(self, rate: float) -> float:
        """Speed (m/s) at which the water enters at discharge ``rate``: the rate over the
        area it enters through (``entry_area``); 0 where nothing enters."""
        area = self.entry_area(rate)
        return rate / area if rate > 0 and area > 0 else 0.0

    def area_into(self, rate: float, standing_depth: float) -> float:
        """Area (m^2, m in 2D) the water enters through at discharge ``rate`` into water
        standing ``standing_depth`` m deep downstream of the face (``entry_area``)."""
        return self.entry_area(rate, int(self.rows_of_depth(standing_depth)))

    def rows_of_depth(self, depth):
        """Rows of the face (from the lowest) that water ``depth`` m above the face's bottom
        edge fills, to the nearest row: 0 where it is dry, at most all of them."""
        return np.clip(np.rint(np.asarray(depth, float) / self.l0), 0, self.row_count).astype(np.int64)

    def standing_depth(self, fluid_x: np.ndarray) -> float:
        """Depth (m) above the face's bottom edge of the water (fluid positions (N, D))
        just downstream of the face and across its cells: their volume, l0^D a particle,
        over the plan area of a strip 2 l0 long, each particle weighted by a hat 4 l0 wide
        that starts at the face (the hats of a lattice's columns sum to 2 wherever it
        stands, so the count does not jump as particles cross the strip's ends)."""
        if not self.per_layer:
            return 0.0
        up = self.across.shape[1] - 1
        ahead = self.sign * fluid_x[:, self.axis] - self.face
        bottom = self.across[:, up].min() - 0.5 * self.l0
        weight = np.maximum(1.0 - np.abs(ahead - 2.0 * self.l0) / (2.0 * self.l0), 0.0)
        weight *= (fluid_x[:, up] > bottom) & self.across_face(fluid_x, 0.5 * self.l0)
        width = np.prod([np.ptp(self.across[:, a]) + self.l0 for a in range(up) if a != self.axis])  # 1 in 2D
        return float(weight.sum() * self.l0 ** (up + 1) / (2.0 * self.l0 * width))

    def standing_rows(self, fluid_x: np.ndarray) -> int:
        """Rows of the face that the water standing just downstream of it fills
        (``standing_depth``, ``rows_of_depth``)."""
        return int(self.rows_of_depth(self.standing_depth(fluid_x)))

    def row_thresholds(self) -> np.ndarray:
        """Discharges (m^2/s, m^3/s) at which entry 'critical' opens its k-th row above the
        first, k = 1 ..: where h_c = k l0."""
        k = np.arange(1, max(self.row_count, 1))
        return self._bottom_width() * np.sqrt(self.gravity * (k * self.l0) ** 3)

    def _bottom_width(self) -> float:
        """Width (m) of the face's lowest row of points; 1 in 2D (per unit width)."""
        return float(np.count_nonzero(self.rows == 0) * self.l0 ** (self.across.shape[1] - 2))

    @property
    def normal(self) -> np.ndarray:
        """Unit vector along which the water enters (out of the buffer)."""
        n = np.zeros(self.across.shape[1])
        n[self.axis] = self.sign
        return n

    @property
    def per_layer(self) -> int:
        return int(self.across.shape[0])

    @property
    def area(self) -> float:
        """The face's lattice area (m^2 in 3D, m in 2D): M l0^(D-1)."""
        return self.per_layer * self.l0 ** (self.across.shape[1] - 1)

    def phase(self, travelled: float) -> float:
        """Offset (m) of the layers from their built places, in [-l0/2, l0/2)."""
        half = 0.5 * self.l0
        return (travelled + half) % self.l0 - half

    def front(self, travelled: float) -> float:
        """s of the front layer (m) once the buffer has travelled ``travelled`` (m)."""
        return self.face - 0.5 * self.l0 + self.phase(travelled)

    def wraps(self, before: float, after: float) -> int:
        """Layers that cross the face while the buffer travels from ``before`` to ``after`` (m)."""
        half = 0.5 * self.l0
        return int(math.floor((after + half) / self.l0) - math.floor((before + half) / self.l0))

    def across_face(self, p: np.ndarray, margin: float) -> np.ndarray:
        """Points (N, D) within ``margin`` (m) of the face's lattice cells across the flow
        (whatever their coordinate along it)."""
        within = np.ones(p.shape[0], bool)
        for a in range(p.shape[1]):
            if a != self.axis:
                lo, hi = self.across[:, a].min() - margin, self.across[:, a].max() + margin
                within &= (p[:, a] > lo) & (p[:, a] < hi)
        return within

    def layer_points(self, s: float) -> np.ndarray:
        """(M, D) points of a layer standing at s (m)."""
        pts = self.across.copy()
        pts[:, self.axis] = self.sign * s
        return pts

    def particles(self, travelled: float, first: int = 0, count: int | None = None, below_row: int | None = None):
        """(x, type, depth) of layers ``first`` .. ``first + count - 1`` (k counted from the
        front) after the buffer has travelled ``travelled`` (m), only their rows below
        ``below_row`` if given; type 1 wall, 2 dummy; depth (m) below the buffer's moving
        surface."""
        count = self.layers - first if count is None else count
        front = self.front(travelled)
        ks = np.arange(first, first + count)
        keep = np.ones(self.per_layer, bool) if below_row is None else self.rows < below_row
        x = np.concatenate([self.layer_points(front - k * self.l0)[keep] for k in ks]) if count else \
            np.zeros((0, self.across.shape[1]))
        k_of = np.repeat(ks, int(keep.sum()))
        return x, layer_types(k_of, self.wall_layers), self.layer_depth(k_of)

    def layer_depth(self, k):
        """Depth (m) of layer ``k`` (0 = the front) below the buffer's moving surface, the
        wall surface the fluid sees l0/2 ahead of the front layer."""
        return (np.asarray(k) + 0.5) * self.l0

    def layer_of(self, s, travelled: float):
        """Layer number (0 = the front) of points standing at s (m, along the normal) once
        the buffer has travelled ``travelled`` (m)."""
        return np.rint((self.front(travelled) - np.asarray(s)) / self.l0).astype(np.int64)


def layer_types(k: np.ndarray, wall_layers: int) -> np.ndarray:
    """Wall (1) for the first ``wall_layers`` layers from the front, dummy (2) behind."""
    return np.where(k < wall_layers, 1, 2).astype(np.int8)


def build_inflow_buffers(scene: Scene, l0: float, wall_layers: int, dummy_layers: int,
                         clearance: float = 0.0, gravity: float | None = None) -> list[InflowBuffer]:
    """The buffer of every inflow of ``scene`` at spacing ``l0`` (m): its cross-section is
    the face's lattice centres, half-open [min, max) as the fluid blocks fill, outside
    every solid by ``clearance`` (m) at the front layer.  ``gravity``: |g| (m/s^2), needed
    by an inflow with entry 'critical'."""
    if gravity is None and any(f.entry == "critical" for f in scene.inflows):
        raise ValueError("an inflow with entry 'critical' needs the gravity (build_inflow_buffers(gravity=...))")
    d = scene.dimension
    out = []
    for k, f in enumerate(scene.inflows):
        across_axes = [a for a in range(d) if a != f.axis]
        axes = []
        for a, lo, hi in zip(across_axes, f.min, f.max):
            i0, i1 = int(np.floor(lo / l0)) - 1, int(np.ceil(hi / l0)) + 1
            c = (np.arange(i0, i1 + 1) + 0.5) * l0
            axes.append(c[(c >= lo - TIE * l0) & (c < hi - TIE * l0)])
        grids = np.meshgrid(*axes, indexing="ij")
        pts = np.zeros((grids[0].size, d))
        for a, g in zip(across_axes, grids):
            pts[:, a] = g.ravel()
        probe = pts.copy()
        probe[:, f.axis] = f.sign * (f.sign * f.at - 0.5 * l0)
        free = scene_distance(scene.solids, probe) >= clearance - TIE * l0 if scene.solids else np.ones(len(pts), bool)
        out.append(InflowBuffer(k + 1, f.name, f.axis, f.sign, f.sign * f.at, np.ascontiguousarray(pts[free]),
                                wall_layers + dummy_layers, wall_layers, l0, f.entry == "critical",
                                float(gravity or 0.0)))
    return out


def travelled_by(inflow: Inflow, buffer: InflowBuffer, t: float) -> float:
    """Distance (m) the buffer of ``inflow`` has moved by time ``t`` (s): the volume
    entered over the face's lattice area; with entry 'critical' the integral of the rate
    over the entering rows' area, piecewise between the times that area changes, as it
    is while the water downstream stands below the critical depth (the run advances it
    step by step, ``Simulation.travel``; this places the buffer at the start and for a
    run saved before that was recorded)."""
    if buffer.per_layer == 0:
        return 0.0
    if not buffer.critical:
        return inflow.volume_by(t, buffer.area) / buffer.area
    ts, qs, _ = inflow.hydrograph_table()
    # the rate is linear between the hydrograph's knots and the times it crosses a threshold
    qk = buffer.row_thresholds()[None, :]
    qa, qb, ta, tb = qs[:-1, None], qs[1:, None], ts[:-1, None], ts[1:, None]
    between = (np.minimum(qa, qb) < qk) & (qk < np.maximum(qa, qb))
    with np.errstate(divide="ignore", invalid="ignore"):
        crossings = np.where(between, ta + (qk - qa) / (qb - qa) * (tb - ta), np.nan)
    cuts = np.unique(np.concatenate(([0.0, t], ts, crossings[np.isfinite(crossings)])))
    cuts = cuts[(cuts >= 0.0) & (cuts <= t)]
    rates = np.interp(cuts, ts, qs)  # held beyond the ends, as rate_at
    area = buffer.entry_area(np.interp(0.5 * (cuts[1:] + cuts[:-1]), ts, qs))  # constant on each piece
    return float(np.sum(0.5 * (rates[1:] + rates[:-1]) * np.diff(cuts) / area))


def inside_buffers(buffers: list[InflowBuffer], p: np.ndarray) -> np.ndarray:
    """Points (N, D) that lie in the volume a buffer sweeps (its layers' cells): a fluid
    block is not filled there."""
    hit = np.zeros(p.shape[0], bool)
    for b in buffers:
        if not b.per_layer:
            continue
        s = b.sign * p[:, b.axis]
        along = (s < b.face + TIE * b.l0) & (s > b.face - (b.layers + 0.5) * b.l0)
        hit |= along & b.across_face(p, 0.5 * b.l0)
    return hit
