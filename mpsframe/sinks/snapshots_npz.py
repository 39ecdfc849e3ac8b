"""``snapshots_npz`` sink: the particle state as numpy ``.npz`` files.

``<run_dir>/snapshots/frame_<step:08d>.npz`` per output time with the keys ``t`` (s),
``step``, ``x`` (N, D) m, ``v`` (N, D) m/s, ``p`` (Pa), ``n`` (the number density of
SPEC eq. 5 that the step's free surface and PPE used), ``type`` (int8: 0 fluid, 1 wall,
2 dummy) and ``surface`` (bool); and ``snapshots/index.csv`` with the columns
``step,t_s,file``, one row appended and flushed per frame after its file is complete
(each file is written under a temporary name and renamed), so the index of a killed run
only lists whole files.  Read them with ``np.load``.  Usage:
``outputs: [{type: snapshots_npz, every_s: 0.05}]``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, Mapping

import numpy as np
from pydantic import Field

from mpsframe.atomic_files import open_atomic
from mpsframe.sinks.base import Frame, RunInfo, Sink, SinkParams, open_csv_series
from mpsframe.sinks.registry import SINKS

KEYS = ("x", "v", "p", "n", "type", "surface")


class SnapshotsNpzParams(SinkParams):
    """Keys of the ``snapshots_npz`` sink (plus the schedule)."""

    directory: str = Field("snapshots", min_length=1, description="folder, relative to the run directory")
    compressed: bool = Field(False, description="zip-deflate the arrays (np.savez_compressed): smaller, slower")


@SINKS.register
class SnapshotsNpz(Sink):
    """Particle snapshots (x, v, p, n, type, surface) as .npz files with a CSV index."""

    name: ClassVar[str] = "snapshots_npz"
    Params: ClassVar[type] = SnapshotsNpzParams
    wants: ClassVar[frozenset[str]] = frozenset(KEYS)
    path_keys: ClassVar[tuple[str, ...]] = ("directory",)

    def __init__(self, params: SnapshotsNpzParams):
        super().__init__(params)
        self.dir: Path | None = None
        self._index = None

    def open(self, run: RunInfo) -> None:
        self.dir = Path(run.run_dir) / self.params.directory
        self.dir.mkdir(parents=True, exist_ok=True)
        self._index = open_csv_series(self.dir / "index.csv", "step,t_s,file", 1, run.resumed_at)
        self._index.flush()

    def write(self, frame: Frame) -> None:
        name = f"frame_{frame.step:08d}.npz"
        save = np.savez_compressed if self.params.compressed else np.savez
        with open_atomic(self.dir / name, "wb") as fh:
            save(fh, t=np.float64(frame.t), step=np.int64(frame.step),
                 **{k: frame.fields[k] for k in KEYS if k in frame.fields})
        self._index.write(f"{frame.step},{float(frame.t)!r},{name}\n")
        self._index.flush()

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._index is not None:
            self._index.close()
            self._index = None

    def describe_outputs(self) -> list[str]:
        return [str(self.dir / "index.csv")] if self.dir else []
