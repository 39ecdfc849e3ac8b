"""The mcap sink, read back with the standard mcap / mcap_ros2 readers."""
from __future__ import annotations

import json
import signal
import subprocess
import sys

import numpy as np
import pytest

from mpsframe.sinks import ros_messages as rm
from mpsframe.sinks.mcap_sink import McapParams, McapSink

import _synth as S
from _procs import HERE, subprocess_env

pytest.importorskip("mcap_ros2")  # the record extra: no exit(102) risk here


def _read_all(path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        msgs = [(c.topic, s.name, m, d) for s, c, m, d in reader.iter_decoded_messages()]
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        att = {a.name: bytes(a.data) for a in reader.iter_attachments()}
        header = reader.get_header()
        summary = reader.get_summary()
    return msgs, meta, att, header, summary


@pytest.mark.parametrize("dim,compression", [(2, "none"), (3, "lz4")])
def test_roundtrip_every_message_and_metadata(tmp_path, dim, compression):
    n, n_frames = 4000, 6
    frames = [S.frame(i, n, dim) for i in range(n_frames)]
    run = S.run_info(tmp_path, dim, n, refs={"G4": (np.array([0.0, 0.5]), np.array([0.1, 0.2]))})
    sink = McapSink(McapParams(compression=compression, chunk_size_mb=0.25, cloud_types=["fluid", "wall"]))
    summary = {"steps": 60, "status": "completed"}
    S.drive(sink, run, frames, summary=summary)

    msgs, meta, att, header, smry = _read_all(tmp_path / "run.mcap")
    assert header.profile == "ros2"
    assert {s.encoding for s in smry.schemas.values()} == {"ros2msg"}
    assert {c.message_encoding for c in smry.channels.values()} == {"cdr"}
    assert smry.statistics.chunk_count > 1  # chunked
    topics = [t for t, *_ in msgs]
    assert topics.count("/clock") == topics.count("/mpsframe/gauges") == topics.count("/mpsframe/particles") == n_frames

    clouds = [(m, d) for t, _, m, d in msgs if t == "/mpsframe/particles"]
    keep = frames[0].fields["type"] != 2  # dummy particles are left out
    for fr, (m, d) in zip(frames, clouds):
        assert m.log_time == rm.time_ns(fr.t) and abs(rm.cloud_time(d) - fr.t) < 1e-9
        assert d.width == int(keep.sum()) and d.header.frame_id == "world"
        got = rm.decode_cloud(d)
        for name, want in S.expected_cloud(fr.fields).items():
            np.testing.assert_array_equal(got[name], want[keep].astype(got[name].dtype), err_msg=name)
    gauges = [d for t, _, m, d in msgs if t == "/mpsframe/gauges"]
    for fr, g in zip(frames, gauges):
        np.testing.assert_array_equal(np.array(g.data, np.float32), fr.fields["gauges"].astype(np.float32))
        assert rm.gauge_names_of(g) == list(S.GAUGES)
    clock = [d.clock.sec + d.clock.nanosec * 1e-9 for t, _, m, d in msgs if t == "/clock"]
    np.testing.assert_allclose(clock, [f.t for f in frames], atol=1e-9)

    assert json.loads(meta["mpsframe.config"]["json"]) == run.config
    assert json.loads(att["config.json"]) == run.config
    assert json.loads(meta["mpsframe.summary"]["json"]) == summary == json.loads(att["summary.json"])
    info = meta["mpsframe.run"]
    assert int(info["dim"]) == dim and json.loads(info["gauge_names"]) == list(S.GAUGES)
    assert json.loads(info["gauge_references"])["G4"]["h_m"] == [0.1, 0.2]


def test_decodes_identically_with_rclpy_when_available(tmp_path):
    """The CDR written without ROS is what rclpy itself decodes."""
    from mpsframe.sinks.ros2 import ros_unavailable_reason

    if ros_unavailable_reason() is not None:
        pytest.skip(ros_unavailable_reason())
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import PointCloud2

    fr = S.frame(3, 1000, 3)
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 3, 1000), [fr])
    msgs, *_ = _read_all(tmp_path / "run.mcap")
    (m,) = [m for t, _, m, _ in msgs if t == "/mpsframe/particles"]
    got = rm.decode_cloud(deserialize_message(m.data, PointCloud2))
    np.testing.assert_array_equal(got["pressure"], fr.fields["p"].astype(np.float32))


def test_sigkill_leaves_readable_file_up_to_last_chunk(tmp_path):
    """A writer killed with SIGKILL: the standard linear reader decodes every message
    of every completed chunk, values intact, and then stops at the cut."""
    from mcap.exceptions import EndOfFile
    from mcap.reader import NonSeekingReader
    from mcap_ros2.decoder import DecoderFactory

    from mpsframe.sinks.mcap_sink import iter_decoded, read_metadata

    n = 2000  # 64 kB per cloud
    proc = subprocess.Popen([sys.executable, str(HERE / "_mcap_kill_writer.py"), str(tmp_path), str(n), "0.2"],
                            env=subprocess_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    flushed = []
    try:
        while len(flushed) < 4:
            line = proc.stdout.readline()
            assert line, proc.stderr.read()
            flushed.append(int(line.split()[1]))
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    path = tmp_path / "run.mcap"

    decoded, hit_end = [], False
    with open(path, "rb") as fh:
        try:
            for _, ch, m, d in NonSeekingReader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                    log_time_order=False):
                decoded.append((ch.topic, d))
        except EndOfFile:
            hit_end = True
    assert hit_end  # no footer: the reader runs into the cut
    clouds = [d for t, d in decoded if t == "/mpsframe/particles"]
    # at least every frame whose chunk was on disk before the kill was requested
    assert len(clouds) >= flushed[-1]
    for i, c in enumerate(clouds):  # a contiguous prefix with the right values
        want = S.fields(i, n, 2)
        assert abs(rm.cloud_time(c) - i * S.DT) < 1e-9
        np.testing.assert_array_equal(rm.decode_cloud(c)["pressure"], want["p"].astype(np.float32))
    # mpsframe's own reader (used by replay/export) reads the same, quietly
    ours = [c.topic for _, c, _, _ in iter_decoded(path)]
    assert ours == [t for t, _ in decoded]
    assert "mpsframe.config" in read_metadata(path)


def test_close_after_partial_run_without_summary(tmp_path):
    sink = McapSink(McapParams())
    sink.close(None)  # never opened
    S.drive(sink, S.run_info(tmp_path, 2, 100), [], summary=None)
    msgs, meta, *_ = _read_all(tmp_path / "run.mcap")
    assert msgs == [] and "mpsframe.summary" not in meta
