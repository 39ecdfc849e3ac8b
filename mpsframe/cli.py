"""The ``mpsframe`` command line: run, resume, check, stages, info, schema, report, replay, export.

Exit codes: 0 done (also a run stopped by max_steps); 1 an output failed during a run or
an unexpected error (traceback shown); 2 invalid config, unknown stage or sink, missing
optional dependency, or a file problem (one paragraph, nothing written); 3 the run
stopped on a step failure (NaN, a particle leaving the domain, no PPE convergence)
after writing what it computed; 130 / 143 / 129 stopped by SIGINT / SIGTERM / SIGHUP
(its terminal closed; ignored under ``nohup``) after closing every output; 141 the
reader of its standard output went (``mpsframe schema | head``), quietly (``mpsframe
report`` writes its files on).  Heavy modules are imported only by the command that
needs them.
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
import textwrap
from pathlib import Path

EXIT_OK, EXIT_FAILED, EXIT_CONFIG, EXIT_STEP = 0, 1, 2, 3


def error(message: str) -> int:
    """One paragraph on stderr, exit code 2."""
    text = message if message.startswith("mpsframe") else f"mpsframe: error: {message}"
    print(textwrap.fill(text, width=100, break_long_words=False, break_on_hyphens=False), file=sys.stderr)
    return EXIT_CONFIG


def _user_errors() -> tuple[type[BaseException], ...]:
    from mpsframe.config import ConfigError
    from mpsframe.registry import RegistryError
    from mpsframe.sinks.base import SinkUnavailable

    return (ConfigError, RegistryError, SinkUnavailable, OSError)


def _explain(exc: BaseException) -> str:
    if isinstance(exc, OSError) and not str(exc).strip().endswith("."):
        from mpsframe.atomic_files import os_error_reason

        return f"a file could not be read or written: {os_error_reason(exc)}."
    return str(exc)


def _resolve(args):
    from mpsframe.assembly.resolve import resolve_file

    overrides, flags = list(args.set or []), {}
    if getattr(args, "max_steps", None) is not None:
        overrides.append(f"run.max_steps={args.max_steps}")
        flags[overrides[-1]] = f"--max-steps {args.max_steps}"
    return resolve_file(Path(args.config), overrides, flags)


def _load_plugins(files: list[str] | None, config: str | None) -> None:
    """Plugin files given with --plugin, and those named in a config's ``plugins:``."""
    from mpsframe.registry import load_plugin_file

    for f in files or []:
        load_plugin_file(Path(f))
    if config:
        from mpsframe.assembly.resolve import load_plugins
        from mpsframe.config import load_config

        cfg, _, lines = load_config(Path(config))
        load_plugins(cfg, Path(config).resolve().parent, lines, Path(config).name)


# -- commands -------------------------------------------------------------------------------------
def cmd_run(args) -> int:
    from mpsframe.assembly import inspect as _views  # noqa: F401  (before the run: see _finish)
    from mpsframe.assembly import rundir
    from mpsframe.assembly.preflight import check_report_references, check_sinks_available, load_gauge_references
    from mpsframe.assembly.run import RunNotStarted, run_simulation
    from mpsframe.assembly.stop import StopRequest, handle_signals

    stop = StopRequest()
    with handle_signals(stop):
        # everything that can be refused is checked before the run directory exists
        res = _resolve(args)
        check_sinks_available(res)
        refs = load_gauge_references(res)
        check_report_references(res)
        out = Path(args.out) if args.out else rundir.default_run_dir(res.config.scene.name)
        rundir.check_run_dir(out, args.overwrite)
        if stop.is_set():
            print("mpsframe: interrupted before the run started; nothing was written", file=sys.stderr)
            return 128 + int(stop.signum)
        was_empty_dir = out.is_dir() and not any(out.iterdir())
        rundir.create_run_dir(out, args.overwrite)
        print(f"mpsframe: run directory {out}", file=sys.stderr, flush=True)
        _note_lattice(res)
        try:
            summary = run_simulation(res, out, progress=not args.no_progress, stop=stop, gauge_references=refs,
                                     startup_from_process_start=True, compile_ahead=True)
        except RunNotStarted as exc:  # an output could not open: nothing ran, nothing is kept
            rundir.discard_run_dir(out, keep_dir=was_empty_dir)
            gone = "is empty again" if was_empty_dir else "was removed"
            raise rundir.RunDirError(f"{exc}; nothing was kept ({out} {gone}).") from None
    return _finish(summary, stop, out)


def _note_lattice(res) -> None:
    """Say which fluid boxes the lattice fills short or over (whole layers of l0), which
    solid faces it moves to a cell face, and which output cuts every step short."""
    from mpsframe.assembly.inspect import fill_lines, landing_lines, snap_lines

    scene, l0 = res.config.scene, res.config.numerics.l0
    lattice = [line for line in fill_lines(scene, l0) + snap_lines(scene, l0)
               if line.split(None, 1)[1].startswith(("fluid[", "solids["))]  # not their all-clear lines
    for line in lattice + landing_lines(res):
        print("mpsframe: note: " + line.split(None, 1)[1], file=sys.stderr)


