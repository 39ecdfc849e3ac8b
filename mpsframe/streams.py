"""Text streams whose reader may go: a pipe closed (``mpsframe run ... 2>&1 | head``, a
pager quit) or the terminal hung up (SIGHUP, assembly/stop.py).  What mpsframe shows
there is not what it computes, so it writes nothing more there instead of failing.
Shared by the run (assembly), the report and the command line, which do not import
each other."""
from __future__ import annotations

import errno
import os

# EPIPE: the reading end of a pipe closed; EIO: the terminal hung up
_GONE = (errno.EPIPE, errno.EIO)


def reader_gone(exc: BaseException) -> bool:
    """Whether ``exc`` says a stream's reader has gone (a closed pipe, a hung-up terminal)."""
    return isinstance(exc, OSError) and exc.errno in _GONE


def silence(stream) -> None:
    """Point ``stream``'s file descriptor at the null device, so that the interpreter's
    flush of it at exit stays quiet (a stream without one is left as it is)."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), stream.fileno())
    except (AttributeError, OSError, ValueError):
        pass


class ReaderTolerantStream:
    """``stream``, but writing nothing more, instead of raising, once its reader has gone.
    A run's status line met a closed pipe, and the run was marked failed ("writing the
    run directory failed after step 424: Broken pipe"); the report stopped after its
    first figure."""

    def __init__(self, stream):
        self._stream = stream
        self.reader_gone = False

    def write(self, text: str) -> int:
        if not self.reader_gone:
            try:
                return self._stream.write(text)
            except OSError as exc:
                self._gone(exc)
        return len(text)

    def flush(self) -> None:
        if not self.reader_gone:
            try:
                self._stream.flush()
            except OSError as exc:
                self._gone(exc)

    def _gone(self, exc: OSError) -> None:
        if not reader_gone(exc):
            raise exc
        self.reader_gone = True
        silence(self._stream)

    def __getattr__(self, name):  # isatty, fileno, encoding... of the stream itself
        return getattr(self._stream, name)
