"""What a run shows while it goes (mpsframe/assembly/progress.py): the status line's
rates and the tqdm bar."""
from __future__ import annotations

import io
import time

import pytest

import mpsframe.assembly.progress as progress_module
from mpsframe.assembly.progress import Progress


def _status_lines(monkeypatch, seconds, steps_in_second, sim_time):
    """The status lines of a run without a terminal whose clock is faked: it makes
    ``steps_in_second(s)`` steps in second s, for ``seconds`` seconds, and has reached
    ``sim_time(second, steps)`` of simulated time (s) by then."""
    clock = [0.0]
    monkeypatch.setattr(progress_module.time, "perf_counter", lambda: clock[0])
    buf = io.StringIO()
    progress = Progress(0.0, 100.0, False, buf)
    progress.start(0.0, 0)
    steps = 0
    for second in range(1, seconds + 1):
        clock[0] = float(second)
        steps += steps_in_second(second)
        progress.update(sim_time(second, steps), steps)
    return buf.getvalue().splitlines()


def _last_status_line(monkeypatch, seconds, steps_in_second, t_per_second):
    """The last line, with simulated time advancing t_per_second (s) a wall second."""
    return _status_lines(monkeypatch, seconds, steps_in_second, lambda second, steps: second * t_per_second)[-1]


def test_status_line_shows_the_recent_rate_of_a_run_that_slowed_down(monkeypatch):
    # 10 steps/s for 200 s, then 1 step/s
    last = _last_status_line(monkeypatch, 300, lambda s: 10 if s <= 200 else 1, 0.1)
    # the average since the start is 2,100 / 300 s = 7 steps/s; the last minute ran 1
    assert "7.0 steps/s (1.0 in the last 60 s)" in last, last


def test_status_line_gives_two_digits_of_a_rate_below_one_step_per_second(monkeypatch):
    # a step every 3 s, from 100 s on every 4 s: bend90's rates at the paper's l0
    last = _last_status_line(monkeypatch, 200, lambda s: (s % 3 == 0) if s <= 100 else (s % 4 == 0), 0.001)
    # 58 steps in 200 s, 15 in the last 60 s; one decimal would say 0.3 for both
    assert "0.29 steps/s (0.25 in the last 60 s)" in last, last


def _lines_of_steps(monkeypatch, seconds, steps_in_second, dt):
    """The lines, with simulated time advancing dt (s) a step."""
    return _status_lines(monkeypatch, seconds, steps_in_second, lambda second, steps: steps * dt)


def test_eta_goes_by_the_recent_rate_of_a_run_that_slowed_down(monkeypatch):
    # 10 steps of 0.01 s a second for 200 s, then 1: t = 21 s of 100 at 300 s
    lines = _lines_of_steps(monkeypatch, 300, lambda s: 10 if s <= 200 else 1, 0.01)
    # the last minute advanced 0.01 s of simulated time a second: 79 s left take 7,900 s;
    # the average since the start (0.07 s a second) would say 1,129 s
    assert "ETA 2:11:40" in lines[-1], lines[-1]
    # while the window still spans the whole run, the ETA is the average's: at 10 s,
    # 1 s of 100 done at 0.1 s a second
    assert "ETA 0:16:30" in lines[0] and "in the last" not in lines[0], lines[0]


def test_eta_of_a_steady_run_is_the_same_by_either_rate(monkeypatch):
    lines = _lines_of_steps(monkeypatch, 300, lambda s: 4, 0.01)
    # 12 s of 100 done at 0.04 s a second: 2,200 s left
    assert "ETA 0:36:40" in lines[-1] and "(4.0 in the last 60 s)" in lines[-1], lines[-1]


def test_progress_bar_on_a_stream():
    buf = io.StringIO()
    bar = Progress(0.0, 1.0, True, buf)
    bar.start(0.1, 1)
    bar.update(0.5, 5)
    bar.close()
    assert "t=0.5000/1.0000 s" in buf.getvalue()


