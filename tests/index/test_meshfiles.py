"""Plain mesh files and folders as assets: formats, units, bad inputs."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from index.errors import AssetError
from index.labels import label_from_name
from index.meshfiles import assets_from_path, guess_unit, parse_unit

CHAIR = (0.45, 0.9, 0.42)  # width, height, depth in metres


def _box(path, extents=CHAIR, **kw):
    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.box(extents=extents).export(path, **kw)
    return path


def _failed(result):
    return dict(result.failed)


@pytest.mark.parametrize("suffix", ["obj", "ply", "stl", "off", "glb", "gltf"])
def test_each_format_gives_a_canonical_asset(tmp_path, suffix):
    _box(tmp_path / "lib" / f"office_chair.{suffix}")
    result = assets_from_path(tmp_path / "lib", unit="m")
    assert not result.failed
    (asset,) = result.assets
    assert asset.id == "lib#office_chair" and asset.source == "lib"
    assert asset.name == "office chair" and asset.extra["label"] == label_from_name("office chair")
    assert asset.licence == "unknown" and asset.mesh.member is None
    assert asset.mesh.file_type == suffix and asset.extra["format"] == suffix
    np.testing.assert_allclose(asset.size, CHAIR, atol=1e-6)  # glTF stores float32
    lo, hi = asset.load_mesh().bounds
    np.testing.assert_allclose(hi - lo, asset.size, atol=1e-12)
    assert lo[1] == pytest.approx(0.0) and lo[0] == pytest.approx(-hi[0]) and lo[2] == pytest.approx(-hi[2])


def test_obj_with_mtl_and_companion_files(tmp_path):
    folder = tmp_path / "set"
    folder.mkdir()
    mtl = "newmtl wood\nKd 0.5 0.3 0.1\nmap_Kd wood.png\n"
    (folder / "table.mtl").write_text(mtl)
    (folder / "wood.png").write_bytes(b"\x89PNG not really")
    (folder / "README.txt").write_text("notes")
    box = trimesh.creation.box(extents=(1.2, 0.75, 0.8))
    lines = ["mtllib table.mtl", "usemtl wood"] + [f"v {x} {y} {z}" for x, y, z in box.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in box.faces]
    (folder / "table.obj").write_text("\n".join(lines) + "\n")
    result = assets_from_path(folder, licence="CC0")
    assert not result.failed  # materials, textures and notes are companions, not failures
    (asset,) = result.assets
    np.testing.assert_allclose(asset.size, (1.2, 0.75, 0.8))
    assert asset.licence == "CC0" and asset.extra["unit"] == "m"


def test_folder_is_recursive_with_ids_and_categories(tmp_path):
    root = tmp_path / "models"
    _box(root / "chairs" / "office.obj")
    _box(root / "chairs" / "kitchen" / "stool.ply", extents=(0.35, 0.65, 0.35))
    _box(root / "wardrobe.stl", extents=(1.0, 2.0, 0.6))
    result = assets_from_path(root, library="mine")
    assert not result.failed
    by_id = {a.id: a for a in result.assets}
    assert set(by_id) == {"mine#chairs/office", "mine#chairs/kitchen/stool", "mine#wardrobe"}
    assert by_id["mine#chairs/office"].category == "chairs"
    assert by_id["mine#chairs/kitchen/stool"].category == "chairs"
    assert by_id["mine#wardrobe"].category == label_from_name("wardrobe")
    assert by_id["mine#chairs/kitchen/stool"].extra["file"] == "chairs/kitchen/stool.ply"
    assert all(a.source == "mine" for a in result.assets)
    given = assets_from_path(root, category="Bedroom")
    assert {a.category for a in given.assets} == {"Bedroom"}
    assert {a.source for a in given.assets} == {"models"}


def test_single_file_name_library_and_rotation(tmp_path):
    # a z-up file: 0.45 wide, 0.42 deep, 0.9 tall along z
    path = _box(tmp_path / "zup" / "chair.obj", extents=(0.45, 0.42, 0.9))
    (asset,) = assets_from_path(path, name="My chair", rotation=[[1, 0, 0], [0, 0, 1], [0, -1, 0]]).assets
    assert asset.id == "zup#chair" and asset.source == "zup" and asset.name == "My chair"
    np.testing.assert_allclose(asset.size, CHAIR)
    np.testing.assert_allclose(np.ptp(asset.load_mesh().vertices, axis=0), CHAIR)
    with pytest.raises(AssetError, match="single file"):
        assets_from_path(tmp_path / "zup", name="My chair")
    with pytest.raises(AssetError, match="rotation"):
        assets_from_path(path, rotation=[1, 0, 0])


def test_duplicate_stems_are_reported(tmp_path):
    _box(tmp_path / "d" / "chair.obj")
    _box(tmp_path / "d" / "chair.ply")
    result = assets_from_path(tmp_path / "d")
    assert [a.id for a in result.assets] == ["d#chair"]
    (reason,) = [r for k, r in result.failed if k == "d#chair"]
    assert "duplicate id" in reason and "chair.ply" in reason


# ---------------------------------------------------------------- units

def test_parse_unit():
    assert parse_unit("m") == (1.0, "m") and parse_unit("CM") == (0.01, "cm") and parse_unit("mm") == (0.001, "mm")
    assert parse_unit("in") == (0.0254, "in") and parse_unit(0.01) == (0.01, "cm") and parse_unit("0.5") == (0.5, "0.5")
    assert parse_unit("auto") == (None, "auto")
    for bad in ("furlong", -1.0, 0, float("nan"), True, None, "inf"):
        with pytest.raises(AssetError, match="unit"):
            parse_unit(bad)


def test_guess_unit_prefers_metres_then_the_size_nearest_a_metre():
    assert guess_unit(0.9) == "m" and guess_unit(5.5) == "m"  # metres win while plausible
    assert guess_unit(45.0) == "cm" and guess_unit(200.0) == "cm"
    assert guess_unit(450.0) == "mm" and guess_unit(2000.0) == "mm"
    assert guess_unit(0.001) is None and guess_unit(1e7) is None


def test_45_metre_chair_is_flagged_with_explicit_metres(tmp_path):
    path = _box(tmp_path / "u" / "chair.obj", extents=(45, 90, 42))
    result = assets_from_path(path, unit="m")
    assert not result.assets
    reason = _failed(result)["u#chair"]
    assert "implausible" in reason and "90 m" in reason and "'cm'" in reason and "chair.obj" in reason
    (asset,) = assets_from_path(path, unit="cm").assets
    np.testing.assert_allclose(asset.size, CHAIR)
    assert asset.extra["unit"] == "cm" and asset.extra["unit_chosen"] == "given"


def test_45_metre_chair_is_fixed_by_auto(tmp_path):
    path = _box(tmp_path / "u" / "chair.obj", extents=(45, 90, 42))
    (asset,) = assets_from_path(path).assets
    assert asset.extra["unit"] == "cm" and asset.extra["unit_chosen"] == "auto"
    np.testing.assert_allclose(asset.size, CHAIR)
    assert asset.mesh.unit == 0.01
    np.testing.assert_allclose(np.ptp(asset.load_mesh().vertices, axis=0), CHAIR)


def test_millimetres_suggested_and_chosen(tmp_path):
    path = _box(tmp_path / "u" / "chair.stl", extents=(450, 900, 420))
    assert "'mm'" in _failed(assets_from_path(path, unit="m"))["u#chair"]
    (asset,) = assets_from_path(path, unit="auto").assets
    assert asset.extra["unit"] == "mm"
    np.testing.assert_allclose(asset.size, CHAIR, atol=1e-6)


def test_too_small_with_explicit_unit_and_implausible_for_auto(tmp_path):
    path = _box(tmp_path / "u" / "chair.off")
    reason = _failed(assets_from_path(path, unit="mm"))["u#chair"]
    assert "implausible" in reason and "'m'" in reason
    huge = _box(tmp_path / "v" / "city.obj", extents=(1e7, 1e6, 1e7))
    reason = _failed(assets_from_path(huge))["v#city"]
    assert "implausible" in reason and "unit=" in reason


def test_inches_and_numeric_units(tmp_path):
    path = _box(tmp_path / "u" / "chair.ply", extents=(18, 36, 16))
    (inch,) = assets_from_path(path, unit="in").assets
    np.testing.assert_allclose(inch.size, np.array([18, 36, 16]) * 0.0254)
    (num,) = assets_from_path(path, unit=0.0254).assets
    np.testing.assert_allclose(num.size, inch.size)
    with pytest.raises(AssetError, match="unit"):
        assets_from_path(path, unit="cubits")


# ---------------------------------------------------------------- bad inputs

def test_bad_inputs_are_reported_with_reasons(tmp_path):
    d = tmp_path / "bad"
    d.mkdir()
    (d / "empty.obj").write_bytes(b"")
    (d / "nan.obj").write_text("v 0 0 0\nv 1 0 nan\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n")
    trimesh.PointCloud(np.random.default_rng(0).random((20, 3))).export(d / "cloud.ply")
    (d / "text.obj").write_text("Dear user,\nthis is a letter, not a mesh.\n")
    (d / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n")
    (d / "dot.obj").write_text("v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n")
    (d / "garbage.glb").write_bytes(b"glTF garbage bytes")
    (d / "model.fbx").write_bytes(b"Kaydara FBX Binary")
    _box(d / "good.obj")
    result = assets_from_path(d)
    assert [a.id for a in result.assets] == ["bad#good"]
    failed = _failed(result)
    expected = {
        "bad#empty": "empty",
        "bad#nan": "NaN",
        "bad#cloud": "not a triangle mesh",
        "bad#text": "no triangle faces",
        "bad#flat": "flat",
        "bad#dot": "coincide",
        "bad#garbage": "could not be read as glb",
        "bad#model": "not supported",
    }
    assert set(failed) == set(expected)
    for key, fragment in expected.items():
        assert fragment in failed[key], (key, failed[key])
        assert str(d) in failed[key]


def test_missing_path_raises(tmp_path):
    with pytest.raises(AssetError, match="no such file or folder"):
        assets_from_path(tmp_path / "nothing")


def test_empty_folder_gives_an_empty_result(tmp_path):
    result = assets_from_path(tmp_path)
    assert result.assets == [] and result.failed == []


def test_a_mesh_file_read_from_disk_equals_its_bytes_read_and_an_empty_one_is_named(tmp_path):
    from index.meshio import forget_last_mesh, load_mesh_bytes, load_mesh_file

    path = tmp_path / "box.obj"
    trimesh.creation.box((1.0, 2.0, 0.5)).export(path)
    forget_last_mesh()
    on_disk = load_mesh_file(path)
    from_bytes = load_mesh_bytes(path.read_bytes(), "obj", name=str(path))
    assert np.array_equal(on_disk.vertices, from_bytes.vertices) and np.array_equal(on_disk.faces, from_bytes.faces)
    empty = tmp_path / "empty.obj"
    empty.write_bytes(b"")
    with pytest.raises(AssetError, match="empty.obj: file is empty"):
        load_mesh_file(empty)
