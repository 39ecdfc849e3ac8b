"""What a run shows while it goes: a tqdm bar over simulated time on a terminal, else a
status line every STATUS_EVERY_S of wall time with steps/s (overall and recent) and an ETA
at the recent rate (a 3D run from rest slows down as its flow develops: bend90 at the paper's
l0 makes 0.34 steps/s from rest and 0.24 once the water runs, with shorter steps)."""
from __future__ import annotations

import math
import os
import sys
import textwrap
import threading
import time
from collections import deque

from numba.core import event

STATUS_EVERY_S = 10.0  # wall seconds between status lines / summary.json refreshes
RECENT_S = 60.0  # wall seconds over which the status line's current rate is taken
SLOW_START_S = 15.0  # wall seconds without a finished first step before the run says why


def _rate(steps_per_s: float) -> str:
    """One decimal from 1 step/s up, two significant digits below (a 3D run at the paper's
    l0 makes 0.2-0.34 steps/s, which one decimal cannot tell apart)."""
    return f"{steps_per_s:.1f}" if not steps_per_s < 1.0 else f"{steps_per_s:.2g}"


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """tqdm bar over simulated time on a TTY, else a status line every ~10 s of wall time."""

    def __init__(self, t0: float, t1: float, bar: bool, stream=None):
        self.t0, self.t1 = t0, t1
        self.stream = stream or sys.stderr
        self.bar = None
        self.wall0 = time.perf_counter()
        self._last_line = self.wall0
        self._last_post = 0.0
        self._shown = t0
        self._t_rate, self._steps_rate = t0, 0
        self._last: tuple[float, int] | None = None
        self._recent: deque[tuple[float, int, float]] = deque()  # (wall s, steps, t) of recent status lines
        if bar:
            from tqdm import tqdm

            self.bar = tqdm(total=t1 - t0, file=self.stream, unit="s", unit_scale=False, dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| t={n:.4f}/{total:.4f} s [{elapsed}<{remaining}{postfix}]")

    def start(self, t: float, steps: int) -> None:
        """Measure rates from here (call after the first step, which compiles)."""
        self.wall0 = self._last_line = time.perf_counter()
        self._t_rate, self._steps_rate = t, steps
        self._recent = deque([(self.wall0, steps, t)])

    def rates(self, t: float, steps: int) -> tuple[float, float]:
        """(steps per wall second, estimated wall seconds left)."""
        el = max(time.perf_counter() - self.wall0, 1e-9)
        sim_rate = (t - self._t_rate) / el
        eta = (self.t1 - t) / sim_rate if sim_rate > 0 else math.inf
        return (steps - self._steps_rate) / el, eta

    def recent_rate(self, now: float, steps: int, t: float) -> tuple[float, float, float]:
        """(steps per wall second over about the last RECENT_S, the seconds it spans, the
        estimated wall seconds left at that window's rate of simulated time): the average
        since the start hides a run that has sped up or slowed down."""
        self._recent.append((now, steps, t))
        while len(self._recent) > 2 and now - self._recent[1][0] >= RECENT_S:
            self._recent.popleft()
        w0, s0, t_w0 = self._recent[0]
        span = now - w0
        if not span > 0:
            return math.nan, span, math.inf
        sim_rate = (t - t_w0) / span
        return (steps - s0) / span, span, ((self.t1 - t) / sim_rate if sim_rate > 0 else math.inf)

    def update(self, t: float, steps: int) -> bool:
        """Advance; True when a status line was due (the caller may refresh files)."""
        now = time.perf_counter()
        self._last = (t, steps)
        if self.bar is not None:
            if now - self._last_post > 0.5:
                self._last_post = now
                self.bar.set_postfix_str(self._postfix(t, steps), refresh=False)
            self.bar.update(min(t, self.t1) - self._shown)
            self._shown = min(t, self.t1)
        if now - self._last_line >= STATUS_EVERY_S:
            self._last_line = now
            if self.bar is None:
                sps, eta = self.rates(t, steps)
                recent, span, eta_recent = self.recent_rate(now, steps, t)
                frac = (t - self.t0) / (self.t1 - self.t0)
                now_part = ""
                if now - self.wall0 > 1.5 * span:  # the window is not the whole run: say it and go by it
                    now_part, eta = f" ({_rate(recent)} in the last {span:.0f} s)", eta_recent
                print(f"mpsframe: t = {t:.4f} of {self.t1:.4f} s ({100 * frac:.1f}%), step {steps}, "
                      f"{_rate(sps)} steps/s{now_part}, ETA {_hms(eta)}", file=self.stream, flush=True)
            return True
        return False

    def _postfix(self, t: float, steps: int) -> str:
        sps = self.rates(t, steps)[0] if steps > self._steps_rate else math.nan
        return f"step {steps}, {_rate(sps)} steps/s"

    def close(self) -> None:
        if self.bar is not None:
            if self._last is not None:
                self.bar.set_postfix_str(self._postfix(*self._last), refresh=True)
            self.bar.close()
            self.bar = None


class _Compiles(event.Listener):
    """Counts the numba compilations that start (a kernel loaded from the cache is none)."""

    def __init__(self):
        self.started = 0

    def on_start(self, ev) -> None:
        self.started += 1

    def on_end(self, ev) -> None:
        pass


class SlowStartNotice:
    """One line on ``stream`` when the first step has not ended SLOW_START_S after the run
    began, saying why: on a first run numba compiles the kernels, a minute or more in
    which the run would otherwise print nothing; with every kernel in numba's cache a
    large scene's build and first step take that long (bend90 at l0 = 0.01 m: 5 M
    particles; a warm start of bend90 at 0.02 m ends its first step in about 8 s)."""

    COMPILING = ("mpsframe: still starting: numba is compiling the kernels of this scene's stages, as on a first "
                 "run on this machine (a minute or two; later runs load them from its cache in seconds)")
    BUILDING = ("mpsframe: still starting: building the particles and taking the first step (numba has compiled "
                "nothing so far: its cache holds this scene's kernels)")

    def __init__(self, stream, after_s: float | None = None):
        self._timer = threading.Timer(SLOW_START_S if after_s is None else after_s, self._say, args=(stream,))
        self._timer.daemon = True
        self._said = False
        self._compiles = _Compiles()
        self._listening = False

    def _say(self, stream) -> None:
        from tqdm import tqdm

        self._said = True
        message = self.COMPILING if self._compiles.started else self.BUILDING
        # tqdm.write clears and redraws a bar on the stream (the first step runs under it)
        tqdm.write(textwrap.fill(message, width=100, break_long_words=False), file=stream)
        stream.flush()

    def start(self) -> "SlowStartNotice":
        event.register("numba:compile", self._compiles)
        self._listening = True
        self._timer.start()
        return self

    def cancel(self) -> bool:
        """Stop the timer (idempotent); True when the line was printed."""
        self._timer.cancel()
        if self._listening:
            event.unregister("numba:compile", self._compiles)
            self._listening = False
        return self._said


# columns below which a terminal shows no bar: tqdm draws nothing in a terminal of no
# width (`script`, `docker run -t` without a size), and the run showed nothing for hours
BAR_MIN_COLUMNS = 20


def isatty(stream) -> bool:
    """Whether ``stream`` is a terminal wide enough for the bar; otherwise the run prints
    status lines."""
    try:
        return bool(stream.isatty()) and os.get_terminal_size(stream.fileno()).columns >= BAR_MIN_COLUMNS
    except (AttributeError, ValueError, OSError):
        return False
