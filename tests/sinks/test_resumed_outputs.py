"""File sinks in a continued run (``RunInfo.resumed_at``): the vtk collection keeps the
earlier data sets, an MCAP recording starts its own segment file instead of
overwriting the first, and the gauge series refuses another scene's file."""
from __future__ import annotations

import dataclasses

import pytest

from mpsframe.sinks.gauges_csv import GaugesCsv, GaugesCsvParams
from mpsframe.sinks.mcap_sink import McapParams, McapSink, check_recording
from mpsframe.sinks.vtk import VtkParams, VtkSink, read_pvd_entries

import _synth as S


def _resumed(info, t):
    return dataclasses.replace(info, resumed_at=t, segment=1)


def test_vtk_collection_continues(tmp_path):
    info = S.run_info(tmp_path, 2, 200)
    S.drive(VtkSink(VtkParams()), info, [S.frame(i, 200, 2) for i in range(4)])
    # the stopped run saved its state at frame 2; frame 3 was written after it
    S.drive(VtkSink(VtkParams()), _resumed(info, 2 * S.DT), [S.frame(i, 200, 2) for i in range(5, 7)])
    times = [t for t, _ in read_pvd_entries(tmp_path / "vtk" / "particles.pvd")]
    assert times == pytest.approx([0.0, S.DT, 2 * S.DT, 5 * S.DT, 6 * S.DT])


def test_mcap_continuation_is_a_second_file(tmp_path):
    pytest.importorskip("mcap")
    info = S.run_info(tmp_path, 2, 100)
    S.drive(McapSink(McapParams()), info, [S.frame(i, 100, 2) for i in range(3)])
    first = (tmp_path / "run.mcap").read_bytes()
    S.drive(McapSink(McapParams()), _resumed(info, 2 * S.DT), [S.frame(i, 100, 2) for i in range(3, 5)])
    assert (tmp_path / "run.mcap").read_bytes() == first
    check_recording(tmp_path / "run.seg1.mcap")


def test_gauge_series_of_another_scene_is_refused(tmp_path):
    (tmp_path / "gauges.csv").write_text("t_s,A,B\n0,0.1,0.2\n")
    sink = GaugesCsv(GaugesCsvParams())
    with pytest.raises(ValueError, match="not this run's series"):
        sink.open(_resumed(S.run_info(tmp_path, 2, 10), 0.0))


def test_a_row_cut_short_by_a_kill_is_dropped(tmp_path):
    """A process killed while it wrote a row leaves the row without its line end; the
    continued series drops it instead of keeping half a row."""
    from mpsframe.sinks.base import open_csv_series

    path = tmp_path / "gauges.csv"
    path.write_text("t_s,A\n0.0,0.1\n0.01,0.2\n0.02,0.")  # the last row cut mid-number
    with open_csv_series(path, "t_s,A", 0, resumed_at=1.0) as fh:
        fh.write("0.03,0.4\n")
    assert path.read_text() == "t_s,A\n0.0,0.1\n0.01,0.2\n0.03,0.4\n"


def test_drain_waits_for_every_submitted_frame(tmp_path):
    """SinkHost.drain returns once the worker has written all it was given (a checkpoint
    waits for it), also after frames were dropped."""
    import threading

    from mpsframe.sinks.base import ScheduleClock, Schedule, Sink, SinkHost, SinkParams

    release = threading.Event()

    class Slow(Sink):
        name = "slow"
        drop_policy = "drop_oldest"
        queue_size = 2

        def open(self, run):
            self.seen = []

        def write(self, frame):
            release.wait(5.0)
            self.seen.append(frame)

        def close(self, summary):
            self.closed = True

    host = SinkHost(Slow(SinkParams()), ScheduleClock(Schedule()))
    host.open(S.run_info(tmp_path, 2, 10))
    for i in range(6):  # two wait in the queue, one is being written, the rest are dropped
        host.submit(S.frame(i, 10, 2))
    threading.Timer(0.2, release.set).start()
    host.drain()
    assert host.written == len(host.sink.seen) and host.written + host.dropped == 6
    host.close(None)
    assert host.sink.closed
