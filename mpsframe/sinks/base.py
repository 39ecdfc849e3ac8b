"""The sink interface: what the solver hands to outputs, and when.

A sink declares the fields it wants and a schedule; the solver builds a read-only
:class:`Frame` only when some sink is due (DESIGN §5) and hands it over.  Sinks never
import the numerical core or numba: they see numpy arrays and plain metadata only.

Field vocabulary of a frame (units SI):

==========  ===========  =====  ==========================================
name        shape        unit   meaning
==========  ===========  =====  ==========================================
``x``       (N, D) f8    m      particle positions
``v``       (N, D) f8    m/s    particle velocities
``p``       (N,) f8      Pa     pressure
``n``       (N,) f8      1      particle number density (SPEC eq. 5)
``type``    (N,) i1      -      0 fluid, 1 wall, 2 dummy
``surface`` (N,) bool    -      free-surface flag of the last step
``gauges``  (G,) f8      m      water depth at each gauge (SPEC §4)
``gauge_velocity``  (G, D-1) f8  m/s  depth-averaged plan velocity at each gauge
``gauge_surface_velocity``  (G, D-1) f8  m/s  the same over the top SURFACE_LAYER_L0 l0
``discharges``  (S,) f8  m^(D-1)·m/s  volume flux through each cross-section (m²/s per
            unit width in 2D, m³/s in 3D; mpsframe/core/sections.py)
``pressures``  (P,) f8  Pa  pressure at each probe point (scene.probes;
            mpsframe/core/probes.py), 0 where no fluid is within its radius
``inflows``  (I, 3) f8  -  per inflow (scene.inflows): the discharge it feeds now
            (m²/s per unit width in 2D, m³/s in 3D), the volume that has entered
            through its face since the run's start (m² per unit width in 2D, m³ in 3D),
            and the depth (m) of the rows it enters through now (the face's, or a
            critical entry's; mpsframe/assembly/inflows.py)
==========  ===========  =====  ==========================================

The gauge fields use the depth's window (mpsframe/core/gauges.py); a velocity is nan
where no fluid is under the gauge.
"""
from __future__ import annotations

import math
import queue
import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, Callable, ClassVar, Mapping

import numpy as np
from pydantic import Field, model_validator

from mpsframe.atomic_files import write_text_atomic
from mpsframe.config.strict import Strict

FIELD_NAMES = ("x", "v", "p", "n", "type", "surface", "gauges", "gauge_velocity", "gauge_surface_velocity",
               "discharges", "pressures", "inflows")
GAUGE_FIELDS = frozenset({"gauges", "gauge_velocity", "gauge_surface_velocity"})
SECTION_FIELDS = frozenset({"discharges"})
PROBE_FIELDS = frozenset({"pressures"})
INFLOW_FIELDS = frozenset({"inflows"})
#: the fields measured at frame time (not copies of the state): from the particles, and the inflows' record
MEASURED_FIELDS = GAUGE_FIELDS | SECTION_FIELDS | PROBE_FIELDS | INFLOW_FIELDS
#: names of the ``inflows`` field's two columns: the discharge fed now, the volume entered so far
INFLOW_COLUMNS = ("discharge", "volume", "depth")
#: thickness of the top layer a surface velocity averages over, in l0 (as the report's speed map)
SURFACE_LAYER_L0 = 1.5
#: the frame field of each layer a gauge velocity is averaged over (depth_mean: q / h)
VELOCITY_LAYER_FIELDS = MappingProxyType({"depth_mean": "gauge_velocity", "surface": "gauge_surface_velocity"})
#: names of a plan velocity's components: along x, along y (2D scenes have u only)
VELOCITY_COMPONENTS = ("u", "v")
PARTICLE_TYPE_NAMES = {0: "fluid", 1: "wall", 2: "dummy"}


@dataclass(frozen=True)
class Frame:
    """A read-only snapshot handed to sinks.

    ``t`` is the simulated time in s, ``step`` the step index; ``fields`` maps field
    names (see the module table) to read-only numpy arrays that the sink may keep.
    """

    t: float
    step: int
    fields: Mapping[str, np.ndarray]


