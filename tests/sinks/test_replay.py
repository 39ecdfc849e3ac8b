"""replay: a recording republished live, received in order by another process.

The replays run as ``mpsframe replay`` subprocesses with a wall-clock limit, so a
replay that never returns (its subscriber died under load) fails the test with its
output instead of holding the suite."""
from __future__ import annotations

import time

import pytest

from mpsframe.sinks.mcap_sink import McapParams, McapSink, iter_messages
from mpsframe.sinks.ros2 import ros_unavailable_reason

import _synth as S

REASON = ros_unavailable_reason()
pytestmark = pytest.mark.skipif(REASON is not None, reason=f"ROS 2 unavailable: {REASON}")


REPLAY_LIMIT_S = 120


def test_replay_republishes_in_order_with_clock(listener, tmp_path, mps):
    from mpsframe.sinks import ros_messages as rm

    n, n_frames, rate = 2000, 10, 0.5  # 0.09 s of simulated time played over 0.18 s
    frames = [S.frame(i, n, 2) for i in range(n_frames)]
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 2, n), frames)
    rec = tmp_path / "run.mcap"
    recorded = [(c.topic, bytes(m.data)) for _, c, m in iter_messages(rec)]

    lst = listener({
        "/mpsframe/gauges": (rm.FLOAT32_MULTI_ARRAY, n_frames),
        "/mpsframe/particles": (rm.POINTCLOUD2, n_frames),
        "/clock": (rm.CLOCK, n_frames),
    })
    t0 = time.monotonic()
    r = mps.run_cli("replay", rec, "--rate", rate, "--wait-subscribers", "15", "--delay", "0.3", "--depth", "20",
                    timeout=REPLAY_LIMIT_S)
    elapsed = time.monotonic() - t0
    assert r.returncode == 0, r.stderr
    assert f"replayed {3 * n_frames} messages" in r.stdout
    assert elapsed >= (n_frames - 1) * S.DT / rate  # the recorded timing, scaled by the rate

    res = lst.result()
    assert not res["timed_out"]
    got = [(topic, data) for topic, _, data in res["messages"]]
    for topic in ("/clock", "/mpsframe/gauges", "/mpsframe/particles"):
        # every message, in the recorded order, with the recorded CDR bytes (the DDS
        # payload may carry up to 3 zero bytes of alignment padding at its end)
        mine = [d for t, d in got if t == topic]
        theirs = [d for t, d in recorded if t == topic]
        assert len(mine) == len(theirs) == n_frames
        for r, d in zip(mine, theirs):
            assert r[: len(d)] == d and len(r) - len(d) < 4 and not any(r[len(d):])
    # the three topics interleave by time: message k of each arrives in frame order
    recv_t = {t: [rt for tp, rt, _ in res["messages"] if tp == t] for t in ("/clock", "/mpsframe/particles")}
    assert all(b > a for a, b in zip(recv_t["/clock"][:-1], recv_t["/mpsframe/particles"][1:]))


def test_replay_topic_filter_keeps_clock(listener, tmp_path, mps):
    from mpsframe.sinks import ros_messages as rm

    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 3, 500), [S.frame(i, 500, 3) for i in range(4)])
    lst = listener({"/mpsframe/gauges": (rm.FLOAT32_MULTI_ARRAY, 4), "/clock": (rm.CLOCK, 4)})
    r = mps.run_cli("replay", tmp_path / "run.mcap", "--rate", "0", "--topics", "/mpsframe/gauges",
                    "--wait-subscribers", "15", "--delay", "0.3", timeout=REPLAY_LIMIT_S)
    assert r.returncode == 0, r.stderr
    assert "replayed 8 messages: /clock 4, /mpsframe/gauges 4" in r.stdout
    assert not lst.result()["timed_out"]


def test_replay_of_a_run_directory_plays_its_segments_in_turn(listener, tmp_path, mps):
    """run.mcap and the run.seg1.mcap of a resumed run, played as one recording on the
    same publishers: every /clock in time order, none twice."""
    import dataclasses

    from mpsframe.sinks import ros_messages as rm

    info = S.run_info(tmp_path, 2, 300)
    S.drive(McapSink(McapParams()), info, [S.frame(i, 300, 2) for i in range(3)])
    S.drive(McapSink(McapParams()), dataclasses.replace(info, resumed_at=2 * S.DT, segment=1),
            [S.frame(i, 300, 2) for i in range(3, 6)])
    lst = listener({"/clock": (rm.CLOCK, 6), "/mpsframe/particles": (rm.POINTCLOUD2, 6)})
    r = mps.run_cli("replay", tmp_path, "--rate", "0", "--topics", "/mpsframe/particles", "--wait-subscribers", "15",
                    "--delay", "0.3", "--depth", "20", timeout=REPLAY_LIMIT_S)
    assert r.returncode == 0, r.stderr
    assert "replayed 12 messages: /clock 6, /mpsframe/particles 6" in r.stdout
    res = lst.result()
    assert not res["timed_out"]
    recorded = [bytes(m.data) for p in ("run.mcap", "run.seg1.mcap") for _, c, m in iter_messages(tmp_path / p)
                if c.topic == "/mpsframe/particles"]
    got = [d for topic, _, d in res["messages"] if topic == "/mpsframe/particles"]
    assert len(got) == len(recorded) == 6
    for r, d in zip(got, recorded):  # in the order of the segments (CDR may carry up to 3 bytes of padding)
        assert r[: len(d)] == d and len(r) - len(d) < 4


def test_a_topic_the_recording_lacks_is_named_with_those_it_has(tmp_path, mps):
    """A misspelt --topics replayed /clock alone and exited 0."""
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 3, 500), [S.frame(i, 500, 3) for i in range(2)])
    r = mps.run_cli("replay", tmp_path / "run.mcap", "--rate", "0", "--topics", "/mpsframe/gauge", "--delay", "0",
                    timeout=REPLAY_LIMIT_S)
    assert r.returncode == 2, r.stderr
    msg = " ".join(r.stderr.split())
    assert msg.startswith("mpsframe replay: --topics /mpsframe/gauge: not in the recording")
    assert "/clock, /mpsframe/gauges, /mpsframe/particles" in msg and "Traceback" not in msg
