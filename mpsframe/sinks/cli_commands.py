"""The ``replay`` and ``export`` subcommands; ``mpsframe.cli`` adds them with
:func:`register_commands`.  Each ``func`` takes the argparse Namespace and returns an
exit code, as ``mpsframe run`` does: 0 done, 2 bad input (a missing file, one that is not
an MCAP recording, an extra not installed), 1 a failure reading or writing, 130
interrupted; every error is one paragraph on stderr, no traceback.
"""
from __future__ import annotations

import argparse
import math
import sys
import textwrap
from pathlib import Path
from typing import Callable


BAD_INPUT, FAILURE = 2, 1  # the exit codes of mpsframe.cli


def _fail(message: str, code: int = FAILURE) -> int:
    print(textwrap.fill(message, width=88, break_long_words=False, break_on_hyphens=False), file=sys.stderr)
    return code


def _guarded(run: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Turn the expected failures into one clear paragraph and their exit code."""

    def wrapper(args: argparse.Namespace) -> int:
        from mpsframe.sinks.base import SinkUnavailable
        from mpsframe.sinks.mcap_sink import RecordingError

        try:
            return run(args)
        except KeyboardInterrupt:
            print("interrupted", file=sys.stderr)
            return 130
        except BrokenPipeError:  # its reader went (`mpsframe export RUN | head`): mpsframe.cli ends quietly
            raise
        except (RecordingError, SinkUnavailable, ValueError) as exc:
            return _fail(f"mpsframe {args.command}: {exc}", BAD_INPUT)
        except OSError as exc:
            return _fail(f"mpsframe {args.command}: {exc}")
        except Exception as exc:  # a corrupt recording surfaces as McapError and friends
            name = type(exc).__name__
            named = " ".join(str(p) for p in args.recording)
            return _fail(f"mpsframe {args.command}: cannot read {named}: {name}: {exc}. "
                         "Is it a complete or truncated MCAP recording written by mpsframe?")

    return wrapper


@_guarded
def cmd_replay(args: argparse.Namespace) -> int:
    from mpsframe.sinks.replay import replay

    sent = replay(args.recording, rate=args.rate, topics=args.topics, clock=not args.no_clock,
                  delay_s=args.delay, wait_for_subscribers_s=args.wait_subscribers, depth=args.depth,
                  domain_id=args.domain_id)
    total = sum(sent.values())
    print(f"replayed {total} messages: " + ", ".join(f"{t} {n}" for t, n in sorted(sent.items())))
    return 0


@_guarded
def cmd_export(args: argparse.Namespace) -> int:
    from mpsframe.sinks.export import export_rrd

    first = args.recording[0]
    # <stem>.export.rrd beside it, so that the rerun sink's run.rrd in a run directory stays
    out = args.rrd or (first / "run.export.rrd" if first.is_dir() else first.with_name(f"{first.stem}.export.rrd"))
    if out.is_dir():
        return _fail(f"mpsframe export: the output {out} is a directory; name the file to write (--rrd OUT.rrd).",
                     BAD_INPUT)
    if not out.parent.is_dir():
        return _fail(f"mpsframe export: the output's folder {out.parent} does not exist; create it or name "
                     "another (--rrd OUT.rrd).", BAD_INPUT)
    refusal = _output_refusal(out, args.recording, args.overwrite)
    if refusal:
        return _fail(f"mpsframe export: {refusal}", BAD_INPUT)
    counts = export_rrd(args.recording, out, color_by=args.color_by)
    extra = "".join(f", {counts[k]} {what} samples" for k, what in (("gauge_velocity", "gauge velocity"),
                                                                        ("discharges", "discharge"),
                                                                        ("pressures", "pressure"),
                                                                        ("inflows", "inflow")) if counts[k])
    print(f"wrote {out}: {counts['clouds']} clouds, {counts['gauges']} gauge samples{extra}")
    return 0


def _output_refusal(out: Path, recordings: list[Path], overwrite: bool) -> str:
    """Why ``export`` must not write ``out`` ('' where it may): one of the recordings it
    reads (the writer opens it first, and the recording was lost), or a file that is
    there already, unless it is an earlier export (``*.export.rrd``) or ``overwrite``:
    a run directory's own files (the rerun sink's run.rrd, its CSV series) stay."""
    from mpsframe.sinks.mcap_sink import recording_segments

    if not out.exists():
        return ""
    read = next((p for p in recording_segments(recordings) if p.exists() and p.samefile(out)), None)
    if read is not None:
        return (f"the output {out} is the recording {read} it reads; writing it would destroy that recording. "
                "Name another file (--rrd OUT.rrd).")
    if out.name.endswith(".export.rrd") or overwrite:
        return ""
    return (f"the output {out} is there already and is not an earlier export (*.export.rrd); a run directory's "
            "own files (the rerun output's run.rrd, its CSV series) are not written over. Name another file "
            "(--rrd OUT.rrd), or pass --overwrite to replace it.")


def _positive_or_zero(text: str) -> float:
    v = float(text)
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError("must be a finite number >= 0")
    return v


def _whole(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, not {text!r}") from None


def _depth(text: str) -> int:
    v = _whole(text)
    if v < 1:
        raise argparse.ArgumentTypeError("must be a whole number >= 1 (messages kept per topic)")
    return v


def _domain_id(text: str) -> int:
    from mpsframe.sinks.ros_messages import DOMAIN_ID_MAX

    v = _whole(text)
    if not 0 <= v <= DOMAIN_ID_MAX:
        raise argparse.ArgumentTypeError(f"must be a ROS 2 domain id, a whole number from 0 to {DOMAIN_ID_MAX}")
    return v


def register_commands(subparsers) -> None:
    """Add ``replay`` and ``export`` to an ``add_subparsers()`` object."""
    p = subparsers.add_parser(
        "replay", help="republish an .mcap recording live on ROS 2 (with /clock)",
        description="Republish a recording on ROS 2 with its recorded timing (simulated time "
                    "for mpsframe recordings) scaled by --rate. Needs the ros extra.")
    p.add_argument("recording", type=Path, nargs="+",
                   help="the .mcap file, several played one after the other, or a run directory (its run.mcap "
                        "and the run.seg<k>.mcap that each resume added)")
    p.add_argument("--rate", type=_positive_or_zero, default=1.0,
                   help="playback speed factor (2 = twice as fast, 0 = as fast as possible)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics (/clock is always added)")
    p.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    p.add_argument("--delay", type=_positive_or_zero, default=1.0, metavar="S",
                   help="seconds between creating the publishers and the first message (discovery)")
    p.add_argument("--wait-subscribers", type=_positive_or_zero, default=0.0, metavar="S",
                   help="first wait up to S seconds for a subscriber on every topic")
    p.add_argument("--depth", type=_depth, default=None, help="KEEP_LAST depth for every topic")
    p.add_argument("--domain-id", type=_domain_id, default=None, help="ROS domain id (default: ROS_DOMAIN_ID)")
    p.set_defaults(func=cmd_replay, command="replay")

    e = subparsers.add_parser(
        "export", help="convert an .mcap recording to a rerun .rrd",
        description="Convert a recording (complete or truncated) to a rerun .rrd file with the "
                    "entities of the rerun sink. Needs the record extra.")
    e.add_argument("recording", type=Path, nargs="+",
                   help="the .mcap file, several in turn, or a run directory (its run.mcap and run.seg<k>.mcap); "
                        "the output is <name>.export.rrd beside it unless --rrd names one")
    e.add_argument("--rrd", type=Path, default=None, metavar="OUT.rrd",
                   help="output (default: <name>.export.rrd beside the input, run.export.rrd in a run directory)")
    e.add_argument("--color-by", choices=["speed", "pressure", "type", "none"], default="speed")
    e.add_argument("--overwrite", action="store_true",
                   help="replace an existing --rrd file that is not an earlier export (never a recording it reads)")
    e.set_defaults(func=cmd_export, command="export")


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (tests, ``python -m mpsframe.sinks.cli_commands``)."""
    parser = argparse.ArgumentParser(prog="mpsframe")
    register_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
