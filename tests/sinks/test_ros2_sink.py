"""The ros2 sink, received by a subscriber in another process."""
from __future__ import annotations

import numpy as np
import pytest

from mpsframe.sinks.ros2 import Ros2Params, Ros2Sink, ros_unavailable_reason

import _synth as S

REASON = ros_unavailable_reason()
pytestmark = pytest.mark.skipif(REASON is not None, reason=f"ROS 2 unavailable: {REASON}")


@pytest.mark.parametrize("dim", [2, 3])
def test_subscriber_receives_gauges_cloud_and_clock(listener, tmp_path, dim):
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import PointCloud2
    from std_msgs.msg import Float32MultiArray

    from mpsframe.sinks import ros_messages as rm

    n, n_frames = 3000, 8
    lst = listener({
        "/sim/gauges": (rm.FLOAT32_MULTI_ARRAY, n_frames),
        "/sim/particles": (rm.POINTCLOUD2, n_frames // 2),  # cloud every 2nd frame
        "/clock": (rm.CLOCK, n_frames),
    })
    params = Ros2Params(topic_prefix="/sim", frame_id="tank", cloud_every_s=2 * S.DT, drop_policy="block",
                        wait_for_subscribers_s=15, qos={"particles": {"depth": 10}})
    sink = Ros2Sink(params)
    frames = [S.frame(i, n, dim) for i in range(n_frames)]
    host = S.drive(sink, S.run_info(tmp_path, dim, n), frames, pace_s=0.02)
    assert host.dropped == 0 and sink.published == {"gauges": n_frames, "particles": n_frames // 2, "clock": n_frames}

    res = lst.result()
    assert not res["timed_out"], "listener did not get every message"
    by_topic: dict[str, list] = {}
    for topic, _, data in res["messages"]:
        by_topic.setdefault(topic, []).append(data)

    clocks = [deserialize_message(b, Clock).clock for b in by_topic["/clock"]]
    clock_t = [c.sec + c.nanosec * 1e-9 for c in clocks]
    assert np.allclose(clock_t, [f.t for f in frames], atol=1e-9)
    assert np.all(np.diff(clock_t) > 0)

    gauges = [deserialize_message(b, Float32MultiArray) for b in by_topic["/sim/gauges"]]
    for g, fr in zip(gauges, frames):
        assert g.layout.dim[0].label == ",".join(S.GAUGES) and g.layout.dim[0].size == len(S.GAUGES)
        np.testing.assert_array_equal(np.array(g.data, np.float32), fr.fields["gauges"].astype(np.float32))

    clouds = [deserialize_message(b, PointCloud2) for b in by_topic["/sim/particles"]]
    by_time = {round(f.t, 6): f for f in frames}
    assert [round(rm.cloud_time(c), 6) for c in clouds] == [round(f.t, 6) for f in frames[::2]]
    for c in clouds:
        fr = by_time[round(rm.cloud_time(c), 6)]
        assert c.header.frame_id == "tank" and c.width == n and c.point_step == 32
        assert [f.name for f in c.fields] == ["x", "y", "z", "vx", "vy", "vz", "pressure", "type"]
        got = rm.decode_cloud(c)
        for name, want in S.expected_cloud(fr.fields).items():
            np.testing.assert_array_equal(got[name], want.astype(got[name].dtype), err_msg=name)


def test_a_stop_ends_the_wait_for_subscribers(tmp_path):
    """Ctrl-C on a run whose ros2 output waits for subscribers at its open: the run sat
    out the whole wait_for_subscribers_s (54 s of a 60 s wait) before it stopped."""
    import dataclasses
    import time

    asked = time.monotonic() + 0.5
    run = dataclasses.replace(S.run_info(tmp_path, 2, 10), stop_requested=lambda: time.monotonic() > asked)
    sink = Ros2Sink(Ros2Params(topic_prefix="/stop_wait", wait_for_subscribers_s=60.0))
    started = time.monotonic()
    S.drive(sink, run, [])
    assert 0.5 <= time.monotonic() - started < 20.0