def _finish(summary: dict, stop, out: Path) -> int:
    """Print the summary table and the closing line; the exit code of a run.  Its module
    is imported when the run starts: a run of hours must not end by importing code that
    was changed (an upgrade, an edit) while it ran — that import can fail."""
    from mpsframe.assembly.inspect import summary_table
    from mpsframe.streams import ReaderTolerantStream

    # after a hangup (SIGHUP) or with its reader gone these say nothing; the exit code still tells
    stdout, stderr = ReaderTolerantStream(sys.stdout), ReaderTolerantStream(sys.stderr)
    print(summary_table(summary), file=stdout, flush=True)
    if summary["status"] == "failed":
        reason = summary.get("stop_reason")
        print(textwrap.fill(f"mpsframe: error: {summary['message']}. What was computed so far is in {out}.",
                            width=100, break_long_words=False), file=stderr, flush=True)
        return EXIT_STEP if reason == "step_failure" else EXIT_FAILED
    if summary["status"] == "stopped" and stop.signum is not None:
        print(f"mpsframe: {summary['message']}; the files are in {out}", file=stderr, flush=True)
        return 128 + int(stop.signum)
    return EXIT_OK


def cmd_resume(args) -> int:
    from mpsframe.assembly import inspect as _views  # noqa: F401  (before the run: see _finish)
    from mpsframe.assembly import rundir
    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.assembly.resume import ResumeError, load_resume_point
    from mpsframe.assembly.preflight import check_report_references, check_sinks_available, load_gauge_references
    from mpsframe.assembly.run import run_simulation
    from mpsframe.assembly.stop import StopRequest, handle_signals

    stop = StopRequest()
    with handle_signals(stop):
        out = Path(args.run_dir)
        point = load_resume_point(out, tuple(args.overrides))
        overrides, flags = list(args.overrides), {}
        if args.end_time is not None:
            overrides.append(f"run.end_time={args.end_time!r}")
            flags[overrides[-1]] = f"--end-time {args.end_time:g}"
        # a step cap of the stopped run (--max-steps) is what stopped it: it does not carry over
        overrides.append(f"run.max_steps={point.step + args.max_steps if args.max_steps else 'null'}")
        flags[overrides[-1]] = f"--max-steps {args.max_steps}" if args.max_steps else "resume"
        res = resolve_file(out / rundir.CONFIG_FILE, overrides, flags)
        end = res.config.run.end_time
        if point.t >= end - 1e-9 * max(1.0, abs(end)):
            raise ResumeError(f"cannot resume {out}: it already reached t = {point.t:g} s of end_time = {end:g} s; "
                              "give a later --end-time to extend it.")
        check_sinks_available(res)
        refs = load_gauge_references(res)
        check_report_references(res)
        if stop.is_set():
            print("mpsframe: interrupted before the run continued; nothing was changed", file=sys.stderr)
            return 128 + int(stop.signum)
        killed = " (the run was killed: from its last checkpoint)" if point.previous.get("status") == "killed" else ""
        print(f"mpsframe: continuing {out} from t = {point.t:.6g} s (step {point.step}){killed} to {end:g} s",
              file=sys.stderr, flush=True)
        summary = run_simulation(res, out, progress=not args.no_progress, stop=stop, gauge_references=refs,
                                 startup_from_process_start=True, resume=point, compile_ahead=True)
    return _finish(summary, stop, out)


def cmd_check(args) -> int:
    from mpsframe.assembly.inspect import check_report
    from mpsframe.assembly.pipeline import build_simulation
    from mpsframe.assembly.preflight import check_report_references, check_sinks_available, load_gauge_references

    res = _resolve(args)
    check_sinks_available(res)
    load_gauge_references(res)
    check_report_references(res)
    sim = build_simulation(res)
    print(check_report(res, sim, Path(args.config)))
    return EXIT_OK


def cmd_stages(args) -> int:
    from mpsframe.assembly.inspect import stages_report

    _load_plugins(args.plugin, args.config)
    print(stages_report(args.kind), end="")
    return EXIT_OK


def cmd_info(args) -> int:
    from mpsframe.assembly.inspect import info_report

    _load_plugins(args.plugin, args.config)
    print(info_report(args.spec), end="")
    return EXIT_OK


def cmd_schema(args) -> int:
    import json

    from mpsframe.config.schema import scene_file_schema

    print(json.dumps(scene_file_schema(), indent=2))
    return EXIT_OK


# -- parser ------------------------------------------------------------------------------------------
def _config_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help="scene file (YAML)")
    p.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                   help="override a config value (YAML syntax; repeatable), e.g. --set numerics.l0=0.05")


def _plugin_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--plugin", action="append", metavar="FILE", help="also load this plugin file (repeatable)")
    p.add_argument("--config", metavar="CONFIG", help="also load the plugin files a scene file names")


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not an integer") from None
    if v <= 0:
        raise argparse.ArgumentTypeError("must be a positive number of steps")
    return v


