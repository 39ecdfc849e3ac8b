"""The CSV outputs a run adds on its own for the sites its scene declares."""
from __future__ import annotations

from mpsframe.sinks.discharge_csv import DischargeCsv, DischargeCsvParams
from mpsframe.sinks.gauges_csv import GaugesCsv, GaugesCsvParams
from mpsframe.sinks.inflow_csv import InflowCsv, InflowCsvParams
from mpsframe.sinks.pressures_csv import PressuresCsv, PressuresCsvParams


def implied_sinks(cfg, sinks) -> list:
    """The CSV sinks a run adds on its own, every ``run.gauge_interval``: ``gauges_csv``
    when the scene has gauges, ``discharge_csv`` when it has sections, ``pressures_csv``
    when it has probes, ``inflow_csv`` when it has inflows, unless ``outputs`` lists one."""
    names = {s.name for s in sinks}
    every = cfg.run.gauge_interval
    out = []
    if cfg.scene.gauges and GaugesCsv.name not in names:
        out.append(GaugesCsv(GaugesCsvParams(every_s=every)))
    if cfg.scene.sections and DischargeCsv.name not in names:
        out.append(DischargeCsv(DischargeCsvParams(every_s=every)))
    if cfg.scene.probes and PressuresCsv.name not in names:
        out.append(PressuresCsv(PressuresCsvParams(every_s=every)))
    if cfg.scene.inflows and InflowCsv.name not in names:
        out.append(InflowCsv(InflowCsvParams(every_s=every)))
    return out
