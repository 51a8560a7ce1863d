"""Tests of the Sweet Home 3D home reader and placement chain.

Unit tests build tiny Home.xml documents (and .sh3d zips, OBJ models) in
``tmp_path``; the ``realdata`` tests read the 9 example homes in place from
the cached Sweet Home 3D jar.
"""

from __future__ import annotations

import math
import zipfile

import defusedxml.ElementTree as DET
import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from synthesis.errors import CorpusError
from synthesis.readers.sh3d_home import (
    PieceRecord,
    WallRecord,
    example_home_names,
    example_home_xml,
    load_example_homes,
    opening_kind,
    parse_example_homes,
    parse_home,
    read_home_file,
    read_home_xml,
)
from synthesis.readers.sh3d_place import (
    PLAN_SIZE_TOL_CM,
    as_piece_record,
    default_catalogue,
    piece_mesh,
    piece_plan_size,
    piece_rotation,
    piece_world_vertices,
)
from synthesis.room import front_vector, shoelace_area

# --------------------------------------------------------------------------- fixture builders


def _attrs(**kw) -> str:
    return " ".join(f"{k}='{v}'" for k, v in kw.items() if v is not None)


def home_xml(body: str, levels: str = "", wall_height: float = 250.0) -> str:
    return (f"<?xml version='1.0'?>\n<home version='7000' name='t.sh3d' wallHeight='{wall_height}'>\n"
            f"{levels}{body}</home>\n")


def level(id, elevation=0.0, height=250.0, visible=None) -> str:
    return f"<level {_attrs(id=id, name=id, elevation=elevation, floorThickness=12, height=height, elevationIndex=0, visible=visible)}/>\n"


def room(points, name="Room", level=None, **kw) -> str:
    pts = "".join(f"<point x='{x}' y='{y}'/>" for x, y in points)
    return f"<room {_attrs(name=name, level=level, **kw)}>{pts}</room>\n"


def piece(tag="pieceOfFurniture", name="Chair", catalogId="eTeks#chair", x=100.0, y=100.0, width=40.0,
          depth=50.0, height=90.0, model="m.obj", **kw) -> str:
    return f"<{tag} {_attrs(catalogId=catalogId, name=name, model=model, x=x, y=y, width=width, depth=depth, height=height, **kw)}/>\n"


def wall(xs, ys, xe, ye, thickness=10.0, level=None, **kw) -> str:
    return f"<wall {_attrs(id=f'w{xs}_{ys}_{xe}_{ye}', level=level, xStart=xs, yStart=ys, xEnd=xe, yEnd=ye, thickness=thickness, height=250, **kw)}/>\n"


SQUARE = [(0, 0), (400, 0), (400, 300), (0, 300)]  # clockwise on screen: plan y points down


def one_room(*pieces, points=SQUARE) -> str:
    return home_xml(room(points, "Living room") + "".join(pieces))


def objects(result):
    return [o for r in result.rooms for o in r.objects]


# --------------------------------------------------------------------------- conversion


