"""index.analysis: a mesh file analysed once and read back; a changed file, other options or a damaged entry
analysed again; a huge mesh simplified first, posed and described as the whole one."""

import numpy as np
import pytest
import trimesh

from index import AssetIndex
from index.analysis import analyse_file
from index.analysis_cache import AnalysisCache
from index.importer import import_paths


def _chair(seat=0.45, back=0.9, width=0.45):
    """A seat on four legs with a back at -z: front +z, y up."""
    parts = [trimesh.creation.box(extents=[width, 0.05, width]).apply_translation([0, seat, 0]),
             trimesh.creation.box(extents=[width, back - seat, 0.05]).apply_translation([0, (seat + back) / 2, -width / 2])]
    for sx in (-1, 1):
        for sz in (-1, 1):
            parts.append(trimesh.creation.box(extents=[0.04, seat, 0.04]).apply_translation(
                [sx * (width / 2 - 0.02), seat / 2, sz * (width / 2 - 0.02)]))
    return trimesh.util.concatenate(parts)


def _table(w=1.2, h=0.75, d=0.8):
    parts = [trimesh.creation.box(extents=[w, 0.04, d]).apply_translation([0, h, 0])]
    for sx in (-1, 1):
        for sz in (-1, 1):
            parts.append(trimesh.creation.box(extents=[0.05, h, 0.05]).apply_translation([sx * (w / 2 - 0.05), h / 2, sz * (d / 2 - 0.05)]))
    return trimesh.util.concatenate(parts)


def _shelf(w=0.8, h=1.8, d=0.3):
    parts = [trimesh.creation.box(extents=[w, h, 0.02]).apply_translation([0, h / 2, -d / 2])]
    for y in np.linspace(0.02, h - 0.02, 5):
        parts.append(trimesh.creation.box(extents=[w, 0.02, d]).apply_translation([0, y, 0]))
    return trimesh.util.concatenate(parts)


Z_UP = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])  # y up -> z up


