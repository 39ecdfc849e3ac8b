"""numba cache saves that two processes can make at once.

numba saves a kernel's compiled code by reading the kernel's index file, taking the first
free data file number for a new signature, writing the index and then the data file.  Two
processes saving different signatures of one kernel at the same moment (the test suite's
workers on an empty cache, a first run beside its compile-ahead helper) could both take
number 1: one entry is lost, and the index may name a data file that holds the other
signature's code, which a later process would load and call with the wrong argument
types.  :func:`save` takes an exclusive ``flock`` on the cache directory's
``numba-index.lock`` for the whole read-modify-write and writes the data file before the index names it, so a reader never
finds an index entry whose data is not yet there.  Readers take no lock: numba replaces
each file whole (``os.replace``).  Where ``fcntl`` is missing (Windows) numba's own save
stays.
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


#: the lock file in each cache directory (one for all its kernels: a save takes milliseconds)
LOCK_NAME = "numba-index.lock"


@contextlib.contextmanager
def locked(cache_path: str):
    """An exclusive lock on ``cache_path``'s :data:`LOCK_NAME` (created if missing) for the
    block; none where the file system refuses it, rather than no cache at all."""
    handle = None
    try:
        handle = open(os.path.join(cache_path, LOCK_NAME), "a+b")
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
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


def install() -> None:
    """Make numba's cache files save through :func:`save` (once per process; POSIX only)."""
    if fcntl is not None and caching.IndexDataCacheFile.save is _NUMBA_SAVE:
        caching.IndexDataCacheFile.save = save

