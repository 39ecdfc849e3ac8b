"""End to end: `mpsframe run` with recording sinks, killed hard or stopped with Ctrl-C.

A run killed with SIGKILL leaves an .mcap that mcap's standard (non-seeking) reader
decodes up to its last completed chunk; a run stopped with SIGINT closes every sink
(a complete .mcap with a summary, a readable .rrd, a valid .pvd) and says where the
files are.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("mcap_ros2")
pytest.importorskip("rerun")

REPO = Path(__file__).resolve().parents[2]


def scene(tmp_path: Path, chunk_mb: float) -> Path:
    data = {
        "scene": {
            "name": "rec",
            "dimension": 2,
            "domain": {"min": [0.0, 0.0], "max": [0.5, 1.0]},
            "fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.5]}],
            "solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]}],
            "gauges": [{"name": "mid", "position": [0.25]}],
        },
        "numerics": {"l0": 0.05, "dt": 0.002},
        "run": {"end_time": 1000.0, "gauge_interval": 0.002, "progress": False},
        "outputs": [
            {"type": "mcap", "every_s": 0.002, "chunk_size_mb": chunk_mb, "flush_every_wall_s": 0.2},
            {"type": "rerun", "every_s": 0.01},
            {"type": "vtk", "every_s": 0.01},
        ],
    }
    path = tmp_path / "rec.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def start(cfg: Path, out: Path) -> subprocess.Popen:
    env = dict(os.environ, CI="true")
    return subprocess.Popen(
        [sys.executable, "-m", "mpsframe.cli", "run", str(cfg), "--out", str(out), "--no-progress"],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )


def wait_for(path: Path, size: int, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout:
        if path.exists() and path.stat().st_size > size:
            return
        if proc.poll() is not None:
            raise AssertionError(f"run ended early: {proc.stdout.read()}")
        time.sleep(0.2)
    raise AssertionError(f"{path} did not grow past {size} bytes")


def read_nonseeking(path: Path) -> list[tuple[str, float]]:
    from mcap.exceptions import McapError
    from mcap.stream_reader import StreamReader
    from mcap.records import Channel, Message

    channels, out = {}, []
    with open(path, "rb") as fh:
        try:
            for rec in StreamReader(fh, skip_magic=False).records:
                if isinstance(rec, Channel):
                    channels[rec.id] = rec.topic
                elif isinstance(rec, Message):
                    out.append((channels[rec.channel_id], rec.log_time * 1e-9))
        except (McapError, EOFError, Exception) as exc:  # a cut file ends mid-record
            if not out:
                raise AssertionError(f"no message decoded before the cut: {exc}")
    return out


def test_sigkill_leaves_a_readable_mcap(tmp_path):
    out = tmp_path / "run"
    proc = start(scene(tmp_path, chunk_mb=0.05), out)
    try:
        wait_for(out / "run.mcap", 400_000, proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    msgs = read_nonseeking(out / "run.mcap")
    topics = {t for t, _ in msgs}
    assert {"/mpsframe/gauges", "/mpsframe/particles", "/clock"} <= topics
    clock = [t for topic, t in msgs if topic == "/clock"]
    assert len(clock) >= 10 and np.all(np.diff(clock) > 0)  # whole frames, in time order
    # the gauge CSV kept every row it had flushed
    rows = (out / "gauges.csv").read_text().splitlines()
    assert rows[0].startswith("t_s,mid") and len(rows) > 10


def test_ctrl_c_closes_every_sink(tmp_path):
    from mpsframe.sinks.mcap_sink import iter_decoded
    from rerun.chunk import RrdReader
    import xml.etree.ElementTree as ET

    out = tmp_path / "run"
    proc = start(scene(tmp_path, chunk_mb=1.0), out)
    try:
        wait_for(out / "gauges.csv", 2_000, proc)
        proc.send_signal(signal.SIGINT)
        text, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, text
    assert str(out) in text  # says where the files are
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "stopped"
    decoded = list(iter_decoded(out / "run.mcap"))
    assert decoded and {m[1].topic for m in decoded} >= {"/mpsframe/gauges", "/clock"}
    # the last recorded cloud is the solver's final state, value for value
    from mpsframe.sinks import ros_messages as rm

    clouds = [m for m in decoded if m[1].topic == "/mpsframe/particles"]
    final = np.load(out / "final_state.npz")
    last = rm.decode_cloud(clouds[-1][3])
    assert rm.cloud_time(clouds[-1][3]) == pytest.approx(float(final["t"]))
    np.testing.assert_array_equal(last["x"], final["x"][:, 0].astype(np.float32))
    np.testing.assert_array_equal(last["pressure"], final["p"].astype(np.float32))
    assert list(RrdReader(out / "run.rrd").recordings())
    pvd = ET.parse(out / "vtk" / "particles.pvd").getroot()
    assert len(pvd.findall(".//DataSet")) >= 1
