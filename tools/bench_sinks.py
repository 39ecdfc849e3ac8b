"""Benchmark of the output sinks: solver-thread cost and worker cost per frame.

For each case (a 2D cloud of Case A size, a 3D cloud of Case C size) and each sink,
frames are handed over exactly as the solver does -- ``freeze`` (copy of the wanted
fields) then ``SinkHost.submit`` -- at ``--rate`` frames per second.  Reported per
frame (median, ms): ``copy`` and ``submit`` on the solver thread, ``write`` on the
sink's worker thread; plus open/close times, bytes written and frames dropped.

    python tools/bench_sinks.py                      # short default run (~1 min)
    python tools/bench_sinks.py --frames 30 --rate 20 --sinks ros2 --ros-subscriber

ROS 2 runs stay on this machine: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a
ROS_DOMAIN_ID are set when not already given.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mpsframe.sinks.base import Frame, RunInfo, ScheduleClock, SinkHost, SinkUnavailable, freeze  # noqa: E402

CASES = {"2d": (2, 45_000), "3d": (3, 600_000)}
GAUGES = ("G4", "G10", "G13", "G20")

_SUBSCRIBER = r"""
import signal, sys, time, rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import PointCloud2
ctx = Context(); rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO,
                            args=['--ros-args', '--disable-external-lib-logs'])
