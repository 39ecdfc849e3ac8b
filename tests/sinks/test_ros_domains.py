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
