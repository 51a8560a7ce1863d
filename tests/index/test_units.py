"""Choosing a mesh file's unit by its shape (``index.units``, ``pose_for``, ``furnish add``)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from index.asset import Asset, MeshRef
from index.errors import AssetError
from index.importer import import_paths
from index.posing import pose_for, unit_line, with_unit
from index.meshfiles import assets_from_path
from index.store import AssetIndex
from index.units import SURE_UNIT_MARGIN, plausible_units, vote_unit

from describers import SizedBoxDescriber  # proportions and log extents: a shape and its size


KNOWN = {  # name: (extents in metres, label)
    "chair1": ([0.45, 0.90, 0.45], "chair"), "chair2": ([0.48, 0.95, 0.50], "chair"),
    "vase1": ([0.20, 0.30, 0.21], "vase"), "vase2": ([0.22, 0.33, 0.20], "vase"),
    "wardrobe1": ([1.00, 2.00, 0.60], "wardrobe"), "wardrobe2": ([1.20, 2.10, 0.62], "wardrobe"),
}


@pytest.fixture
def index(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    assets = []
    for name, (ext, label) in KNOWN.items():
        path = lib / f"{name}.obj"
        trimesh.creation.box(extents=ext).export(path)
        assets.append(Asset(id=f"known#{name}", name=name, category=label, source="known", licence="CC0",
                            size=np.asarray(ext, float), mesh=MeshRef(path=str(path), file_type="obj"),
                            extra={"label": label}))
    idx = AssetIndex.open(tmp_path / "idx", describer=SizedBoxDescriber())
    idx.add(assets)
    return idx


def _file(tmp_path, name, extents_m, metres_per_unit):
    path = tmp_path / "new" / f"{name}.obj"
    path.parent.mkdir(exist_ok=True)
    trimesh.creation.box(extents=np.asarray(extents_m) / metres_per_unit).export(path)
    return path


def test_plausible_units():
    assert plausible_units(0.9) == ["m"]
    assert plausible_units(36.0) == ["cm", "in"]
    assert plausible_units(100.0) == ["cm", "mm", "in"]
    assert plausible_units(1e7) == []
    with pytest.raises(AssetError, match="unknown units"):
        plausible_units(1.0, candidates=("m", "furlong"))


@pytest.mark.parametrize("name, extents, unit, rule", [
    ("chair_in", [0.46, 0.92, 0.46], "in", "cm"),   # the rule reads 36 units as a 36 cm chair
    ("vase_mm", [0.21, 0.31, 0.20], "mm", "cm"),    # ... and 310 units as a 3.1 m vase
    ("chair_cm", [0.46, 0.92, 0.46], "cm", "cm"),   # the vote keeps what the rule had right
    ("wardrobe_in", [1.1, 2.05, 0.6], "in", "cm"),
])
def test_the_unit_is_voted_by_shape(tmp_path, index, name, extents, unit, rule):
    from index.meshfiles import UNITS

    path = _file(tmp_path, name, extents, UNITS[unit])
    asset = assets_from_path(path).assets[0]  # unit="auto": the rule alone
    assert asset.extra["unit"] == rule and asset.extra["unit_chosen"] == "auto"
    posed = pose_for(index, asset, up="y", front="z")
    assert posed.extra["unit"] == unit and posed.extra["unit_chosen"] == "shape vote"
    assert np.allclose(posed.size, extents, rtol=1e-6)
    assert np.isclose(posed.mesh.unit, UNITS[unit])
    assert np.allclose(np.ptp(posed.load_mesh().vertices, axis=0), extents, rtol=1e-6)  # the mesh agrees with its size
    vote = posed.extra["unit_vote"]
    assert vote["unit"] == unit and vote["runner_up"] in plausible_units(max(extents) / UNITS[unit])
    assert vote["sure"] == (vote["margin"] >= SURE_UNIT_MARGIN)
    assert f"unit {unit} by shape" in unit_line(posed.extra)


def test_the_pose_is_recovered_again_at_the_voted_unit(tmp_path, index):
    """A chair in inches stored z up: pose first at the rule's unit, then the unit, then the pose again."""
    path = tmp_path / "chair_zup.obj"
    mesh = trimesh.creation.box(extents=np.array([0.46, 0.92, 0.46]) / 0.0254)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # y up -> z up
    mesh.export(path)
    posed = pose_for(index, assets_from_path(path).assets[0])
    assert posed.extra["pose"]["up"] in ("z", "-z") and posed.extra["unit"] == "in"
    assert np.allclose(posed.size, [0.46, 0.92, 0.46], rtol=1e-6)
    # cm against in (a factor 2.54) is decided by the poses recovered at each, the shape vote kept beside
    vote = posed.extra["unit_vote"]
    assert vote["decided_by"] == "poses recovered at cm and in" and set(vote["costs"]) == {"cm", "in"}
    assert vote["shape_vote"]["unit"] in ("cm", "in") and set(vote["shape_vote"]["costs"]) == {"cm", "in"}
    # the same chair in centimetres stays in centimetres
    mesh.apply_scale(2.54)
    mesh.export(path)
    posed = pose_for(index, assets_from_path(path).assets[0])
    assert posed.extra["unit"] == "cm" and posed.extra["unit_vote"]["runner_up"] == "in"
    assert np.allclose(posed.size, [0.46, 0.92, 0.46], rtol=1e-6)


