"""Reading a file the config names, refused in one sentence when it is missing or unreadable."""
from __future__ import annotations

from pathlib import Path
from typing import Callable


def read_text(path: Path, what: str, error: Callable[[str], Exception]) -> str:
    """The text of ``path``; raises ``error("<what> <path> does not exist")`` (or "cannot be
    read: ...") when it cannot be had."""
    try:
        return Path(path).read_text()
    except FileNotFoundError:
        raise error(f"{what} {path} does not exist") from None
    except OSError as exc:
        raise error(f"{what} {path} cannot be read: {exc.strerror}") from None
