"""A mesh file given to arrange is analysed once: the second call reads its pose, class and proxy back and
arranges the same room."""

import numpy as np
import pytest

import index.analysis as analysis
from synthesis.online.arrange import Arranger
from synthesis.online.items import resolve_items
from test_online_arrange import _room
from test_online_items_wild import _radiator, index, priors  # noqa: F401 (fixtures)


def test_a_second_call_reads_the_file_back_and_arranges_the_same(tmp_path, monkeypatch, priors, index):  # noqa: F811
    monkeypatch.setenv("FURNISH_ANALYSIS_CACHE", str(tmp_path / "cache"))
    piece = tmp_path / "download" / "heater.obj"
    piece.parent.mkdir()
    _radiator(0.7, 0.6).export(piece)
    items = [str(piece), "bed:1.6x0.5x2.0", "nightstand:0.45x0.55x0.4"]
    cold = Arranger(priors, index).arrange(_room(), items, seed=2)
    written = sorted(p.name for p in (tmp_path / "cache").iterdir() if p.suffix == ".npz")
    assert len(written) == 2  # the file's analysis and its proxy

    def no_pose(*args, **kwargs):
        raise AssertionError("the file was posed again")

    monkeypatch.setattr(analysis, "pose_for", no_pose)
    warm = Arranger(priors, index).arrange(_room(), items, seed=2)
    assert sorted(p.name for p in (tmp_path / "cache").iterdir() if p.suffix == ".npz") == written
    assert np.array_equal(warm.positions, cold.positions) and np.array_equal(warm.yaws, cold.yaws)
    a, b = (resolve_items(items[:1], priors, index)[0] for _ in range(2))
    assert (a.label, a.key, a.key_source, a.extra["class"], a.extra["pose"]) == (b.label, b.key, b.key_source, b.extra["class"], b.extra["pose"])
    assert a.proxy.to_dict() == b.proxy.to_dict() and np.array_equal(a.size, b.size)
    assert a.label == "radiator" and len(a.mesh[1]) == len(_radiator(0.7, 0.6).faces)


def test_a_changed_file_is_analysed_again_when_arranged(tmp_path, monkeypatch, priors, index):  # noqa: F811
    monkeypatch.setenv("FURNISH_ANALYSIS_CACHE", str(tmp_path / "cache"))
    piece = tmp_path / "thing.obj"
    _radiator(0.6, 0.6).export(piece)
    first = resolve_items([str(piece)], priors, index)[0]
    _radiator(1.2, 0.5).export(piece)
    second = resolve_items([str(piece)], priors, index)[0]
    assert second.size[0] > 1.5 * first.size[0]
    assert second.proxy.to_dict() != first.proxy.to_dict()
    monkeypatch.setenv("FURNISH_CACHE_MB", "0")  # off: analysed every time, nothing written
    before = sorted((tmp_path / "cache").iterdir())
    third = resolve_items([str(piece)], priors, index)[0]
    assert np.array_equal(third.size, second.size) and sorted((tmp_path / "cache").iterdir()) == before


def test_a_bad_cache_size_is_a_clear_error(tmp_path, monkeypatch, priors, index):  # noqa: F811
    from index.analysis_cache import CacheSettingError

    monkeypatch.setenv("FURNISH_CACHE_MB", "big")
    piece = tmp_path / "thing.obj"
    _radiator(0.6, 0.6).export(piece)
    with pytest.raises(CacheSettingError, match="FURNISH_CACHE_MB"):
        resolve_items([str(piece)], priors, index)
