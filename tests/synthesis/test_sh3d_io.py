"""Sweet Home 3D in and out without the real data: homes read by room name, arrangements written back.

A small home is built in ``tmp_path`` the way Sweet Home 3D packages one
(``Home.xml`` beside content entries: each model in a folder of its own,
``3/box.obj``, icons as entries ``4``): two levels, a kitchen and a guest
bedroom on the ground floor, a bedroom upstairs with a bed, a group of a desk
and a chair and a hidden piece. Arrangements are built by hand (boxes and
mesh files made here), so what is checked is the writer and the reader, not
the arranger. The real example homes and Sweet Home 3D's own reader are in
``test_sh3d_io_realdata.py``.
"""

from __future__ import annotations

import copy
import math
import zipfile
from types import SimpleNamespace

import defusedxml.ElementTree as DET
import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from index.meshfiles import asset_from_file
from index.pose import rotation_from_axes
from synthesis.cli import app
from synthesis.errors import CorpusError, SynthesisError
from synthesis.online.export import object_world_mesh
from synthesis.online.items import Item
from synthesis.readers.sh3d_file import RoomNotFound, read_sh3d
from synthesis.readers.sh3d_home import PieceRecord
from synthesis.readers.sh3d_place import piece_world_vertices
from synthesis.room import PlacedObject, wrap_angle
from synthesis.sh3d_content import BOX_OBJ, ContentPacker, obj_dependencies
from synthesis.sh3d_out import plan_pose, write_sh3d

runner = CliRunner()


def _piece(name, x, y, w=80, d=60, h=75, level="upper", model=0, **kw):
    extra = "".join(f" {k}='{v}'" for k, v in kw.items())
    lvl = f" level='{level}'" if level else ""
    return (f"<pieceOfFurniture{lvl} catalogId='test#{name.lower()}' name='{name}' model='{model}/box.obj' "
            f"icon='{model + 1}' x='{x}' y='{y}' width='{w}' depth='{d}' height='{h}'{extra}/>\n")


def _room(name, pts, level):
    return f"<room level='{level}' name='{name}'>" + "".join(f"<point x='{x}' y='{y}'/>" for x, y in pts) + "</room>\n"


def _walls(pts, level, prefix):
    n = len(pts)
    return "".join(f"<wall id='{prefix}{i}' level='{level}' xStart='{pts[i][0]}' yStart='{pts[i][1]}' "
                   f"xEnd='{pts[(i + 1) % n][0]}' yEnd='{pts[(i + 1) % n][1]}' height='250' thickness='10'/>\n"
                   for i in range(n))


KITCHEN = [(0, 0), (400, 0), (400, 300), (0, 300)]
GUEST = [(500, 0), (800, 0), (800, 300), (500, 300)]
BEDROOM = [(0, 0), (500, 0), (500, 400), (0, 400)]

HOME_XML = (
    "<?xml version='1.0'?>\n<home version='7000' name='flat.sh3d' wallHeight='250.0'>\n"
    "<level id='ground' name='Ground' elevation='0' floorThickness='12' height='250' elevationIndex='0'/>\n"
    "<level id='upper' name='Upper' elevation='300' floorThickness='12' height='250' elevationIndex='1'/>\n"
    + _piece("Fridge", 50, 40, 60, 65, 180, level="ground", model=0)
    + _piece("Bed", 250, 200, 160, 200, 50, model=2)
    + "<furnitureGroup level='upper' name='Desk set' x='400' y='60' width='120' depth='100' height='75'>\n"
    + _piece("Desk", 400, 40, 120, 60, 75, level=None, model=4) + _piece("Chair", 400, 90, 45, 45, 90, level=None, model=6)
    + "</furnitureGroup>\n"
    + _piece("Ghost", 100, 300, model=8, visible="false")
    + "<doorOrWindow level='ground' catalogId='test#door' name='Door' model='10/box.obj' icon='11' x='200' y='300' "
      "width='90' depth='10' height='210' wallThickness='1' wallDistance='0'/>\n"
    + _walls(KITCHEN, "ground", "k") + _walls(BEDROOM, "upper", "b")
    + _room("Kitchen", KITCHEN, "ground") + _room("Bedroom", BEDROOM, "upper") + _room("bedroom", GUEST, "ground")
    + "<label level='upper' x='10' y='10'><text>keep me</text></label>\n"
    + "</home>\n"
)


