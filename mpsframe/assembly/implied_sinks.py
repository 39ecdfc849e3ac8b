"""The CSV outputs a run adds on its own for the sites its scene declares."""
from __future__ import annotations

from mpsframe.sinks.base import ScheduleClock
from mpsframe.sinks.discharge_csv import DischargeCsv, DischargeCsvParams
from mpsframe.sinks.gauges_csv import GaugesCsv, GaugesCsvParams
from mpsframe.sinks.inflow_csv import InflowCsv, InflowCsvParams
from mpsframe.sinks.pressures_csv import PressuresCsv, PressuresCsvParams


# each CSV sink a run adds on its own, in this order, and the scene.<key> whose sites make it add it
_IMPLIED = ((GaugesCsv, GaugesCsvParams, "gauges"), (DischargeCsv, DischargeCsvParams, "sections"),
            (PressuresCsv, PressuresCsvParams, "probes"), (InflowCsv, InflowCsvParams, "inflows"))
#: {sink name: the scene.<key> that makes a run add it}
IMPLIED_FOR = {sink.name: key for sink, _, key in _IMPLIED}


def implied_sinks(cfg, sinks) -> list:
    """The CSV sinks a run adds on its own, every ``run.gauge_interval``: ``gauges_csv``
    when the scene has gauges, ``discharge_csv`` when it has sections, ``pressures_csv``
    when it has probes, ``inflow_csv`` when it has inflows, unless ``outputs`` lists one."""
    names = {s.name for s in sinks}
    every = cfg.run.gauge_interval
    return [sink(params(every_s=every)) for sink, params, key in _IMPLIED
            if getattr(cfg.scene, key) and sink.name not in names]


def output_intervals(cfg, sinks) -> list[tuple[str, float]]:
    """``(who, every_s)`` for each output of the run that samples every ``every_s`` of
    simulated time (s), the ones it adds on its own first: the run lands on each of
    those times, so the shortest of them caps its step (``Simulation.choose_dt``)."""
    named = ([(f"the {s.name} output the run adds for scene.{IMPLIED_FOR[s.name]} (run.gauge_interval)", s)
              for s in implied_sinks(cfg, sinks)] + [(f"outputs.{k} ('{s.name}')", s) for k, s in enumerate(sinks)])
    out = []
    for who, sink in named:
        every = ScheduleClock(sink.params, default_every_s=cfg.run.gauge_interval).every_s
        if every is not None:
            out.append((who, every))
    return out
