"""The ``mpsframe report RUN_DIR`` subcommand (registered by mpsframe/cli.py).

Heavy imports (matplotlib, scipy) happen only when the command runs.
"""
from __future__ import annotations

import argparse
import sys


def register_commands(subparsers) -> None:
    """Add ``report`` to an argparse subparsers object; its ``func(args)`` returns an exit code."""
    p = subparsers.add_parser(
        "report",
        help="figures and gauge metrics of a run directory",
        description="Write PNG figures (gauge depths against the measured data, free-surface "
                    "snapshots in 2D, centre-line water level and surface-speed map in 3D) and "
                    "the gauge metrics (metrics.csv, metrics.md) of a finished or stopped run.",
    )
    p.add_argument("run_dir", help="folder written by `mpsframe run` (holds config.resolved.yaml)")
    p.add_argument("--out", default=None, help="output folder (default: RUN_DIR/report)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="report.KEY=VALUE",
                   help="change a key of the run's report section for this report (repeatable), "
                        "e.g. --set report.arrival_tolerance_s=0.2")
    p.add_argument("-q", "--quiet", action="store_true", help="print only warnings and errors")
    p.set_defaults(func=run_report_command)


def run_report_command(args: argparse.Namespace) -> int:
    """Exit 0 on success (also for partial records), 2 if RUN_DIR is not a reportable run."""
    from mpsframe.report.rundir import ReportError
    from mpsframe.streams import ReaderTolerantStream

    try:
        from mpsframe.report.build import make_report

        # a reader that goes (`mpsframe report RUN | head`) leaves the report writing its files
        out = ReaderTolerantStream(sys.stdout)
        log = (lambda msg: None) if getattr(args, "quiet", False) else (lambda msg: print(msg, file=out, flush=True))
        result = make_report(args.run_dir, args.out, log=log, overrides=getattr(args, "overrides", []))
    except ReportError as exc:
        print(f"mpsframe report: error: {exc}", file=sys.stderr)
        return 2
    if result.partial and getattr(args, "quiet", False):
        print("mpsframe report: the record is partial (see metrics.md).", file=sys.stderr)
    return 0
