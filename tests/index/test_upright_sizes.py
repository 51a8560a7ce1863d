"""A model's own geometry and its class's real size in its pose and unit (``index.upright``, ``index.sizes``)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from index.asset import Asset, MeshRef
from index.errors import AssetError
from index.meshfiles import UNITS, assets_from_path
from index.pose import AXES, recover_pose, rotation_from_axes
from index.posing import named_class, pose_for, unit_line
from index.sizes import SIZE_SD_FLOOR, class_members, size_cost, size_model, sized_unit, unit_costs
from index.store import AssetIndex
from index.upright import axis_asymmetry, axis_cues, resting_axes, surface_samples, symmetry_costs

from describers import SizedBoxDescriber


def _of_boxes(parts) -> trimesh.Trimesh:
    """One mesh of boxes ``[(extents, centre)]``."""
    boxes = []
    for ext, centre in parts:
        b = trimesh.creation.box(extents=ext)
        b.apply_translation(centre)
        boxes.append(b)
    return trimesh.util.concatenate(boxes)


def box_chair() -> trimesh.Trimesh:
    """A chair of boxes, y up, its back at -z: seat 0.45 m wide and deep at 0.45 m, four legs, a back up to 0.925 m."""
    parts = [((0.45, 0.05, 0.45), (0.0, 0.45, 0.0)), ((0.45, 0.45, 0.04), (0.0, 0.70, -0.205))]
    parts += [((0.04, 0.425, 0.04), (x, 0.2125, z)) for x in (-0.2, 0.2) for z in (-0.2, 0.2)]
    return _of_boxes(parts)


def box_bed() -> trimesh.Trimesh:
    """A bed of boxes, y up: a 1.6 x 0.3 x 2.0 m base on four short legs, a headboard at -z up to 1.0 m."""
    parts = [((1.6, 0.3, 2.0), (0.0, 0.25, 0.0)), ((1.6, 0.9, 0.06), (0.0, 0.55, -0.97))]
    parts += [((0.08, 0.1, 0.08), (x, 0.05, z)) for x in (-0.75, 0.75) for z in (-0.95, 0.95)]
    return _of_boxes(parts)


def _in_pose(mesh: trimesh.Trimesh, up: str, front: str) -> trimesh.Trimesh:
    """``mesh`` (canonical: y up, z front) written with its up along file axis ``up`` and its front along ``front``."""
    rot = rotation_from_axes(up, front)  # file -> canonical; the file is canonical @ rot
    out = mesh.copy()
    out.vertices = np.asarray(mesh.vertices) @ rot
    return out


def _index(tmp_path, models: dict) -> AssetIndex:
    """An index of ``{name: (mesh in metres, y up, label)}`` with the box describer (extents only)."""
    lib = tmp_path / "lib"
    lib.mkdir(exist_ok=True)
    assets = []
    for name, (mesh, label) in models.items():
        path = lib / f"{name}.obj"
        mesh.export(path)
        assets.append(Asset(id=f"known#{name}", name=name, category=label, source="known", licence="CC0",
                            size=np.ptp(np.asarray(mesh.vertices), axis=0), mesh=MeshRef(path=str(path), file_type="obj"),
                            extra={"label": label}))
    idx = AssetIndex.open(tmp_path / "idx", describer=SizedBoxDescriber())
    idx.add(assets)
    return idx


def test_a_chair_rests_on_its_legs_not_upside_down():
    chair = box_chair()
    rest = resting_axes(chair.vertices, chair.faces)
    assert rest["y"] and not rest["-y"]  # on its legs; upside down it would stand on the back's top edge
    assert rest["z"] and not rest["-z"]  # on its back it lies stably (legs and back); on its front it tips
    asym = axis_asymmetry(surface_samples(chair.vertices, chair.faces))
    assert asym[0] < 0.2 * min(asym[1], asym[2])  # mirrored left to right it is itself
    # file axes follow the mesh: the chair written x up has its top-bottom asymmetry on file x
    lying = _in_pose(chair, "x", "y")
    turned = axis_asymmetry(surface_samples(lying.vertices, lying.faces))
    assert np.isclose(turned[0], asym[1], rtol=0.2) and turned[2] < 0.2 * turned[0]


def test_symmetry_costs_prefer_an_asymmetric_up_and_a_symmetric_side():
    from index.upright import AxisCues

    cues = AxisCues(np.array([0.01, 0.08, 0.04]), {a: True for a in AXES})
    costs = symmetry_costs(cues, [("y", "z"), ("x", "z"), ("z", "y"), ("y", "x")])
    assert np.argmin(costs) == 0 and np.argmax(costs) == 1
    assert np.all(np.abs(costs) <= 1.0)
    flat = axis_cues(np.zeros((3, 3)), np.array([[0, 1, 2]]))  # no area: no preference
    assert np.all(flat.asymmetry == 0) and all(flat.resting.values())
    with pytest.raises(AssetError, match="positive area"):
        surface_samples(np.zeros((3, 3)), np.array([[0, 1, 2]]))


@pytest.mark.parametrize("up, front", [("-x", "z"), ("x", "-y"), ("-y", "x"), ("z", "y")])
def test_a_chair_lying_on_its_side_or_upside_down_is_stood_up(tmp_path, up, front):
    """The box describer sees extents only: upright and upside down look the same to the vote, and
    where the chair can rest decides."""
    idx = _index(tmp_path, {"chair": (box_chair(), "chair"), "bed": (box_bed(), "bed")})
    chair = _in_pose(box_chair(), up, front)
    pose = recover_pose(idx, chair.vertices, chair.faces, ups=tuple(AXES))
    assert pose.up == up
    if up.lstrip("-") != "y":
        pose = recover_pose(idx, chair.vertices, chair.faces, ups=tuple(AXES), resting_weight=0.0, symmetry_weight=0.0)
        opposite = {(u, f) for u, f, c in pose.costs if u == (up[1:] if up.startswith("-") else "-" + up)}
        best = min(c for _, _, c in pose.costs)
        # without the geometry's cues, the chair on its head ties with the upright one
        assert any(np.isclose(c, best) for u, f, c in pose.costs if (u, f) in opposite)


def test_a_bed_written_z_up_is_stood_up_by_pose_for(tmp_path):
    idx = _index(tmp_path, {"chair": (box_chair(), "chair"), "bed": (box_bed(), "bed")})
    path = tmp_path / "new" / "model.obj"
    path.parent.mkdir()
    _in_pose(box_bed(), "z", "x").export(path)
    posed = pose_for(idx, assets_from_path(path, unit="m").assets[0])
    assert posed.extra["pose"]["up"] == "z"
    assert np.allclose(posed.size, np.ptp(box_bed().vertices, axis=0), atol=1e-6)  # 0.6 m high, not 2 m


def test_class_sizes_learned_from_the_index(tmp_path):
    idx = _index(tmp_path, {"chair": (box_chair(), "chair"), "bed": (box_bed(), "bed"),
                            "bed2": (box_bed().apply_scale([1.1, 1.0, 1.05]), "bed")})
    model = size_model(idx)
    assert set(model) == {"chair", "bed"} and model["bed"].models == 2
    assert np.all(model["chair"].sd == SIZE_SD_FLOOR)  # one model: the floor, not a zero spread
    bed = np.ptp(box_bed().vertices, axis=0)
    assert size_cost(model["bed"], bed) < 0.2
    assert size_cost(model["bed"], bed[[1, 0, 2]]) > 2.0  # a bed on its side: 1.6 m high
    assert np.isclose(size_cost(model["bed"], bed[[1, 0, 2]], posed=False), size_cost(model["bed"], bed, posed=False))
    costs = unit_costs(model["bed"], bed / UNITS["in"], ["cm", "in"])
    assert costs["in"] < 0.2 < 4.0 < costs["cm"]
    assert sized_unit(model, "bed", bed / UNITS["in"], "cm", ["cm", "in"])[0] == "in"
    assert sized_unit(model, "bed", bed / UNITS["in"], "in", ["cm", "in"]) is None  # the vote was right
    assert sized_unit(model, "other", bed / UNITS["in"], "cm", ["cm", "in"]) is None  # never judged
    assert sized_unit(model, "sofa", bed / UNITS["in"], "cm", ["cm", "in"]) is None  # nothing known of it
    with pytest.raises(AssetError, match="unknown"):
        unit_costs(model["bed"], bed, ["cm", "furlong"])
    assert size_model(idx, exclude={"known#bed2"})["bed"].models == 1
    assert [m[0] for m in class_members(idx, "bed")] == ["known#bed", "known#bed2"]
    assert [m[0] for m in class_members(idx, "bed", exclude={"known#bed"})] == ["known#bed2"]
    assert class_members(idx, "sofa") == []


def test_a_bed_in_inches_gets_inches_from_its_class_size(tmp_path):
    """A toy box shaped like a bed 2.54 times smaller: the shape vote cannot tell a bed in inches from
    the toy in centimetres (and handicaps inches); the name says bed, and beds are 2 m long."""
    bed = box_bed()
    toy = box_bed().apply_scale(1 / 2.54)
    idx = _index(tmp_path, {"bed": (bed, "bed"), "toy": (toy, "box"),
                            "toy2": (toy.copy().apply_scale([1.1, 1.0, 1.05]), "box"), "chair": (box_chair(), "chair")})
    folder = tmp_path / "new"
    folder.mkdir()
    inches = box_bed().apply_scale(1 / UNITS["in"])
    for stem in ("bed", "model"):
        inches.export(folder / f"{stem}.obj")
    named = pose_for(idx, assets_from_path(folder / "bed.obj").assets[0], up="y", front="z")
    nameless = pose_for(idx, assets_from_path(folder / "model.obj").assets[0], up="y", front="z")
    assert named_class(assets_from_path(folder / "bed.obj").assets[0]) == "bed"
    assert named_class(assets_from_path(folder / "model.obj").assets[0]) is None
    assert nameless.extra["unit"] == "cm"  # the toy's size: what the shape vote alone takes
    assert named.extra["unit"] == "in" and named.extra["unit_vote"]["decided_by"] == "the size of a bed"
    assert named.extra["unit_vote"]["voted"] == "cm"
    assert unit_line(named.extra) == "unit in by the size of a bed (the shape voted cm)"
    assert unit_line(nameless.extra).startswith("unit cm by shape")
    assert np.allclose(named.size, np.ptp(bed.vertices, axis=0), rtol=1e-6)


def test_the_class_its_names_say_votes_the_pose(tmp_path):
    """A plain 0.45 x 0.925 x 0.45 m box looks as much like an upright chair as like a bench of that
    size lying lengthwise; its name says which it is, and that class's models decide the pose."""
    chair = trimesh.creation.box(extents=[0.45, 0.925, 0.45])
    bench = trimesh.creation.box(extents=[0.925, 0.45, 0.45])
    idx = _index(tmp_path, {"chair": (chair, "chair"), "bench": (bench, "bench")})
    folder = tmp_path / "new"
    folder.mkdir()
    standing = _in_pose(chair, "z", "x")  # 0.925 m along file z
    got = {}
    for stem in ("chair", "bench"):
        standing.export(folder / f"{stem}.obj")
        posed = pose_for(idx, assets_from_path(folder / f"{stem}.obj", unit="m").assets[0])
        got[stem] = posed.extra["pose"]
        assert got[stem]["class_vote"] == stem
    assert got["chair"]["up"] == "z" and np.isclose(pose_for(idx, assets_from_path(folder / "chair.obj", unit="m")
                                                               .assets[0]).size[1], 0.925)
    assert got["bench"]["up"] == "y"
