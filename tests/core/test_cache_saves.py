"""Two savers of one kernel's cache at the same moment keep both signatures, each with its
own data file, and a load waits for a save in progress (mpsframe/core/cache_saves.py).
numba's own save, with the same timing, loses one of them."""
from __future__ import annotations

import threading
import time

import pytest
from numba.core import caching

from mpsframe.core import cache_saves

pytestmark = pytest.mark.skipif(cache_saves.fcntl is None, reason="flock is POSIX only")


class SlowIndex(caching.IndexDataCacheFile):
    """A cache file whose index read takes 0.3 s, so that two saves overlap."""

    def _load_index(self):
        overloads = super()._load_index()
        time.sleep(0.3)
        return overloads


def _save_both_at_once(tmp_path, save):
    files = [SlowIndex(str(tmp_path), "kernel-10.py311", source_stamp="stamp") for _ in range(2)]
    threads = [threading.Thread(target=save, args=(f, (f"signature {n}",), f"code of {n}"))
               for n, f in enumerate(files)]
    for t in threads:
        t.start()
        time.sleep(0.05)  # the second starts while the first is reading the index
    for t in threads:
        t.join()
    reader = caching.IndexDataCacheFile(str(tmp_path), "kernel-10.py311", source_stamp="stamp")
    return reader, reader._load_index()


def test_overlapping_saves_keep_each_signature_with_its_own_code(tmp_path):
    reader, index = _save_both_at_once(tmp_path, cache_saves.save)
    assert set(index) == {("signature 0",), ("signature 1",)}
    assert len(set(index.values())) == 2
    for n in range(2):
        assert reader.load((f"signature {n}",)) == f"code of {n}"


def test_numbas_own_save_loses_one_of_them(tmp_path):
    # the race the module guards against: both read an empty index and take number 1.
    # This also shows that the two saves above did overlap; and it fails if numba's save
    # changes, which cache_saves.save replaces whole and should then be checked against.
    _, index = _save_both_at_once(tmp_path, cache_saves._NUMBA_SAVE)
    assert len(index) == 1


def test_the_installed_save_and_load_are_the_locked_ones():
    import mpsframe.core  # noqa: F401  (installs them)

    assert caching.IndexDataCacheFile.save is cache_saves.save
    assert caching.IndexDataCacheFile.load is cache_saves.load


def test_a_load_waits_for_a_save_in_progress(tmp_path):
    cache_file = caching.IndexDataCacheFile(str(tmp_path), "kernel-10.py311", source_stamp="stamp")
    cache_saves.save(cache_file, ("signature 0",), "code of 0")
    loaded = []
    reader = threading.Thread(target=lambda: loaded.append(cache_saves.load(cache_file, ("signature 0",))))
    with cache_saves.locked(str(tmp_path)):  # what a save holds while it writes
        reader.start()
        time.sleep(0.3)
        assert reader.is_alive() and not loaded
    reader.join(timeout=10)
    assert loaded == ["code of 0"]


def test_a_file_system_that_refuses_the_lock_still_gets_the_save(tmp_path, monkeypatch):
    def refuse(fd, operation):
        raise OSError(37, "No locks available")

    monkeypatch.setattr(cache_saves.fcntl, "flock", refuse)
    cache_file = caching.IndexDataCacheFile(str(tmp_path), "kernel-10.py311", source_stamp="stamp")
    cache_saves.save(cache_file, ("signature 0",), "code of 0")
    assert cache_file.load(("signature 0",)) == "code of 0"