def test_coordinate_conversion_of_a_turned_piece():
    res = read_home_xml(one_room(piece(x=100, y=200, angle=math.pi / 2, elevation=30)), "t.xml")
    (obj,) = objects(res)
    assert obj.position == pytest.approx([1.0, 0.30, 2.0])
    assert obj.yaw == pytest.approx(-math.pi / 2)
    assert front_vector(obj.yaw) == pytest.approx([-1.0, 0.0], abs=1e-12)
    assert obj.size == pytest.approx([0.40, 0.90, 0.50])
    # the footprint in world (x, z) is the plan footprint / 100: width axis (cos a, sin a), depth axis (-sin a, cos a)
    a = math.pi / 2
    wa, da = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    plan = [np.array([100, 200]) + sw * 20 * wa + sd * 25 * da for sw, sd in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    assert obj.footprint() == pytest.approx(np.array(plan) / 100.0)


def test_angle_zero_front_faces_plan_down_which_is_world_plus_z():
    res = read_home_xml(one_room(piece(x=50, y=60)), "t.xml")
    (obj,) = objects(res)
    assert obj.yaw == 0.0
    assert front_vector(obj.yaw) == pytest.approx([0.0, 1.0])


def test_piece_extra_and_labels():
    res = read_home_xml(one_room(piece(name="Bedside table", catalogId="eTeks#bedsideTable", modelMirrored="true",
                                       modelRotation="0 0 -1 0 1 0 1 0 0")), "My home.xml")
    (obj,) = objects(res)
    assert obj.asset_key == "eTeks#bedsideTable"
    assert obj.category == "nightstand"
    assert obj.name == "Bedside table"
    assert obj.extra["home"] == "My home" and obj.extra["level"] == "" and obj.extra["kind"] == "furniture"
    assert obj.extra["model_mirrored"] == "true"
    assert [float(v) for v in obj.extra["model_rotation"].split()] == [0, 0, -1, 0, 1, 0, 1, 0, 0]
    assert res.rooms[0].id == "sh3d-homes/My home/0-living-room"
    assert res.rooms[0].room_type == "living room"


def test_polygon_orientation_is_normalised_to_positive_area():
    for pts in (SQUARE, SQUARE[::-1]):
        res = read_home_xml(one_room(points=pts), "t.xml")
        floor = res.rooms[0].floor
        assert shoelace_area(floor) == pytest.approx(12.0)
        assert {tuple(p) for p in floor.tolist()} == {(x / 100, y / 100) for x, y in SQUARE}


def test_concave_room_holds_only_its_own_pieces():
    ell = [(0, 0), (400, 0), (400, 100), (100, 100), (100, 400), (0, 400)]
    res = read_home_xml(one_room(piece(x=50, y=300), piece(x=300, y=300), points=ell), "t.xml")
    assert [o.position[0] for o in objects(res)] == [0.5]
    assert [s.reason for s in res.skipped] == ["outside every room"]


def test_room_type_and_heights():
    levels = level("l0", 0.0, 250.0) + level("l1", 262.0, 240.0, visible="false")
    body = (room(SQUARE, "Bedroom #2", level="l1") + room(SQUARE, "Kitchen", level="l0")
            + piece(x=100, y=100, elevation=10, level="l1") + piece(x=100, y=100, level="l0"))
    res = read_home_xml(home_xml(body, levels), "t.xml")
    by_type = {r.room_type: r for r in res.rooms}
    up, down = by_type["bedroom"], by_type["kitchen"]
    assert up.floor_y == pytest.approx(2.62) and up.height == pytest.approx(2.40)
    assert down.floor_y == 0.0 and down.height == pytest.approx(2.50)
    # invisible level kept (a viewing toggle), pieces go to the room of their own level
    assert up.extra["level_visible"] == "false"
    assert [o.position[1] for o in up.objects] == [pytest.approx(2.72)]
    assert [o.position[1] for o in down.objects] == [0.0]
    # no levels: the home's wall height
    res = read_home_xml(home_xml(room(SQUARE), wall_height=300.0), "t.xml")
    assert res.rooms[0].height == pytest.approx(3.0) and res.rooms[0].floor_y == 0.0


def test_piece_outside_every_room_is_reported():
    levels = level("l0") + level("l1", 262.0)
    body = room(SQUARE, level="l0") + piece(x=100, y=100, level="l1", name="Lamp") + piece(x=900, y=100, level="l0")
    res = read_home_xml(home_xml(body, levels), "t.xml")
    assert objects(res) == []
    assert [s.reason for s in res.skipped] == ["outside every room", "outside every room"]
    assert "Lamp" in res.skipped[0].item and res.skipped[0].source == "t.xml"


def test_overlapping_rooms_prefer_a_visible_floor_then_the_smallest():
    big = [(-100, -100), (600, -100), (600, 600), (-100, 600)]
    body = (room(big, "Terrace") + room(SQUARE, "Hall", floorVisible="false")
            + room([(0, 0), (200, 0), (200, 200), (0, 200)], "Office") + piece(x=100, y=100) + piece(x=300, y=250))
    res = read_home_xml(home_xml(body), "t.xml")
    placed = {r.room_type: len(r.objects) for r in res.rooms}
    assert placed == {"terrace": 1, "hall": 0, "office": 1}


def test_lights_are_furniture_marked_light():
    res = read_home_xml(one_room(piece("light", name="Pendant lamp", catalogId="eTeks#pendantLamp", power=0.5)), "t.xml")
    (obj,) = objects(res)
    assert obj.extra["kind"] == "light" and obj.category == "ceiling light"


def test_nested_furniture_groups_give_their_leaves_with_absolute_coordinates():
    levels = level("l0") + level("l1", 262.0)
    body = (room(SQUARE, level="l1")
            + "<furnitureGroup name='Outer' x='150' y='150' width='200' depth='200' height='90' level='l1'>"
            + piece(x=110, y=120)
            + "<furnitureGroup name='Inner' x='200' y='200' width='100' depth='100' height='90'>"
            + piece("light", name="Lamp", x=210, y=220) + piece(x=190, y=180, level="l1")
            + "</furnitureGroup></furnitureGroup>")
    doc = parse_home(home_xml(body, levels), "t.xml")
    assert [(p.x, p.y, p.group, p.level) for p in doc.pieces] == [
        (110, 120, "Outer", "l1"), (210, 220, "Outer/Inner", "l1"), (190, 180, "Outer/Inner", "l1")]
    res = read_home_xml(home_xml(body, levels), "t.xml")
    assert sorted(o.position[0] for o in objects(res)) == [1.1, 1.9, 2.1]
    assert all(o.position[1] == pytest.approx(2.62) for o in objects(res))


def test_invisible_piece_and_unknown_level_and_malformed_piece_are_skipped():
    body = (room(SQUARE) + piece(visible="false") + piece(level="nowhere") + piece(x="abc")
            + piece(x=50, y=50))
    res = read_home_xml(home_xml(body), "t.xml")
    assert sorted(s.reason for s in res.skipped) == ["invisible piece", "malformed pieceOfFurniture", "unknown level"]
    assert len(objects(res)) == 1


def test_unknown_catalogue_id_is_skipped_when_a_catalogue_is_given():
    xml = one_room(piece(catalogId="eTeks#chair"), piece(catalogId="someone#thing"), piece(catalogId=None))
    assert len(objects(read_home_xml(xml, "t.xml"))) == 3
    res = read_home_xml(xml, "t.xml", catalogue={"eTeks#chair": {}})
    assert len(objects(res)) == 1
    assert [s.reason for s in res.skipped] == ["unknown catalogue id"] * 2


def test_bad_room_polygon_is_skipped():
    res = read_home_xml(home_xml(room([(0, 0), (100, 0), (200, 0)]) + room(SQUARE)), "t.xml")
    assert len(res.rooms) == 1 and [s.reason for s in res.skipped] == ["bad room polygon"]


# --------------------------------------------------------------------------- doors, windows, walls


def test_opening_kind_rule():
    assert opening_kind("Door", "eTeks#door") == "door"
    assert opening_kind("Double door", "eTeks#doubleFrenchWindow126x200") == "door"
    assert opening_kind("Round door frame", "x") == "door"
    assert opening_kind("Fixed window", "eTeks#fixedWindow85x123") == "window"
    assert opening_kind("French window", "eTeks#frenchWindow85x200") == "window"
    assert opening_kind("Service hatch", "eTeks#serviceHatch") == "window"


def two_rooms_with_openings(extra: str = "") -> str:
    # rooms at the inner faces of 10 cm walls; the shared wall at x = 400
    a = [(5, 5), (395, 5), (395, 295), (5, 295)]
    b = [(405, 5), (795, 5), (795, 295), (405, 295)]
    walls = (wall(0, 0, 800, 0) + wall(800, 0, 800, 300) + wall(800, 300, 0, 300) + wall(0, 300, 0, 0)
             + wall(400, 0, 400, 300))
    door = piece("doorOrWindow", name="Door", catalogId="eTeks#door", x=400, y=150, angle=math.pi / 2,
                 width=90, depth=10, height=208)
    window = piece("doorOrWindow", name="Window", catalogId="eTeks#window85x123", x=200, y=0, width=80,
                   depth=10, height=120, elevation=90)
    # an open door in the bottom wall of room B: its 70 cm footprint reaches 65 cm into the room (the swing);
    # only its back 10 cm sit in the wall, centred on the wall's centre line y = 300
    open_door = piece("doorOrWindow", name="Open door", catalogId="eTeks#openDoor", x=600, y=270,
                      angle=math.pi, width=90, depth=70, height=208, wallThickness=1 / 7, wallDistance=0)
    return home_xml(room(a, "Bedroom") + room(b, "Office") + walls + door + window + open_door + extra)


def test_doors_and_windows_attach_to_the_rooms_whose_boundary_they_lie_on():
    res = read_home_xml(two_rooms_with_openings(), "t.xml")
    bed, office = res.rooms
    assert [d.name for d in bed.doors] == ["Door"] and [w.name for w in bed.windows] == ["Window"]
    assert sorted(d.name for d in office.doors) == ["Door", "Open door"] and office.windows == []
    door = bed.doors[0]
    assert door.kind == "door" and door.position == pytest.approx([4.0, 0.0, 1.5])
    assert door.size == pytest.approx([0.9, 2.08, 0.1]) and door.yaw == pytest.approx(-math.pi / 2)
    assert bed.windows[0].kind == "window" and bed.windows[0].position[1] == pytest.approx(0.9)
    assert res.skipped == []


def test_opening_far_from_every_room_is_reported():
    far = piece("doorOrWindow", name="Window", catalogId="w", x=2000, y=2000, width=80, depth=10, height=100)
    res = read_home_xml(two_rooms_with_openings(far), "t.xml")
    assert [s.reason for s in res.skipped] == ["opening on no room boundary"]


def test_walls_go_to_the_rooms_they_bound():
    res = read_home_xml(two_rooms_with_openings(wall(2000, 0, 2100, 0)), "t.xml")
    bed, office = res.rooms
    assert len(bed.walls) == 4 and len(office.walls) == 4
    ends = lambda w: (tuple(w.start.tolist()), tuple(w.end.tolist()))  # noqa: E731
    # the long top and bottom walls bound both rooms, and so does the wall between them
    shared = {ends(w) for w in bed.walls} & {ends(w) for w in office.walls}
    assert shared == {((0.0, 0.0), (8.0, 0.0)), ((8.0, 3.0), (0.0, 3.0)), ((4.0, 0.0), (4.0, 3.0))}
    assert all(w.thickness == pytest.approx(0.1) and w.height == pytest.approx(2.5) for w in bed.walls)
    assert bed.walls[0] is not office.walls[0]  # each room owns its Wall objects
    assert [s.reason for s in res.skipped] == ["wall on no room boundary"]


def test_round_wall_arc():
    w = WallRecord(0, "w", None, np.array([0.0, 0.0]), np.array([200.0, 0.0]), 10.0, arc_extent=math.pi)
    pts = w.centre_line()
    assert pts[0] == pytest.approx([0, 0]) and pts[-1] == pytest.approx([200, 0])
    assert np.hypot(pts[:, 0] - 100, pts[:, 1]) == pytest.approx(np.full(len(pts), 100.0))
    assert len(pts) > 10


# --------------------------------------------------------------------------- files and errors


def test_sh3d_zip_and_plain_xml_files(tmp_path):
    xml = one_room(piece())
    sh3d = tmp_path / "Flat.sh3d"
    with zipfile.ZipFile(sh3d, "w") as z:
        z.writestr("Home", b"java serialised data")
        z.writestr("Home.xml", xml)
    res = read_home_file(sh3d)
    assert res.rooms[0].id.startswith("sh3d-homes/Flat/")
    assert objects(res)[0].extra["model_archive"] == str(sh3d)
    plain = tmp_path / "Home.xml"
    plain.write_text(xml)
    assert len(objects(read_home_file(plain))) == 1


def test_truncated_sh3d_names_the_file(tmp_path):
    good = tmp_path / "good.sh3d"
    with zipfile.ZipFile(good, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("Home.xml", one_room(piece()) * 20)
    bad = tmp_path / "cut.sh3d"
    bad.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(CorpusError, match="cut.sh3d"):
        read_home_file(bad)
    empty = tmp_path / "old.sh3d"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("Home", b"serialised")
    with pytest.raises(CorpusError, match="old.sh3d.*no 'Home.xml'"):
        read_home_file(empty)
    with pytest.raises(CorpusError, match="missing.sh3d"):
        read_home_file(tmp_path / "missing.sh3d")


def test_malformed_xml_names_the_file(tmp_path):
    f = tmp_path / "broken.xml"
    f.write_text("<home><room name='a'><point x='1' y='2'></room>")
    with pytest.raises(CorpusError, match="broken.xml.*not well-formed"):
        read_home_file(f)
    with pytest.raises(CorpusError, match="t.xml.*<home> root"):
        read_home_xml("<house/>", "t.xml")


def test_xml_bomb_is_refused_by_defusedxml(tmp_path):
    bomb = ("<?xml version='1.0'?>\n<!DOCTYPE home [\n <!ENTITY lol 'lol'>\n"
            + "".join(f" <!ENTITY lol{i} '{('&lol' + (str(i - 1) if i > 1 else '') + ';') * 10}'>\n" for i in range(1, 10))
            + "]>\n<home wallHeight='250'><room name='&lol9;'><point x='0' y='0'/></room></home>\n")
    f = tmp_path / "bomb.xml"
    f.write_text(bomb)
    with pytest.raises(CorpusError, match=r"bomb.xml: refused by defusedxml \(EntitiesForbidden"):
        read_home_file(f)


# --------------------------------------------------------------------------- placement chain on a tiny model

# a tetrahedron: asymmetric on every axis, raw extents (2, 4, 6)
TETRA = "v 0 0 0\nv 2 0 0\nv 0 4 0\nv 0 0 6\nv 9 9 9\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"  # v 5 is unused


def tetra_home(tmp_path, **kw):
    sh3d = tmp_path / "t.sh3d"
    with zipfile.ZipFile(sh3d, "w") as z:
        z.writestr("Home.xml", one_room(piece(model="0/tetra.obj", width=100, height=50, depth=30, **kw)))
        z.writestr("0/tetra.obj", TETRA)
    return sh3d


def test_chain_centres_fits_and_mirrors(tmp_path):
    sh3d = tetra_home(tmp_path)
    (rec,) = parse_home(read_sh3d_xml(sh3d), "t", archive=str(sh3d)).pieces
    v, f = piece_mesh(rec, catalogue={})
    assert len(v) == 4 and f.shape == (4, 3)  # the unused vertex is dropped
    assert v.min(axis=0) == pytest.approx([-50, 0, -15]) and v.max(axis=0) == pytest.approx([50, 50, 15])
    assert piece_plan_size(rec, catalogue={}) == pytest.approx([100, 50, 30])
    # raw (2, 0, 0) -> width end +50; mirrored -> -50
    assert v[np.argmax(v[:, 0])] == pytest.approx([50, 0, -15])
    mirrored = replace_rec(rec, model_mirrored=True)
    vm, fm = piece_mesh(mirrored, catalogue={})
    assert vm == pytest.approx(v * [-1, 1, 1]) and (fm == f[:, ::-1]).all()


def read_sh3d_xml(path):
    with zipfile.ZipFile(path) as z:
        return z.read("Home.xml")


def replace_rec(rec, **kw):
    from dataclasses import replace

    return replace(rec, **kw)


def test_chain_model_rotation_own_then_catalogue(tmp_path):
    sh3d = tetra_home(tmp_path)
    rec = parse_home(read_sh3d_xml(sh3d), "t", archive=str(sh3d)).pieces[0]
    # rotation taking raw z (the 6-long axis) to x: the apex (0, 0, 6) must end at +width/2
    rot = (0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0)
    own = replace_rec(rec, model_rotation=rot)
    v, _ = piece_mesh(own, catalogue={})
    apex = v[np.argmax(v[:, 0])]
    assert apex == pytest.approx([50, 0, 15])  # centred apex (-1, -2, 3) -> (3, -2, 1) -> fitted and lifted
    cat = {"eTeks#chair": {"modelRotation": " ".join(str(r) for r in rot)}}
    assert piece_rotation(rec, cat) == pytest.approx(np.array(rot).reshape(3, 3))
    assert piece_mesh(rec, catalogue=cat)[0] == pytest.approx(v)
    identity_cat = {"eTeks#chair": {"modelRotation": "1 0 0 0 1 0 0 0 1"}}
    assert piece_rotation(own, identity_cat) == pytest.approx(np.array(rot).reshape(3, 3))  # the piece's own wins
    assert piece_rotation(rec, {}) == pytest.approx(np.eye(3))


@pytest.mark.parametrize("roll,pitch", [(0.0, math.pi / 2), (math.pi / 2, 0.0), (0.3, 0.0), (0.0, 2.0), (0.4, 0.7)])
def test_chain_roll_and_pitch_extents(tmp_path, roll, pitch):
    sh3d = tetra_home(tmp_path)
    rec = replace_rec(parse_home(read_sh3d_xml(sh3d), "t", archive=str(sh3d)).pieces[0], roll=roll, pitch=pitch)
    size = piece_plan_size(rec, catalogue={})
    # reference: the corners of the fitted (100, 50, 30) box turned the same way (the tetra spans its box's
    # extreme corners only on some axes, so compare with its own vertices instead)
    v0, _ = piece_mesh(replace_rec(rec, roll=0.0, pitch=0.0), catalogue={})
    cz, sz = math.cos(-roll), math.sin(-roll)
    cx, sx = math.cos(-pitch), math.sin(-pitch)
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ref = (v0 @ rz.T) @ rx.T
    assert size == pytest.approx(ref.max(axis=0) - ref.min(axis=0))
    v, _ = piece_mesh(rec, catalogue={})
    assert v[:, 1].min() == pytest.approx(0.0)
    assert (v.max(axis=0) + v.min(axis=0))[[0, 2]] == pytest.approx([0.0, 0.0], abs=1e-9)


def test_chain_pitch_of_a_box_matches_the_in_plan_formula(tmp_path):
    box = ("v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
           "f 1 2 3\nf 1 3 4\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 3 7\nf 4 7 8\n")
    sh3d = tmp_path / "b.sh3d"
    with zipfile.ZipFile(sh3d, "w") as z:
        z.writestr("Home.xml", one_room(piece(model="box.obj", width=100, height=2, depth=300, pitch=0.4)))
        z.writestr("box.obj", box)
    rec = parse_home(read_sh3d_xml(sh3d), "b", archive=str(sh3d)).pieces[0]
    p = 0.4
    expected = [100, 300 * math.sin(p) + 2 * math.cos(p), 300 * math.cos(p) + 2 * math.sin(p)]
    assert piece_plan_size(rec, catalogue={}) == pytest.approx(expected)


def test_world_vertices_and_placed_object_round_trip(tmp_path):
    sh3d = tetra_home(tmp_path, angle=0.7, elevation=20, x=150, y=120)
    res = read_home_file(sh3d)
    (obj,) = objects(res)
    rec = as_piece_record(obj)
    assert piece_plan_size(rec, catalogue={}) == pytest.approx(obj.size * 100)
    w = piece_world_vertices(obj, catalogue={})
    assert w[:, 1].min() == pytest.approx(obj.position[1])
    # every vertex lies in the object's footprint box
    assert all(Polygon(obj.footprint()).buffer(1e-9).covers(Point(x, z)) for x, _, z in w)
    # the local +x (width) end goes to world (cos a, sin a) from the centre
    apex = w[np.argmax(piece_mesh(rec, catalogue={})[0][:, 0])]
    along = (apex[[0, 2]] - obj.position[[0, 2]]) @ np.array([math.cos(0.7), math.sin(0.7)])
    assert along == pytest.approx(0.5)


def test_piece_record_properties():
    doc = parse_home(one_room(piece(x=10, y=20, angle=4.0, elevation=5, widthInPlan=41)), "t.xml")
    (rec,) = doc.pieces
    assert isinstance(rec, PieceRecord) and rec.has_plan_size
    assert rec.plan_size == pytest.approx([41, 90, 50])
    assert rec.world_position == pytest.approx([0.1, 0.05, 0.2])
    assert rec.yaw == pytest.approx(-4.0 + 2 * math.pi)


# --------------------------------------------------------------------------- the 9 example homes (real data)


def _raw_counts():
    counts = {"room": 0, "pieceOfFurniture": 0, "light": 0, "doorOrWindow": 0, "wall": 0}
    for h in example_home_names():
        for el in DET.fromstring(example_home_xml(h)).iter():
            if el.tag in counts:
                counts[el.tag] += 1
    return counts


@pytest.mark.realdata
def test_example_homes_are_all_read_and_accounted_for():
    names = example_home_names()
    assert len(names) == 9 and "Studio" in names
    raw = _raw_counts()
    res = load_example_homes(catalogue=default_catalogue())
    assert len(res.rooms) == raw["room"]
    assert len({r.id for r in res.rooms}) == len(res.rooms)
    reasons = res.skipped_by_reason()
    assert "unknown catalogue id" not in reasons and "malformed pieceOfFurniture" not in reasons
    placed = objects(res)
    outside = reasons.get("outside every room", 0)
    assert len(placed) + outside == raw["pieceOfFurniture"] + raw["light"]
    assert sum(o.extra["kind"] == "light" for o in placed) + sum(
        s.item.startswith("light ") for s in res.skipped if s.reason == "outside every room") == raw["light"]
    # every door and window is attached to at least one room or reported
    seen = {(r.extra["home"], o.name, tuple(o.position)) for r in res.rooms for o in r.doors + r.windows}
    assert len(seen) + reasons.get("opening on no room boundary", 0) == raw["doorOrWindow"]
    # invariants: positive floors, each placed piece's centre in its room's polygon, at or above its floor
    for r in res.rooms:
        assert r.area > 0
        poly = Polygon(r.floor)
        for o in r.objects:
            assert poly.buffer(1e-6).covers(Point(o.position[0], o.position[2]))
            assert o.position[1] >= r.floor_y - 1e-9
            assert o.extra["home"] == r.extra["home"] and o.extra["level"] == r.extra["level"]
    studio = load_example_homes("Studio").rooms
    assert studio and all(r.extra["home"] == "Studio" for r in studio)
    with pytest.raises(CorpusError, match="unknown example home"):
        load_example_homes("Castle")


@pytest.mark.realdata
def test_group_children_carry_absolute_coordinates():
    """Each leaf of a group lies in its group's (turned) box: coordinates are absolute, not relative."""
    n = 0
    for h in example_home_names():
        root = DET.fromstring(example_home_xml(h))
        for g in root.iter("furnitureGroup"):
            gx, gy, gw, gd, ga = (float(g.get(k, 0)) for k in ("x", "y", "width", "depth", "angle"))
            for c in g.iter():
                if c.tag not in ("pieceOfFurniture", "light", "doorOrWindow"):
                    continue
                x, y, a = (float(c.get(k, 0)) for k in ("x", "y", "angle"))
                w, d = float(c.get("widthInPlan", c.get("width"))), float(c.get("depthInPlan", c.get("depth")))
                u = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [w / 2, d / 2]
                pts = u @ np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]]) + [x, y]
                local = (pts - [gx, gy]) @ np.array([[math.cos(ga), -math.sin(ga)], [math.sin(ga), math.cos(ga)]])
                assert (np.abs(local) <= np.array([gw / 2, gd / 2]) + 0.01).all(), (h, g.get("name"), c.get("name"))
                n += 1
    assert n > 100
    grouped = [p for d in parse_example_homes() for p in d.pieces if p.group]
    assert len(grouped) == n