_VERSIONED = ("numba", "numpy", "scipy", "pyamg", "pydantic", "mcap", "rerun-sdk", "ros-jazzy-rclpy")


def version_text() -> str:
    """mpsframe's version and those of the packages a bug report needs (read from the
    installed metadata, nothing imported); an optional one not installed says so."""
    from importlib import metadata

    from mpsframe import __version__

    def installed(name: str) -> str:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return "not installed"

    python = ".".join(str(v) for v in sys.version_info[:3])
    packages = ", ".join(f"{name} {installed(name)}" for name in _VERSIONED)
    return f"mpsframe {__version__} (Python {python}; {packages})"


class _VersionAction(argparse.Action):
    """``--version``: print :func:`version_text` and exit 0, before any command is needed."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="print the version of mpsframe and of its main dependencies, and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        print(textwrap.fill(version_text(), width=100, break_long_words=False))
        parser.exit(EXIT_OK)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mpsframe", description="Config-driven modified-MPS particle simulator for free-surface flow.",
        epilog="exit codes: 0 done, 1 output/internal failure, 2 invalid input, 3 step failure, "
               "130/143/129 stopped by SIGINT/SIGTERM/SIGHUP, 141 its output's reader closed the pipe")
    parser.add_argument("--version", "-V", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="run a scene into a run directory",
                       description="Validate CONFIG, then run it into a new run directory "
                                   "(config.resolved.yaml, gauges.csv, snapshots/, final_state.npz, summary.json).")
    _config_args(p)
    p.add_argument("--out", metavar="DIR", help="run directory (default runs/<scene.name>-<YYYYmmdd-HHMMSS>)")
    p.add_argument("--overwrite", action="store_true", help="replace a previous run directory at --out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (status lines every ~10 s instead)")
    p.add_argument("--max-steps", type=_positive_int, metavar="N", help="stop after N steps (sets run.max_steps)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("resume", help="continue a stopped run in its own run directory",
                       description="Continue RUN_DIR from its final_state.npz with its config.resolved.yaml: "
                                   "the gauge series and snapshot index are appended, recordings that cannot "
                                   "be appended (mcap, rerun) start a new file <name>.seg<k>.<ext>, and "
                                   "summary.json lists the segments.")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("--end-time", type=float, metavar="T", help="run to T s instead of the config's run.end_time")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="change a stage, physics, run, output or report key from here on, not the scene "
                        "(repeatable; recorded in the summary's segment; a failed run continues only with a "
                        "change)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (status lines every ~10 s instead)")
    p.add_argument("--max-steps", type=_positive_int, metavar="N",
                   help="stop after N more steps (the stopped run's own step cap does not carry over)")
    p.set_defaults(func=cmd_resume)

    p = sub.add_parser("check", help="validate a scene and print the resolved pipeline",
                       description="Validate CONFIG (both phases), build its particles and stages without "
                                   "stepping, and print stages, phases, counts, lattice constants, outputs "
                                   "and a memory estimate.")
    _config_args(p)
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("stages", help="list the registered stages and sinks with their parameters")
    p.add_argument("kind", nargs="?", help="only this kind (kernel, free_surface, ppe_source, gradient, solver, collision, sink)")
    _plugin_args(p)
    p.set_defaults(func=cmd_stages)

    p = sub.add_parser("info", help="documentation and parameter schema of one stage (KIND.NAME)")
    p.add_argument("spec", metavar="KIND.NAME", help="e.g. kernel.singularity_free, solver.cg, sink.vtk")
    _plugin_args(p)
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("schema", help="print the JSON schema of a scene file (for editor completion)")
    p.set_defaults(func=cmd_schema)

    from mpsframe.report.cli_commands import register_commands as register_report
    from mpsframe.sinks.cli_commands import register_commands as register_sinks

    register_report(sub)
    register_sinks(sub)
    return parser


def _environment_problem() -> str | None:
    """Why an environment variable that numba reads at its import would give a traceback
    there (None when none would): NUMBA_NUM_THREADS must be a whole number above 0 (numba
    stops at 0 or less, and prints its parser's traceback for a word)."""
    text = os.environ.get("NUMBA_NUM_THREADS", "").strip()
    try:
        threads = int(text) if text else 1
    except ValueError:
        threads = 0
    if threads < 1:
        return (f"NUMBA_NUM_THREADS={text} in the environment: numba needs at least 1 thread; unset it (numba then "
                "uses every core) or set a whole number from 1.")
    return None


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    problem = _environment_problem()
    if problem:
        return error(problem)
    try:
        return args.func(args)
    except BrokenPipeError:  # `mpsframe schema | head`: the reader has what it wanted
        from mpsframe.streams import silence

        silence(sys.stdout)  # the exit's flush stays quiet
        return 128 + signal.SIGPIPE
    except _user_errors() as exc:
        return error(_explain(exc))
    except KeyboardInterrupt:
        print("mpsframe: interrupted", file=sys.stderr)
        return 128 + signal.SIGINT


if __name__ == "__main__":
    sys.exit(main())