def test_a_slow_start_says_why_once(monkeypatch, tmp_path, mps):
    """A run whose first step has not ended SLOW_START_S after it began prints one line
    saying why; a start faster than that prints none."""
    from mpsframe.assembly import rundir
    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.assembly.run import run_simulation
    from mpsframe.assembly.progress import SlowStartNotice

    from mpsframe.assembly import run as run_module

    build = run_module.build_simulation

    def slow_build(res):  # a start that takes 0.3 s at least, as a compiling one takes a minute
        time.sleep(0.3)
        return build(res)

    monkeypatch.setattr(run_module, "build_simulation", slow_build)
    scene = mps.write_scene(tmp_path / "tiny.yaml")
    for after_s, expected in ((0.05, 1), (600.0, 0)):
        monkeypatch.setattr(progress_module, "SLOW_START_S", after_s)
        buf = io.StringIO()
        out = rundir.create_run_dir(tmp_path / f"after_{after_s:g}")
        run_simulation(resolve_file(scene, []), out, progress=False, max_steps=2, stream=buf)
        assert buf.getvalue().count("mpsframe: still starting: ") == expected, buf.getvalue()


def test_the_notice_is_not_printed_once_cancelled():
    from mpsframe.assembly.progress import SlowStartNotice

    buf = io.StringIO()
    notice = SlowStartNotice(buf, after_s=0.05).start()
    assert notice.cancel() is False
    time.sleep(0.2)
    assert buf.getvalue() == ""
    said = SlowStartNotice(buf, after_s=0.0).start()
    time.sleep(0.2)
    assert said.cancel() is True and buf.getvalue().count("still starting") == 1


def test_the_notice_says_whether_numba_is_compiling():
    """With every kernel in numba's cache a slow start is the build and the first step,
    and the notice said numba was compiling all the same (bend90 at l0 = 0.01 m)."""
    from numba import njit

    from mpsframe.assembly.progress import SlowStartNotice

    for compiles, expected in ((False, "numba has compiled nothing so far"), (True, "numba is compiling the kernels")):
        buf = io.StringIO()
        notice = SlowStartNotice(buf, after_s=0.5).start()
        if compiles:
            njit(lambda a: a + 1)(1)  # a fresh function: compiled, not loaded from the cache
        time.sleep(1.0)
        assert notice.cancel() is True
        assert expected in " ".join(buf.getvalue().split()), buf.getvalue()


def test_a_run_goes_on_when_the_reader_of_its_status_lines_goes(tmp_path, mps, monkeypatch):
    """`mpsframe run ... 2>&1 | head -1`: the first status line after head had gone met
    the closed pipe, and the run was marked failed ("writing the run directory failed
    after step 424: Broken pipe"). It completes now, and writes nothing more there."""
    from mpsframe.assembly import progress as progress_module
    from mpsframe.assembly import rundir
    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.assembly.run import run_simulation

    class ClosedPipe(io.StringIO):
        def write(self, text):
            if self.getvalue():  # a first line goes through, as head reads it
                raise BrokenPipeError(32, "Broken pipe")
            return super().write(text)

    monkeypatch.setattr(progress_module, "STATUS_EVERY_S", 0.0)  # a status line every step
    stream = ClosedPipe()
    out = rundir.create_run_dir(tmp_path / "run")
    summary = run_simulation(resolve_file(mps.write_scene(tmp_path / "tiny.yaml"), []), out, progress=False,
                             stream=stream)
    assert summary["status"] == "completed" and summary["steps"] >= 3 and stream.getvalue().count("mpsframe: t = ") == 1
    assert rundir.read_summary(out)["status"] == "completed"


@pytest.mark.parametrize("columns, bar", [(100, True), (0, False)])
def test_a_terminal_of_no_width_gets_status_lines(columns, bar):
    """A pseudo-terminal without a size (`script`, `docker run -t`): tqdm drew nothing
    in it and, as the bar stands in for the status lines, the run showed nothing at all."""
    import fcntl
    import os
    import pty
    import struct
    import termios

    from mpsframe.assembly.progress import isatty

    leader, follower = pty.openpty()
    try:
        fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
        with os.fdopen(os.dup(follower), "w") as terminal:
            assert isatty(terminal) is bar
    finally:
        os.close(leader)
        os.close(follower)
    assert isatty(io.StringIO()) is False
