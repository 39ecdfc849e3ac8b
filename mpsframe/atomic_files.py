"""Replace a file in one step, so that a reader (or a run killed mid-write) sees the old
content or the new one, never half a file.  Shared by the run directory (assembly) and
the file sinks, which do not import each other; and an OSError told in words, for the
messages of the CLI, the run and the report."""
from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def open_atomic(path: Path, mode: str = "w", *, fsync: bool = False):
    """Open ``path.tmp`` for writing (``mode`` "w" for UTF-8 text, "wb" for bytes) and
    rename it over ``path`` when the block ends without an error; on an error the
    temporary file is removed and ``path`` is left as it was.  ``fsync`` forces the
    bytes to disk before the rename (files written once per run, such as the summary
    and the final state; the per-frame files of the sinks skip it)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    fh = open(tmp, mode, encoding=None if "b" in mode else "utf-8")
    try:
        with fh:
            yield fh
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)


def write_text_atomic(path: Path, text: str, *, fsync: bool = False) -> None:
    """Replace ``path`` by ``text`` (UTF-8) in one step."""
    with open_atomic(path, "w", fsync=fsync) as fh:
        fh.write(text)


def os_error_reason(exc: OSError) -> str:
    """'/out/x: No space left on device': the file the error names, where it names one,
    and the system's reason."""
    reason = exc.strerror or str(exc)
    return f"{exc.filename}: {reason}" if getattr(exc, "filename", None) else reason
