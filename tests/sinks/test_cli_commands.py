"""replay/export errors: one clear paragraph on stderr, non-zero exit, no traceback."""
from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from mpsframe.sinks.cli_commands import main, register_commands

from _procs import subprocess_env


def test_register_commands_sets_func():
    parser = argparse.ArgumentParser()
    register_commands(parser.add_subparsers(dest="command"))
    a = parser.parse_args(["replay", "x.mcap", "--rate", "2", "--topics", "/a", "/b"])
    assert callable(a.func) and a.rate == 2.0 and a.topics == ["/a", "/b"]
    b = parser.parse_args(["export", "x.mcap", "--rrd", "y.rrd"])
    assert callable(b.func) and str(b.rrd) == "y.rrd"
    for rate in ("-1", "nan", "inf"):  # nan and inf were taken, and replayed as if 0
        with pytest.raises(SystemExit):
            parser.parse_args(["replay", "x.mcap", "--rate", rate])


@pytest.mark.parametrize("out, needle", [
    (".", "the output {tmp} is a directory; name the file to write"),
    ("no/such/out.rrd", "the output's folder {tmp}/no/such does not exist"),
])
def test_export_refuses_an_output_it_cannot_write(tmp_path, capsys, out, needle):
    """An --rrd that is a folder, or inside a missing one: bad input (2) that names it,
    where it was a failure (1) with an errno text, or blamed on reading the recording."""
    import _synth as S
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    pytest.importorskip("mcap_ros2")
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 2, 10), [S.frame(0, 10, 2)])
    target = tmp_path if out == "." else tmp_path / out
    assert main(["export", str(tmp_path / "run.mcap"), "--rrd", str(target)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert needle.format(tmp=tmp_path) in err and "Traceback" not in err


def test_export_writes_over_no_recording_it_reads_and_no_file_of_the_run(tmp_path, capsys):
    """``--rrd run.mcap`` opened the recording for writing before reading it: the MCAP
    was lost and the export then said it was not one.  An existing file that is no
    earlier export (a run's CSV, the rerun output's run.rrd) was written over too."""
    import _synth as S
    from mpsframe.sinks.mcap_sink import McapParams, McapSink, recording_segments

    pytest.importorskip("mcap_ros2")
    pytest.importorskip("rerun")
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 2, 10), [S.frame(0, 10, 2)])
    recording = tmp_path / "run.mcap"
    kept = recording.read_bytes()
    for target in (recording, tmp_path / "." / "run.mcap"):
        for extra in ([], ["--overwrite"]):
            assert main(["export", str(tmp_path), "--rrd", str(target), *extra]) == 2
            err = " ".join(capsys.readouterr().err.split())
            assert "is the recording" in err and "it reads; writing it would destroy that recording" in err
            assert recording.read_bytes() == kept
    (tmp_path / "gauges.csv").write_text("t_s,g\n0,0.1\n")
    (tmp_path / "run.rrd").write_bytes(b"RRF2 the rerun output's own")
    for name in ("gauges.csv", "run.rrd"):
        before = (tmp_path / name).read_bytes()
        assert main(["export", str(recording), "--rrd", str(tmp_path / name)]) == 2
        assert "is there already and is not an earlier export" in " ".join(capsys.readouterr().err.split())
        assert (tmp_path / name).read_bytes() == before
    assert main(["export", str(recording), "--rrd", str(tmp_path / "run.rrd"), "--overwrite"]) == 0
    assert (tmp_path / "run.rrd").read_bytes()[:3] == b"RRF" and (tmp_path / "run.rrd").stat().st_size > 100
    for _ in range(2):  # an earlier export is replaced without asking
        assert main(["export", str(recording)]) == 0
    assert (tmp_path / "run.export.rrd").is_file() and recording_segments(tmp_path) == [recording]


@pytest.mark.parametrize("command", ["replay", "export"])
def test_missing_file(tmp_path, capsys, command):
    missing = tmp_path / "nope.mcap"
    assert main([command, str(missing)]) == 2  # bad input, as mpsframe run exits
    err = " ".join(capsys.readouterr().err.split())
    assert "no such file" in err and "Traceback" not in err