def _png() -> bytes:
    import io

    from PIL import Image

    out = io.BytesIO()
    Image.new("RGB", (4, 4), (10, 20, 30)).save(out, format="PNG")
    return out.getvalue()


@pytest.fixture
def flat(tmp_path):
    """The home above as a .sh3d: every model the box OBJ in its folder, every icon a PNG entry."""
    path = tmp_path / "flat.sh3d"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("Home.xml", HOME_XML)
        for k in range(0, 12, 2):
            z.writestr(f"{k}/box.obj", BOX_OBJ)
            z.writestr(str(k + 1), _png())
        z.writestr("99/unused.obj", BOX_OBJ)  # content nothing names: not copied
    return path


def _arranged(room, objects, items):
    """An arrangement-like record: the room holding ``objects`` (what write_sh3d reads of an Arrangement)."""
    out = copy.copy(room)
    out.objects = objects
    return SimpleNamespace(room=out, items=items)


def _box(label, size):
    return Item(f"{label}:{'x'.join(map(str, size))}", f"box:{label}", label, label, np.asarray(size, dtype=float))


# --------------------------------------------------------------------------- the frame


@pytest.mark.parametrize("floor_y", [0.0, 3.0, -1.5])
def test_plan_pose_inverts_the_readers_conversion(floor_y):
    rng = np.random.default_rng(7)
    for _ in range(200):
        pos = np.array([rng.uniform(-20, 20), floor_y + rng.uniform(0, 2), rng.uniform(-20, 20)])
        yaw, size = float(wrap_angle(rng.uniform(-10, 10))), rng.uniform(0.05, 3, 3)
        p = plan_pose(pos, yaw, size, floor_y)
        assert 0.0 <= p.angle < 2 * math.pi
        rec = PieceRecord(source="t", index=0, tag="pieceOfFurniture", kind="furniture", catalog_id="", name="", model="",
                          x=p.x, y=p.y, elevation=p.elevation, angle=p.angle, width=p.width, height=p.height,
                          depth=p.depth, width_in_plan=p.width, height_in_plan=p.height, depth_in_plan=p.depth,
                          level_elevation=floor_y * 100.0)
        np.testing.assert_allclose(rec.world_position, pos, atol=1e-9)
        assert abs(wrap_angle(rec.yaw - yaw)) < 1e-12
        np.testing.assert_allclose(rec.plan_size / 100.0, size, atol=1e-12)
        # the footprint Sweet Home 3D draws (width axis (cos a, sin a), depth axis (-sin a, cos a) on the plan)
        # is the one the room model uses for that yaw
        a = p.angle
        u, v = np.array([math.cos(a), math.sin(a)]) * p.width / 2, np.array([-math.sin(a), math.cos(a)]) * p.depth / 2
        c = np.array([p.x, p.y])
        sh3d = np.array([c - u - v, c + u - v, c + u + v, c - u + v]) / 100.0
        ours = PlacedObject("k", "c", pos, yaw, size).footprint()
        np.testing.assert_allclose(sh3d, ours, atol=1e-9)


def test_front_faces_plan_plus_y_at_angle_zero():
    # yaw 0: front +z in the world, plan +y (down the screen) in Sweet Home 3D, angle 0
    assert plan_pose([1, 0, 2], 0.0, [1, 1, 1]).angle == 0.0
    # a quarter turn of yaw (front to world +x) is the angle 3 pi / 2 (clockwise on the plan)
    assert plan_pose([1, 0, 2], math.pi / 2, [1, 1, 1]).angle == pytest.approx(3 * math.pi / 2)


# --------------------------------------------------------------------------- in


def test_rooms_are_found_by_name_id_or_number(flat):
    home = read_sh3d(flat)
    assert [r.extra["name"] for r in home.rooms] == ["Kitchen", "Bedroom", "bedroom"]
    assert home.room("KITCHEN").id.endswith("/0-kitchen")
    assert home.room("1-bedroom").floor_y == pytest.approx(3.0)
    assert home.room("2").extra["name"] == "bedroom"
    bed = home.room("1")
    assert sorted(o.name for o in bed.objects) == ["Bed", "Chair", "Desk"]  # the hidden one is not there
    with pytest.raises(RoomNotFound, match=r"(?s)2 rooms are called 'Bedroom'.*0-kitchen.*1-bedroom.*2-bedroom"):
        home.room("Bedroom")
    with pytest.raises(RoomNotFound, match=r"no room is called 'attic'; its 3 rooms:\n  0-kitchen +Kitchen"):
        home.room("attic")
    with pytest.raises(RoomNotFound, match=r"which room\? name one with --room NAME"):
        home.room(None)


