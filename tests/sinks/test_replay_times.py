"""When each message of a recording plays (replay.playing_times), without ROS: the log
times less the first's, segment after segment; a wall-clock segment follows the one
before it without the pause between them."""
from __future__ import annotations

import dataclasses
import time

import pytest

pytest.importorskip("mcap_ros2")

import _synth as S
from mpsframe.sinks.mcap_sink import McapParams, McapSink, iter_messages, recording_segments
from mpsframe.sinks.replay import playing_times

N = 100


def _two_segments(tmp_path, log_time, pause_s=0.0):
    info = S.run_info(tmp_path, 2, N)
    S.drive(McapSink(McapParams(log_time=log_time)), info, [S.frame(i, N, 2) for i in range(3)], pace_s=0.01)
    time.sleep(pause_s)  # the kill and the time until the resume
    S.drive(McapSink(McapParams(log_time=log_time)), dataclasses.replace(info, resumed_at=2 * S.DT, segment=1),
            [S.frame(i, N, 2) for i in range(3, 6)], pace_s=0.01)
    return recording_segments(tmp_path)


def test_sim_time_segments_play_at_their_simulated_times(tmp_path):
    paths = _two_segments(tmp_path, "sim")
    at = [a for ch, _, a in playing_times(paths, None, {"/clock"})]
    assert at == [round(i * S.DT * 1e9) for i in range(6)]


def test_a_wall_clock_segment_starts_where_the_one_before_ended(tmp_path):
    paths = _two_segments(tmp_path, "wall", pause_s=1.0)
    logged = [m.log_time for p in paths for _, ch, m in iter_messages(p) if ch.topic == "/clock"]
    assert logged[3] - logged[2] > 1e9  # the pause is in the log times
    at = [a for ch, _, a in playing_times(paths, None, {"/clock"})]
    assert at[:3] == [t - logged[0] for t in logged[:3]]
    assert at[3] == at[2]  # the second segment starts where the first ended, not a second later
    assert [b - a for a, b in zip(at[3:], at[4:])] == [b - a for a, b in zip(logged[3:], logged[4:])]