def test_no_vote_when_the_unit_is_given_or_nothing_can_vote(tmp_path, index):
    path = _file(tmp_path, "chair_in", [0.46, 0.92, 0.46], 0.0254)
    given = pose_for(index, assets_from_path(path, unit="cm").assets[0], up="y", front="z")
    assert given.extra["unit"] == "cm" and given.extra["unit_chosen"] == "given" and "unit_vote" not in given.extra
    assert unit_line(given.extra) == ""
    empty = AssetIndex.open(tmp_path / "empty", describer=SizedBoxDescriber())
    kept = pose_for(empty, assets_from_path(path).assets[0])
    assert kept.extra["unit"] == "cm" and kept.extra["unit_chosen"] == "auto"
    one = _file(tmp_path, "chair_m", [0.46, 0.92, 0.46], 1.0)  # only metres are plausible: nothing to vote
    got = pose_for(index, assets_from_path(one).assets[0], up="y", front="z")
    assert got.extra["unit"] == "m" and "unit_vote" not in got.extra


def test_vote_unit_errors_and_held_out_models(tmp_path, index):
    v = trimesh.creation.box(extents=[18.0, 36.0, 18.0])
    with pytest.raises(AssetError, match="empty index"):
        vote_unit(AssetIndex.open(tmp_path / "empty", describer=SizedBoxDescriber()), v.vertices, v.faces)
    with pytest.raises(AssetError, match="plausible furniture"):
        vote_unit(index, v.vertices * 1e6, v.faces)
    with pytest.raises(AssetError, match="unknown units"):
        vote_unit(index, v.vertices, v.faces, candidates=("cm", "cubit"))
    assert vote_unit(index, v.vertices, v.faces).unit == "in"
    # with the chairs left out, the nearest known shapes are vases and wardrobes: the vote changes
    held = vote_unit(index, v.vertices, v.faces, exclude=("known#chair1", "known#chair2"))
    assert set(held.costs) == {"cm", "in"}
    assert held.costs != vote_unit(index, v.vertices, v.faces).costs


def test_with_unit_rescales_size_and_mesh(tmp_path):
    path = _file(tmp_path, "box", [0.4, 0.9, 0.4], 0.01)
    a = assets_from_path(path).assets[0]
    b = with_unit(a, "mm")
    assert np.allclose(b.size, np.asarray(a.size) / 10) and b.mesh.unit == 0.001 and b.extra["unit"] == "mm"
    with pytest.raises(AssetError, match="unit: expected one of"):
        with_unit(a, "cubit")


def test_furnish_add_reports_the_voted_unit(tmp_path, index):
    path = _file(tmp_path, "chair_in", [0.46, 0.92, 0.46], 0.0254)
    lines = []
    rep = import_paths([path], index=index, up="y", front="z", log=lines.append)
    assert len(rep.added) == 1
    assert any("unit in by shape (runner-up cm" in line for line in lines), lines
    got = index.get(rep.added[0])
    assert got.extra["unit"] == "in" and np.allclose(got.size, [0.46, 0.92, 0.46], rtol=1e-6)
