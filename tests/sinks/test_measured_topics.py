"""Measured fields on the recorded topic sinks (mcap, rerun, export): gauge velocities
in their (gauge, component) layout, with dry gauges (nan) and the measured velocities
beside them, the discharges through the sections, labelled with their names, and the
inflows in their (inflow, discharge/volume) layout; each as the solver handed it over,
and only when asked for."""
from __future__ import annotations

import json

import numpy as np
import pytest

from mpsframe.sinks import ros_messages as rm

import _synth as S
from _rrd import column, read_rrd, sim_times

MEASURED = {"G4": (np.array([0.0, 0.02, 0.04]), np.array([[0.5, 0.1], [0.6, 0.0], [0.7, -0.1]]))}


def _run(tmp_path, dim):
    return S.run_info(tmp_path, dim, 500, velocity_refs=MEASURED)


def _mcap_messages(path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        msgs = [(c.topic, d) for _, c, _, d in reader.iter_decoded_messages()]
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return msgs, meta


def test_topic_names_follow_the_layers():
    params = rm.TopicParams(topic_prefix="/lab/", gauge_velocity=["surface", "depth_mean", "surface"], discharge=True,
                            pressures=True, inflows=True)
    assert params.measured_fields() == ["gauge_surface_velocity", "gauge_velocity", "discharges", "pressures",
                                        "inflows"]
    names = rm.topic_names(params)
    assert names["gauge_velocity"] == "/lab/gauge_velocity"
    assert names["gauge_surface_velocity"] == "/lab/gauge_surface_velocity"
    assert names["discharges"] == "/lab/discharges"
    assert names["inflows"] == "/lab/inflows"
    assert names["pressures"] == "/lab/pressures"
    qos = rm.TopicQos(inflows={"depth": 3}, gauge_velocity={"depth": 7})
    assert (qos.of("inflows").depth, qos.of("gauge_surface_velocity").depth, qos.of("discharges").depth) == (3, 7, 10)
    assert set(rm.topic_names(rm.TopicParams())) == {"gauges", "particles", "clock"}  # none unless asked


@pytest.mark.parametrize("dim", [2, 3])
def test_mcap_records_both_layers_row_major_with_dry_gauges_as_nan(tmp_path, dim):
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    n_frames = 4
    frames = [S.frame(i, 500, dim) for i in range(n_frames)]
    sink = McapSink(McapParams(gauge_velocity=["depth_mean", "surface"]))
    assert {"gauge_velocity", "gauge_surface_velocity"} <= sink.fields_wanted()
    S.drive(sink, _run(tmp_path, dim), frames)

    msgs, meta = _mcap_messages(tmp_path / "run.mcap")
    for field in ("gauge_velocity", "gauge_surface_velocity"):
        got = [d for t, d in msgs if t == f"/mpsframe/{field}"]
        assert len(got) == n_frames
        for fr, d in zip(frames, got):
            assert [(x.label, x.size, x.stride) for x in d.layout.dim] == [
                (",".join(S.GAUGES), 3, 3 * (dim - 1)), ({2: "u", 3: "u,v"}[dim], dim - 1, dim - 1)]
            names, uv = rm.decode_gauge_velocity(d)
            assert names == list(S.GAUGES)
            np.testing.assert_array_equal(uv, fr.fields[field].astype(np.float32))
        assert np.isnan(rm.decode_gauge_velocity(got[1])[1][0]).all()  # dry in odd frames
    info = meta["mpsframe.run"]
    assert json.loads(info["topics"])["gauge_velocity"] == "/mpsframe/gauge_velocity"
    assert json.loads(info["gauge_velocity_references"])["G4"]["uv_mps"][2] == [0.7, -0.1]


def test_mcap_without_the_option_has_no_velocity_topic(tmp_path):
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    sink = McapSink(McapParams())
    assert not sink.fields_wanted() & {"gauge_velocity", "gauge_surface_velocity"}
    S.drive(sink, _run(tmp_path, 3), [S.frame(i, 500, 3) for i in range(2)])
    msgs, meta = _mcap_messages(tmp_path / "run.mcap")
    assert {t for t, _ in msgs} == {"/clock", "/mpsframe/gauges", "/mpsframe/particles"}
    assert not sink.fields_wanted() & {"discharges", "inflows"}
    assert json.loads(meta["mpsframe.run"]["gauge_velocity_references"]) == {}


def test_rerun_logs_each_component_and_the_measured_series(tmp_path):
    pytest.importorskip("rerun")
    from mpsframe.sinks.rerun_sink import RerunParams, RerunSink

    frames = [S.frame(i, 500, 3) for i in range(4)]
    S.drive(RerunSink(RerunParams(gauge_velocity=["depth_mean"])), _run(tmp_path, 3), frames)
    ent = read_rrd(tmp_path / "run.rrd")
    assert not any(e.startswith("/gauge_surface_velocity") for e in ent)
    for j, g in enumerate(S.GAUGES):
        for c, comp in enumerate("uv"):
            batches = ent[f"/gauge_velocity/{g}/{comp}"]
            logged = [f for f in frames if np.isfinite(f.fields["gauge_velocity"][j, c])]
            assert len(logged) == (2 if j == 0 else 4)  # a dry gauge logs nothing
            np.testing.assert_allclose([v[0] for v in column(batches, "Scalars:scalars")],
                                       [f.fields["gauge_velocity"][j, c] for f in logged])
            np.testing.assert_allclose(sim_times(batches), [f.t for f in logged], atol=1e-9)
    v_measured = ent["/gauge_velocity_measured/G4/v"]
    np.testing.assert_allclose([v[0] for v in column(v_measured, "Scalars:scalars")], [0.1, 0.0, -0.1])
    np.testing.assert_allclose(sim_times(v_measured), [0.0, 0.02, 0.04], atol=1e-9)


def test_export_carries_the_velocity_topics_into_rerun(tmp_path, capsys):
    pytest.importorskip("rerun")
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.cli_commands import main
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    frames = [S.frame(i, 500, 3) for i in range(4)]
    S.drive(McapSink(McapParams(gauge_velocity=["surface"])), _run(tmp_path, 3), frames)
    out = tmp_path / "out.rrd"
    assert main(["export", str(tmp_path / "run.mcap"), "--rrd", str(out)]) == 0
    assert "4 gauge samples, 4 gauge velocity samples" in capsys.readouterr().out
    ent = read_rrd(out)
    u = ent["/gauge_surface_velocity/G13/u"]
    np.testing.assert_allclose([v[0] for v in column(u, "Scalars:scalars")],
                               [np.float32(f.fields["gauge_surface_velocity"][2, 0]) for f in frames])
    np.testing.assert_allclose(sim_times(u), [f.t for f in frames], atol=1e-9)
    assert len(column(ent["/gauge_velocity_measured/G4/u"], "Scalars:scalars")) == 3
    assert not any(e.startswith("/gauges/gauge") for e in ent)  # not mistaken for depth samples


@pytest.mark.parametrize("option,field,names,meta_key", [
    ("discharge", "discharges", S.SECTIONS, "section_names"),
    ("pressures", "pressures", S.PROBES, "probe_names"),
], ids=["discharges", "pressures"])
def test_mcap_records_a_named_series_labelled_by_its_sites(tmp_path, option, field, names, meta_key):
    """The discharges (one per section) and the pressures (one per probe): one value per
    site, labelled with the sites' names, only the field asked for."""
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    frames = [S.frame(i, 500, 2) for i in range(3)]
    sink = McapSink(McapParams(**{option: True}))
    assert field in sink.fields_wanted() and not ({"discharges", "pressures"} - {field}) & sink.fields_wanted()
    S.drive(sink, _run(tmp_path, 2), frames)
    msgs, meta = _mcap_messages(tmp_path / "run.mcap")
    got = [d for t, d in msgs if t == f"/mpsframe/{field}"]
    assert len(got) == 3
    for fr, d in zip(frames, got):
        assert rm.gauge_names_of(d) == list(names)
        np.testing.assert_array_equal(np.array(d.data, np.float32), fr.fields[field].astype(np.float32))
    assert json.loads(meta["mpsframe.run"][meta_key]) == list(names)


def _rerun_and_exported(tmp_path, capsys, frames, dim, **option):
    """Drive a rerun sink and an mcap sink with ``option``, export the recording to rerun:
    (what export printed, [(rrd path, dtype its values went through)])."""
    pytest.importorskip("rerun")
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.cli_commands import main
    from mpsframe.sinks.mcap_sink import McapParams, McapSink
    from mpsframe.sinks.rerun_sink import RerunParams, RerunSink

    S.drive(RerunSink(RerunParams(**option)), _run(tmp_path, dim), frames)
    S.drive(McapSink(McapParams(**option)), _run(tmp_path, dim), frames)
    out = tmp_path / "out.rrd"
    assert main(["export", str(tmp_path / "run.mcap"), "--rrd", str(out)]) == 0
    return capsys.readouterr().out, [(tmp_path / "run.rrd", np.float64), (out, np.float32)]  # CDR is float32


def _assert_logged(batches, values, frames) -> None:
    """A rerun entity's Scalars are ``values``, one per frame, at the frames' times."""
    np.testing.assert_allclose([v[0] for v in column(batches, "Scalars:scalars")], values, rtol=1e-7)
    np.testing.assert_allclose(sim_times(batches), [f.t for f in frames], atol=1e-9)


@pytest.mark.parametrize("option,field,names,entity,dim,printed_as", [
    ("discharge", "discharges", S.SECTIONS, "sections", 3, "4 discharge samples"),
    ("pressures", "pressures", S.PROBES, "probes", 2, "4 pressure samples"),
], ids=["discharges", "pressures"])
def test_rerun_and_export_carry_a_named_series(tmp_path, capsys, option, field, names, entity, dim, printed_as):
    frames = [S.frame(i, 500, dim) for i in range(4)]
    printed, files = _rerun_and_exported(tmp_path, capsys, frames, dim, **{option: True})
    assert printed_as in printed
    other = {"sections", "probes"} - {entity}
    for path, dtype in files:
        ent = read_rrd(path)
        assert not any(e.startswith(f"/{o}") for o in other for e in ent)  # only what was asked for
        for j, site in enumerate(names):
            _assert_logged(ent[f"/{entity}/{site}"], [dtype(f.fields[field][j]) for f in frames], frames)


def test_mcap_records_the_inflows_by_name_and_column(tmp_path):
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    frames = [S.frame(i, 500, 3) for i in range(3)]
    sink = McapSink(McapParams(inflows=True))
    assert "inflows" in sink.fields_wanted() and "discharges" not in sink.fields_wanted()
    S.drive(sink, _run(tmp_path, 3), frames)
    msgs, meta = _mcap_messages(tmp_path / "run.mcap")
    got = [d for t, d in msgs if t == "/mpsframe/inflows"]
    assert len(got) == 3
    for fr, d in zip(frames, got):
        assert [(x.label, x.size, x.stride) for x in d.layout.dim] == [("river,tributary", 2, 6),
                                                                      ("discharge,volume,depth", 3, 3)]
        names, columns, rows = rm.decode_table(d)
        assert (names, columns) == (list(S.INFLOWS), ["discharge", "volume", "depth"])
        np.testing.assert_array_equal(rows, fr.fields["inflows"].astype(np.float32))
    assert json.loads(meta["mpsframe.run"]["inflow_names"]) == list(S.INFLOWS)


def test_rerun_and_export_carry_the_inflows(tmp_path, capsys):
    frames = [S.frame(i, 500, 2) for i in range(4)]
    printed, files = _rerun_and_exported(tmp_path, capsys, frames, 2, inflows=True)
    assert "4 inflow samples" in printed
    for path, dtype in files:
        ent = read_rrd(path)
        assert not any(e.startswith("/sections") for e in ent)  # discharges were not asked for
        for j, name in enumerate(S.INFLOWS):
            for c, column_name in enumerate(("discharge", "volume", "depth")):
                _assert_logged(ent[f"/inflows/{name}/{column_name}"],
                               [dtype(f.fields["inflows"][j, c]) for f in frames], frames)


def test_export_of_a_recording_from_before_the_depth_carries_its_two_columns(tmp_path, capsys, monkeypatch):
    pytest.importorskip("rerun")
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.cli_commands import main
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    monkeypatch.setattr(rm, "INFLOW_COLUMNS", ("discharge", "volume"))  # the layout such a recording has
    frames = [S.frame(i, 500, 2) for i in range(3)]
    old = [type(f)(t=f.t, step=f.step, fields={**f.fields, "inflows": f.fields["inflows"][:, :2]}) for f in frames]
    S.drive(McapSink(McapParams(inflows=True)), _run(tmp_path, 2), old)
    monkeypatch.undo()
    out = tmp_path / "out.rrd"
    assert main(["export", str(tmp_path / "run.mcap"), "--rrd", str(out)]) == 0
    assert "3 inflow samples" in capsys.readouterr().out
    ent = read_rrd(out)
    for j, name in enumerate(S.INFLOWS):
        for c, column_name in enumerate(("discharge", "volume")):
            _assert_logged(ent[f"/inflows/{name}/{column_name}"],
                           [np.float32(f.fields["inflows"][j, c]) for f in frames], frames)
        assert f"/inflows/{name}/depth" not in ent


def test_a_scene_without_gauges_records_no_gauge_topic(tmp_path, capsys):
    pytest.importorskip("mcap_ros2")
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    frames = [S.frame(i, 200, 2, n_gauges=0) for i in range(3)]
    S.drive(McapSink(McapParams(inflows=True)), S.run_info(tmp_path, 2, 200, gauges=()), frames)
    msgs, _ = _mcap_messages(tmp_path / "run.mcap")
    assert {t for t, _ in msgs} == {"/clock", "/mpsframe/particles", "/mpsframe/inflows"}  # no empty gauge arrays
