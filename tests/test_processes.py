"""mpsframe/processes.py: a pid counts as a running mpsframe process only when it is one
(and not this process, which is the one asking)."""
from __future__ import annotations

import os
import subprocess
import sys

from mpsframe.processes import is_mpsframe_process


def test_only_a_live_mpsframe_process_counts():
    assert not is_mpsframe_process(os.getpid())
    for odd in (None, 0, -1, True, "123", 1.5):
        assert not is_mpsframe_process(odd), odd
    # alive, not mpsframe, though its path may hold the name (a checkout in a folder called mpsframe)
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", "/home/u/mpsframe/x"])
    ours = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", "mpsframe"])
    try:
        assert is_mpsframe_process(ours.pid)
        assert not is_mpsframe_process(other.pid)
    finally:
        for p in (other, ours):
            p.kill()
            p.wait()
    assert not is_mpsframe_process(ours.pid)  # gone
