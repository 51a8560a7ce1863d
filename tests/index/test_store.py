"""The persistent asset index: add, remove, lookup, persistence, crash safety."""

from __future__ import annotations

import multiprocessing as mp

import numpy as np
import pytest
import trimesh

from index.asset import Asset, MeshRef
from index.migrations import fill_cells, upgrade
from index.store import AssetIndex


class BoxDescriber:
    """A tiny stand-in descriptor (proportions + face count), so these tests do
    not depend on shapesim's choices."""

    version = "test-box-1"
    dim = 4

    def describe(self, vertices, faces, size):
        ext = np.ptp(vertices, axis=0)
        return np.concatenate([ext / ext.sum(), [np.log1p(len(faces)) / 10]]).astype(np.float32)


def _asset(tmp_path, name, extents, category="box", n_sub=0):
    mesh = trimesh.creation.box(extents=extents)
    for _ in range(n_sub):
        mesh = mesh.subdivide()
    path = tmp_path / f"{name}.obj"
    mesh.export(path)
    return Asset(id=f"test#{name}", name=name, category=category, source="test", licence="CC0",
                 size=np.asarray(extents, float), mesh=MeshRef(path=str(path), file_type="obj"), extra={"label": category})


@pytest.fixture
def assets(tmp_path):
    shapes = {
        "cube": ([1, 1, 1], "box"), "cube2": ([1.1, 1.1, 1.1], "box"), "slab": ([2, 0.1, 1], "table"),
        "slab2": ([2.1, 0.12, 1], "table"), "pole": ([0.1, 2, 0.1], "lamp"), "pole2": ([0.12, 2.2, 0.1], "lamp"),
    }
    return [_asset(tmp_path, n, e, c) for n, (e, c) in shapes.items()]


def test_add_query_and_exclude_self(tmp_path, assets):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    rep = idx.add(assets)
    assert len(rep.added) == 6 and not rep.failed and len(idx) == 6
    res = idx.similar("test#slab", k=3)
    assert [m.asset_id for m in res][0] == "test#slab2"
    assert all(m.asset_id != "test#slab" for m in res)
    assert res[0].score >= res[1].score >= res[2].score
    assert all(0.0 <= m.score <= 1.0 for m in res)


def test_query_by_mesh_and_filters(tmp_path, assets):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    q = trimesh.creation.box(extents=[0.11, 2.1, 0.1])
    assert idx.similar(q, k=1)[0].category == "lamp"
    only_tables = idx.similar("test#cube", k=5, category="table")
    assert {m.category for m in only_tables} == {"table"} and len(only_tables) == 2
    near_size = idx.similar("test#cube", k=5, size_ratio=1.2)
    assert [m.asset_id for m in near_size] == ["test#cube2"]
    batch = idx.similar_batch(["test#pole", "test#cube"], k=1)
    assert [b[0].asset_id for b in batch] == ["test#pole2", "test#cube2"]


def test_readd_is_noop_and_remove(tmp_path, assets):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    gen = idx.catalogue.get_meta("generation")
    rep = idx.add(assets[:2])
    assert rep.added == [] and len(rep.unchanged) == 2
    assert idx.catalogue.get_meta("generation") == gen
    same_file = Asset(id="test#other-name", name="x", category="box", source="test", licence="CC0",
                      size=assets[0].size, mesh=assets[0].mesh)
    rep = idx.add(same_file)
    assert rep.added == [] and "same mesh as test#cube" in rep.unchanged[0]
    assert idx.remove(["test#cube2", "test#missing"]) == ["test#cube2"]
    assert "test#cube2" not in idx
    assert all(m.asset_id != "test#cube2" for m in idx.similar("test#cube", k=5))


def test_persistence_and_stale_faiss_rebuilt(tmp_path, assets):
    path = tmp_path / "idx"
    idx = AssetIndex.open(path, describer=BoxDescriber())
    idx.add(assets)
    before = [m.asset_id for m in idx.similar("test#pole", k=5)]
    idx.close()
    again = AssetIndex.open(path, describer=BoxDescriber())
    assert [m.asset_id for m in again.similar("test#pole", k=5)] == before
    assert again.get("test#slab").size.tolist() == [2.0, 0.1, 1.0]
    # simulate a crash after the catalogue commit but before the faiss write
    (path / "vectors.faiss").unlink()
    with again.catalogue.transaction():
        again.catalogue.bump_generation()
    again.close()
    third = AssetIndex.open(path, describer=BoxDescriber())
    assert [m.asset_id for m in third.similar("test#pole", k=5)] == before