@pytest.fixture(scope="module")
def index(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("analysis")
    lib = tmp / "lib"
    lib.mkdir()
    for k, (s, b, w) in enumerate([(0.45, 0.9, 0.45), (0.42, 0.85, 0.5), (0.48, 1.0, 0.42)]):
        _chair(s, b, w).export(lib / f"chair{k}.obj")
    for k, size in enumerate([(1.2, 0.75, 0.8), (1.6, 0.74, 0.9)]):
        _table(*size).export(lib / f"table{k}.obj")
    for k, size in enumerate([(0.8, 1.8, 0.3), (1.0, 2.0, 0.35)]):
        _shelf(*size).export(lib / f"bookcase{k}.obj")
    idx = AssetIndex.open(tmp / "idx")
    import_paths([lib], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    return idx


@pytest.fixture()
def cache(tmp_path):
    return AnalysisCache(tmp_path / "cache", max_mb=64)


def _query(path, mesh=None):
    mesh = _chair(0.46, 0.95, 0.47) if mesh is None else mesh
    mesh = mesh.copy()
    mesh.apply_transform(Z_UP)
    path.parent.mkdir(parents=True, exist_ok=True)
    mesh.export(path)
    return path


def test_a_file_is_analysed_once_and_read_back_the_same(tmp_path, index, cache):
    f = _query(tmp_path / "q" / "seat.obj")
    cold = analyse_file(index, f, cache=cache)
    warm = analyse_file(index, f, cache=cache)
    assert not cold.cached and warm.cached and warm.key == cold.key != ""
    assert (warm.asset.extra["pose"]["up"], warm.asset.extra["pose"]["front"]) == ("z", "-y")  # recovered: z up
    assert warm.asset.extra["pose"] == cold.asset.extra["pose"] and warm.asset.id == cold.asset.id
    assert np.array_equal(warm.asset.size, cold.asset.size) and warm.asset.mesh == cold.asset.mesh
    assert np.array_equal(warm.descriptor, cold.descriptor) and np.array_equal(warm.cells, cold.cells)
    assert warm.cues == cold.cues and warm.cues[0].text == "seat"
    assert [m.asset_id for m in index.similar(warm, k=3)] == [m.asset_id for m in index.similar(cold, k=3)]
    assert index.similar(warm, k=1, space="shape")[0].label == "chair"
    # the index's own query path goes through the same analysis
    assert index.posed_query_asset(f).extra["pose"] == cold.asset.extra["pose"]


def test_a_changed_file_or_other_options_are_analysed_again(tmp_path, index, cache):
    f = _query(tmp_path / "thing.obj")
    first = analyse_file(index, f, cache=cache)
    given = analyse_file(index, f, up="z", front="-y", cache=cache)
    assert not given.cached and given.key != first.key and given.asset.extra["pose"]["method"] == "given"
    assert analyse_file(index, f, unit="ft", cache=cache).key not in (first.key, given.key)
    _query(f, _table(1.4, 0.7, 0.85))  # same name, new bytes
    changed = analyse_file(index, f, cache=cache)
    assert not changed.cached and changed.key != first.key
    assert not np.allclose(changed.asset.size, first.asset.size)
    assert "table" in index.similar(changed, k=1, space="shape")[0].label
    assert analyse_file(index, f, cache=cache).cached


def test_a_damaged_entry_is_analysed_again(tmp_path, index, cache):
    f = _query(tmp_path / "x.obj")
    cold = analyse_file(index, f, cache=cache)
    cache.path_of(cold.key).write_bytes(b"PK\x03\x04 cut short")
    again = analyse_file(index, f, cache=cache)
    assert not again.cached and np.array_equal(again.descriptor, cold.descriptor)
    assert analyse_file(index, f, cache=cache).cached


def test_a_huge_mesh_is_simplified_first_and_posed_and_described_as_the_whole(tmp_path, index, cache):
    whole = _chair(0.46, 0.95, 0.47)
    v, faces = whole.vertices, whole.faces
    for _ in range(4):
        v, faces = trimesh.remesh.subdivide(v, faces)
    f = _query(tmp_path / "big" / "armchair.obj", trimesh.Trimesh(v, faces, process=False))
    full = analyse_file(index, f, cache=cache)
    small = analyse_file(index, f, cache=cache, huge_faces=5000, analysis_faces=2500)
    assert full.faces == small.faces == len(faces) > 5000
    assert not full.simplified and small.simplified and 0 < small.analysed_faces <= 2500
    assert small.key != full.key and small.asset.extra["analysed_faces"] == str(small.analysed_faces)
    for k in ("up", "front"):
        assert small.asset.extra["pose"][k] == full.asset.extra["pose"][k]
    assert np.allclose(small.asset.size, full.asset.size)  # the whole file's size, its mesh kept for export
    assert small.asset.mesh.path == full.asset.mesh.path
    assert len(small.full_mesh()[1]) == len(faces) and len(small.analysis_mesh()[1]) == small.analysed_faces
    near = index.similar(full, k=7, space="shape")
    d_simplified = float(np.linalg.norm(small.descriptor - full.descriptor))
    d_others = [float(np.linalg.norm(index.catalogue.vector(m.asset_id) - full.descriptor)) for m in near if m.label != "chair"]
    assert len(d_others) == 4 and d_simplified < 0.5 * min(d_others)  # far nearer the whole than any table or bookcase
    got = index.similar(small, k=3, space="shape")
    assert got[0].asset_id == near[0].asset_id and {m.label for m in got} == {"chair"}
    back = analyse_file(index, f, cache=cache, huge_faces=5000, analysis_faces=2500)
    assert back.cached and back.simplified and np.array_equal(back.mesh[1], small.mesh[1])


def test_an_indexed_mesh_is_read_once_and_the_same_numbers_come_back(index, cache, monkeypatch):
    from index.asset import Asset
    from index.meshcache import canonical_mesh

    asset = index.get(index.ids()[0])
    v0, f0 = canonical_mesh(index, asset, cache=cache)
    direct = asset.load_mesh()
    assert np.array_equal(v0, np.asarray(direct.vertices, dtype=np.float64)) and np.array_equal(f0, direct.faces)
    assert len(cache.entries()) == 1

    def no_read(self):
        raise AssertionError("read from the file again")

    monkeypatch.setattr(Asset, "load_mesh", no_read)
    v1, f1 = canonical_mesh(index, asset, cache=cache)
    assert v1.dtype == np.float64 and f1.dtype == np.int64
    assert np.array_equal(v0, v1) and np.array_equal(f0, f1)  # bit for bit: an arrangement is the same either way
    with pytest.raises(AssertionError, match="again"):  # the test above can fail: a cache turned off reads the file
        canonical_mesh(index, asset, cache=AnalysisCache(cache.root, max_mb=0))
