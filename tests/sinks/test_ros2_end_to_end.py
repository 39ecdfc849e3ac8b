"""`mpsframe run` publishing on ROS 2, received by a subscriber in another process: the
decoded cloud, gauges, gauge velocities, discharges and inflows equal the solver's own
arrays at the same simulation time (the run's npz snapshots and CSV series), and /clock
advances."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import inflow_scenes

from mpsframe.sinks.ros2 import ros_unavailable_reason

from _procs import subprocess_env

REASON = ros_unavailable_reason()
pytestmark = pytest.mark.skipif(REASON is not None, reason=f"ROS 2 unavailable: {REASON}")
REPO = Path(__file__).resolve().parents[2]


def _run_and_receive(config: Path, out: Path, ros_env, lst) -> dict[str, list[bytes]]:
    """``mpsframe run config --out out`` in another process; the serialized messages the
    listener ``lst`` received, by topic, once it has all it waits for."""
    proc = subprocess.run([sys.executable, "-m", "mpsframe.cli", "run", str(config), "--out", str(out),
                           "--no-progress"], cwd=REPO, env=subprocess_env(ros_env), capture_output=True, text=True,
                          timeout=180)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    res = lst.result(timeout_s=120)
    assert not res["timed_out"], "the subscriber did not receive every message"
    by_topic: dict[str, list] = {}
    for topic, _, data in res["messages"]:
        by_topic.setdefault(topic, []).append(data)
    return by_topic


def test_run_publishes_the_solver_arrays(listener, ros_env, tmp_path):
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import PointCloud2
    from std_msgs.msg import Float32MultiArray

    from mpsframe.sinks import ros_messages as rm

    n_frames = 6  # t = 0, 0.01, ..., 0.05
    lst = listener({
        "/mpsframe/gauges": (rm.FLOAT32_MULTI_ARRAY, n_frames),
        "/mpsframe/particles": (rm.POINTCLOUD2, n_frames),
        "/mpsframe/gauge_velocity": (rm.FLOAT32_MULTI_ARRAY, n_frames),
        "/mpsframe/discharges": (rm.FLOAT32_MULTI_ARRAY, n_frames),
        "/mpsframe/pressures": (rm.FLOAT32_MULTI_ARRAY, n_frames),
        "/clock": (rm.CLOCK, n_frames),
    }, timeout_s=90)
    cfg = {
        "scene": {
            "name": "ros", "dimension": 2,
            "domain": {"min": [0.0, 0.0], "max": [0.5, 1.0]},
            "fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.3]}],
            "solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]}],
            "gauges": [{"name": "mid", "position": [0.25]}, {"name": "left", "position": [0.1]}],
            "sections": [{"name": "middle", "position": [0.25]}],
            "probes": [{"name": "bed", "position": [0.25, 0.0]}, {"name": "wall", "position": [0.0, 0.1]}],
        },
        "numerics": {"l0": 0.05, "dt": 0.002},
        "run": {"end_time": 0.05, "gauge_interval": 0.01, "progress": False},
        "outputs": [
            {"type": "ros2", "every_s": 0.01, "wait_for_subscribers_s": 20, "drop_policy": "block",
             "gauge_velocity": ["depth_mean"], "discharge": True, "pressures": True},
            {"type": "snapshots_npz", "every_s": 0.01},
            {"type": "gauge_velocity_csv", "every_s": 0.01, "digits": 9},
            {"type": "discharge_csv", "every_s": 0.01, "digits": 9},
            {"type": "pressures_csv", "every_s": 0.01, "digits": 9},
        ],
    }
    path = tmp_path / "ros.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    by_topic = _run_and_receive(path, out, ros_env, lst)

    clock = [deserialize_message(b, Clock).clock for b in by_topic["/clock"]]
    clock_t = np.array([c.sec + c.nanosec * 1e-9 for c in clock])
    assert np.all(np.diff(clock_t) > 0) and clock_t[-1] == pytest.approx(0.05)

    snapshots = {}
    with open(out / "snapshots" / "index.csv") as fh:
        for row in csv.DictReader(fh):
            snapshots[round(float(row["t_s"]), 6)] = np.load(out / "snapshots" / row["file"])
    clouds = [deserialize_message(b, PointCloud2) for b in by_topic["/mpsframe/particles"]]
    assert len(clouds) == n_frames
    for c in clouds:
        snap = snapshots[round(rm.cloud_time(c), 6)]
        got = rm.decode_cloud(c)
        np.testing.assert_array_equal(got["x"], snap["x"][:, 0].astype(np.float32))
        np.testing.assert_array_equal(got["y"], snap["x"][:, 1].astype(np.float32))  # 2D: (x, vertical, 0)
        np.testing.assert_array_equal(got["z"], np.zeros(len(snap["x"]), np.float32))
        np.testing.assert_array_equal(got["vy"], snap["v"][:, 1].astype(np.float32))
        np.testing.assert_array_equal(got["pressure"], snap["p"].astype(np.float32))
        np.testing.assert_array_equal(got["type"], snap["type"].astype(got["type"].dtype))
    assert any(np.abs(rm.decode_cloud(c)["pressure"]).max() > 0 for c in clouds)  # a real pressure field

    with open(out / "gauges.csv") as fh:
        rows = {round(float(r["t_s"]), 6): r for r in csv.DictReader(fh)}
    gauges = [deserialize_message(b, Float32MultiArray) for b in by_topic["/mpsframe/gauges"]]
    for g, t in zip(gauges, clock_t):
        row = rows[round(float(t), 6)]
        assert g.layout.dim[0].label == "mid,left"
        np.testing.assert_allclose(g.data, [float(row["mid"]), float(row["left"])], rtol=1e-6)

    with open(out / "gauge_velocity.csv") as fh:
        rows = {round(float(r["t_s"]), 6): r for r in csv.DictReader(fh)}
    velocities = [deserialize_message(b, Float32MultiArray) for b in by_topic["/mpsframe/gauge_velocity"]]
    assert len(velocities) == n_frames
    for msg, t in zip(velocities, clock_t):
        row = rows[round(float(t), 6)]
        names, u = rm.decode_gauge_velocity(msg)
        assert names == ["mid", "left"] and u.shape == (2, 1)  # 2D: u only
        np.testing.assert_allclose(u[:, 0], [float(row["mid_u_mps"]), float(row["left_u_mps"])], rtol=1e-6, atol=1e-9)
    assert any(np.abs(rm.decode_gauge_velocity(m)[1]).max() > 0 for m in velocities[1:])  # measured, not zeros

    for topic, file, columns in (("/mpsframe/discharges", "discharge.csv", ["middle_q_m2ps"]),
                                 ("/mpsframe/pressures", "pressures.csv", ["bed_p_Pa", "wall_p_Pa"])):
        with open(out / file) as fh:
            rows = {round(float(r["t_s"]), 6): r for r in csv.DictReader(fh)}
        msgs = [deserialize_message(b, Float32MultiArray) for b in by_topic[topic]]
        assert len(msgs) == n_frames
        for msg, t in zip(msgs, clock_t):
            assert rm.gauge_names_of(msg) == [c.rsplit("_", 2)[0] for c in columns]  # the sites' names
            np.testing.assert_allclose(msg.data, [float(rows[round(float(t), 6)][c]) for c in columns],
                                       rtol=1e-6, atol=1e-9)
    pressures = [deserialize_message(b, Float32MultiArray) for b in by_topic["/mpsframe/pressures"]]
    assert pressures[-1].data[0] > 2000.0  # 0.3 m of water on the bed: about rho g 0.275 m


def test_run_publishes_each_inflows_discharge_and_volume(listener, ros_env, tmp_path):
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float32MultiArray

    from mpsframe.sinks import ros_messages as rm

    n_frames = 11  # t = 0, 0.02, ..., 0.2
    lst = listener({"/mpsframe/inflows": (rm.FLOAT32_MULTI_ARRAY, n_frames),  # the sink waits for all its topics
                    "/mpsframe/particles": (rm.POINTCLOUD2, n_frames)}, timeout_s=90)
    cfg = inflow_scenes.channel(2, 0.025, velocity=0.5, end_time=0.2)
    cfg["outputs"] = [{"type": "ros2", "every_s": 0.02, "wait_for_subscribers_s": 20, "drop_policy": "block",
                       "inflows": True, "clock": False},
                      {"type": "inflow_csv", "every_s": 0.02, "digits": 9}]
    path = inflow_scenes.write(tmp_path / "inflow.yaml", cfg)
    out = tmp_path / "run"
    msgs = [deserialize_message(data, Float32MultiArray)
            for data in _run_and_receive(path, out, ros_env, lst)["/mpsframe/inflows"]]
    with open(out / "inflows.csv") as fh:
        rows = [[float(c) for c in r] for r in list(csv.reader(fh))[1:]]
    assert len(msgs) == len(rows) == n_frames
    for msg, row in zip(msgs, rows):
        names, columns, values = rm.decode_table(msg)
        assert (names, columns) == (["inlet"], ["discharge", "volume", "depth"])
        np.testing.assert_allclose(values[0], row[1:], rtol=1e-6, atol=1e-12)
        assert values[0, 0] == pytest.approx(0.5 * 0.1, rel=1e-6)  # 0.5 m/s through the 0.1 m face
        assert values[0, 2] == pytest.approx(0.1, rel=1e-6)  # the whole face: 4 rows of 0.025 m
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sinks"]["ros2"]["outputs"] == ["ROS 2 topics /mpsframe/particles, /mpsframe/inflows"]  # no gauges
    volumes = [rm.decode_table(m)[2][0, 1] for m in msgs]
    assert volumes[0] == 0.0 and volumes[-1] == pytest.approx(0.01, rel=1e-6)  # 0.05 m^2/s for 0.2 s: 4 layers
