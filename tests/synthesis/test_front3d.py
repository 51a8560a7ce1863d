"""3D-FRONT house reader on small fixture houses written into tmp_path."""

from __future__ import annotations

import json

import numpy as np
import pytest
from shapely.geometry import Polygon

from synthesis.errors import CorpusError
from synthesis.readers.front3d import (
    floor_polygon,
    quaternion_matrix,
    read_front_folder,
    read_front_house,
    yaw_from_quaternion,
)
from synthesis.room import front_vector, shoelace_area, wrap_angle


def _rect_mesh(uid, mtype, x0, z0, x1, z1, y=0.0, ccw=True):
    """Two triangles covering an x-z rectangle at height y (flat lists, as in 3D-FRONT)."""
    v = [[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]]
    f = [0, 1, 2, 0, 2, 3] if ccw else [0, 2, 1, 0, 3, 2]
    return {"uid": uid, "jid": "", "type": mtype, "xyz": sum(v, []), "faces": f,
            "normal": [0.0, 1.0, 0.0] * 4, "uv": [0.0, 0.0] * 4, "material": "m0"}


def _box_mesh(uid, mtype, lo, hi, constructid=None):
    """A box (12 triangles) between corners lo and hi."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    faces = [0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3]
    m = {"uid": uid, "jid": f"{mtype.lower()}-jid", "type": mtype, "xyz": sum(v, []), "faces": faces,
         "normal": [0.0, 1.0, 0.0] * 8, "uv": [0.0, 0.0] * 8}
    if constructid:
        m["constructid"] = constructid
    return m


def _yaw_quat(deg):
    h = np.radians(deg) / 2
    return [0.0, float(np.sin(h)), 0.0, float(np.cos(h))]


def _child(ref, pos, deg=0.0, scale=(1.0, 1.0, 1.0), iid="c"):
    return {"ref": ref, "instanceid": iid, "pos": list(pos), "rot": _yaw_quat(deg), "scale": list(scale)}


def _house():
    """Two rooms side by side (a wall 0.2 m thick at x = 4..4.2), a door between them,
    a window in the living room's far wall, a balcony in two parts, a closet with no floor."""
    meshes = [
        # bedroom: L-shaped, (0,0)-(4,0)-(4,2)-(2,2)-(2,3)-(0,3), in two floor meshes
        _rect_mesh("floor-a1", "Floor", 0, 0, 4, 2),
        _rect_mesh("floor-a2", "Floor", 0, 2, 2, 3, ccw=False),
        _rect_mesh("ceil-a", "Ceiling", 0, 0, 4, 3, y=2.8),
        # living room 3.8 x 3
        _rect_mesh("floor-b", "Floor", 4.2, 0, 8, 3),
        # balcony: two separate squares, 2 m^2 and 0.25 m^2
        _rect_mesh("floor-c1", "Floor", 10, 0, 12, 1),
        _rect_mesh("floor-c2", "Floor", 13, 0, 13.5, 0.5),
        # a door through the wall between the rooms, made of two meshes of one construct
        _box_mesh("door-1", "Door", (4.0, 0.0, 0.5), (4.2, 2.0, 0.95), constructid="door-c"),
        _box_mesh("door-2", "Door", (4.0, 0.0, 0.95), (4.2, 2.0, 1.4), constructid="door-c"),
        # a window in the living room's far wall (x = 8..8.2)
        _box_mesh("win-1", "Window", (8.0, 0.9, 1.0), (8.2, 2.1, 2.2)),
        _box_mesh("wall-1", "WallInner", (8.0, 0.0, 0.0), (8.2, 2.8, 3.0)),
    ]
    furniture = [
        {"uid": "f-bed", "jid": "bed-jid", "title": "double bed", "category": "King-size Bed",
         "bbox": [1.6, 0.5, 2.0], "valid": True},
        {"uid": "f-stand", "jid": "stand-jid", "title": "nightstand", "category": "Nightstand",
         "bbox": [0.4, 0.5, 0.3]},
        {"uid": "f-sofa", "jid": "sofa-jid", "title": "Three-seat Sofa/Multi-seat Sofa", "size": [2.1, 0.8, 0.9]},
        {"uid": "f-ghost", "jid": "ghost-jid", "title": "lamp", "bbox": [0.3, 1.5, 0.3], "valid": False},
        {"uid": "f-nosize", "jid": "nosize-jid", "title": "rug"},
    ]
    rooms = [
        {"type": "MasterBedroom", "instanceid": "MasterBedroom-1", "size": 10.0, "pos": [0, 0, 0],
         "rot": [0, 0, 0, 1], "scale": [1, 1, 1],
         "children": [
             {"ref": "floor-a1", "instanceid": "m1"}, {"ref": "floor-a2", "instanceid": "m2"},
             {"ref": "ceil-a", "instanceid": "m3"},
             _child("f-bed", (1.0, 0.0, 1.0), 0.0, iid="furniture/1"),
             _child("f-stand", (2.5, 0.0, 0.3), 90.0, scale=(1.5, 1.0, 1.0), iid="furniture/2"),
             _child("f-ghost", (0.5, 0.0, 2.5), 0.0, iid="furniture/3"),
         ]},
        {"type": "LivingRoom", "instanceid": "LivingRoom-2", "size": 11.4, "pos": [0, 0, 0],
         "rot": [0, 0, 0, 1], "scale": [1, 1, 1],
         "children": [
             {"ref": "floor-b", "instanceid": "m4"},
             _child("f-sofa", (6.0, 0.0, 2.5), 180.0, iid="furniture/4"),
             _child("no-such-uid", (5.0, 0.0, 1.0), 0.0, iid="furniture/5"),
             _child("f-nosize", (5.0, 0.0, 1.5), 0.0, iid="furniture/6"),
         ]},
        {"type": "Balcony", "instanceid": "Balcony-3", "children": [
            {"ref": "floor-c1", "instanceid": "m5"}, {"ref": "floor-c2", "instanceid": "m6"}]},
        {"type": "StorageRoom", "instanceid": "StorageRoom-4", "children": [_child("f-sofa", (20, 0, 0))]},
    ]
    return {"uid": "house-1", "jobid": "j", "furniture": furniture, "mesh": meshes, "material": [],
            "scene": {"uid": "s", "room": rooms}}