@pytest.mark.parametrize("command", ["replay", "export"])
def test_not_an_mcap(tmp_path, capsys, command):
    bad = tmp_path / "bad.mcap"
    bad.write_text("hello, not a recording\n")
    assert main([command, str(bad)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "not an MCAP file" in err and "Traceback" not in err


def test_replay_without_ros_says_how_to_install(tmp_path):
    """With rclpy hidden, replay explains the install instead of crashing."""
    import _synth as S
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    pytest.importorskip("mcap_ros2")
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 2, 10), [S.frame(0, 10, 2)])
    code = ("import sys; sys.modules['rclpy'] = None\n"
            "from mpsframe.sinks.cli_commands import main\n"
            f"sys.exit(main(['replay', {str(tmp_path / 'run.mcap')!r}]))\n")
    r = subprocess.run([sys.executable, "-c", code], env=subprocess_env(drop=("RMW_IMPLEMENTATION",)),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert ".[ros]" in r.stderr and "Traceback" not in r.stderr


def test_bad_rmw_is_refused_before_importing_rclpy(tmp_path):
    """A foreign RMW_IMPLEMENTATION must give SinkUnavailable, not exit(102)."""
    code = ("from mpsframe.sinks.ros2 import Ros2Sink\n"
            "from mpsframe.sinks.base import SinkUnavailable\n"
            "try:\n    Ros2Sink.check_available()\nexcept SinkUnavailable as e:\n    print('UNAVAILABLE', e)\n")
    r = subprocess.run([sys.executable, "-c", code], env=subprocess_env({"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "UNAVAILABLE" in r.stdout and "rmw_fastrtps_cpp" in r.stdout


def test_modules_import_without_optional_dependencies():
    """Every sink module imports with rclpy, mcap and rerun missing; check_available
    then names the extra to install."""
    code = (
        "import sys\n"
        "for m in ('rclpy', 'mcap', 'mcap_ros2', 'rerun', 'rosbags', 'std_msgs', 'sensor_msgs'):\n"
        "    sys.modules[m] = None\n"
        "import importlib.util\n"
        "real = importlib.util.find_spec\n"
        "importlib.util.find_spec = lambda n, *a: None if n.split('.')[0] in ('rclpy','mcap','mcap_ros2','rerun') else real(n, *a)\n"
        "from mpsframe.sinks.base import SinkUnavailable\n"
        "import mpsframe.sinks.replay, mpsframe.sinks.export, mpsframe.sinks.cli_commands, mpsframe.sinks.vtk\n"
        "from mpsframe.sinks.ros2 import Ros2Sink\n"
        "from mpsframe.sinks.mcap_sink import McapSink\n"
        "from mpsframe.sinks.rerun_sink import RerunSink\n"
        "for cls, extra in ((Ros2Sink, '.[ros]'), (McapSink, '.[record]'), (RerunSink, '.[record]')):\n"
        "    try:\n        cls.check_available()\n    except SinkUnavailable as e:\n"
        "        assert extra in str(e), e\n    else:\n        raise SystemExit(f'{cls.name} claims to be available')\n"
        "print('OK')\n")
    r = subprocess.run([sys.executable, "-c", code], env=subprocess_env(drop=("RMW_IMPLEMENTATION",)),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "OK" in r.stdout, r.stderr


@pytest.mark.parametrize("command", ["replay", "export"])
def test_a_directory_without_one_recording_is_refused(tmp_path, capsys, command):
    assert main([command, str(tmp_path)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "holds no .mcap recording; a run records one with an output of type mcap" in err  # how to get one
    for name in ("run.mcap", "other.mcap", "run.seg1.mcap"):
        (tmp_path / name).write_bytes(b"\x89MCAP0\r\n")
    assert main([command, str(tmp_path)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "several recordings (other.mcap, run.mcap); name the file(s)." in err and "Traceback" not in err


def test_a_run_directory_names_its_segments_in_order(tmp_path):
    from mpsframe.sinks.mcap_sink import recording_segments

    for name in ("run.seg10.mcap", "run.seg2.mcap", "run.mcap", "run.seg1.mcap", "gauges.csv", "run.rrd"):
        (tmp_path / name).write_bytes(b"\x89MCAP0\r\n")
    assert [p.name for p in recording_segments(tmp_path)] == ["run.mcap", "run.seg1.mcap", "run.seg2.mcap",
                                                              "run.seg10.mcap"]
    assert recording_segments([tmp_path / "run.seg2.mcap", tmp_path / "run.mcap"]) == [
        tmp_path / "run.seg2.mcap", tmp_path / "run.mcap"]  # files as named


def test_rerun_missing_under_python_3_10_says_which_python_it_needs(monkeypatch):
    """The record extra installs rerun-sdk from Python 3.11 only (its 0.41 wheels are
    cp311-abi3): under 3.10 the rerun sink says so, not just 'install the extra'."""
    from types import SimpleNamespace

    from mpsframe.sinks import rerun_sink
    from mpsframe.sinks.base import SinkUnavailable

    monkeypatch.setattr(rerun_sink.importlib.util, "find_spec", lambda name, *args: None)
    monkeypatch.setattr(rerun_sink, "sys", SimpleNamespace(version_info=(3, 10, 13)))
    monkeypatch.setattr(rerun_sink.platform, "python_version", lambda: "3.10.13")
    with pytest.raises(SinkUnavailable, match=r"needs Python 3\.11 or later, and this is Python 3\.10\.13"):
        rerun_sink.RerunSink.check_available()
    monkeypatch.setattr(rerun_sink, "sys", SimpleNamespace(version_info=(3, 12, 1)))
    with pytest.raises(SinkUnavailable) as missing:
        rerun_sink.RerunSink.check_available()
    assert "3.11" not in str(missing.value) and "pip install -e '.[record]'" in str(missing.value)


def test_a_closed_pipe_is_left_to_the_command_line(tmp_path, monkeypatch):
    """`mpsframe export RUN | head`: the closing line met the closed pipe after the file
    was written, and the export said "[Errno 32] Broken pipe", exit 1; mpsframe.cli ends
    such a command quietly (141, tests/report/test_report_cli.py)."""
    import _synth as S
    from mpsframe.sinks import cli_commands
    from mpsframe.sinks.mcap_sink import McapParams, McapSink

    pytest.importorskip("mcap_ros2")
    pytest.importorskip("rerun")
    S.drive(McapSink(McapParams()), S.run_info(tmp_path, 2, 10), [S.frame(0, 10, 2)])

    def closed(*args, file=None, **kwargs):  # stdout's reader has gone; stderr is there
        if file is None:
            raise BrokenPipeError(32, "Broken pipe")
        print(*args, file=file, **kwargs)

    monkeypatch.setattr(cli_commands, "print", closed, raising=False)
    with pytest.raises(BrokenPipeError):
        main(["export", str(tmp_path / "run.mcap")])
    assert (tmp_path / "run.export.rrd").stat().st_size > 0
