"""The shared cloud/gauge layout and the embedded message definitions."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from mpsframe.sinks import ros_messages as rm
from mpsframe.sinks.ros2 import Ros2Params, Ros2Sink

import _synth as S


@pytest.mark.parametrize("type_name", sorted(rm.MSGDEFS))
def test_msgdefs_match_rosbags(type_name):
    typesys = pytest.importorskip("rosbags.typesys")
    ts = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    assert rm.MSGDEFS[type_name] == ts.generate_msgdef(type_name, ros_version=2)[0]


@pytest.mark.parametrize("type_name", sorted(rm.MSGDEFS))
def test_msgdefs_fields_match_shipped_msg_files(type_name):
    """Same field lines as the .msg files the ROS wheels ship (comments aside)."""
    pkg, _, typ = type_name.split("/")
    path = Path(sys.prefix) / "share" / pkg / "msg" / f"{typ}.msg"
    if not path.exists():
        pytest.skip("ROS message files not installed")
    lines = [ln.split("#")[0].strip() for ln in path.read_text().splitlines()]

    def norm(ln):  # "pkg/Type name" and "Type name" (same package) name the same type
        typ, *rest = ln.split()
        return " ".join([typ.split("/")[-1], *rest])

    shipped = [norm(ln) for ln in lines if ln]
    top = [norm(ln) for ln in rm.MSGDEFS[type_name].split("=" * 80)[0].strip().splitlines()]
    assert top == shipped


def test_pack_layout_and_decode_roundtrip():
    f = S.fields(0, 1000, 2)
    buf = rm.CloudPacker().pack(f["x"], f["v"], f["p"], f["type"])
    assert len(buf) == 1000 * rm.POINT_STEP and buf.typecode == "B"

    class Msg:  # what a decoder hands back
        width, height, point_step, data = 1000, 1, rm.POINT_STEP, bytes(buf)
        fields = [type("F", (), d) for d in rm.point_fields()]

    got = rm.decode_cloud(Msg)
    for name, want in S.expected_cloud(f).items():
        np.testing.assert_array_equal(got[name], want.astype(got[name].dtype), err_msg=name)
    assert np.all(got["z"] == 0) and got["type"].dtype == np.uint8


def test_packer_reuses_buffer_and_follows_size():
    pk = rm.CloudPacker()
    f = S.fields(1, 100, 3)
    a = pk.pack(f["x"], f["v"], f["p"], f["type"])
    b = pk.pack(f["x"], f["v"], f["p"], f["type"])
    assert a is b
    c = pk.pack(f["x"][:50], f["v"][:50], f["p"][:50], f["type"][:50])
    assert len(c) == 50 * rm.POINT_STEP


def test_stamp_and_helpers():
    assert rm.stamp(1.25) == {"sec": 1, "nanosec": 250_000_000}
    assert rm.stamp(0.01 * 7)["nanosec"] == 70_000_000
    assert rm.as_xyz(np.array([[1.0, 2.0]])).tolist() == [[1.0, 2.0, 0.0]]
    assert rm.type_mask(np.array([0, 1, 2]), ["fluid", "wall", "dummy"]) is None
    assert rm.type_mask(np.array([0, 1, 2]), ["fluid"]).tolist() == [True, False, False]
    g = rm.gauges_dict(np.array([0.1, 0.2]), ["A", "B"])
    assert g["layout"]["dim"] == [{"label": "A,B", "size": 2, "stride": 2}]
    assert rm.topic_names(Ros2Params(topic_prefix="tank/")) == {
        "gauges": "/tank/gauges", "particles": "/tank/particles", "clock": "/clock"}


def test_cloud_schedule():
    due = rm.CloudSchedule(0.03)
    assert [due.due(i * 0.01) for i in range(7)] == [True, False, False, True, False, False, True]


def test_ros2_sink_params_defaults_and_drop_policy():
    sink = Ros2Sink(Ros2Params())
    assert sink.drop_policy == "drop_oldest" and sink.queue_size == 4  # read by SinkHost
    q = sink.params.qos
    assert (q.particles.reliability, q.particles.depth) == ("reliable", 2)
    assert q.gauges.depth >= 10 and q.clock.reliability == "reliable"
    with pytest.raises(ValueError):
        Ros2Params(unknown_key=1)


def test_sinks_pass_the_registry_checks():
    """Each built-in sink module registers its class under its name (re-registering
    the same class is a no-op that still runs the checks)."""
    from mpsframe.sinks.mcap_sink import McapSink
    from mpsframe.sinks.registry import SINKS
    from mpsframe.sinks.rerun_sink import RerunSink
    from mpsframe.sinks.vtk import VtkSink

    for cls, name in ((Ros2Sink, "ros2"), (McapSink, "mcap"), (RerunSink, "rerun"), (VtkSink, "vtk")):
        assert cls.name == name and SINKS.register(cls) is cls
        assert cls.Params().model_dump()  # every key has a default


@pytest.mark.parametrize("prefix, gauges", [("/mpsframe", "/mpsframe/gauges"), ("/flume/run1/", "/flume/run1/gauges"),
                                            ("/", "/gauges"), ("lab_2", "/lab_2/gauges")])
def test_a_topic_prefix_of_ros_names_gives_its_topics(prefix, gauges):
    assert rm.topic_names(Ros2Params(topic_prefix=prefix))["gauges"] == gauges


@pytest.mark.parametrize("prefix", ["/my run", "/1abc", "a//b", "/flume-1", "/ü"])
def test_a_topic_prefix_ros_2_would_refuse_is_refused_with_the_params(prefix):
    with pytest.raises(ValueError, match="is not a ROS 2 topic prefix"):
        Ros2Params(topic_prefix=prefix)
