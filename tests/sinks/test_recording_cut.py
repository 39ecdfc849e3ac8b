"""A checkpoint puts the MCAP and rerun recordings' frames on disk (``Sink.flush``), and a
continued run cuts the earlier segments' recordings back to the time it resumes from, as
it cuts the CSV series: the frames a killed run recorded after its last checkpoint are
recorded again by the continuation, and must not be there twice."""
from __future__ import annotations

import dataclasses
import warnings

import pytest

pytest.importorskip("mcap_ros2")

import _synth as S
from mpsframe.sinks.base import ScheduleClock, SinkHost
from mpsframe.sinks.mcap_sink import McapParams, McapSink, cut_after, iter_messages, read_metadata

N = 300  # particles per frame


def _resumed(info, t, segment=1):
    return dataclasses.replace(info, resumed_at=t, segment=segment)


def _log_times(path, topic="/clock"):
    return [m.log_time for _, ch, m in iter_messages(path) if ch.topic == topic]


def _ns(i):
    return int(round(i * S.DT * 1e9))


def _drained(sink, info, frames):
    """Open ``sink`` under a SinkHost, submit ``frames`` and drain it, as a checkpoint does;
    the caller reads its file while it is still open, then closes the host."""
    host = SinkHost(sink, ScheduleClock(sink.params))
    host.open(info)
    for fr in frames:
        host.submit(fr)
    host.drain()
    return host


def test_a_checkpoint_puts_the_mcap_frames_on_disk(tmp_path):
    # chunks of 4 MiB and a flush every 5 s: without the drain's flush all three frames
    # would still be in memory
    host = _drained(McapSink(McapParams()), S.run_info(tmp_path, 2, N), [S.frame(i, N, 2) for i in range(3)])
    try:
        assert _log_times(tmp_path / "run.mcap") == [_ns(i) for i in range(3)]
    finally:
        host.close(None)


def test_mcap_of_the_killed_segment_is_cut_back(tmp_path):
    info = S.run_info(tmp_path, 2, N)
    # saved its state at frame 3 and went on: what a kill leaves is tested below; this one closed
    S.drive(McapSink(McapParams()), info, [S.frame(i, N, 2) for i in range(7)], summary={"status": "stopped"})
    sink = McapSink(McapParams())
    S.drive(sink, _resumed(info, 3 * S.DT), [S.frame(i, N, 2) for i in range(4, 8)])

    first, second = tmp_path / "run.mcap", tmp_path / "run.seg1.mcap"
    assert _log_times(first) == [_ns(i) for i in range(4)]
    assert _log_times(first, "/mpsframe/particles") == [_ns(i) for i in range(4)]
    assert _log_times(second) == [_ns(i) for i in range(4, 8)]
    meta = read_metadata(first)
    assert meta["mpsframe.cut"] == {"t_s": repr(3 * S.DT), "dropped_messages": str(3 * _per_frame(first)),
                                    "was_complete": "true"}
    assert "mpsframe.summary" in meta and "mpsframe.run" in meta  # the rest is kept
    assert sink.notes() == [f"run.mcap cut back to t = 0.03 s, where this run resumed: {3 * _per_frame(first)} "
                            f"messages recorded after it dropped, {4 * _per_frame(first)} kept"]


def _per_frame(path):
    """Messages per frame: one per topic."""
    return len({ch.topic for _, ch, _ in iter_messages(path)})


def test_a_torn_mcap_is_cut_to_its_whole_records_and_indexed(tmp_path):
    from mcap.reader import SeekingReader

    info = S.run_info(tmp_path, 2, N)
    S.drive(McapSink(McapParams(chunk_size_mb=0.02)), info, [S.frame(i, N, 2) for i in range(12)])
    path = tmp_path / "run.mcap"
    data = path.read_bytes()
    path.write_bytes(data[: int(0.6 * len(data))])  # what a kill leaves: no summary, a torn chunk
    readable = _log_times(path)
    assert 0 < len(readable) < 12

    cut = cut_after(path, 100.0)
    assert cut.rewritten and not cut.was_complete and cut.dropped == 0
    with open(path, "rb") as fh:  # now a complete file: a seeking reader opens its index
        stats = SeekingReader(fh).get_summary().statistics
    assert stats.message_count == cut.kept == len(readable) * _per_frame(path)
    assert _log_times(path) == readable


def test_an_mcap_with_nothing_after_the_cut_is_left_as_it_is(tmp_path):
    info = S.run_info(tmp_path, 2, N)
    S.drive(McapSink(McapParams()), info, [S.frame(i, N, 2) for i in range(3)])
    before = (tmp_path / "run.mcap").read_bytes()
    cut = cut_after(tmp_path / "run.mcap", 2 * S.DT)
    assert not cut.rewritten
    assert (tmp_path / "run.mcap").read_bytes() == before
    assert not list(tmp_path.glob("*.tmp"))