def test_failed_add_leaves_index_unchanged(tmp_path, assets):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets[:2])
    bad_file = tmp_path / "broken.obj"
    bad_file.write_text("this is not a mesh\n")
    broken = Asset(id="test#broken", name="broken", category="box", source="test", licence="CC0",
                   size=np.ones(3), mesh=MeshRef(path=str(bad_file)))
    rep = idx.add([broken])
    assert rep.added == [] and rep.failed and rep.failed[0][0] == "test#broken"
    assert len(idx) == 2 and "test#broken" not in idx


def test_crash_during_add_rolls_back(tmp_path, assets, monkeypatch):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets[:2])
    calls = {"n": 0}
    real = idx.catalogue.insert

    def flaky(*a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt("power cut")
        return real(*a, **k)

    monkeypatch.setattr(idx.catalogue, "insert", flaky)
    with pytest.raises(KeyboardInterrupt):
        idx.add(assets[2:])
    assert len(idx) == 2 and sorted(idx.ids()) == ["test#cube", "test#cube2"]


def test_wrong_descriptor_version_refused(tmp_path, assets):
    path = tmp_path / "idx"
    AssetIndex.open(path, describer=BoxDescriber()).add(assets[:1])

    class Other(BoxDescriber):
        version = "test-box-2"

    with pytest.raises(Exception, match="rebuild"):
        AssetIndex.open(path, describer=Other())


def _worker(args):
    path, files = args
    idx = AssetIndex.open(path, describer=BoxDescriber())
    rep = idx.add([Asset(id=f"p#{i}", name=str(i), category="box", source="p", licence="CC0",
                         size=np.ones(3), mesh=MeshRef(path=f)) for i, f in files])
    return len(rep.added)


def test_two_processes_adding_at_once(tmp_path):
    files = []
    for i in range(16):
        p = tmp_path / f"b{i}.obj"
        trimesh.creation.box(extents=[1 + i / 10, 1, 1]).export(p)
        files.append((i, str(p)))
    path = str(tmp_path / "idx")
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        added = pool.map(_worker, [(path, files[:8]), (path, files[8:])])
    assert sum(added) == 16
    idx = AssetIndex.open(path, describer=BoxDescriber())
    assert len(idx) == 16 and len(set(idx.catalogue.vectors()[0])) == 16
    assert len(idx.similar("p#0", k=15)) == 15


def _open_at(args):
    path, start = args
    import time

    from index.catalogue import Catalogue

    while time.time() < start:  # all processes open the new catalogue at the same moment
        pass
    cat = Catalogue(path)
    return cat.get_meta("format"), cat.get_meta("generation")


def test_processes_creating_one_catalogue_at_once(tmp_path):
    # SQLite answers "database is locked" without waiting when two processes
    # switch a new file to WAL at once; the catalogue retries its set-up
    # (without the retry, about a quarter of these rounds fail).
    import time

    ctx = mp.get_context("spawn")
    with ctx.Pool(4) as pool:
        pool.map(abs, range(4))  # workers started before the rounds
        for round_ in range(25):
            path = str(tmp_path / f"c{round_}.sqlite")
            got = pool.map(_open_at, [(path, time.time() + 0.05)] * 4)
            assert got == [("furnish-asset-index", 0)] * 4, (round_, got)


class HugeDescriber(BoxDescriber):
    """Gives values beyond float16's range for the 'pole' shapes only."""

    version = "test-huge-1"

    def describe(self, vertices, faces, size):
        v = super().describe(vertices, faces, size)
        return v * (1e6 if np.ptp(vertices, axis=0)[1] > 1.5 else 1.0)


def test_descriptors_stored_in_half_precision(tmp_path, assets):
    import sqlite3

    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    assert idx.catalogue.vector_dtype == np.float16
    blob = sqlite3.connect(tmp_path / "idx" / "catalogue.sqlite").execute("SELECT vec FROM vectors LIMIT 1").fetchone()[0]
    assert len(blob) == 2 * BoxDescriber.dim
    mesh = assets[2].load_mesh()
    exact = BoxDescriber().describe(np.asarray(mesh.vertices), np.asarray(mesh.faces), None)
    stored = idx.catalogue.vector("test#slab")
    assert stored.dtype == np.float32 and np.allclose(stored, exact, rtol=1e-3, atol=1e-4)
    assert np.array_equal(stored, exact.astype(np.float16).astype(np.float32))


def test_values_beyond_half_precision_fail_alone(tmp_path, assets):
    idx = AssetIndex.open(tmp_path / "idx", describer=HugeDescriber())
    rep = idx.add(assets)
    failed = dict(rep.failed)
    assert set(failed) == {"test#pole", "test#pole2"}
    assert "float16" in failed["test#pole"] and "test#pole" in failed["test#pole"]
    assert len(idx) == 4 and "test#pole" not in idx


def test_old_float32_index_still_read(tmp_path, assets):
    import sqlite3

    path = tmp_path / "idx"
    AssetIndex.open(path, describer=BoxDescriber()).add(assets[:2])
    # turn it into an index written before half precision: no vector_dtype key, float32 blobs
    db = sqlite3.connect(path / "catalogue.sqlite")
    rows = db.execute("SELECT row, vec FROM vectors").fetchall()
    db.executemany("UPDATE vectors SET vec=? WHERE row=?",
                   [(np.frombuffer(v, dtype=np.float16).astype(np.float32).tobytes(), r) for r, v in rows])
    db.execute("DELETE FROM meta WHERE key='vector_dtype'")
    db.commit()
    db.close()
    again = AssetIndex.open(path, describer=BoxDescriber())
    assert again.catalogue.vector_dtype == np.float32
    again.add(assets[2:4])
    assert len(again) == 4 and again.similar("test#slab", k=1)[0].asset_id == "test#slab2"
    blob = sqlite3.connect(path / "catalogue.sqlite").execute("SELECT vec FROM vectors").fetchall()
    assert {len(b[0]) for b in blob} == {4 * BoxDescriber.dim}


class BoxDescriberV2(BoxDescriber):
    """The same stand-in with other numbers: a new descriptor version."""

    version = "test-box-2"

    def describe(self, vertices, faces, size):
        return super().describe(vertices, faces, size)[::-1].copy()


class BrokenDescriber(BoxDescriberV2):
    """Crashes (not a FurnishError) on the fourth mesh it describes."""

    def __init__(self):
        self.calls = 0

    def describe(self, vertices, faces, size):
        self.calls += 1
        if self.calls == 4:
            raise RuntimeError("simulated crash midway")
        return super().describe(vertices, faces, size)


def test_stale_index_refused_then_upgraded(tmp_path, assets):
    from pathlib import Path

    from index.errors import FurnishError

    path = tmp_path / "idx"
    old = AssetIndex.open(path, describer=BoxDescriber())
    old.add(assets)
    old.catalogue.put_turned([(0, "some-turn", np.ones(BoxDescriber.dim, np.float32))])
    Path(assets[5].mesh.path).unlink()  # pole2's file is gone: it cannot be re-described
    with pytest.raises(FurnishError, match="furnish index upgrade"):
        AssetIndex.open(path, describer=BoxDescriberV2())
    idx = AssetIndex.open(path, describer=BoxDescriberV2(), stale_ok=True)
    assert idx.stale_version == "test-box-1"
    with pytest.raises(FurnishError, match="upgrade"):
        idx.similar("test#slab", k=1)
    with pytest.raises(FurnishError, match="upgrade"):
        idx.add(assets[:1])
    rep = upgrade(idx)
    assert sorted(rep.added) == sorted(a.id for a in assets[:5])
    assert [aid for aid, _ in rep.failed] == ["test#pole2"] and "removed" in rep.failed[0][1]
    assert idx.stale_version is None and len(idx) == 5 and "test#pole2" not in idx
    mesh = assets[2].load_mesh()
    want = BoxDescriberV2().describe(np.asarray(mesh.vertices), np.asarray(mesh.faces), None)
    assert np.allclose(idx.catalogue.vector("test#slab"), want, atol=1e-3)
    assert idx.catalogue.turned([0], {"some-turn"}) == {}
    assert idx.cells_missing() == []  # the surface cells do not depend on the descriptor: kept
    assert idx.similar("test#cube", k=1)[0].asset_id == "test#cube2"
    # reopened with the new describer, it is current
    assert AssetIndex.open(path, describer=BoxDescriberV2()).stale_version is None
    assert upgrade(idx).added == []


def test_upgrade_crash_leaves_the_old_index(tmp_path, assets):
    path = tmp_path / "idx"
    AssetIndex.open(path, describer=BoxDescriber()).add(assets)
    before = AssetIndex.open(path, describer=BoxDescriber()).catalogue.vectors()[1]
    idx = AssetIndex.open(path, describer=BrokenDescriber(), stale_ok=True)
    with pytest.raises(RuntimeError, match="midway"):
        upgrade(idx)
    again = AssetIndex.open(path, describer=BoxDescriber())
    assert np.array_equal(again.catalogue.vectors()[1], before) and len(again) == 6
    assert again.similar("test#slab", k=1)[0].asset_id == "test#slab2"


def test_import_paths_uses_the_empty_index_it_is_given(tmp_path, monkeypatch):
    """An empty AssetIndex is falsy (len 0): import_paths must still add to it, not to the default index."""
    import trimesh

    from index.importer import import_paths
    from index.store import AssetIndex

    monkeypatch.setenv("FURNISH_HOME", str(tmp_path / "home"))  # where a wrong default index would land
    f = tmp_path / "crate.obj"
    trimesh.creation.box(extents=[0.5, 0.4, 0.3]).export(f)
    idx = AssetIndex.open(tmp_path / "mine")
    rep = import_paths([f], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    assert len(rep.added) == 1 and len(idx) == 1
    assert not (tmp_path / "home" / "index").exists()


def test_query_by_an_indexed_file_leaves_it_out(tmp_path, assets):
    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    slab = next(a for a in assets if a.id == "test#slab")
    res = idx.similar(slab.mesh.path, k=3)
    assert "test#slab" not in [m.asset_id for m in res]
    assert res[0].asset_id == "test#slab2"
    # a file the index does not hold is compared with everything
    other = tmp_path / "new" / "slab.obj"
    other.parent.mkdir()
    trimesh.creation.box(extents=[2, 0.1, 1.05]).export(other)
    assert "test#slab" in [m.asset_id for m in idx.similar(other, k=3)]


def test_pose_with_one_axis_given_or_fixed_by_the_format(tmp_path, assets):
    """``pose_for``: one given axis leaves the other to the vote; glTF files are y up by their format."""
    from index.errors import AssetError
    from index.posing import pose_for
    from index.meshfiles import assets_from_path

    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    lying = trimesh.creation.box(extents=[0.1, 0.1, 2.0])  # a pole stored z up
    for suffix in ("obj", "glb"):
        lying.export(tmp_path / f"pole_zup.{suffix}")
    obj = assets_from_path(tmp_path / "pole_zup.obj", unit="m").assets[0]
    glb = assets_from_path(tmp_path / "pole_zup.glb", unit="m").assets[0]
    # the vote stands the OBJ up on its z axis; a glTF file keeps +y up, only its front is voted
    voted = pose_for(idx, obj)
    assert voted.extra["pose"]["up"] == "z" and voted.extra["pose"]["method"] == "index-vote"
    assert np.isclose(voted.size[1], 2.0)
    kept = pose_for(idx, glb)
    assert kept.extra["pose"]["up"] == "y" and "glTF" in kept.extra["pose"]["method"]
    assert np.isclose(kept.size[1], 0.1)
    assert pose_for(idx, glb, up="z").extra["pose"]["up"] == "z"  # the user's word beats the format's
    # --up alone: the front is voted among the 4 about it (front z, the default beside y up, is no front for z up)
    got = pose_for(idx, obj, up="z").extra["pose"]
    assert got["up"] == "z" and got["front"] in ("x", "-x", "y", "-y") and got["method"] == "index-vote, up given"
    # --front alone: the up axis among y and z that are perpendicular to it
    got = pose_for(idx, obj, front="x").extra["pose"]
    assert (got["up"], got["front"]) == ("z", "x") and got["method"] == "index-vote, front given"
    got = pose_for(idx, obj, front="z").extra["pose"]  # only y up is left: no choice, so sure
    assert (got["up"], got["front"]) == ("y", "z") and got["confidence"] == 1.0
    # an empty index keeps the given axis, with a perpendicular front
    empty = AssetIndex.open(tmp_path / "empty", describer=BoxDescriber())
    got = pose_for(empty, obj, up="z").extra["pose"]
    assert (got["up"], got["front"], got["confidence"]) == ("z", "-y", 0.0)
    with pytest.raises(AssetError, match="up: expected one of"):
        pose_for(idx, obj, up="w")


def test_bad_axes_refused_once_before_any_file(tmp_path, assets):
    """import_paths checks --up/--front before reading files: one clear error, the index untouched."""
    from index.errors import AssetError
    from index.importer import import_paths

    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    folder = tmp_path / "new"
    folder.mkdir()
    for i in range(3):
        trimesh.creation.box(extents=[0.2 + i, 0.3, 0.4]).export(folder / f"b{i}.obj")
    for up, front, msg in (("z", "z", "perpendicular"), ("up", None, "up: expected one of"), (None, "+x", "front: expected one of")):
        with pytest.raises(AssetError, match=msg):
            import_paths([folder], index=idx, up=up, front=front, log=lambda m: None)
    assert len(idx) == len(assets)


class SpacesDescriber(BoxDescriber):
    """BoxDescriber with shapesim's whitening, blend and calibration (small sizes)."""

    version = "test-spaces-1"

    def make_projection(self):
        from shapesim import PCAWhitener

        return PCAWhitener(n_components=3)

    def make_blend(self):
        from shapesim import BlendedProjection

        return BlendedProjection(n_components=3, n_pca=4)

    def make_calibration(self):
        from shapesim import Calibration

        return Calibration()


def _two_class_library(tmp_path, n=12, label_b="lamp"):
    rng = np.random.default_rng(4)
    out = []
    for i in range(n):  # tall thin poles and flat slabs, sizes spread within each class
        out.append(_asset(tmp_path, f"pole{i}", [0.1 + 0.05 * rng.random(), 1.5 + rng.random(), 0.1 + 0.05 * rng.random()], label_b))
        out.append(_asset(tmp_path, f"slab{i}", [1.5 + rng.random(), 0.1 + 0.05 * rng.random(), 0.8 + rng.random()], "table"))
    return out


def test_blended_space_is_the_default_and_persists(tmp_path, monkeypatch):
    import json

    import index.store as store

    monkeypatch.setattr(store, "MIN_FOR_BLEND", 16)
    monkeypatch.setattr(store, "MIN_BLEND_CLASSES", 2)
    monkeypatch.setattr(store, "MIN_FOR_PROJECTION", 16)
    path = tmp_path / "idx"
    idx = AssetIndex.open(path, describer=SpacesDescriber())
    idx.add(_two_class_library(tmp_path))
    assert idx.default_space() == "blend" and idx.info()["blend"] == {"classes": 2, "dim": 3 + 1}
    blend = idx.similar("test#pole3", k=6)
    shape = idx.similar("test#pole3", k=6, space="shape")
    assert {m.space for m in blend} == {"blend"} and {m.space for m in shape} == {"shape"}
    assert all(m.label == "lamp" for m in blend[:5])
    assert blend[0].score >= blend[-1].score and all(0.0 <= m.score <= 1.0 for m in blend)
    assert (path / "blend.faiss").is_file() and json.loads((path / "faiss.json").read_text())["derived"] == store.DERIVED_FORMAT
    # the shape space is the one an index without a blend searches: same matches, same scores
    class NoBlend(SpacesDescriber):
        make_blend = None

    plain = AssetIndex.open(tmp_path / "plain", describer=NoBlend())
    plain.add(_two_class_library(tmp_path))
    assert plain.default_space() == "shape" and plain.info()["blend"] == {"missing": "the describer has no blended space"}
    assert [(m.asset_id, round(m.score, 6)) for m in plain.similar("test#pole3", k=6)] == \
           [(m.asset_id, round(m.score, 6)) for m in shape]
    idx.close()
    again = AssetIndex.open(path, describer=SpacesDescriber())
    assert [(m.asset_id, m.distance) for m in again.similar("test#pole3", k=6)] == [(m.asset_id, m.distance) for m in blend]
    assert again._blend_faiss is not None
    # the blend's shape part is the shape space's whitener: stored once, and one object again after reading
    with np.load(path / "state.npz") as z:
        assert bool(z["blend_shared_whitener"]) and not any(k.startswith("blend_w_") for k in z.files)
        assert any(k.startswith("proj_") for k in z.files)
    assert again._blend.whitener_ is again._proj
    # derived files of an older format (before the blend) are rebuilt on open, not trusted
    side = json.loads((path / "faiss.json").read_text())
    (path / "faiss.json").write_text(json.dumps({k: v for k, v in side.items() if k != "derived"}))
    (path / "blend.faiss").unlink()
    again.close()
    third = AssetIndex.open(path, describer=SpacesDescriber())
    assert [(m.asset_id, m.distance) for m in third.similar("test#pole3", k=6)] == [(m.asset_id, m.distance) for m in blend]
    assert (path / "blend.faiss").is_file()
    with pytest.raises(ValueError, match="space must be one of"):
        third.similar("test#pole3", space="class")


def test_no_blend_without_enough_labelled_models(tmp_path, monkeypatch):
    import index.store as store

    monkeypatch.setattr(store, "MIN_FOR_PROJECTION", 16)
    idx = AssetIndex.open(tmp_path / "idx", describer=SpacesDescriber())
    idx.add(_two_class_library(tmp_path, label_b="other"))  # 12 tables, 12 unnamed: below MIN_FOR_BLEND (64)
    assert idx.default_space() == "shape"
    assert "12 assets carry a class label" in idx.info()["blend"]["missing"]
    assert {m.space for m in idx.similar("test#slab1", k=3)} == {"shape"}
    with pytest.raises(ValueError, match="no blended space .*12 assets"):
        idx.similar("test#slab1", k=3, space="blend")
    idx.close()
    assert "12 assets" in AssetIndex.open(tmp_path / "idx", describer=SpacesDescriber()).info()["blend"]["missing"]
    # enough labelled assets but too few classes (2 < MIN_BLEND_CLASSES): no blend either
    monkeypatch.setattr(store, "MIN_FOR_BLEND", 16)
    few = AssetIndex.open(tmp_path / "few", describer=SpacesDescriber())
    few.add(_two_class_library(tmp_path))
    assert few.default_space() == "shape" and f"in 2 classes; the blended space needs 16 in {store.MIN_BLEND_CLASSES}" in \
        few.info()["blend"]["missing"]


def test_derived_state_rebuilt_in_memory_when_the_folder_cannot_be_written(tmp_path, assets, monkeypatch):
    import json

    path = tmp_path / "idx"
    idx = AssetIndex.open(path, describer=BoxDescriber())
    idx.add(assets)
    before = [m.asset_id for m in idx.similar("test#pole", k=5)]
    idx.close()
    side = json.loads((path / "faiss.json").read_text())
    (path / "faiss.json").write_text(json.dumps({k: v for k, v in side.items() if k != "derived"}))  # an older format
    stamp = (path / "faiss.json").read_text()

    def refuse(*_args, **_kw):
        raise PermissionError(13, "Permission denied", str(path / ".lock"))

    for where in ("lock", "write"):
        ro = AssetIndex.open(path, describer=BoxDescriber())
        if where == "lock":  # a read-only folder: not even the lock file can be made
            monkeypatch.setattr(type(ro._lock), "acquire", refuse)
        else:
            monkeypatch.setattr("index.store.np.savez", refuse)
        with pytest.warns(RuntimeWarning, match="cannot be written"):
            got = [m.asset_id for m in ro.similar("test#pole", k=5)]
        assert got == before and (path / "faiss.json").read_text() == stamp
        monkeypatch.undo()
        ro.close()


def test_surface_cells_stored_on_add_and_filled_for_older_indexes(tmp_path, assets):
    """Pose recovery compares the models' surface cells: added with each asset, computed (and
    stored) when an index made before them is asked for them, kept through an upgrade."""
    from shapesim.surface import surface_cells

    from index.pose import CELL_GRID, CELLS_KEY, model_cells

    idx = AssetIndex.open(tmp_path / "idx", describer=BoxDescriber())
    idx.add(assets)
    assert idx.cells_missing() == []
    rows = sorted(idx.catalogue.rows_with_turned(CELLS_KEY))
    cube = idx.catalogue.row_of("test#cube")
    mesh = idx.get("test#cube").load_mesh()
    want = surface_cells(np.asarray(mesh.vertices), np.asarray(mesh.faces), CELL_GRID)
    assert np.allclose(model_cells(idx, [cube])[0], want, atol=1e-3)  # half-precision storage
    # an index from before: no cells stored
    with idx.catalogue.transaction() as db:
        db.execute("DELETE FROM turned WHERE rot=?", (CELLS_KEY,))
    again = AssetIndex.open(idx.path, describer=BoxDescriber())
    assert again.cells_missing() == rows
    got = model_cells(again, [cube])  # computed from the mesh and stored
    assert np.allclose(got[0], want, atol=1e-3) and cube not in again.cells_missing()
    ticks = []
    assert fill_cells(again, progress=ticks.append) == len(rows) - 1 and len(ticks) == len(rows) - 1
    assert AssetIndex.open(idx.path, describer=BoxDescriber()).cells_missing() == []