@dataclass(frozen=True)
class RunInfo:
    """What a sink learns once, at ``open``.

    ``gauge_names`` label the ``gauges`` field, ``section_names`` the ``discharges``
    field, ``probe_names`` the ``pressures`` field, ``inflow_names`` the rows of ``inflows``; ``gauge_positions`` are plan positions
    (m, D-1 values each); ``gauge_references`` maps a gauge name to a measured
    ``(t_s, h_m)`` series when the scene names one, ``gauge_velocity_references`` a
    measured ``(t_s, uv)`` plan velocity (uv (n, 2), m/s); ``config`` is the resolved config
    as plain data; ``run_dir`` is where file sinks write.
    """

    run_dir: Path
    dim: int
    n_particles: int
    particle_counts: Mapping[str, int]
    gauge_names: tuple[str, ...]
    gauge_positions: tuple[tuple[float, ...], ...]
    config: Mapping[str, Any]
    gauge_references: Mapping[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    gauge_velocity_references: Mapping[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    section_names: tuple[str, ...] = ()
    probe_names: tuple[str, ...] = ()
    inflow_names: tuple[str, ...] = ()
    end_time: float = math.inf
    #: simulated time (s) a resumed run continues from; None for a fresh run
    resumed_at: float | None = None
    #: 0 for a fresh run, k for its k-th continuation (``mpsframe resume``)
    segment: int = 0
    #: whether the run has been asked to stop (Ctrl-C, SIGTERM): a sink that waits at its
    #: open (a ros2 output's wait_for_subscribers_s) stops waiting
    stop_requested: Callable[[], bool] = lambda: False

    def output_path(self, filename: str) -> Path:
        """``run_dir/filename``; in a continuation ``run_dir/<stem>.seg<k><suffix>``, so a
        sink that cannot append to its file starts a new one instead of overwriting it."""
        path = Path(self.run_dir) / filename
        if self.segment:
            path = path.with_name(f"{path.stem}.seg{self.segment}{path.suffix}")
        return path

    def earlier_output_paths(self, filename: str) -> list[Path]:
        """The files of ``filename`` that the earlier segments of a continued run wrote
        (those that exist), oldest first."""
        paths = [replace(self, segment=k).output_path(filename) for k in range(self.segment)]
        return [p for p in paths if p.is_file()]


class Schedule(Strict):
    """When a sink is due: every ``every_s`` of simulated time, every ``every_steps``
    steps, or every ``every_wall_s`` of wall-clock time (the first that applies)."""

    every_s: float | None = Field(None, gt=0, description="simulated-time interval, s")
    every_steps: int | None = Field(None, gt=0, description="step interval")
    every_wall_s: float | None = Field(None, gt=0, description="wall-clock interval, s")

    @model_validator(mode="after")
    def _one_at_most(self) -> "Schedule":
        given = [k for k in ("every_s", "every_steps", "every_wall_s") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"give one of every_s / every_steps / every_wall_s, not {given}")
        return self


class SinkParams(Schedule):
    """Base of every sink's parameter model: the schedule plus the sink's own keys."""


class Sink(ABC):
    """An output.  Subclasses set ``name``, ``Params`` and ``wants`` and implement
    ``open``/``write``/``close``.  ``write`` runs on the sink's own worker thread
    (see :class:`SinkHost`), so it may block on I/O without slowing the solver."""

    name: ClassVar[str]
    #: what messages call it, as a stage's ``kind`` ("the sink 'vtk' takes: ...")
    kind: ClassVar[str] = "sink"
    Params: ClassVar[type[SinkParams]] = SinkParams
    #: fields this sink reads; the solver copies only these
    wants: ClassVar[frozenset[str]] = frozenset()
    #: bound of the hand-over queue; when full, ``drop_policy`` decides
    queue_size: ClassVar[int] = 8
    #: "block" (never lose a frame; the solver waits) or "drop_oldest"
    drop_policy: ClassVar[str] = "block"
    #: the keys of ``Params`` that name a file or folder the sink writes, relative to the
    #: run directory (the run refuses two outputs that would write the same one)
    path_keys: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: SinkParams):
        self.params = params

    @classmethod
    def check_available(cls) -> None:
        """Raise :class:`SinkUnavailable` with install advice when an optional
        dependency is missing; called before the run starts."""

    def fields_wanted(self) -> frozenset[str]:
        return self.wants

    @abstractmethod
    def open(self, run: RunInfo) -> None: ...

    @abstractmethod
    def write(self, frame: Frame) -> None: ...

    @abstractmethod
    def close(self, summary: Mapping[str, Any] | None) -> None:
        """Flush and close. ``summary`` is the run summary (None when the run failed
        before one existed). Must be safe to call after a partial run."""

    def flush(self) -> None:
        """Put everything written so far into the sink's files, so that a process killed
        after this keeps it (a checkpoint of the run's state is taken after it).  Sinks
        that write each frame through need nothing here."""

    def describe_outputs(self) -> list[str]:
        """Paths or endpoints this sink wrote to, for the end-of-run message."""
        return []

    def run_dir_paths(self) -> dict[str, str]:
        """{key of ``Params``: the file or folder it names, relative to the run directory}."""
        return {key: getattr(self.params, key) for key in self.path_keys}

    def notes(self) -> list[str]:
        """What the sink did to files it found, for the summary and the end-of-run message
        (e.g. an earlier segment's recording cut back at a resume)."""
        return []


class ScheduleClock:
    """Decides when a schedule is due; ``next_time`` lets the solver land on it."""

    def __init__(self, schedule: Schedule, default_every_s: float | None = None):
        self.every_s = schedule.every_s
        self.every_steps = schedule.every_steps
        self.every_wall_s = schedule.every_wall_s
        if self.every_s is None and self.every_steps is None and self.every_wall_s is None:
            self.every_s = default_every_s
        self._next_t = 0.0
        self._last_wall = -math.inf

    def due(self, t: float, step: int, wall: float, eps: float = 1e-9) -> bool:
        if self.every_s is not None:
            if t + eps >= self._next_t:
                self.start_after(t, eps)
                return True
            return False
        if self.every_steps is not None:
            return step % self.every_steps == 0
        if self.every_wall_s is not None:
            if wall - self._last_wall >= self.every_wall_s:
                self._last_wall = wall
                return True
            return False
        return True

    def start_after(self, t: float, eps: float = 1e-9) -> None:
        """Continue a time schedule whose frame at ``t`` (s) was already written."""
        if self.every_s is not None:
            while self._next_t <= t + eps:
                self._next_t += self.every_s

    def next_time(self) -> float:
        """The next simulated time this clock is due at (inf if not time-based)."""
        return self._next_t if self.every_s is not None else math.inf


_STOP = object()


class SinkHost:
    """Runs one sink on its own thread behind a bounded queue.

    The solver calls :meth:`submit` with a frame whose arrays it already copied; the
    worker calls ``sink.write``.  An exception in the worker is kept and re-raised in
    the solver's thread at the next :meth:`submit` or at :meth:`close`.
    """

    def __init__(self, sink: Sink, clock: ScheduleClock):
        self.sink = sink
        self.clock = clock
        self.dropped = 0
        self.written = 0
        self.write_time_s = 0.0
        self._queue: queue.Queue = queue.Queue(maxsize=sink.queue_size)
        self._error: BaseException | None = None
        self._thread: threading.Thread | None = None

    def open(self, run: RunInfo) -> None:
        self.sink.open(run)
        self._thread = threading.Thread(target=self._work, name=f"sink-{self.sink.name}", daemon=True)
        self._thread.start()

    def _work(self) -> None:
        import time

        while True:
            item = self._queue.get()
            try:
                if item is _STOP:
                    return
                if self._error is not None:
                    continue
                t0 = time.perf_counter()
                self.sink.write(item)
                self.write_time_s += time.perf_counter() - t0
                self.written += 1
            except BaseException as exc:  # re-raised on the solver thread
                self._error = exc
            finally:
                self._queue.task_done()

    def raise_if_failed(self) -> None:
        if self._error is not None:
            err, self._error = self._error, None
            raise SinkError(f"output '{self.sink.name}' failed: {err}") from err

    def submit(self, frame: Frame) -> None:
        self.raise_if_failed()
        if self.sink.drop_policy == "drop_oldest":
            while True:
                try:
                    self._queue.put_nowait(frame)
                    return
                except queue.Full:
                    try:
                        self._queue.get_nowait()
                        self._queue.task_done()
                        self.dropped += 1
                    except queue.Empty:
                        pass
        self._queue.put(frame)

    def drain(self) -> None:
        """Wait until the worker has written every frame submitted so far and the sink has
        put it in its files (a checkpoint of the state must not be ahead of what the sinks
        hold on disk).  The worker is idle then, so the sink is flushed from this thread."""
        if self._thread is not None:
            self._queue.join()
        self.raise_if_failed()
        try:
            self.sink.flush()
        except Exception as exc:
            raise SinkError(f"output '{self.sink.name}' failed: {exc}") from exc

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._thread is not None:
            self._queue.put(_STOP)
            self._thread.join()
            self._thread = None
        try:
            self.sink.close(summary)
        finally:
            self.raise_if_failed()


class SinkError(RuntimeError):
    """An output failed; the message names the sink."""


class SinkUnavailable(RuntimeError):
    """A sink's optional dependency is missing; the message says how to install it."""


def freeze(arrays: Mapping[str, np.ndarray]) -> Mapping[str, np.ndarray]:
    """Copy arrays and mark the copies read-only, for a :class:`Frame`."""
    out = {}
    for key, arr in arrays.items():
        c = np.array(arr, copy=True)
        c.flags.writeable = False
        out[key] = c
    return MappingProxyType(out)


# -- file helpers of the file sinks ------------------------------------------------------------
def cut_earlier_segments(run: RunInfo, filename: str, new: Path, cut: Callable[[Path, float], Any]) -> list[str]:
    """In a continued run, ``cut(path, t)`` each file of ``filename`` an earlier segment
    recorded back to ``t = run.resumed_at`` (s); the notes of what was done: the
    ``describe()`` of each cut that rewrote a file, and each file that could not be read,
    which stays as it was (the run goes on; ``new`` records that time again)."""
    notes: list[str] = []
    if run.resumed_at is None:
        return notes
    t = run.resumed_at
    for path in run.earlier_output_paths(filename):
        try:
            done = cut(path, t)
        except Exception as exc:
            notes.append(f"{path.name} was not cut back to t = {t:.6g} s, where this run resumed "
                         f"({type(exc).__name__}: {exc}); it is left as it was, and what it holds after that "
                         f"time {new.name} records again")
            continue
        if done.rewritten:
            notes.append(done.describe())
    return notes


def open_csv_series(path: Path, header: str, t_column: int, resumed_at: float | None, eps: float = 1e-9):
    """Open a CSV time series for writing: a new file with ``header``, or, in a continued
    run (``resumed_at``, s), the existing one for appending after cutting its rows later
    than ``resumed_at`` (the time is column ``t_column``) — rows a killed run wrote after
    its saved state would otherwise repeat.  ValueError if the existing file does not
    start with ``header`` (it belongs to another scene)."""
    if resumed_at is None or not path.is_file():
        fh = open(path, "w", encoding="utf-8", newline="")
        fh.write(header + "\n")
        return fh
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    whole = lines[:-1] if lines and not text.endswith("\n") else lines  # a row cut short by a killed process
    if not whole or whole[0] != header:
        raise ValueError(f"{path} does not start with the header '{header}'; it is not this run's series")
    kept = whole[:1] + [ln for ln in whole[1:] if ln and float(ln.split(",")[t_column]) <= resumed_at + eps]
    if len(kept) != len(lines):
        write_text_atomic(path, "\n".join(kept) + "\n")
    return open(path, "a", encoding="utf-8", newline="")