node = Node('bench_listener', context=ctx); got = [0]
node.create_subscription(PointCloud2, sys.argv[1], lambda m: got.__setitem__(0, got[0] + 1), 5, raw=True)
ex = SingleThreadedExecutor(context=ctx); ex.add_node(node); stop = [False]
signal.signal(signal.SIGTERM, lambda *a: stop.__setitem__(0, True)); print('READY', flush=True)
end = time.monotonic() + float(sys.argv[2])
while not stop[0] and time.monotonic() < end: ex.spin_once(timeout_sec=0.05)
print(got[0], flush=True); ctx.try_shutdown()
"""


def make_sink(name: str, args):
    """The sink under test with its default parameters (queue/drop as shipped)."""
    if name == "ros2":
        from mpsframe.sinks.ros2 import Ros2Params, Ros2Sink

        return Ros2Sink(Ros2Params(wait_for_subscribers_s=10 if args.ros_subscriber else 0))
    if name == "mcap":
        from mpsframe.sinks.mcap_sink import McapParams, McapSink

        return McapSink(McapParams(compression=args.mcap_compression))
    if name == "rerun":
        from mpsframe.sinks.rerun_sink import RerunParams, RerunSink

        return RerunSink(RerunParams())
    if name == "vtk":
        from mpsframe.sinks.vtk import VtkParams, VtkSink

        return VtkSink(VtkParams())
    raise SystemExit(f"unknown sink {name}")


def base_fields(dim: int, n: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    k = np.arange(n)
    return {
        "x": rng.random((n, dim)), "v": rng.normal(size=(n, dim)), "p": rng.random(n) * 1e4,
        "n": np.full(n, 7.5), "surface": k % 7 == 0,
        "type": np.where(k < 0.8 * n, 0, 1).astype(np.int8), "gauges": np.full(len(GAUGES), 0.1),
    }


def dir_size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def bench_one(sink_name: str, case: str, args, workdir: Path) -> dict:
    dim, n = CASES[case]
    n = args.particles.get(case, n)
    sink = make_sink(sink_name, args)
    try:
        sink.check_available()
    except SinkUnavailable as exc:
        return {"sink": sink_name, "case": case, "skipped": str(exc)}
    run_dir = workdir / f"{case}_{sink_name}"
    run = RunInfo(run_dir=run_dir, dim=dim, n_particles=n, particle_counts={"fluid": n},
                  gauge_names=GAUGES, gauge_positions=tuple((0.0,) * (dim - 1) for _ in GAUGES),
                  config={"bench": True})
    fields = base_fields(dim, n)
    wanted = sink.fields_wanted()
    writes: list[float] = []
    write = sink.write

    def timed_write(frame):  # the worker-thread cost of one frame
        t0 = time.perf_counter()
        write(frame)
        writes.append(time.perf_counter() - t0)

    sink.write = timed_write
    listener = None
    if sink_name == "ros2" and args.ros_subscriber:
        listener = subprocess.Popen([sys.executable, "-c", _SUBSCRIBER, "/mpsframe/particles", str(60)],
                                    stdout=subprocess.PIPE, text=True)
        listener.stdout.readline()
    host = SinkHost(sink, ScheduleClock(sink.params))
    t0 = time.perf_counter()
    host.open(run)
    t_open = time.perf_counter() - t0
    copies, submits = [], []
    period = 1.0 / args.rate if args.rate > 0 else 0.0
    next_t = time.perf_counter()
    for i in range(args.frames[case]):
        fields["x"][0, 0] = i * 1e-3  # the solver moved on
        t0 = time.perf_counter()
        frame = Frame(t=i * 0.05, step=i, fields=freeze({k: v for k, v in fields.items() if k in wanted}))
        t1 = time.perf_counter()
        host.submit(frame)
        t2 = time.perf_counter()
        copies.append(t1 - t0)
        submits.append(t2 - t1)
        next_t += period
        time.sleep(max(0.0, next_t - time.perf_counter()))
    t0 = time.perf_counter()
    host.close({"bench": True})
    t_close = time.perf_counter() - t0
    received = None
    if listener is not None:
        time.sleep(0.5)  # let the last samples arrive
        listener.terminate()
        out = listener.communicate(timeout=30)[0].split()
        received = int(out[-1]) if out and out[-1].isdigit() else None
    ms = lambda xs: round(1e3 * float(np.median(xs)), 3) if len(xs) else None  # noqa: E731
    return {
        "sink": sink_name, "case": case, "dim": dim, "particles": n, "frames": len(copies),
        "copy_ms": ms(copies), "submit_ms": ms(submits), "solver_ms": ms(np.add(copies, submits)),
        "write_ms": ms(writes), "write_max_ms": round(1e3 * max(writes), 3) if writes else None,
        "open_s": round(t_open, 3), "close_s": round(t_close, 3), "dropped": host.dropped,
        "bytes": dir_size(run_dir) if run_dir.exists() else 0, "received_by_subscriber": received,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sinks", nargs="+", default=["ros2", "mcap", "rerun", "vtk"])
    ap.add_argument("--cases", nargs="+", default=["2d", "3d"], choices=sorted(CASES))
    ap.add_argument("--frames", type=int, default=None, help="frames per case (default: 2d 20, 3d 8)")
    ap.add_argument("--n2d", type=int, default=CASES["2d"][1], help="particles of the 2d case")
    ap.add_argument("--n3d", type=int, default=CASES["3d"][1], help="particles of the 3d case")
    ap.add_argument("--rate", type=float, default=10.0, help="frames handed over per second (0: no pause)")
    ap.add_argument("--mcap-compression", default="none", choices=["none", "lz4", "zstd"])
    ap.add_argument("--ros-subscriber", action="store_true", help="ros2: a subscriber in another process")
    ap.add_argument("--dir", type=Path, default=None, help="where to write the outputs (deleted after)")
    ap.add_argument("--out", type=Path, default=Path("bench_sinks.json"))
    args = ap.parse_args(argv)
    args.frames = {"2d": args.frames or 20, "3d": args.frames or 8}
    args.particles = {"2d": args.n2d, "3d": args.n3d}
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 200))
    os.environ.setdefault("CI", "true")

    results = []
    with tempfile.TemporaryDirectory(dir=args.dir, prefix="bench_sinks_") as tmp:
        for case in args.cases:
            for name in args.sinks:
                r = bench_one(name, case, args, Path(tmp))
                results.append(r)
                if "skipped" in r:
                    print(f"{case:3} {name:6} skipped: {r['skipped']}", flush=True)
                else:
                    print(f"{case:3} {name:6} done: write {r['write_ms']} ms/frame", flush=True)
    cols = ["case", "sink", "particles", "frames", "copy_ms", "submit_ms", "write_ms", "write_max_ms",
            "close_s", "dropped", "bytes"]
    print("\n" + " | ".join(f"{c:>12}" for c in cols))
    for r in results:
        if "skipped" not in r:
            print(" | ".join(f"{str(r[c]):>12}" for c in cols))
    meta = {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(),
            "rate_hz": args.rate, "mcap_compression": args.mcap_compression, "ros_subscriber": args.ros_subscriber}
    args.out.write_text(json.dumps({"meta": meta, "results": results}, indent=2))
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