@pytest.fixture
def house_file(tmp_path):
    p = tmp_path / "house-1.json"
    p.write_text(json.dumps(_house()))
    return p


def _rooms(res):
    return {r.extra["type"]: r for r in res.rooms}


def test_quaternion_yaw_round_trip():
    for deg in np.linspace(-350, 350, 29):
        q = _yaw_quat(deg)
        yaw = yaw_from_quaternion(q)
        assert -np.pi <= yaw < np.pi
        assert abs(float(wrap_angle(yaw - np.radians(deg)))) < 1e-9
        r = quaternion_matrix(q)
        assert np.allclose(r @ r.T, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
        # the front of the rotated piece is the furnish front of its yaw
        assert np.allclose((r @ [0, 0, 1])[[0, 2]], front_vector(yaw_from_quaternion(q)), atol=1e-9)
    with pytest.raises(ValueError, match="4 finite"):
        quaternion_matrix([0, 0, 1])


def test_floor_polygon_of_an_l_shape():
    v = np.array([[0, 0, 0], [4, 0, 0], [4, 0, 2], [0, 0, 2], [2, 0, 3], [0, 0, 3], [2, 0, 2]], float)
    # vertex 6 at (2, 2) is a T-junction on the edge 2-3 of the lower rectangle; one triangle is clockwise
    f = np.array([[0, 1, 2], [0, 2, 3], [3, 6, 4], [3, 5, 4], [0, 0, 1]])  # the last one is degenerate
    parts, area = floor_polygon(v, f)
    assert len(parts) == 1 and np.isclose(area, 10.0)
    expected = Polygon([(0, 0), (4, 0), (4, 2), (2, 2), (2, 3), (0, 3)])
    assert parts[0].symmetric_difference(expected).area < 1e-6


def test_rooms_and_floors(house_file):
    res = read_front_house(house_file)
    rooms = _rooms(res)
    assert set(rooms) == {"MasterBedroom", "LivingRoom", "Balcony"}
    bed = rooms["MasterBedroom"]
    assert bed.id == "3d-front/house-1/MasterBedroom-1"
    assert bed.room_type == "master bedroom" and bed.source == "3d-front"
    assert np.isclose(bed.area, 10.0) and np.isclose(shoelace_area(bed.floor), 10.0)
    assert len(bed.floor) == 6
    expected = Polygon([(0, 0), (4, 0), (4, 2), (2, 2), (2, 3), (0, 3)])
    assert Polygon(bed.floor).symmetric_difference(expected).area < 1e-6
    assert np.isclose(bed.height, 2.8) and bed.extra["height_from"] == "ceiling mesh"
    living = rooms["LivingRoom"]
    assert np.isclose(living.area, 3.8 * 3.0) and np.isclose(living.height, 2.5)
    # the balcony keeps its larger part and reports the other
    balcony = rooms["Balcony"]
    assert np.isclose(balcony.area, 2.0) and balcony.extra["floor_parts"] == 2
    reasons = res.skipped_by_reason()
    assert reasons["floor in several parts"] == 1
    assert reasons["no floor mesh"] == 1
    assert any("StorageRoom-4" in s.item for s in res.skipped if s.reason == "no floor mesh")


def test_furniture_pose_and_size(house_file):
    rooms = _rooms(read_front_house(house_file))
    bed_room, living = rooms["MasterBedroom"], rooms["LivingRoom"]
    by_key = {o.asset_key: o for o in bed_room.objects}
    assert set(by_key) == {"bed-jid", "stand-jid"}
    bed, stand = by_key["bed-jid"], by_key["stand-jid"]
    assert bed.category == "king-size bed" and np.isclose(bed.yaw, 0.0)
    assert np.allclose(bed.position, [1.0, 0.0, 1.0]) and np.allclose(bed.size, [1.6, 0.5, 2.0])
    assert np.isclose(stand.yaw, np.pi / 2)
    assert np.allclose(stand.size, [0.6, 0.5, 0.3])  # bbox x scaled by 1.5
    # rotated 90 degrees, its 0.6 m width runs along world z
    fp = stand.footprint()
    assert np.allclose(np.ptp(fp, axis=0), [0.3, 0.6])
    sofa = living.objects[0]
    assert sofa.category == "three-seat sofa"  # from the title, up to the '/'
    assert np.isclose(abs(sofa.yaw), np.pi) and np.allclose(front_vector(sofa.yaw), [0, -1], atol=1e-9)
    assert np.allclose(sofa.size, [2.1, 0.8, 0.9]) and sofa.extra["size_from"] == "size"


def test_skipped_references(house_file):
    res = read_front_house(house_file)
    reasons = res.skipped_by_reason()
    assert reasons["unknown reference"] == 1
    assert reasons["marked invalid"] == 1
    assert reasons["no size"] == 1
    unknown = [s for s in res.skipped if s.reason == "unknown reference"][0]
    assert "no-such-uid" in unknown.item and str(house_file) == unknown.source


def test_openings(house_file):
    rooms = _rooms(read_front_house(house_file))
    bed, living = rooms["MasterBedroom"], rooms["LivingRoom"]
    # the door (one construct of two meshes) belongs to both rooms, facing into each
    assert len(bed.doors) == 1 and len(living.doors) == 1
    for room, inward in ((bed, [-1.0, 0.0]), (living, [1.0, 0.0])):
        d = room.doors[0]
        assert np.allclose(d.size, [0.9, 2.0, 0.2])
        assert np.allclose(d.position, [4.1, 0.0, 0.95])
        assert np.allclose(front_vector(d.yaw), inward, atol=1e-9)
    assert bed.windows == [] and len(living.windows) == 1
    w = living.windows[0]
    assert np.allclose(w.size, [1.2, 1.2, 0.2]) and np.isclose(w.position[1], 0.9)
    assert np.allclose(front_vector(w.yaw), [-1.0, 0.0], atol=1e-9)
    assert "far_openings" not in living.extra


def test_malformed_files_name_the_file(tmp_path):
    bad = tmp_path / "broken.json"
    bad.write_text("{not json")
    with pytest.raises(CorpusError, match="broken.json.*not valid JSON"):
        read_front_house(bad)
    for drop, key in ((("scene",), "scene"), (("mesh",), "mesh"), (("scene", "room"), "room")):
        data = _house()
        target = data
        for k in drop[:-1]:
            target = target[k]
        del target[drop[-1]]
        p = tmp_path / f"no-{key}.json"
        p.write_text(json.dumps(data))
        with pytest.raises(CorpusError, match=rf"no-{key}.json.*missing key '{key}'"):
            read_front_house(p)
    data = _house()
    del data["scene"]["room"][0]["children"][3]["pos"]
    p = tmp_path / "no-pos.json"
    p.write_text(json.dumps(data))
    with pytest.raises(CorpusError, match=r"no-pos.json: scene.room\[0\].children\[3\]: missing key 'pos'"):
        read_front_house(p)
    data = _house()
    data["mesh"][0]["faces"] = [0, 1, 9]
    p = tmp_path / "bad-faces.json"
    p.write_text(json.dumps(data))
    with pytest.raises(CorpusError, match=r"bad-faces.json: mesh\[0\]: face index out of range"):
        read_front_house(p)
    with pytest.raises(CorpusError, match="no such file"):
        read_front_house(tmp_path / "missing.json")


def test_folder(tmp_path, house_file):
    (tmp_path / "zz-broken.json").write_text("[1, 2")
    res = read_front_folder(tmp_path)
    assert len(res.rooms) == 3
    assert res.skipped_by_reason()["unreadable house file"] == 1
    with pytest.raises(CorpusError, match="expected a folder"):
        read_front_folder(house_file)


def test_learn_from_a_front3d_folder(tmp_path, monkeypatch):
    """furnish learn --front3d fits and saves the '3d-front' priors set from house files."""
    from typer.testing import CliRunner

    from synthesis.cli import app
    from synthesis.learn.priors import LayoutPriors

    folder = tmp_path / "houses"
    folder.mkdir()
    (folder / "broken.json").write_text("{not json")
    monkeypatch.setenv("FURNISH_HOME", str(tmp_path / "home"))
    res = CliRunner().invoke(app, ["learn", "--front3d", str(folder)])
    assert res.exit_code != 0 and "no room could be read" in res.output
    for i in range(3):
        (folder / f"house{i}.json").write_text(json.dumps(_house()))
    res = CliRunner().invoke(app, ["learn", "--front3d", str(folder)])
    assert res.exit_code == 0, res.output
    pr = LayoutPriors.load(tmp_path / "home" / "priors" / "3d-front")
    assert pr.corpus_["rooms"] >= 3 and pr.by == "model"
    assert all(r["too_few"] for r in pr.pairs())  # three copies of two rooms are too few to test
