"""The run directory: where one ``mpsframe run`` keeps everything it computed.

Layout (SPEC §4; read back by :mod:`mpsframe.report.rundir`)::

    <run_dir>/
      config.resolved.yaml   the fully resolved config, written before anything else
      gauges.csv             t_s,<gauge>...  depth in m, one row per sample (gauges_csv sink)
      snapshots/             frame_<step:08d>.npz + index.csv (snapshots_npz sink, if listed)
      final_state.npz        t, step, x, v, p, type, surface (and inflow) of the last state reached
      summary.json           status, times, counts, timings (see assembly/summary.py)

Every file is flushed as it is written and the whole-file ones (summary, final state)
are replaced atomically (temporary name + rename), so a killed run leaves complete
files describing what it computed.
"""
from __future__ import annotations

import json
import math
import shutil
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from mpsframe.atomic_files import open_atomic, write_text_atomic
from mpsframe.processes import is_mpsframe_process

CONFIG_FILE = "config.resolved.yaml"
GAUGES_FILE = "gauges.csv"
SNAPSHOT_DIR = "snapshots"
FINAL_STATE_FILE = "final_state.npz"
SUMMARY_FILE = "summary.json"
REPORT_DIR = "report"  # where `mpsframe report RUN_DIR` writes unless given --out
STATE_KEYS = ("x", "v", "p", "type", "surface", "inflow")


class RunDirError(OSError):
    """The run directory cannot be used; ``str()`` is one paragraph for the user."""


def default_run_dir(scene_name: str, root: Path | str = "runs", now: float | None = None) -> Path:
    """``runs/<scene.name>-<YYYYmmdd-HHMMSS>``; a ``-2``, ``-3``... suffix if taken."""
    stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(now))
    base = Path(root) / f"{scene_name}-{stamp}"
    path, k = base, 1
    while path.exists():
        k += 1
        path = base.with_name(f"{base.name}-{k}")
    return path


def check_run_dir(path: Path, overwrite: bool = False) -> None:
    """Refuse a directory that would mix two runs; touches nothing.

    An existing non-empty ``path`` is refused unless ``overwrite``; even then only a
    previous run directory (one holding config.resolved.yaml) is replaced, so a typo
    never deletes an unrelated folder.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise RunDirError(f"the run directory {path} exists and is not a directory.")
    if not path.is_dir() or not any(path.iterdir()):
        return
    if not overwrite:
        raise RunDirError(
            f"the run directory {path} already exists and is not empty; choose another --out, "
            "or pass --overwrite to replace a previous run there."
        )
    if not (path / CONFIG_FILE).is_file():
        raise RunDirError(
            f"--overwrite refused: {path} is not empty and holds no {CONFIG_FILE}, so it does not "
            "look like a previous run directory; choose another --out."
        )
    try:
        pid = live_pid(read_summary(path))
    except (OSError, ValueError):
        pid = None
    if pid is not None:
        raise RunDirError(
            f"--overwrite refused: {path} is the run directory of a run still going (process {pid}); replacing "
            "it would delete the files that run is writing. Stop it first (Ctrl-C or SIGTERM saves its state) "
            "or choose another --out."
        )


def live_pid(summary: Any) -> int | None:
    """The pid of the process still running the run whose summary.json is ``summary``: it
    says "running" and its pid is an mpsframe process alive (processes.py); None for a run
    that ended, or was killed (its summary says "running" too)."""
    if isinstance(summary, Mapping) and summary.get("status") == "running" and is_mpsframe_process(summary.get("pid")):
        return int(summary["pid"])
    return None


def create_run_dir(path: Path, overwrite: bool = False) -> Path:
    """Create ``path`` (after :func:`check_run_dir`), replacing a previous run there."""
    path = Path(path)
    check_run_dir(path, overwrite)
    try:
        if path.is_dir() and any(path.iterdir()):
            shutil.rmtree(path)
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunDirError(f"the run directory {path} cannot be created: {exc.strerror or exc}.") from None
    return path


def discard_run_dir(path: Path, keep_dir: bool) -> None:
    """Remove what a run that never began wrote into ``path`` (created or emptied for it by
    :func:`create_run_dir`); the directory itself too unless ``keep_dir`` (it was there,
    empty, before)."""
    shutil.rmtree(path, ignore_errors=True)
    if keep_dir:  # as create_run_dir leaves a replaced run's directory
        Path(path).mkdir(parents=True, exist_ok=True)


def entries_under(path: Path) -> set[Path]:
    """Every file and directory below ``path`` (for :func:`remove_entries_since`)."""
    return set(Path(path).rglob("*"))


def remove_entries_since(path: Path, before: set[Path]) -> None:
    """Remove what has appeared below ``path`` since ``before = entries_under(path)``:
    the new segment files of a resume that was refused before its first step."""
    for entry in sorted(entries_under(path) - before, key=lambda p: len(p.parts), reverse=True):
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)


def write_config(run_dir: Path, yaml_text: str) -> Path:
    path = Path(run_dir) / CONFIG_FILE
    write_text_atomic(path, yaml_text, fsync=True)
    return path


def _json_safe(obj: Any) -> Any:
    """NaN/inf -> None (strict JSON), numpy scalars -> Python numbers."""
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_summary(run_dir: Path, summary: Mapping[str, Any]) -> Path:
    """summary.json, replaced atomically."""
    path = Path(run_dir) / SUMMARY_FILE
    write_text_atomic(path, json.dumps(_json_safe(summary), indent=2) + "\n", fsync=True)
    return path


def write_state_npz(path: Path, t: float, step: int, arrays: Mapping[str, np.ndarray],
                    summary: Mapping[str, Any] | None = None) -> Path:
    """An npz with keys t (s), step, and the state arrays present of x, v, p, type, surface,
    inflow (the buffer particles of a scene with inflows); with ``summary``, also that
    summary as JSON text (key ``summary``), the one that belongs to this state."""
    path = Path(path)
    data = {k: arrays[k] for k in STATE_KEYS if k in arrays}
    if summary is not None:
        data["summary"] = np.array(json.dumps(_json_safe(summary)))
    with open_atomic(path, "wb", fsync=True) as fh:
        np.savez(fh, t=np.float64(t), step=np.int64(step), **data)
    return path


def write_final_state(run_dir: Path, t: float, step: int, arrays: Mapping[str, np.ndarray],
                      summary: Mapping[str, Any] | None = None) -> Path:
    """The resumable state: written when a run ends and at its checkpoints
    (run.checkpoint_every_wall_s); a checkpoint carries its own summary, since summary.json
    moves on every STATUS_EVERY_S while the state stays as saved."""
    return write_state_npz(Path(run_dir) / FINAL_STATE_FILE, t, step, arrays, summary)


def read_summary(run_dir: Path) -> dict[str, Any]:
    return json.loads((Path(run_dir) / SUMMARY_FILE).read_text(encoding="utf-8"))
