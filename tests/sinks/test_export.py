"""export: an .mcap recording converted to .rrd keeps every frame and gauge sample."""
from __future__ import annotations

import json

import numpy as np
import pytest

from mpsframe.sinks.cli_commands import main
from mpsframe.sinks.mcap_sink import McapParams, McapSink

import _synth as S
from _rrd import column, read_rrd, sim_times

pytest.importorskip("rerun")
pytest.importorskip("mcap_ros2")


@pytest.mark.parametrize("dim", [2, 3])
def test_export_has_same_frames(tmp_path, dim, capsys):
    n, n_frames = 3000, 7
    frames = [S.frame(i, n, dim) for i in range(n_frames)]
    refs = {"G4": (np.array([0.0, 0.03]), np.array([0.1, 0.2]))}
    S.drive(McapSink(McapParams(cloud_every_s=2 * S.DT)), S.run_info(tmp_path, dim, n, refs=refs), frames,
            summary={"status": "completed"})
    out = tmp_path / "out.rrd"
    assert main(["export", str(tmp_path / "run.mcap"), "--rrd", str(out)]) == 0
    assert "4 clouds" in capsys.readouterr().out

    ent = read_rrd(out)
    clouds = ent["/particles"]
    positions = column(clouds, "Points3D:positions")
    cloud_frames = frames[::2]
    assert len(positions) == len(cloud_frames) == 4
    np.testing.assert_allclose(sim_times(clouds), [f.t for f in cloud_frames], atol=1e-9)
    for fr, pos in zip(cloud_frames, positions):
        want = S.expected_cloud(fr.fields)
        np.testing.assert_array_equal(np.array(pos, np.float32)[:, 1], want["y"].astype(np.float32))
    for j, g in enumerate(S.GAUGES):
        vals = [v[0] for v in column(ent[f"/gauges/{g}"], "Scalars:scalars")]
        np.testing.assert_allclose(vals, [np.float32(f.fields["gauges"][j]) for f in frames])
        np.testing.assert_allclose(sim_times(ent[f"/gauges/{g}"]), [f.t for f in frames], atol=1e-9)
    np.testing.assert_allclose([v[0] for v in column(ent["/gauges/G4/measured"], "Scalars:scalars")], [0.1, 0.2])


def test_a_resumed_runs_segments_export_as_one_recording(tmp_path, capsys):
    """A run directory: run.mcap and the run.seg1.mcap its resume added, in that order,
    with the summary of the last segment; the default output does not touch run.rrd."""
    import dataclasses

    n = 200
    info = S.run_info(tmp_path, 2, n)
    S.drive(McapSink(McapParams()), info, [S.frame(i, n, 2) for i in range(4)], summary={"segment": 0})
    resumed = dataclasses.replace(info, resumed_at=3 * S.DT, segment=1)
    S.drive(McapSink(McapParams()), resumed, [S.frame(i, n, 2) for i in range(4, 9)], summary={"segment": 1})
    (tmp_path / "run.rrd").write_bytes(b"the rerun sink's")
    assert main(["export", str(tmp_path)]) == 0
    assert f"wrote {tmp_path / 'run.export.rrd'}: 9 clouds, 9 gauge samples" in capsys.readouterr().out
    ent = read_rrd(tmp_path / "run.export.rrd")
    np.testing.assert_allclose(sim_times(ent["/particles"]), [i * S.DT for i in range(9)], atol=1e-9)
    assert json.loads(column(ent["/run/summary"], "TextDocument:text")[0][0]) == {"segment": 1}
    assert (tmp_path / "run.rrd").read_bytes() == b"the rerun sink's"


def test_the_default_output_of_a_file_keeps_the_rerun_sinks_file(tmp_path, capsys):
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 2, 50), [S.frame(i, 50, 2) for i in range(2)])
    (tmp_path / "run.rrd").write_bytes(b"the rerun sink's")
    assert main(["export", str(tmp_path / "run.mcap")]) == 0
    assert f"wrote {tmp_path / 'run.export.rrd'}: 2 clouds" in capsys.readouterr().out
    assert (tmp_path / "run.rrd").read_bytes() == b"the rerun sink's"
