"""index.analysis_cache: entries read back, damaged ones missed, the folder bounded, two writers at once."""

import multiprocessing as mp
import os

import numpy as np
import pytest

from index.analysis_cache import AnalysisCache, CacheEntry, CacheSettingError, cache_key


def _entry(seed: int, n: int = 1000) -> CacheEntry:
    rng = np.random.default_rng(seed)
    return CacheEntry(meta={"seed": seed, "name": f"model {seed}"}, arrays={"x": rng.normal(size=n), "f": np.arange(9).reshape(3, 3)})


def test_an_entry_reads_back_as_written(tmp_path):
    cache = AnalysisCache(tmp_path, max_mb=10)
    key = cache_key("file", 1)
    assert cache.get(key) is None
    assert cache.put(key, _entry(3))
    got = cache.get(key)
    assert got.meta == {"seed": 3, "name": "model 3"}
    assert np.array_equal(got.arrays["x"], _entry(3).arrays["x"]) and got.arrays["f"].shape == (3, 3)
    assert cache.get(cache_key("file", 2)) is None  # another key: another entry


@pytest.mark.parametrize("damage", [b"", b"not a zip at all", "truncated", "other key"])
def test_a_damaged_entry_is_a_miss_and_goes(tmp_path, damage):
    cache = AnalysisCache(tmp_path, max_mb=10)
    key = cache_key("k")
    cache.put(key, _entry(1))
    path = cache.path_of(key)
    if damage == "truncated":
        path.write_bytes(path.read_bytes()[:200])
    elif damage == "other key":
        other = cache_key("other")
        cache.put(other, _entry(2))
        os.replace(cache.path_of(other), path)  # a whole entry, but filed under another key
    else:
        path.write_bytes(damage)
    assert cache.get(key) is None
    assert not path.exists()
    assert cache.put(key, _entry(1)) and cache.get(key).meta["seed"] == 1  # recomputed and kept again


def test_the_folder_stays_under_its_bound_and_the_last_read_survives(tmp_path):
    probe = AnalysisCache(tmp_path / "probe", max_mb=10)
    probe.put("probe", _entry(0))
    size = probe.path_of("probe").stat().st_size
    cache = AnalysisCache(tmp_path / "c", max_mb=4.5 * size / 2**20)  # room for 4 entries
    keys = [cache_key(i) for i in range(12)]
    for i, key in enumerate(keys):
        cache.put(key, _entry(i))
        os.utime(cache.path_of(key), (1000 + i, 1000 + i))  # written in order, a second apart
        if i == 2:
            assert cache.get(keys[0]) is not None  # read now: the newest of all
        assert cache.size_bytes() <= cache.max_bytes
    left = [k for k in keys if cache.path_of(k).exists()]
    assert keys[-1] in left and keys[1] not in left and len(left) <= 4
    assert keys[0] in left  # the first written, but read since (now): the last to go


def test_the_bound_comes_from_the_environment_and_zero_turns_it_off(tmp_path, monkeypatch):
    monkeypatch.setenv("FURNISH_CACHE_MB", "0")
    off = AnalysisCache(tmp_path)
    assert not off.enabled and not off.put("k", _entry(0)) and off.get("k") is None
    assert not any(tmp_path.iterdir())
    monkeypatch.setenv("FURNISH_CACHE_MB", "lots")
    with pytest.raises(CacheSettingError, match="FURNISH_CACHE_MB.*'lots'"):
        AnalysisCache(tmp_path)
    monkeypatch.setenv("FURNISH_CACHE_MB", "-3")
    with pytest.raises(CacheSettingError, match=">= 0"):
        AnalysisCache(tmp_path)
    monkeypatch.delenv("FURNISH_CACHE_MB")
    monkeypatch.setenv("FURNISH_ANALYSIS_CACHE", str(tmp_path / "here"))
    assert AnalysisCache().root == tmp_path / "here"


def _writer(root, key, seed, times):
    cache = AnalysisCache(root, max_mb=1)
    for _ in range(times):
        cache.put(key, _entry(seed, n=20_000))
        cache.get(key)


def test_two_processes_writing_one_key_at_once_leave_a_whole_entry(tmp_path):
    key = cache_key("shared")
    ctx = mp.get_context("fork")
    procs = [ctx.Process(target=_writer, args=(tmp_path, key, s, 15)) for s in (1, 2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0]
    got = AnalysisCache(tmp_path, max_mb=1).get(key)
    assert got is not None and got.meta["seed"] in (1, 2)
    assert np.array_equal(got.arrays["x"], _entry(got.meta["seed"], n=20_000).arrays["x"])
    assert [p.name for p in tmp_path.iterdir() if p.name != ".lock"] == [f"{key}.npz"]  # no temporaries left
