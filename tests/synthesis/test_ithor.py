"""iTHOR/RoboTHOR reader and the procthor ground truth.

Unit tests build a tiny metadata dict; the ``realdata`` tests read the cached
procthor wheel (fetched on first use).
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from synthesis.errors import CorpusError
from synthesis.readers.ithor import (
    FIXTURE_TYPES,
    METADATA_MEMBER,
    PART_TYPES,
    SCENE_KEYS,
    load_ithor,
    read_wheel_json,
    rooms_from_metadata,
    thor_label,
    unity_to_world,
    unity_yaw,
)
from synthesis.readers.procthor_truth import (
    asset_group_files,
    asset_group_pairs,
    placement_annotations,
    related_label_pairs,
)
from synthesis.room import front_vector, wrap_angle

# ---------------------------------------------------------------------------
# unit tests on a hand-made metadata dict


def _box(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = [[x, y, z] for x in (hi[0], lo[0]) for y in (hi[1], lo[1]) for z in (hi[2], lo[2])]
    c, s = (lo + hi) / 2, hi - lo
    return {
        "center": dict(zip("xyz", c.tolist())),
        "size": dict(zip("xyz", s.tolist())),
        "cornerPoints": corners,
    }


def _rec(otype, oid, lo, hi, yaw=0.0, pickupable=False, parents=None, oobb=None, asset=""):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    c = (lo + hi) / 2
    return {
        "objectType": otype,
        "objectId": oid,
        "assetId": asset,
        "name": oid,
        "position": {"x": c[0], "y": lo[1], "z": c[2]},
        "rotation": {"x": 0.0, "y": yaw, "z": 0.0},
        "axisAlignedBoundingBox": _box(lo, hi),
        "objectOrientedBoundingBox": oobb,
        "pickupable": pickupable,
        "parentReceptacles": parents,
    }


def _tiny_metadata():
    floor = _rec("Floor", "Floor|0", [-2, -0.1, -1.5], [2, 0.0, 1.5])
    # a table 1.2 m (x) by 0.6 m (z), Unity yaw 90 (so its AABB is 0.6 x 1.2)
    table = _rec("DiningTable", "Table|1", [0.7, 0.0, -0.6], [1.3, 0.75, 0.6], yaw=90.0, asset="Table_1",
                 parents=["Floor|0"])
    lamp = _rec("DeskLamp", "Lamp|1", [0.9, 0.75, -0.1], [1.1, 1.2, 0.1], parents=["Floor|0", "Table|1"])
    mug = _rec("Mug", "Mug|1", [1.0, 0.75, 0.3], [1.1, 0.85, 0.4], pickupable=True, parents=["Table|1"])
    knob = _rec("StoveKnob", "Knob|1", [1.0, 0.3, 0.0], [1.05, 0.35, 0.05])
    blinds = _rec("Blinds", "Blinds|1", [-2.0, 1.0, -0.5], [-1.9, 2.0, 0.5])
    window = _rec("Window", "Window|1", [-2.1, 0.9, -0.5], [-1.95, 2.1, 0.5], yaw=90.0)
    room = [floor, table, lamp, mug, knob, blinds, window]
    data = {k: [] for k in SCENE_KEYS}
    data["kitchens"] = [room]
    return data


def test_unity_conversion_negates_x_and_yaw():
    p = unity_to_world([[1.0, 2.0, 3.0]])
    assert p.tolist() == [[-1.0, 2.0, 3.0]]
    # Unity yaw 90 turns +z to Unity +x, which is our -x: front (-1, 0)
    assert np.allclose(front_vector(unity_yaw(90.0)), [-1.0, 0.0], atol=1e-12)
    assert np.allclose(front_vector(unity_yaw(0.0)), [0.0, 1.0])
    for r in np.linspace(-720, 720, 37):
        unity_front = np.array([np.sin(np.radians(r)), np.cos(np.radians(r))])
        assert np.allclose(front_vector(unity_yaw(r)), unity_front * [-1, 1], atol=1e-12)


def test_thor_label():
    assert thor_label("DiningTable") == "dining table"
    assert thor_label("TVStand") == "tv stand"
    assert thor_label("ArmChair") == "armchair"
    assert thor_label("HousePlant") == "house plant"
    assert thor_label("Sofa") == "sofa"


def test_tiny_room_conversion():
    res = rooms_from_metadata(_tiny_metadata(), source_name="tiny.json")
    assert len(res.rooms) == 1
    room = res.rooms[0]
    assert room.source == "ithor" and room.room_type == "kitchen"
    # the window's inner face (Unity x = -1.95, ours +1.95) is the x+ wall: that side moves in 5 cm
    assert np.isclose(room.area, 3.95 * 3.0)
    assert np.isclose(room.extra["floor_trim_x+"], 0.05) and room.extra["floor_trim_x-"] == 0.0
    assert np.isclose(room.floor_y, 0.0)
    cats = [o.category for o in room.objects]
    assert cats == ["dining table", "desk lamp"]
    table, lamp = room.objects
    # x negated: the table's footprint centre is at Unity x = 1.0 -> -1.0
    assert np.allclose(table.position, [-1.0, 0.0, 0.0])
    assert np.isclose(table.yaw, wrap_angle(-np.pi / 2))
    # AABB-only size, x/z swapped at yaw 90: the table is 1.2 wide, 0.6 deep
    assert np.allclose(table.size, [1.2, 0.75, 0.6])
    assert table.extra["size_from"] == "aabb (x/z swapped)"
    assert table.asset_key == "Table_1" and lamp.asset_key == "DeskLamp"
    assert lamp.parent == 0 and table.parent is None
    reasons = res.skipped_by_reason()
    assert reasons == {"pickupable": 1, "part of another object": 1, "fixture": 1}
    assert len(room.windows) == 1
    w = room.windows[0]
    # on the x = +2 edge (Unity x = -2), facing into the room (-x), 1 m wide, sill at 0.9
    assert np.allclose(front_vector(w.yaw), [-1.0, 0.0], atol=1e-12)
    assert np.allclose(w.size[[0, 1]], [1.0, 1.2]) and np.isclose(w.position[1], 0.9)
    assert room.doors == []


def test_include_pickupable_keeps_the_mug_on_the_table():
    res = rooms_from_metadata(_tiny_metadata(), include_pickupable=True)
    room = res.rooms[0]
    mug = [o for o in room.objects if o.category == "mug"][0]
    assert room.objects[mug.parent].category == "dining table"
    assert "pickupable" not in res.skipped_by_reason()


def test_oobb_size_and_rejected_receptacle():
    data = _tiny_metadata()
    room = data["kitchens"][0]
    # an oriented box for the table: 1.2 along local x, 0.6 along local z, yaw 90 in Unity
    # local x -> Unity (0, 0, -1), local z -> Unity (1, 0, 0)
    c = np.array([1.0, 0.375, 0.0])
    pts = [c + sx * 0.6 * np.array([0, 0, -1.0]) + sy * 0.375 * np.array([0, 1.0, 0]) + sz * 0.3 * np.array([1.0, 0, 0])
           for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    room[1]["objectOrientedBoundingBox"] = {"cornerPoints": [p.tolist() for p in pts]}
    # the table claims to stand on the lamp (as AI2-THOR's contacts sometimes do)
    room[1]["parentReceptacles"] = ["Lamp|1"]
    res = rooms_from_metadata(data)
    table = res.rooms[0].objects[0]
    assert table.extra["size_from"] == "oobb"
    assert np.allclose(table.size, [1.2, 0.75, 0.6])
    assert table.parent is None and table.extra["receptacles_rejected"] == "Lamp|1"


def test_malformed_metadata_names_the_file():
    with pytest.raises(CorpusError, match="tiny.json.*missing keys"):
        rooms_from_metadata({"kitchens": []}, source_name="tiny.json")
    data = _tiny_metadata()
    del data["kitchens"][0][1]["axisAlignedBoundingBox"]
    with pytest.raises(CorpusError, match=r"tiny.json: kitchens\[0\] object 1.*axisAlignedBoundingBox"):
        rooms_from_metadata(data, source_name="tiny.json")
    data = _tiny_metadata()
    data["kitchens"][0][2]["axisAlignedBoundingBox"]["cornerPoints"] = [[0, 0, 0]]
    with pytest.raises(CorpusError, match="8 finite"):
        rooms_from_metadata(data, source_name="tiny.json")


# ---------------------------------------------------------------------------
# real data


@pytest.fixture(scope="module")
def metadata():
    return read_wheel_json(METADATA_MEMBER)


@pytest.fixture(scope="module")
def corpus():
    return load_ithor()


@pytest.mark.realdata
def test_room_counts(corpus):
    by_source = Counter(r.source for r in corpus.rooms)
    assert len(corpus.rooms) == 195
    assert by_source == {"ithor": 120, "robothor": 75}
    by_type = Counter(r.room_type for r in corpus.rooms)
    assert by_type == {"bathroom": 30, "bedroom": 30, "kitchen": 30, "living room": 30, "apartment": 75}
    assert len({r.id for r in corpus.rooms}) == 195
    assert all(r.area > 1.0 for r in corpus.rooms)
    assert all(r.height >= 2.5 for r in corpus.rooms)
    floor_from = Counter((r.source, r.extra["floor_from"]) for r in corpus.rooms)
    assert floor_from[("ithor", "Floor object")] == 120
    assert floor_from[("robothor", "extent of all objects (no Floor object)")] == 75


@pytest.mark.realdata
def test_nothing_dropped_silently(corpus, metadata):
    """Every record is a floor, a window, a kept object or a skipped item."""
    records = sum(len(room) for key in SCENE_KEYS for room in metadata[key])
    floors = sum(1 for key in SCENE_KEYS for room in metadata[key] for o in room if o["objectType"] == "Floor")
    windows = sum(len(r.windows) for r in corpus.rooms)
    kept = sum(len(r.objects) for r in corpus.rooms)
    assert floors + windows + kept + len(corpus.skipped) == records
    reasons = corpus.skipped_by_reason()
    assert set(reasons) == {"pickupable", "part of another object", "fixture"}
    assert windows == 182 and all(len(r.windows) == 0 for r in corpus.rooms if r.source == "robothor")
    assert all(d == [] for d in (r.doors for r in corpus.rooms))


@pytest.mark.realdata
def test_no_pickupable_or_part_kept(corpus, metadata):
    pick = {(key, i, o["objectId"]) for key in SCENE_KEYS for i, room in enumerate(metadata[key])
            for o in room if o["pickupable"]}
    for r in corpus.rooms:
        key, idx = r.extra["scene_key"], r.extra["scene_index"]
        for o in r.objects:
            assert (key, idx, o.extra["objectId"]) not in pick
            assert o.extra["objectType"] not in PART_TYPES and o.extra["objectType"] not in FIXTURE_TYPES
    with_pick = load_ithor(include_pickupable=True)
    n_default = sum(len(r.objects) for r in corpus.rooms)
    n_all = sum(len(r.objects) for r in with_pick.rooms)
    assert n_all - n_default == corpus.skipped_by_reason()["pickupable"]


@pytest.mark.realdata
def test_known_chair_faces_its_desk(corpus):
    room = [r for r in corpus.rooms if r.extra["scene_key"] == "bedrooms" and r.extra["scene_index"] == 0][0]
    by_id = {o.extra["objectId"]: o for o in room.objects}
    chair = by_id["Chair|+02.43|+00.01|-00.99"]
    desk = by_id["Desk|+02.21|+00.01|-01.26"]
    assert np.isclose(chair.extra["unity_yaw_deg"], 189.128, atol=0.01)
    assert np.isclose(chair.yaw, float(wrap_angle(-np.radians(chair.extra["unity_yaw_deg"]))))
    assert chair.position[0] < 0 and desk.position[0] < 0  # Unity x > 0 became x < 0
    to_desk = desk.position[[0, 2]] - chair.position[[0, 2]]
    to_desk /= np.linalg.norm(to_desk)
    assert front_vector(chair.yaw) @ to_desk > 0.5


@pytest.mark.realdata
def test_chairs_face_nearby_tables(corpus):
    """The handedness check over the corpus: the mirrored yaw would fail it."""
    ours = mirrored = n = 0
    for r in corpus.rooms:
        tables = [o for o in r.objects if o.category in ("dining table", "desk")]
        for o in r.objects:
            if o.category != "chair" or not tables:
                continue
            d = [np.linalg.norm(t.position[[0, 2]] - o.position[[0, 2]]) for t in tables]
            if min(d) > 1.2:
                continue
            v = tables[int(np.argmin(d))].position[[0, 2]] - o.position[[0, 2]]
            n += 1
            ours += front_vector(o.yaw) @ v > 0
            mirrored += front_vector(-o.yaw) @ v > 0
    assert n > 100
    assert ours / n > 0.8 and mirrored / n < 0.6


@pytest.mark.realdata
def test_objects_inside_the_floor_and_parents_valid(corpus):
    inside = total = 0
    for r in corpus.rooms:
        lo, hi = r.floor.min(axis=0), r.floor.max(axis=0)
        for i, o in enumerate(r.objects):
            total += 1
            x, z = o.position[[0, 2]]
            inside += bool(lo[0] - 0.1 <= x <= hi[0] + 0.1 and lo[1] - 0.1 <= z <= hi[1] + 0.1)
            assert np.all(o.size > 0) and np.isfinite(o.position).all()
            if o.parent is not None:
                assert 0 <= o.parent < len(r.objects) and o.parent != i
                assert r.objects[o.parent].position[1] < o.position[1]
    assert total > 2500
    assert inside / total >= 0.99
    assert sum(o.parent is not None for r in corpus.rooms for o in r.objects) > 200


@pytest.mark.realdata
def test_asset_group_pairs():
    assert len(asset_group_files()) == 18
    pairs = asset_group_pairs()
    related = related_label_pairs(pairs)
    for a, b in [("desk", "chair"), ("dining table", "chair"), ("television", "sofa"),
                 ("armchair", "floor lamp"), ("tv stand", "television"), ("sofa", "armchair")]:
        assert frozenset((a, b)) in related, (a, b)
    assert {p["group_file"] for p in pairs} <= {f.rsplit("/", 1)[1] for f in asset_group_files()}
    # every dining chair faces its table: the authored frame is ours
    chairs = [p for p in pairs if p["a"] == "dining table" and p["b"] == "chair" and p["relation"] == "parent"]
    assert len(chairs) >= 20
    for p in chairs:
        to_table = -np.asarray(p["offset"])
        assert front_vector(p["dyaw"]) @ to_table > 0.5 * np.linalg.norm(to_table)
        assert p["vertical"] == "nextTo"
    tv = [p for p in pairs if p["a"] == "tv stand" and p["b"] == "television"]
    assert tv and all(p["vertical"] == "above" and p["distance"] < 1e-6 for p in tv)


@pytest.mark.realdata
def test_truth_labels_match_the_reader(metadata):
    labels = {thor_label(o["objectType"]) for key in SCENE_KEYS for room in metadata[key] for o in room}
    for p in asset_group_pairs():
        assert p["a"] in labels and p["b"] in labels
    ann = placement_annotations()
    assert len(ann) == 109
    assert ann["bed"]["on_floor"] and ann["bed"]["on_edge"] and ann["bed"]["object_type"] == "Bed"
    assert ann["painting"]["on_wall"] and not ann["painting"]["on_floor"]
    assert ann["dining table"]["rooms"]["kitchen"] in (1, 2)
    assert all(v in (0, 1, 2, None) for row in ann.values() for v in row["rooms"].values())
    assert len(labels & set(ann)) >= 80
