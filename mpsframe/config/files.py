"""Reading a file the config names, refused in one sentence when it is missing or unreadable."""
from __future__ import annotations

from pathlib import Path
from typing import Callable


def read_text(path: Path, what: str, error: Callable[[str], Exception]) -> str:
    """The text of ``path``, read as UTF-8 (YAML's encoding, whatever the locale says); raises
    ``error("<what> <path> does not exist")`` (or "cannot be read: ...", "is not UTF-8 text
    ...") when it cannot be had."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{what} {path} does not exist") from None
    except OSError as exc:
        raise error(f"{what} {path} cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{what} {path} is not UTF-8 text: byte {exc.start} is 0x{exc.object[exc.start]:02x}; "
                    "save it as UTF-8") from None
