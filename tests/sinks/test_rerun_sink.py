"""The rerun sink, read back through rerun's own RrdReader."""
from __future__ import annotations

import json

import numpy as np
import pytest

from mpsframe.sinks.rerun_sink import RerunParams, RerunSink

import _synth as S
from _rrd import column, read_rrd, sim_times

pytest.importorskip("rerun")


@pytest.mark.parametrize("dim", [2, 3])
def test_rrd_has_frames_gauges_and_measured(tmp_path, dim):
    n, n_frames = 5000, 6
    frames = [S.frame(i, n, dim) for i in range(n_frames)]
    refs = {"G10": (np.array([0.0, 0.02, 0.04]), np.array([0.11, 0.12, 0.13]))}
    run = S.run_info(tmp_path, dim, n, refs=refs)
    S.drive(RerunSink(RerunParams(cloud_every_s=2 * S.DT, color_by="pressure")), run, frames,
            summary={"status": "completed"})

    ent = read_rrd(tmp_path / "run.rrd")
    cloud = ent["/particles"]
    positions = column(cloud, "Points3D:positions")
    assert len(positions) == n_frames // 2
    np.testing.assert_allclose(sim_times(cloud), [f.t for f in frames[::2]], atol=1e-9)
    for fr, pos in zip(frames[::2], positions):
        want = S.expected_cloud(fr.fields)
        got = np.array(pos, np.float32)
        assert got.shape == (n, 3)
        np.testing.assert_array_equal(got[:, 0], want["x"].astype(np.float32))
        np.testing.assert_array_equal(got[:, 1], want["y"].astype(np.float32))
        np.testing.assert_array_equal(got[:, 2], want["z"].astype(np.float32))
    colors = column(cloud, "Points3D:colors")
    assert len(colors) == len(positions) and len(colors[0]) == n

    for j, g in enumerate(S.GAUGES):
        batches = ent[f"/gauges/{g}"]
        vals = [v[0] for v in column(batches, "Scalars:scalars")]
        np.testing.assert_allclose(vals, [f.fields["gauges"][j] for f in frames])
        np.testing.assert_allclose(sim_times(batches), [f.t for f in frames], atol=1e-9)
    meas = ent["/gauges/G10/measured"]
    np.testing.assert_allclose([v[0] for v in column(meas, "Scalars:scalars")], refs["G10"][1])
    np.testing.assert_allclose(sim_times(meas), refs["G10"][0], atol=1e-9)
    assert json.loads(column(ent["/run/config"], "TextDocument:text")[0][0]) == run.config
    assert json.loads(column(ent["/run/summary"], "TextDocument:text")[0][0]) == {"status": "completed"}


def test_logged_clouds_are_not_aliased(tmp_path):
    """rerun keeps references to what it is given: frames must not share buffers."""
    n = 1000
    frames = [S.frame(i, n, 3) for i in range(3)]
    S.drive(RerunSink(RerunParams()), S.run_info(tmp_path, 3, n), frames)
    positions = column(read_rrd(tmp_path / "run.rrd")["/particles"], "Points3D:positions")
    firsts = [p[0][0] for p in positions]
    np.testing.assert_array_equal(firsts, [np.float32(f.fields["x"][0, 0]) for f in frames])
