"""The ROS 2 domains the sink tests' fixture hands out (tests/sinks/conftest.py): within
ROS's 1..232, and never the same for two pytest-xdist workers, so that two tests that
run at once on different workers cannot hear each other's topics."""
from __future__ import annotations

import pytest


def _domain_id(config):
    """The fixture module's function as pytest holds it (conftest modules share one name
    in sys.modules)."""
    return next(m for m in config.pluginmanager.get_plugins() if hasattr(m, "_domain_id")
                and hasattr(m, "ros_env"))._domain_id


@pytest.mark.parametrize("workers", [2, 4, 8])
def test_workers_draw_disjoint_domains(pytestconfig, monkeypatch, workers):
    domain_id = _domain_id(pytestconfig)
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", str(workers))
    drawn = {}
    for worker in range(workers):
        monkeypatch.setenv("PYTEST_XDIST_WORKER", f"gw{worker}")
        drawn[worker] = {domain_id() for _ in range(300)}
    for worker, ids in drawn.items():
        assert all(1 <= i <= 200 for i in ids)
        assert {(i - 1) % workers for i in ids} == {worker}


def test_one_process_draws_from_the_whole_range(pytestconfig, monkeypatch):
    domain_id = _domain_id(pytestconfig)
    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)  # no xdist
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)
    ids = {domain_id() for _ in range(400)}
    assert all(1 <= i <= 200 for i in ids) and len(ids) > 100


def test_ros_env_keeps_discovery_on_loopback(ros_env):
    assert ros_env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert 1 <= int(ros_env["ROS_DOMAIN_ID"]) <= 200


@pytest.mark.parametrize("value, expected", [("", None), ("0", 0), (" 42 ", 42), ("232", 232)])
def test_a_domain_id_from_the_environment_is_read(monkeypatch, value, expected):
    from mpsframe.sinks.ros2 import domain_id_from_environment

    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    assert domain_id_from_environment() == expected


@pytest.mark.parametrize("value", ["233", "300", "-1", "abc", "1.5"])
def test_a_domain_id_from_the_environment_out_of_range_is_named(monkeypatch, value):
    """ROS_DOMAIN_ID=300 printed Fast DDS port errors at a replay and failed it as if the
    recording were unreadable; ROS_DOMAIN_ID=-1 failed it the same way."""
    from mpsframe.sinks.ros2 import domain_id_from_environment

    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    with pytest.raises(ValueError, match=f"ROS_DOMAIN_ID='{value}' in the environment is not a ROS 2 domain id"):
        domain_id_from_environment()


@pytest.mark.parametrize("flag, value, needle", [
    ("--domain-id", "300", "must be a ROS 2 domain id, a whole number from 0 to 232"),
    ("--domain-id", "-1", "must be a ROS 2 domain id"),
    ("--depth", "0", "must be a whole number >= 1"),
    ("--depth", "-3", "must be a whole number >= 1"),
    ("--depth", "x", "must be a whole number, not 'x'"),
])
def test_replay_refuses_a_domain_or_depth_ros_cannot_take(tmp_path, capsys, flag, value, needle):
    """Refused by the argument parser, before any ROS context: --depth -3 failed in rcl's
    publisher and --domain-id -1 in rclpy.init, each blamed on the recording (exit 1)."""
    from mpsframe import cli

    with pytest.raises(SystemExit) as stop:
        cli.main(["replay", str(tmp_path / "run.mcap"), flag, value])
    assert stop.value.code == 2
    assert needle in capsys.readouterr().err
