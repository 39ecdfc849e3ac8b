"""Fixtures of the sink tests: an isolated ROS 2 environment and subprocess helpers.

Every process that starts rclpy runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, its
own ROS_DOMAIN_ID and a temporary ROS_LOG_DIR, so no traffic leaves loopback and
parallel runs do not cross-talk.  Fast DDS shared-memory segments left in /dev/shm
are removed at teardown (``fastdds shm clean``).
"""
from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # the _synth/_procs helpers, in either pytest import mode
    sys.path.insert(0, str(HERE))

from _procs import subprocess_env  # noqa: E402

_ids = itertools.count()


def _domain_id() -> int:
    """1..200, and under pytest-xdist a residue modulo the worker count that is each
    worker's own, so that two workers' tests never share a domain."""
    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)
    return 1 + workers * ((os.getpid() * 37 + next(_ids) * 11) % (200 // workers)) + worker


def _shm_clean() -> None:
    tool = Path(sys.executable).parent / "fastdds"
    if tool.exists():
        subprocess.run([str(tool), "shm", "clean"], capture_output=True, timeout=30)


@pytest.fixture
def ros_env(monkeypatch, tmp_path):
    """Isolates ROS 2 for one test: sets the variables here (in-process rclpy) and
    returns them for child processes."""
    env = {
        "ROS_DOMAIN_ID": str(_domain_id()),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "ROS_LOG_DIR": str(tmp_path / "ros_log"),
    }
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    yield env
    _shm_clean()


class Listener:
    """A ROS 2 subscriber in a separate process (see _ros_listener.py)."""

    def __init__(self, env: dict[str, str], out: Path, topics: dict[str, tuple[str, int]], timeout_s: float = 30):
        self.out = out
        args = [f"{t}={typ}={n}" for t, (typ, n) in topics.items()]
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "_ros_listener.py"), str(out), str(timeout_s), *args],
            env=subprocess_env(env), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        line = self.proc.stdout.readline()
        if "READY" not in line:
            self.proc.kill()
            raise RuntimeError(f"listener did not start: {line!r} {self.proc.stderr.read()}")

    def result(self, timeout_s: float = 60) -> dict:
        import pickle

        try:
            self.proc.wait(timeout=timeout_s)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
        assert self.proc.returncode == 0, self.proc.stderr.read()
        with open(self.out, "rb") as fh:
            return pickle.load(fh)

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture
def listener(ros_env, tmp_path):
    """``start(topics, timeout_s)`` -> a running :class:`Listener`; killed at teardown."""
    started: list[Listener] = []

    def start(topics, timeout_s: float = 30) -> Listener:
        lst = Listener(ros_env, tmp_path / f"listener{len(started)}.pkl", topics, timeout_s)
        started.append(lst)
        return lst

    yield start
    for lst in started:
        lst.kill()