def test_every_earlier_segment_is_cut(tmp_path):
    """A second kill before the second segment's first checkpoint: the third segment
    resumes where the second began, and the second's file is emptied of frames."""
    info = S.run_info(tmp_path, 2, N)
    S.drive(McapSink(McapParams()), info, [S.frame(i, N, 2) for i in range(5)])
    S.drive(McapSink(McapParams()), _resumed(info, 2 * S.DT), [S.frame(i, N, 2) for i in range(3, 6)])
    S.drive(McapSink(McapParams()), _resumed(info, 2 * S.DT, segment=2), [S.frame(i, N, 2) for i in range(3, 5)])
    assert _log_times(tmp_path / "run.mcap") == [_ns(i) for i in range(3)]
    assert _log_times(tmp_path / "run.seg1.mcap") == []
    assert _log_times(tmp_path / "run.seg2.mcap") == [_ns(i) for i in range(3, 5)]


def test_a_wall_clock_recording_is_cut_at_its_clock(tmp_path):
    """On the wall time base the log times are not simulated time: the cut falls at the
    first /clock past the resume time, with the rest of that frame."""
    from mpsframe.sinks import ros_messages as rm

    info = S.run_info(tmp_path, 2, N)
    S.drive(McapSink(McapParams(log_time="wall")), info, [S.frame(i, N, 2) for i in range(6)])
    sink = McapSink(McapParams(log_time="wall"))
    S.drive(sink, _resumed(info, 2 * S.DT), [S.frame(i, N, 2) for i in range(3, 5)])
    from mpsframe.sinks.mcap_sink import iter_decoded

    clocks = [d.clock.sec + 1e-9 * d.clock.nanosec for _, c, _, d in iter_decoded(tmp_path / "run.mcap")
              if c.topic == "/clock"]
    clouds = [rm.cloud_time(d) for _, c, _, d in iter_decoded(tmp_path / "run.mcap") if c.topic == "/mpsframe/particles"]
    assert clocks == pytest.approx([0.0, S.DT, 2 * S.DT]) and clouds == pytest.approx(clocks)
    assert sink.notes()[0].startswith("run.mcap cut back to t = 0.02 s")


def test_a_wall_clock_recording_without_a_clock_is_left_and_said(tmp_path):
    info = S.run_info(tmp_path, 2, N)
    S.drive(McapSink(McapParams(log_time="wall", clock=False)), info, [S.frame(i, N, 2) for i in range(5)])
    before = (tmp_path / "run.mcap").read_bytes()
    sink = McapSink(McapParams(log_time="wall", clock=False))
    S.drive(sink, _resumed(info, 2 * S.DT), [S.frame(i, N, 2) for i in range(3, 5)])
    assert (tmp_path / "run.mcap").read_bytes() == before
    (note,) = sink.notes()
    assert "has no simulated time to cut by" in note and "run.seg1.mcap records again" in note


# -- rerun ------------------------------------------------------------------------------------
def _rerun():
    pytest.importorskip("rerun")
    from _rrd import read_rrd, sim_times
    from mpsframe.sinks.rerun_sink import RerunParams, RerunSink

    return read_rrd, sim_times, RerunParams, RerunSink


def test_rrd_of_the_killed_segment_is_cut_back(tmp_path):
    read_rrd, sim_times, RerunParams, RerunSink = _rerun()
    info = S.run_info(tmp_path, 2, N)
    S.drive(RerunSink(RerunParams()), info, [S.frame(i, N, 2) for i in range(7)], summary={"status": "stopped"})
    sink = RerunSink(RerunParams())
    S.drive(sink, _resumed(info, 3 * S.DT), [S.frame(i, N, 2) for i in range(4, 8)])

    first, second = read_rrd(tmp_path / "run.rrd"), read_rrd(tmp_path / "run.seg1.rrd")
    assert sim_times(first["/particles"]) == pytest.approx([i * S.DT for i in range(4)])
    assert sim_times(first["/gauges/G4"]) == pytest.approx([i * S.DT for i in range(4)])
    assert sim_times(second["/particles"]) == pytest.approx([i * S.DT for i in range(4, 8)])
    assert "/run/config" in first and "/run/summary" in first  # static data stays
    from rerun.chunk import RrdReader

    (store,) = RrdReader(str(tmp_path / "run.rrd")).recordings()
    assert store.recording_id == tmp_path.resolve().name  # still one recording with the next segment
    (note,) = sink.notes()
    assert note.startswith("run.rrd cut back to t = 0.03 s, where this run resumed:")


def test_a_checkpoint_puts_the_rrd_frames_on_disk(tmp_path):
    read_rrd, sim_times, RerunParams, RerunSink = _rerun()
    from mpsframe.sinks.rrd_cut import whole_messages

    host = _drained(RerunSink(RerunParams()), S.run_info(tmp_path, 2, N), [S.frame(i, N, 2) for i in range(3)])
    try:
        data = (tmp_path / "run.rrd").read_bytes()
        with open(tmp_path / "run.rrd", "rb") as fh:
            length, complete = whole_messages(fh)
        assert not complete  # still open
        (tmp_path / "copy.rrd").write_bytes(data[:length])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "no footer": it is still being written
            assert sim_times(read_rrd(tmp_path / "copy.rrd")["/particles"]) == pytest.approx([0.0, S.DT, 2 * S.DT])
    finally:
        host.close(None)


