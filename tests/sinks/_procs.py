"""Paths and the environment for the child processes of the sink tests."""
from __future__ import annotations

import os
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]


def subprocess_env(extra: dict[str, str] | None = None, drop: tuple[str, ...] = ()) -> dict[str, str]:
    """The environment for a child process: this one less ``drop``, mpsframe
    importable, plus ``extra``."""
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), *filter(None, [env.get("PYTHONPATH")])])
    env["CI"] = "true"  # rerun: no analytics prompt
    env.update(extra or {})
    return env