@pytest.mark.realdata
def test_placement_chain_reproduces_every_in_plan_size():
    """The chain's box must match widthInPlan/depthInPlan/heightInPlan (else w/d/h) within 0.05 cm."""
    pieces = [p for d in parse_example_homes() for p in d.pieces]
    assert len(pieces) == sum(v for k, v in _raw_counts().items() if k in ("pieceOfFurniture", "light", "doorOrWindow"))
    errors = np.array([np.abs(piece_plan_size(p) - p.plan_size).max() for p in pieces])
    worst = pieces[int(np.argmax(errors))]
    assert errors.max() < PLAN_SIZE_TOL_CM, f"{worst.label} in {worst.source}: {errors.max():.4f} cm"
    assert sum(p.has_plan_size for p in pieces) > 10  # the roll/pitch pieces are in there
    assert any(p.roll for p in pieces) and any(p.pitch for p in pieces)


@pytest.mark.realdata
def test_catalogue_rotation_fallback_is_used_by_some_pieces():
    cat = default_catalogue()
    assert len(cat) == 100
    fallback = [p for d in parse_example_homes() for p in d.pieces
                if p.model_rotation is None and cat.get(p.catalog_id, {}).get("modelRotation")]
    assert fallback  # the baths
    rot = piece_rotation(fallback[0])
    assert not np.allclose(rot, np.eye(3))
    listed = [float(v) for v in cat[fallback[0].catalog_id]["modelRotation"].split()]
    assert rot == pytest.approx(np.array(listed).reshape(3, 3))
