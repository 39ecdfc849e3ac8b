"""Whether the process that wrote a run directory is still going: `mpsframe resume`
refuses such a run, and `mpsframe report` says whether a "running" record was killed."""
from __future__ import annotations

import os
from pathlib import Path


def is_mpsframe_process(pid) -> bool:
    """Whether process ``pid`` (summary.json's ``pid``) is an mpsframe process other than
    this one: on Linux, whether /proc/PID/cmdline runs ``mpsframe.cli`` or the ``mpsframe``
    script (a pid reused by another program is not taken for the run); elsewhere, whether the process exists at all."""
    if not isinstance(pid, int) or isinstance(pid, bool) or pid <= 0 or pid == os.getpid():
        return False
    if Path("/proc/self").exists():
        try:
            args = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            return False
        # `python -m mpsframe.cli ...` or the `mpsframe` console script (not any path holding the name)
        return any(a == b"mpsframe.cli" or os.path.basename(a) == b"mpsframe" for a in args)
    try:
        os.kill(pid, 0)
    except (OSError, ValueError):
        return False
    return True
