"""numba cache saves that two processes can make at once.

numba saves a kernel's compiled code by reading the kernel's index file, taking the first
free data file number for a new signature, writing the index and then the data file.  Two
processes saving different signatures of one kernel at the same moment (the test suite's
workers on an empty cache, a first run beside its compile-ahead helper) could both take
number 1: one entry is lost, and the index may name a data file that holds the other
signature's code, which a later process would load and call with the wrong argument
types.  :func:`save` takes an exclusive ``flock`` on the cache directory's
``numba-index.lock`` for the whole read-modify-write and writes the data file before the
index names it, so a reader never finds an index entry whose data is not yet there.
:func:`load` reads the index and then the data file under a shared lock on the same
file, so that no save (a process of another version of the code, whose stale index lets
it reuse a number) replaces the data file between the two.  Where ``fcntl`` is missing
(Windows) numba's own save and load stay.
"""
from __future__ import annotations

import contextlib
import itertools
import os

from numba.core import caching

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

_NUMBA_SAVE = caching.IndexDataCacheFile.save
_NUMBA_LOAD = caching.IndexDataCacheFile.load


#: the lock file in each cache directory (one for all its kernels: a save takes milliseconds)
LOCK_NAME = "numba-index.lock"


@contextlib.contextmanager
def locked(cache_path: str, shared: bool = False):
    """An exclusive (or shared) lock on ``cache_path``'s :data:`LOCK_NAME` (created if
    missing) for the block; none where the file system refuses it (or the folder is
    read-only), rather than no cache at all."""
    handle = None
    try:
        handle = open(os.path.join(cache_path, LOCK_NAME), "a+b")
        fcntl.flock(handle.fileno(), fcntl.LOCK_SH if shared else fcntl.LOCK_EX)
    except OSError:  # a file system without locks (some NFS mounts): save as numba does
        if handle is not None:
            handle.close()
        handle = None
    try:
        yield
    finally:
        if handle is not None:
            handle.close()  # and with it the lock


def save(self, key, data):
    """``IndexDataCacheFile.save`` under the index's lock, the data file written first."""
    with locked(self._cache_path):
        overloads = self._load_index()
        data_name = overloads.get(key)
        if data_name is None:
            existing = set(overloads.values())
            data_name = next(name for name in map(self._data_name, itertools.count(1)) if name not in existing)
            self._save_data(data_name, data)
            overloads[key] = data_name
            self._save_index(overloads)
        else:
            self._save_data(data_name, data)


def load(self, key):
    """``IndexDataCacheFile.load`` under a shared lock: the index and the data file it names
    as one save left them."""
    with locked(self._cache_path, shared=True):
        return _NUMBA_LOAD(self, key)


def install() -> None:
    """Make numba's cache files save through :func:`save` and load through :func:`load`
    (once per process; POSIX only)."""
    if fcntl is not None and caching.IndexDataCacheFile.save is _NUMBA_SAVE:
        caching.IndexDataCacheFile.save = save
        caching.IndexDataCacheFile.load = load