def test_bad_files_are_clear_errors(tmp_path):
    with pytest.raises(CorpusError, match=r"nope.sh3d: no such file"):
        read_sh3d(tmp_path / "nope.sh3d")
    text = tmp_path / "notes.sh3d"
    text.write_text("not a zip at all")
    with pytest.raises(CorpusError, match=r"notes.sh3d: not a Sweet Home 3D file: expected a .sh3d zip archive"):
        read_sh3d(text)
    other = tmp_path / "other.sh3d"
    with zipfile.ZipFile(other, "w") as z:
        z.writestr("readme.txt", "hello")
    with pytest.raises(CorpusError, match=r"no 'Home.xml' entry in the archive; entries: \['readme.txt'\]"):
        read_sh3d(other)
    old = tmp_path / "old.sh3d"
    with zipfile.ZipFile(old, "w") as z:
        z.writestr("Home", b"\xac\xed\x00\x05")
    with pytest.raises(CorpusError, match=r"serialised 'Home' entry.*5.3"):
        read_sh3d(old)
    cut = tmp_path / "cut.sh3d"  # a home whose download stopped half way
    with zipfile.ZipFile(cut, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("Home.xml", HOME_XML * 20)
    cut.write_bytes(cut.read_bytes()[: cut.stat().st_size // 2])
    with pytest.raises(CorpusError, match=r"cut.sh3d: not a Sweet Home 3D file.*truncated or damaged"):
        read_sh3d(cut)
    plain = tmp_path / "Home.xml"
    plain.write_text(HOME_XML)
    assert len(read_sh3d(plain).rooms) == 3 and read_sh3d(plain).archive is None


# --------------------------------------------------------------------------- out


def _xml(path):
    with zipfile.ZipFile(path) as z:
        return DET.fromstring(z.read("Home.xml")), set(z.namelist())


def test_the_rest_of_the_home_is_kept_and_the_room_refurnished(flat, tmp_path):
    home = read_sh3d(flat)
    bed = home.room("1-bedroom")
    objs = [PlacedObject("box:bed", "bed", [2.0, 3.0, 1.5], 0.3, [1.6, 0.5, 2.0], name="new bed"),
            PlacedObject("box:lamp", "lamp", [4.2, 3.75, 0.4], -2.0, [0.3, 0.4, 0.3], name="lamp")]
    out = write_sh3d(_arranged(bed, objs, [_box("bed", [1.6, 0.5, 2.0]), _box("lamp", [0.3, 0.4, 0.3])]),
                     tmp_path / "o" / "flat-arranged.sh3d", home=home)
    root, names = _xml(out)
    before = DET.fromstring(HOME_XML)
    # everything but the bedroom's own pieces is there as it was, in order
    for tag in ("level", "wall", "room", "label", "doorOrWindow"):
        assert [e.attrib for e in root.iter(tag)] == [e.attrib for e in before.iter(tag)], tag
    pieces = {e.get("name"): e for e in root.iter("pieceOfFurniture")}
    assert set(pieces) == {"Fridge", "Ghost", "new bed", "lamp"}
    assert not list(root.iter("furnitureGroup"))  # the desk set lost both its pieces
    fridge = next(e for e in before.iter("pieceOfFurniture") if e.get("name") == "Fridge")
    assert pieces["Fridge"].attrib == fridge.attrib
    # the new pieces stand on the bedroom's level, at the arranged poses, with a model and an icon of their own
    new = pieces["lamp"]
    assert new.get("level") == "upper"
    assert float(new.get("elevation")) == pytest.approx(75.0) and float(new.get("x")) == pytest.approx(420.0)
    assert float(new.get("angle")) == pytest.approx(2.0) and float(new.get("width")) == pytest.approx(30.0)
    assert new.get("model") in names and new.get("icon") in names and new.get("model").endswith("/box.obj")
    # content still named is copied under its name, content nothing names is dropped, no serialised Home
    assert {"0/box.obj", "1", "8/box.obj", "10/box.obj"} <= names
    assert not {"99/unused.obj", "2/box.obj", "Home"} & names
    # both new boxes share one model entry, in a folder of its own
    assert pieces["new bed"].get("model") == new.get("model") and new.get("model").split("/")[0] not in {str(k) for k in range(12)}
    # read back: the bedroom holds the arrangement, the other rooms what they held
    again = read_sh3d(out)
    got = again.room("1-bedroom")
    assert [o.name for o in got.objects] == ["new bed", "lamp"]
    for a, b in zip(objs, got.objects):
        np.testing.assert_allclose(b.position, a.position, atol=1e-3)
        assert abs(wrap_angle(b.yaw - a.yaw)) < math.radians(0.1)
        np.testing.assert_allclose(b.size, a.size, atol=1e-3)
    assert [o.name for o in again.room("0-kitchen").objects] == ["Fridge"]
    assert len(again.room("0-kitchen").doors) == 1


def test_kept_pieces_stay_as_written(flat, tmp_path):
    home = read_sh3d(flat)
    bed = home.room("1-bedroom")
    own = bed.objects  # Bed, Desk, Chair
    kept = [PlacedObject(o.asset_key, o.category, o.position, o.yaw, o.size, name=o.name, extra={"fixed": True})
            for o in own]
    moved = copy.deepcopy(kept[2])
    moved.position = moved.position + [0.5, 0.0, 0.0]  # the chair did not stay: it is written anew
    objs = kept[:2] + [moved, PlacedObject("box:plant", "plant", [0.5, 3.0, 3.5], 0.0, [0.4, 0.9, 0.4], name="plant")]
    items = [_box(o.category, o.size) for o in objs]
    out = write_sh3d(_arranged(bed, objs, items), tmp_path / "kept.sh3d", home=home)
    root, _ = _xml(out)
    before = {e.get("name"): e.attrib for e in DET.fromstring(HOME_XML).iter("pieceOfFurniture")}
    after = {e.get("name"): e.attrib for e in root.iter("pieceOfFurniture")}
    assert after["Bed"] == before["Bed"] and after["Desk"] == before["Desk"]  # untouched, model and icon included
    assert after["Chair"] != before["Chair"] and float(after["Chair"]["x"]) == pytest.approx(450.0)
    group = next(root.iter("furnitureGroup"))  # the desk set keeps its desk
    assert [e.get("name") for e in group] == ["Desk"]
    got = read_sh3d(out).room("1-bedroom")
    assert sorted(o.name for o in got.objects) == ["Bed", "Chair", "Desk", "plant"]


def test_mesh_files_are_written_as_obj_with_their_materials(flat, tmp_path):
    from PIL import Image

    # a textured table in GLB (y up), a coloured pot in PLY (z up), a chair in OBJ with its MTL and texture
    top = trimesh.creation.box(extents=[1.2, 0.05, 0.7])
    top.apply_translation([0.1, 0.7, 0.0])
    top.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(top.vertices), 2)),
                                              material=trimesh.visual.material.SimpleMaterial(
                                                  image=Image.new("RGB", (8, 8), (150, 90, 40))))
    leg = trimesh.creation.box(extents=[0.06, 0.7, 0.06])
    leg.apply_translation([0.6, 0.35, 0.3])
    leg.visual.face_colors = [30, 30, 30, 255]
    (tmp_path / "table.glb").write_bytes(trimesh.Scene([top, leg]).export(file_type="glb"))
    pot = trimesh.creation.cylinder(radius=0.2, height=0.5)
    pot.visual.vertex_colors = np.tile([20, 160, 40, 255], (len(pot.vertices), 1))
    (tmp_path / "pot.ply").write_bytes(pot.export(file_type="ply"))
    chair_dir = tmp_path / "chair"
    chair_dir.mkdir()
    Image.new("RGB", (4, 4), (200, 0, 0)).save(chair_dir / "seat.png")
    (chair_dir / "chair.mtl").write_text("newmtl seat\nKd 0.8 0.2 0.2\nmap_Kd -s 1 1 1 seat.png\n")
    seat = trimesh.creation.box(extents=[0.45, 0.9, 0.5])
    (chair_dir / "chair.obj").write_text("mtllib chair.mtl\nusemtl seat\n" + trimesh.exchange.obj.export_obj(seat, header=None))

    assets = [asset_from_file(tmp_path / "table.glb", "t#table", unit="m"),
              asset_from_file(tmp_path / "pot.ply", "t#pot", unit="m", rotation=rotation_from_axes("z", "x")),
              asset_from_file(chair_dir / "chair.obj", "t#chair", unit="m")]
    items, objs = [], []
    home = read_sh3d(flat)
    bed = home.room("1-bedroom")
    for k, (asset, yaw) in enumerate(zip(assets, [0.4, -1.2, 2.9])):
        mesh = asset.load_mesh()
        items.append(Item(asset.id, asset.id, asset.name, "thing", asset.size, mesh=(mesh.vertices, mesh.faces), asset=asset))
        objs.append(PlacedObject(asset.id, "thing", [1.0 + 1.5 * k, 3.0, 2.0], yaw, asset.size, name=asset.name))
    out = write_sh3d(_arranged(bed, objs, items), tmp_path / "meshes.sh3d", home=home)
    root, names = _xml(out)
    pieces = {e.get("name"): e for e in root.iter("pieceOfFurniture")}
    folder = lambda name: {n.split("/", 1)[1] for n in names if n.startswith(pieces[name].get("model").split("/")[0] + "/")}  # noqa: E731
    assert folder("chair") == {"chair.obj", "chair.mtl", "seat.png"}
    assert {"model.obj", "model.mtl"} < folder("table") and any(n.endswith(".png") for n in folder("table"))
    assert {"model.obj", "model.mtl"} < folder("pot")  # its colours as a palette texture
    # the pot's rotation (its z up, x front to y up, z front) goes with it, as Sweet Home 3D's row-major modelRotation
    assert [float(v) for v in pieces["pot"].get("modelRotation").split()] == list(assets[1].mesh.rotation)
    assert assets[1].mesh.rotation != (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    assert pieces["table"].get("modelRotation") is None
    with zipfile.ZipFile(out) as z:
        mtl = z.read(pieces["table"].get("model").replace("model.obj", "model.mtl")).decode()
    assert "map_Kd" in mtl
    # the placement chain Sweet Home 3D applies to what was written (centre, modelRotation, stretch) puts every
    # model where the arrangement did
    for obj, item, piece in zip(objs, items, read_sh3d(out).room("1-bedroom").objects):
        placed, _ = object_world_mesh(item.mesh[0], item.mesh[1], obj.position, obj.yaw)
        drawn = piece_world_vertices(piece, catalogue={}, jar=out)  # no catalogue: the rotation written, or none
        np.testing.assert_allclose(drawn.min(axis=0), placed.min(axis=0), atol=1e-3, err_msg=obj.name)
        np.testing.assert_allclose(drawn.max(axis=0), placed.max(axis=0), atol=1e-3, err_msg=obj.name)


def test_write_errors_name_what_is_wrong(flat, tmp_path):
    home = read_sh3d(flat)
    stranger = copy.copy(home.room("0-kitchen"))
    stranger.id = "sh3d-homes/elsewhere/0-kitchen"
    with pytest.raises(SynthesisError, match=r"the arranged room 'sh3d-homes/elsewhere/0-kitchen' is not one of the "
                                             r"home's rooms:\n  0-kitchen"):
        write_sh3d(_arranged(stranger, [], []), tmp_path / "x.sh3d", home=home)
    broken = tmp_path / "broken.sh3d"
    with zipfile.ZipFile(flat) as src, zipfile.ZipFile(broken, "w") as dst:
        for n in src.namelist():
            if n != "10/box.obj":  # the door's model
                dst.writestr(n, src.read(n))
    home = read_sh3d(broken)
    with pytest.raises(SynthesisError, match=r"<doorOrWindow> 'Door': model='10/box.obj' is no entry of "
                                             r".*broken.sh3d \(a damaged home\?\)"):
        write_sh3d(_arranged(home.room("0-kitchen"), [], []), tmp_path / "y.sh3d", home=home)
    assert not (tmp_path / "x.sh3d").exists() and not (tmp_path / "y.sh3d").exists()


def test_content_packer_copies_what_an_obj_uses(tmp_path):
    archive = tmp_path / "lib.zip"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("lib/chair.obj", "mtllib chair.mtl\nusemtl wood\nv 0 0 0\n")
        z.writestr("lib/chair.mtl", "newmtl wood\nmap_Kd -o 0 0 0 -s 2 2 2 tex/wood grain.jpg\nbump ../escape.png\n")
        z.writestr("lib/tex/wood grain.jpg", b"jpg")
        z.writestr("lib/table.obj", "v 0 0 0\n")
        z.writestr("bed/bed.obj", "v 0 0 0\n")
        z.writestr("bed/bed.mtl", "newmtl x\n")
        z.writestr("bed/LICENSE.TXT", "cc")
        z.writestr("escape.png", b"png")
    read = lambda rel: b"" if rel in ("chair.mtl", "tex/wood grain.jpg") else None  # noqa: E731
    assert obj_dependencies("mtllib chair.mtl\n", lambda rel: zipfile.ZipFile(archive).read(f"lib/{rel}")
                            if f"lib/{rel}" in zipfile.ZipFile(archive).namelist() else None) == ["chair.mtl", "tex/wood grain.jpg"]
    assert obj_dependencies("mtllib missing.mtl\n", read) == []
    packer = ContentPacker(taken=["0", "1/x.obj", "Home.xml"])
    chair = packer.model_from_zip(str(archive), "/lib/chair.obj")
    assert chair == "2/chair.obj"  # numbered past the names taken
    assert packer.model_from_zip(str(archive), "lib/chair.obj") == chair  # stored once
    assert {n for n in packer.entries if n.startswith("2/")} == {"2/chair.obj", "2/chair.mtl", "2/tex/wood grain.jpg"}
    assert packer.model_from_zip(str(archive), "lib/table.obj") == "3/table.obj"  # its folder's other files stay out
    assert not any(n.startswith("3/") and n != "3/table.obj" for n in packer.entries)
    bed = packer.model_from_zip(str(archive), "bed/bed.obj", whole_folder=True)
    assert {n for n in packer.entries if n.startswith(bed.split("/")[0] + "/")} == {"4/bed.obj", "4/bed.mtl", "4/LICENSE.TXT"}
    assert packer.single(b"icon", key="a") == "5" and packer.single(b"icon", key="a") == "5"


def test_cli_arranges_a_room_of_a_home_and_writes_it_back(flat, tmp_path):
    from synthesis.learn.priors import LayoutPriors
    from test_online_groups import _rooms

    pdir = LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic").save(tmp_path / "priors")
    base = ["arrange", str(flat), "bed", "nightstand", "--priors", str(pdir), "--index", str(tmp_path / "noindex")]
    res = runner.invoke(app, base)
    assert res.exit_code != 0 and "which room?" in str(res.exception) and "1-bedroom" in str(res.exception)
    res = runner.invoke(app, base + ["--room", "Bedroom"])
    assert "2 rooms are called 'Bedroom'" in str(res.exception)
    out = tmp_path / "o"
    res = runner.invoke(app, base + ["--room", "1-bedroom", "--out", str(out / "a.json"), "--sh3d", str(out / "a.sh3d")])
    assert res.exit_code == 0, res.output
    assert f"wrote {out / 'a.sh3d'}" in res.output.replace("\n", "")
    got = read_sh3d(out / "a.sh3d")
    assert sorted(o.category for o in got.room("1-bedroom").objects) == ["bed", "nightstand"]
    assert [o.name for o in got.room("0-kitchen").objects] == ["Fridge"]
    # --keep keeps the bedroom's own three pieces as they were and adds the list around them
    res = runner.invoke(app, base + ["--room", "1", "--keep", "--out", str(out / "k.json"), "--sh3d", str(out / "k.sh3d")])
    assert res.exit_code == 0, res.output
    kept = {e.get("name"): e.attrib for e in _xml(out / "k.sh3d")[0].iter("pieceOfFurniture")}
    before = {e.get("name"): e.attrib for e in DET.fromstring(HOME_XML).iter("pieceOfFurniture")}
    assert all(kept[n] == before[n] for n in ("Bed", "Desk", "Chair", "Fridge", "Ghost"))
    assert len(read_sh3d(out / "k.sh3d").room("1").objects) == 5
    # --room belongs to homes, and a file that is no home says so
    res = runner.invoke(app, ["arrange", str(out / "a.json"), "bed", "--room", "x", "--priors", str(pdir)])
    assert res.exit_code != 0 and "--room picks a room of a Sweet Home 3D home" in res.output
    bad = tmp_path / "bad.sh3d"
    bad.write_text("{}")
    res = runner.invoke(app, ["arrange", str(bad), "bed", "--room", "x", "--priors", str(pdir)])
    assert "not a Sweet Home 3D file" in str(res.exception)
