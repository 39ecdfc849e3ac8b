"""The sinks of a run: each behind its own SinkHost thread, handed frozen frames built
only when some sink is due, with only the fields the due sinks want (DESIGN §5)."""
from __future__ import annotations

import math
import time
from types import MappingProxyType

import numpy as np

from mpsframe.assembly.implied_sinks import implied_sinks
from mpsframe.assembly.inflows import inflow_record
from mpsframe.assembly.pipeline import Simulation
from mpsframe.assembly.resolve import Resolved
from mpsframe.geometry.sections import SectionGeometry
from mpsframe.sinks.base import (GAUGE_FIELDS, MEASURED_FIELDS, SURFACE_LAYER_L0, VELOCITY_LAYER_FIELDS, Frame,
                                 RunInfo, ScheduleClock, SinkHost, freeze)


class Outputs:
    """The sink hosts of a run and the frames handed to them."""

    def __init__(self, sim: Simulation, res: Resolved):
        cfg = res.config
        self.sim = sim
        implied = implied_sinks(cfg, res.sinks)
        sinks = implied + list(res.sinks)
        # where each sink is declared: outputs.K for those the config lists, none for the implied CSV
        self.keys = [None] * len(implied) + [f"outputs.{k}" for k in range(len(res.sinks))]
        self.hosts = [SinkHost(s, ScheduleClock(s.params, default_every_s=cfg.run.gauge_interval)) for s in sinks]
        self.wanted = [frozenset(s.fields_wanted()) for s in sinks]
        self.last_step = [-1] * len(sinks)
        self.labels = _unique_labels([s.name for s in sinks])
        self.opened: list[SinkHost] = []
        self.prepare_s = 0.0  # solver-thread time spent measuring gauges and copying fields
        g = cfg.scene.gauges
        d = cfg.scene.dimension
        self.gauge_xy = np.array([gg.position for gg in g], dtype=np.float64).reshape(len(g), d - 1)
        self.half_width = cfg.scene.gauge_window * cfg.numerics.l0
        self.depths = np.zeros(len(g))
        self.sections = SectionGeometry(cfg.scene)
        self.section_half_width = cfg.scene.section_window * cfg.numerics.l0
        self.probe_points = np.array([p.position for p in cfg.scene.probes], dtype=np.float64).reshape(len(cfg.scene.probes), d)
        self.probe_radius = cfg.scene.probe_radius * cfg.numerics.l0

    def wants_gauge_velocity(self) -> bool:
        """Whether some sink writes a gauge velocity (and so may put the measured one beside it)."""
        return any(w & set(VELOCITY_LAYER_FIELDS.values()) for w in self.wanted)

    def open(self, info: RunInfo) -> None:
        for host, key in zip(self.hosts, self.keys):
            try:
                host.open(info)
            except Exception as exc:
                where = f" ({key})" if key else ""
                raise OutputFailure(f"output '{host.sink.name}'{where} failed to open: {type(exc).__name__}: {exc}") from exc
            self.opened.append(host)

    def next_time(self) -> float:
        return min((h.clock.next_time() for h in self.hosts), default=math.inf)

    def skip_until(self, t: float, step: int) -> None:
        """Schedules continue after a frame at ``t`` (s), ``step`` already written."""
        for k, host in enumerate(self.hosts):
            host.clock.start_after(t)
            self.last_step[k] = step

    def emit(self, wall: float, final: bool = False) -> None:
        """Hand a frame to every due sink (``final``: every sink not given this step yet)."""
        sim = self.sim
        step = sim.step_index
        if final:
            due = [k for k in range(len(self.hosts)) if self.last_step[k] != step]
        else:
            # a schedule due less than half the last step from now is written now:
            # landing on it would take a sliver of a step, which the mixed source
            # (eq. 13) turns into a velocity kick (see Simulation.choose_dt)
            eps = max(1e-9, 0.5 * (1.0 - 1e-6) * sim.dt)
            due = [k for k, h in enumerate(self.hosts) if h.clock.due(sim.t, step, wall, eps)]
        if not due:
            return
        t0 = time.perf_counter()
        need = frozenset().union(*(self.wanted[k] for k in due))
        arrays = {name: sim.state[name] for name in need if name not in MEASURED_FIELDS and name in sim.state}
        arrays.update(self._gauge_fields(need & GAUGE_FIELDS))
        if "discharges" in need:
            arrays["discharges"] = self._discharges()
        if "pressures" in need:
            arrays["pressures"] = self._pressures()
        if "inflows" in need:
            arrays["inflows"] = inflow_record(sim)
        frozen = freeze(arrays)
        self.prepare_s += time.perf_counter() - t0
        for k in due:
            fields = MappingProxyType({n: frozen[n] for n in self.wanted[k] if n in frozen})
            try:
                self.hosts[k].submit(Frame(t=float(sim.t), step=step, fields=fields))
            except Exception as exc:
                raise OutputFailure(str(exc)) from exc
            self.last_step[k] = step

    def _gauge_fields(self, names: frozenset) -> dict[str, np.ndarray]:
        """The gauge fields among ``names``, measured now (sinks/base.py's table)."""
        from mpsframe.core.gauges import measure_depths, measure_plan_velocities

        st, l0, out = self.sim.state, self.sim.ctx.l0, {}
        if "gauges" in names:
            measure_depths(st["x"], st["type"], self.gauge_xy, self.half_width, l0, self.depths)
            out["gauges"] = self.depths
        for name, top_layer in (("gauge_velocity", 0.0), ("gauge_surface_velocity", SURFACE_LAYER_L0 * l0)):
            if name in names:
                u = np.empty((len(self.gauge_xy), st["x"].shape[1] - 1))
                measure_plan_velocities(st["x"], st["v"], st["type"], self.gauge_xy, self.half_width, top_layer, u)
                out[name] = u
        return out

    def _discharges(self) -> np.ndarray:
        """Volume flux through each section now (m^(D-1)·m/s), mpsframe/core/sections.py."""
        from mpsframe.core.sections import measure_discharges

        st, sec = self.sim.state, self.sections
        out = np.empty(len(sec.origin))
        measure_discharges(st["x"], st["v"], st["type"], sec.origin, sec.normal, sec.length,
                           self.section_half_width, self.sim.ctx.l0, out)
        return out

    def _pressures(self) -> np.ndarray:
        """Pressure at each probe now (Pa), mpsframe/core/probes.py."""
        from mpsframe.core.probes import measure_pressures

        st, ctx = self.sim.state, self.sim.ctx
        out = np.empty(len(self.probe_points))
        measure_pressures(st["x"], st["p"], st["type"], self.probe_points, self.probe_radius, ctx.rho, ctx.gravity, out)
        return out

    def drain(self) -> None:
        """Wait until every sink has written what it was given (before a checkpoint)."""
        for host in self.opened:
            try:
                host.drain()
            except Exception as exc:
                raise OutputFailure(str(exc)) from exc

    def close(self, summary: dict) -> list[str]:
        """Close every opened sink (even after a failure); returns the error messages."""
        errors = []
        for host in self.opened:
            try:
                host.close(summary)
            except Exception as exc:
                errors.append(f"output '{host.sink.name}' failed while closing: {exc}")
        return errors

    def stats(self) -> dict[str, dict]:
        out = {}
        for label, host in zip(self.labels, self.hosts):
            try:
                files, notes = host.sink.describe_outputs(), host.sink.notes()
            except Exception:
                files, notes = [], []
            out[label] = {"type": host.sink.name, "written": host.written, "dropped": host.dropped,
                          "write_time_s": host.write_time_s, "outputs": list(files)}
            if notes:
                out[label]["notes"] = list(notes)
        return out


class OutputFailure(RuntimeError):
    """A sink failed while the run was going; the run stops with status 'failed'."""


def _unique_labels(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n}#{seen[n]}")
    return out
