"""Stop requests: SIGINT/SIGTERM, and SIGHUP (its terminal closed) unless the run was
started to ignore it (``nohup``), ask the time loop to finish its step and close the
outputs; a second signal aborts at once.  A run of hours must lose nothing on Ctrl-C."""
from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field


@dataclass
class StopRequest:
    """Set by a signal handler (or a test); the loop finishes its step and stops."""

    signum: int | None = None
    _event: threading.Event = field(default_factory=threading.Event)

    def set(self, signum: int | None = None) -> None:
        if not self._event.is_set():
            self.signum = signum
        self._event.set()

    def is_set(self) -> bool:
        return self._event.is_set()


# SIGHUP: the terminal the run was started from closed (a window shut, an ssh session lost),
# which killed the run where it stood, its recordings open; not on Windows.  Started to
# ignore it (nohup), the run keeps ignoring it; SIGINT and SIGTERM are taken even where
# they came ignored (a job a shell script put in the background, a pytest-xdist worker)
HUP = (signal.SIGHUP,) if hasattr(signal, "SIGHUP") else ()
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM) + HUP


@contextmanager
def handle_signals(stop: StopRequest, signums=STOP_SIGNALS):
    """Each of ``signums`` sets ``stop``; a second one raises KeyboardInterrupt (hard stop).
    SIGHUP stays ignored where the process was started to ignore it (``nohup``).

    Only the main thread may install handlers; elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, frame):
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set(signum)
        try:  # after a hangup, or with its reader gone, stderr cannot be written: the stop goes on
            print(f"\nmpsframe: {signal.Signals(signum).name} received: finishing the current step "
                  "and closing the outputs (send it again to abort at once).", file=sys.stderr, flush=True)
        except OSError:
            pass

    previous = {s: signal.signal(s, handler) for s in signums
                if not (s in HUP and signal.getsignal(s) is signal.SIG_IGN)}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def interrupted(exc: BaseException) -> bool:
    """True for a KeyboardInterrupt, also one that numba's compiled code handed back
    wrapped in another exception (a SystemError whose cause it is)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False
