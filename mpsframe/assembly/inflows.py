"""The inflow phase: move each inflow's buffer and let its front layers enter as fluid.

A buffer (:mod:`mpsframe.geometry.inflow`) is a piston of wall layers.  Each step it
is put where it stands at the end of the step, t + dt, moving at the step's mean speed
(m/s), as a gate is: the wall boundary model then pushes the fluid ahead of it with
that speed (the approach term of b_ij, mpsframe/core/boundary.py).  The layers that
cross the face during the step become fluid particles at their start-of-step places
with that speed, so the step's own motion carries them across, and as many layers are
added at the back.  The distance the buffer has travelled, ``Simulation.travel``,
fixes its place, and a resumed run takes it from the summary, so the buffer stands
where it stood.  Through the whole face it is the volume entered over the face's area
(``travelled_by``).  With entry 'critical' it grows each step by the volume the step
brings over the area it enters through; the layers then enter with the rows open when
they cross, which the step's area did not always cover, so the volume that has run
ahead of the hydrograph (or behind it) is repaid over ``RELAX_S``.  Water that rises above
the face downstream runs back over the buffer; each step a layer enters, the fluid more
than l0 behind the face (over its extent) is counted, and the run's summary names the
largest count (``Simulation.backflow``).  With entry 'critical' only the crossing
layer's rows below the critical depth of the rate at t + dt enter, or below the water
standing just downstream at t if it is deeper; its rows above go round to the back of
the buffer, and only the entering rows are added there.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from mpsframe.core.fields import FLUID
from mpsframe.geometry.inflow import layer_types, travelled_by


# s: with entry 'critical' the rows change while a layer is on its way, so the layers that enter
# carry a little more or less than the hydrograph; each step repays this share of dt / RELAX_S
RELAX_S = 0.2


class InflowFailure(RuntimeError):
    """A step too long for a buffer: more layers would enter than the buffer holds."""


def inflow_speeds(sim, t: float) -> float:
    """Largest speed (m/s) at which an inflow of ``sim`` feeds water at time ``t`` (s): the
    Courant limit of the time step counts it, as the fluid leaves the face at it."""
    best = 0.0
    for f, b in zip(sim.res.config.scene.inflows, sim.particles.inflows):
        if b.per_layer:
            best = max(best, b.entry_speed(f.rate_at(t, b.area)))
    return best


def inflow_record(sim) -> np.ndarray:
    """(I, 3) per inflow of the scene at ``sim.t``: the discharge it feeds (m²/s per unit
    width in 2D, m³/s in 3D); the volume that has entered through its face since
    ``run.start_time`` (m², m³): the particles that crossed it, l0^D each, so the volumes
    sum to ``sim.injected`` l0^D; and the depth (m) of the rows it lets the water in
    through now, rows x l0: the whole face's, or a critical entry's, h_c's or the water
    standing at the face (the frame field ``inflows``, sinks/base.py)."""
    cfg = sim.res.config
    st = sim.state
    out = np.zeros((len(cfg.scene.inflows), 3))
    fluid_x = None
    for k, (f, b) in enumerate(zip(cfg.scene.inflows, sim.particles.inflows)):
        if b.per_layer:
            rate = f.rate_at(sim.t, b.area)
            if b.critical and fluid_x is None:
                fluid_x = st["x"][st["type"] == FLUID]
            rows = b.entry_rows(rate, b.standing_rows(fluid_x) if b.critical else 0)
            out[k] = rate, sim.entered.get(b.name, 0) * b.l0 ** st.dim, rows * b.l0
    return out


def entered_by_layers(sim) -> dict[str, int]:
    """Per inflow with entry 'face', the particles its whole layers brought from
    ``run.start_time`` to ``sim.t``: what ``sim.entered`` holds, for a saved run that
    did not record it."""
    cfg = sim.res.config
    return {b.name: b.wraps(travelled_by(f, b, cfg.run.start_time), travelled_by(f, b, sim.t)) * b.per_layer
            for f, b in zip(cfg.scene.inflows, sim.particles.inflows) if b.per_layer and not b.critical}


def inflow_phase(sim) -> Callable[[float], None]:
    """The phase that moves every buffer over the step ``dt`` (s) and converts the layers
    that cross their face; counts them in ``sim.injected``."""
    st = sim.state
    pairs = [(f, b) for f, b in zip(sim.res.config.scene.inflows, sim.particles.inflows) if b.per_layer]
    cache = {"generation": None, "members": []}
    start = sim.res.config.run.start_time
    # per critical entry, the hydrograph's volume (m^2, m^3) at which the buffer's account is
    # square: its volume at the start, less what the front layer already stands for then
    origins = {b.name: f.volume_by(start, b.area)
               - b.phase(travelled_by(f, b, start)) * b.entry_area(f.rate_at(start, b.area))
               for f, b in pairs if b.critical}

    def members():
        if cache["generation"] != st.generation:
            cache.update(generation=st.generation,
                         members=[np.flatnonzero(st["inflow"] == b.number) for _, b in pairs])
        return cache["members"]

    def feed(dt):
        t0, t1 = sim.t, sim.t + dt
        fluid_x = st["x"][st["type"] == FLUID] if any(b.critical for _, b in pairs) else None
        for (f, b), own in zip(pairs, members()):
            rate = f.rate_at(t1, b.area)
            standing = b.standing_rows(fluid_x) if b.critical else 0
            rows = b.entry_rows(rate, standing)
            d0 = sim.travel[b.name]
            if not b.critical:
                d1 = travelled_by(f, b, t1)
            else:  # the step's volume over the area it enters through, less a share of the volume run ahead
                area = b.entry_area(rate, standing)
                v0, v1 = f.volume_by(t0, b.area), f.volume_by(t1, b.area)
                ahead = sim.entered.get(b.name, 0) * b.l0 ** st.dim + b.phase(d0) * area - (v0 - origins[b.name])
                d1 = d0 + max(v1 - v0 - ahead * min(1.0, dt / RELAX_S), 0.25 * (v1 - v0)) / area
            layers_crossing = b.wraps(d0, d1)
            if layers_crossing >= b.layers:
                raise InflowFailure(f"inflow '{b.name}': a step of {dt:.3g} s carries {layers_crossing} layers of "
                                    f"its buffer across the face, which holds {b.layers}; shorten numerics.dt or "
                                    "set numerics.courant")
            advance, speed = d1 - d0, (d1 - d0) / dt
            x, v = st["x"], st["v"]
            s0 = b.sign * x[own, b.axis]
            front1 = b.front(d1)
            k = b.layer_of(s0 + advance, d1)  # layer number at t1, counted from the front
            crossing = k < 0
            wraps, odd = divmod(int(crossing.sum()), b.per_layer)
            if odd or not np.array_equal(np.unique(k), np.arange(-wraps, b.layers - wraps)):
                raise InflowFailure(f"inflow '{b.name}': its buffer is no longer whole layers "
                                    f"({int(crossing.sum())} particles crossing the face, {b.per_layer} per layer)")
            sim.travel[b.name] = d1
            entering = crossing & (b.row_of(x[own]) < rows)
            k = np.where(crossing & ~entering, k + b.layers, k)  # the rows above go round to the back
            # the buffer snapped onto its lattice at t1; entering layers stay at t0 (the step moves them)
            x[own, b.axis] = b.sign * (front1 - k * b.l0 - np.where(entering, advance, 0.0))
            v[own] = speed * b.normal
            if not wraps:
                continue
            # copies, not writes in place: the saved start of the step keeps the old tables (run.py)
            for name in ("type", "inflow", "normal", "depth"):
                st.arrays[name] = st[name].copy()
            kept = np.maximum(k, 0).astype(np.int64)
            st["type"][own] = np.where(entering, FLUID, layer_types(kept, b.wall_layers))
            st["depth"][own] = np.where(entering, 0.0, b.layer_depth(kept))
            gone = own[entering]
            st["inflow"][gone] = 0
            st["normal"][gone] = 0.0
            new_x, new_type, new_depth = b.particles(d1, first=b.layers - wraps, count=wraps, below_row=rows)
            st.append(len(new_x), {"x": new_x, "v": speed * b.normal, "type": new_type, "depth": new_depth,
                                   "normal": b.normal, "inflow": b.number})
            sim.injected += len(gone)
            sim.entered[b.name] = sim.entered.get(b.name, 0) + len(gone)
            if b.critical:
                seen = sim.entry_rows.get(b.name) or (rows, rows)
                sim.entry_rows[b.name] = (min(seen[0], rows), max(seen[1], rows))
            behind = count_behind(st, b)
            if behind > sim.backflow.get(b.name, 0):
                sim.backflow[b.name] = behind

    return feed


def count_behind(st, b) -> int:
    """Fluid particles more than l0 behind the face of buffer ``b``, within l0 of its
    extent across: water that has run back over the buffer."""
    x = st["x"][st["type"] == FLUID]
    return int(((b.sign * x[:, b.axis] < b.face - b.l0) & b.across_face(x, b.l0)).sum())