def test_a_torn_rrd_is_cut_to_its_whole_messages(tmp_path):
    read_rrd, sim_times, RerunParams, RerunSink = _rerun()
    from mpsframe.sinks.rrd_cut import cut_rrd_after, whole_messages

    info = S.run_info(tmp_path, 2, N)
    # paced, so that the frames are spread over several messages as in a long run
    S.drive(RerunSink(RerunParams()), info, [S.frame(i, N, 2) for i in range(12)], pace_s=0.05)
    path = tmp_path / "run.rrd"
    data = path.read_bytes()
    with open(path, "rb") as fh:
        whole, complete = whole_messages(fh)
    assert complete and whole < len(data)
    starts = _message_starts(data, whole)
    path.write_bytes(data[: (starts[-1] + whole) // 2])  # a kill in the middle of the last message
    with pytest.raises(Exception), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "no footer": the kill took it
        read_rrd(path)  # rerun's reader refuses the torn file
    cut = cut_rrd_after(path, 5 * S.DT, application_id="mpsframe", recording_id="r")
    assert cut.rewritten and not cut.was_complete
    times = sim_times(read_rrd(path)["/particles"])
    assert times and max(times) <= 5 * S.DT + 1e-12
    assert times == pytest.approx([i * S.DT for i in range(len(times))])


def _message_starts(data, end):
    import struct

    off, starts = 12, []
    while off < end:
        starts.append(off)
        off += 16 + struct.unpack_from("<QQ", data, off)[1]
    return starts


def test_an_rrd_with_nothing_after_the_cut_is_left_as_it_is(tmp_path):
    _, _, RerunParams, RerunSink = _rerun()
    from mpsframe.sinks.rrd_cut import cut_rrd_after

    S.drive(RerunSink(RerunParams()), S.run_info(tmp_path, 2, N), [S.frame(i, N, 2) for i in range(3)])
    before = (tmp_path / "run.rrd").read_bytes()
    cut = cut_rrd_after(tmp_path / "run.rrd", 2 * S.DT, application_id="mpsframe", recording_id="r")
    assert not cut.rewritten and cut.kept_rows > 0
    assert (tmp_path / "run.rrd").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd"]


def test_not_an_rrd_is_refused():
    from mpsframe.sinks.rrd_cut import whole_messages

    import io

    with pytest.raises(ValueError, match="RRF2"):
        whole_messages(io.BytesIO(b"\x89MCAP0\r\n" + bytes(20)))
    assert whole_messages(io.BytesIO(b"RRF2" + bytes(8))) == (12, False)
    with pytest.raises(ValueError, match="unknown kind 9 at byte 12"):
        whole_messages(io.BytesIO(b"RRF2" + bytes(8) + bytes([9]) + bytes(15)))


def test_a_garbled_rrd_is_not_truncated(tmp_path):
    _rerun()
    from mpsframe.sinks.rrd_cut import cut_rrd_after

    garbled = b"RRF2" + bytes(8) + b"\x07" * 40
    (tmp_path / "run.rrd").write_bytes(garbled)
    with pytest.raises(ValueError, match="unknown kind"):
        cut_rrd_after(tmp_path / "run.rrd", 1.0, application_id="a", recording_id="r")
    assert (tmp_path / "run.rrd").read_bytes() == garbled


def test_an_earlier_file_that_cannot_be_read_is_left_and_said(tmp_path):
    """A corrupt earlier segment does not stop the continued run: it is left as it was,
    and the sink's notes (the end-of-run message, summary.json) say so."""
    info = S.run_info(tmp_path, 2, N)
    (tmp_path / "run.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\xff" * 64)
    sink = McapSink(McapParams())
    S.drive(sink, _resumed(info, 2 * S.DT), [S.frame(i, N, 2) for i in range(3, 5)])
    assert (tmp_path / "run.mcap").read_bytes() == b"\x89MCAP0\r\n" + b"\xff" * 64
    assert _log_times(tmp_path / "run.seg1.mcap") == [_ns(3), _ns(4)]
    (note,) = sink.notes()
    assert note.startswith("run.mcap was not cut back to t = 0.02 s, where this run resumed (")
    assert note.endswith("it is left as it was, and what it holds after that time run.seg1.mcap records again")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap", "run.seg1.mcap"]

    _, _, RerunParams, RerunSink = _rerun()
    (tmp_path / "run.rrd").write_bytes(b"RRF2" + b"\x00" * 40)
    sink = RerunSink(RerunParams())
    S.drive(sink, _resumed(info, 2 * S.DT), [S.frame(i, N, 2) for i in range(3, 5)])
    assert (tmp_path / "run.rrd").read_bytes() == b"RRF2" + b"\x00" * 40
    (note,) = sink.notes()
    assert note.startswith("run.rrd was not cut back to t = 0.02 s") and "run.seg1.rrd records again" in note
    assert not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob("*.whole"))
