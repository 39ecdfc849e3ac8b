"""Figures and metrics for finished or stopped runs (reads run directories only).

Modules: ``rundir`` (read a run directory, partial-record status), ``metrics`` (arrival,
peak, nRMS against measured gauges), ``estimators`` (depth / level / surface speed from a
snapshot), ``figures`` (PNG), ``build`` (``make_report``), ``cli_commands`` (``mpsframe report``).
Nothing here imports numba or the numerical core.
"""
