"""The glTF scene of an arrangement (synthesis.online.glb): the room, its openings, each model with its own
materials and textures, checked by the Khronos validator and by a top-down render's colours."""

from __future__ import annotations

import io

import numpy as np
import pytest
from glbcheck import read_glb, render_top, validate
from PIL import Image
from typer.testing import CliRunner

from index.asset import MeshRef
from synthesis.cli import app
from synthesis.online.export import glb_bytes, write_glb
from synthesis.online.glb import BOX_RGB, FLOOR_RGB, export_glb, wall_parts
from synthesis.online.items import Item, resize_item
from synthesis.online.result import Arrangement
from synthesis.room import Opening, PlacedObject, Room

RED, BLUE = (230, 20, 20), (20, 40, 220)


def _model(folder, texture: str = "tex.png"):
    """A 0.6 x 0.4 x 0.5 block whose top is textured with the lower (blue) half of a red-over-blue
    image, its sides a plain 50 % grey."""
    img = Image.new("RGB", (8, 8), RED)
    img.paste(Image.new("RGB", (8, 4), BLUE), (0, 4))  # image rows 4..7: its lower half (v 0..0.5)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    (folder / "tex.png").write_bytes(buf.getvalue())
    v = [(x, y, z) for y in (0, 0.4) for z in (0, 0.5) for x in (0, 0.6)]
    lines = ["mtllib block.mtl"] + [f"v {x} {y} {z}" for x, y, z in v]
    lines += ["vt 0 0", "vt 1 0", "vt 1 0.5", "vt 0 0.5", "usemtl top", "f 5/1 7/4 8/3 6/2",
              "usemtl side", "f 1 2 4 3", "f 1 5 6 2", "f 3 4 8 7", "f 1 3 7 5", "f 2 6 8 4"]
    (folder / "block.obj").write_text("\n".join(lines) + "\n")
    (folder / "block.mtl").write_text(f"newmtl top\nKd 0.1 0.1 0.1\nmap_Kd {texture}\nnewmtl side\nKd 0.5 0.5 0.5\n")
    return MeshRef(str(folder / "block.obj"), file_type="obj")


def _item(ref, spec="block.obj"):
    mesh = ref.load()
    size = np.ptp(mesh.vertices, axis=0)
    return Item(spec, spec, "block", "table", size, mesh=(np.asarray(mesh.vertices), np.asarray(mesh.faces)), model=ref)


def _room():
    room = Room("test/glb", np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]), height=2.5)
    room.doors.append(Opening("door", [2.0, 0.0, 0.0], 0.0, [0.9, 2.0, 0.1]))
    room.windows.append(Opening("window", [4.0, 1.0, 1.5], np.pi / 2, [1.0, 1.2, 0.1]))
    return room


def _arrangement(tmp_path, texture="tex.png"):
    ref = _model(tmp_path, texture)
    block = _item(ref)
    wide = resize_item(block, block.size * [2.0, 1.0, 1.0], proxy="box")
    box = Item("nightstand:0.4x0.5x0.4", "box:nightstand", "nightstand", "nightstand", np.array([0.4, 0.5, 0.4]))
    room = _room()
    for it, pos, yaw in ((block, [1.0, 0.0, 1.0], 0.4), (box, [3.0, 0.0, 1.0], 0.0), (wide, [2.0, 0.0, 2.3], 0.0)):
        room.objects.append(PlacedObject(it.asset_key, it.label, pos, yaw, it.size, name=it.name))
    return Arrangement(room, [block, box, wide], groups=[], report=None, seed=0)


def _colours(parts, pixel=0.01):
    """Mean sRGB colour of each root node's pixels in a top-down render, and the pixels' counts."""
    rgb, owner, owners = render_top(parts, (-0.1, -0.1), (4.1, 3.1), pixel)
    return {name: (rgb[owner == k].mean(axis=0), int((owner == k).sum())) for k, name in enumerate(owners)}


def test_the_scene_holds_the_room_and_each_model_as_it_looks(tmp_path):
    arr = _arrangement(tmp_path)
    report = export_glb(arr, tmp_path / "a.glb")
    assert report.textured == [0, 2] and report.notes == [] and report.textures == 1
    assert report.size == (tmp_path / "a.glb").stat().st_size
    check = validate(tmp_path / "a.glb")
    assert check["errors"] == 0 and check["warnings"] == 0, check["messages"]
    assert check["textures"] == 1 and check["materials"] == report.materials
    parts, doc = read_glb((tmp_path / "a.glb").read_bytes())
    names = [n["name"] for n in doc["nodes"]]
    assert names == ["floor", "walls", "0:block", "1:nightstand", "2:block"]
    seen = _colours([p for p in parts if p.owner != "walls"])
    # the top shows its texture's lower half, as the OBJ maps it (blue; red were the rows flipped)
    for name in ("0:block", "2:block"):
        colour, count = seen[name]
        assert np.abs(colour * 255 - BLUE).max() < 3, (name, colour * 255)
    # plain colours come out as the sRGB values given (their factors are linear in the file)
    assert np.abs(seen["1:nightstand"][0] - BOX_RGB).max() < 0.01
    assert np.abs(seen["floor"][0] - FLOOR_RGB).max() < 0.01
    # the resized one covers twice the floor of the other
    assert seen["2:block"][1] / seen["0:block"][1] == pytest.approx(2.0, rel=0.03)
    # its sides are the MTL's 50 % grey: seen from the front (+z), the block's lowest visible row is side
    side = [p for p in parts if p.owner == "0:block" and p.image is None]
    assert len(side) == 1 and np.allclose(side[0].factor, [0.2140] * 3, atol=1e-4)


def test_walls_stand_on_the_floors_edges_with_the_openings_cut_out():
    room = _room()
    walls = wall_parts(room)
    assert len(walls) == 4

    def covered(point):
        for w in walls:
            for tri in w.vertices[w.faces]:
                n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
                area = np.linalg.norm(n)
                if abs(np.dot(point - tri[0], n / area)) > 1e-6:
                    continue
                parts = [np.linalg.norm(np.cross(tri[(k + 1) % 3] - point, tri[(k + 2) % 3] - point)) for k in range(3)]
                if sum(parts) <= area * (1 + 1e-9):
                    return True
        return False

    assert not covered(np.array([2.0, 1.0, 0.0])) and covered(np.array([1.0, 1.0, 0.0]))  # the door
    assert covered(np.array([2.0, 2.2, 0.0]))  # the wall above it
    assert not covered(np.array([4.0, 1.6, 1.5])) and covered(np.array([4.0, 0.5, 1.5]))  # the window and below its sill
    assert covered(np.array([4.0, 2.4, 1.5])) and covered(np.array([0.0, 1.0, 1.5]))
    # every wall faces the room: its normals point to the floor's centre
    for w in walls:
        tri = w.vertices[w.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        to_centre = np.array([2.0, 1.25, 1.5]) - tri.mean(axis=1)
        assert (np.einsum("ij,ij->i", n, to_centre) > 0).all()


def test_plain_scene_and_bytes(tmp_path):
    arr = _arrangement(tmp_path)
    path = write_glb(arr, tmp_path / "a.glb")
    assert path == tmp_path / "a.glb" and path.read_bytes() == glb_bytes(arr)
    plain = export_glb(arr, tmp_path / "plain.glb", textures=False)
    assert plain.textured == [] and plain.textures == 0
    assert validate(tmp_path / "plain.glb")["errors"] == 0
    parts, _ = read_glb((tmp_path / "plain.glb").read_bytes())
    seen = _colours([p for p in parts if p.owner != "walls"])
    for name in ("0:block", "1:nightstand", "2:block"):
        assert np.abs(seen[name][0] - BOX_RGB).max() < 0.01


def test_what_is_not_kept_of_a_look_is_said(tmp_path):
    arr = _arrangement(tmp_path, texture="gone.png")
    report = export_glb(arr, tmp_path / "a.glb")
    assert report.textures == 0 and report.textured == [0, 2]
    assert len(report.notes) == 2 and all("texture 'gone.png' of material 'top' is not beside the model" in n
                                          for n in report.notes)
    assert report.notes[0].startswith("item 0 (block.obj): ")
    parts, _ = read_glb((tmp_path / "a.glb").read_bytes())
    top = _colours([p for p in parts if p.owner == "0:block"])["0:block"][0]
    assert np.abs(top - 0.1).max() < 0.01  # drawn in its Kd
    # a model file that changed since it was arranged is drawn plain, and said
    (tmp_path / "block.obj").write_text((tmp_path / "block.obj").read_text().replace("v 0.6 ", "v 0.9 "))
    report = export_glb(arr, tmp_path / "b.glb")
    assert report.textured == [] and "the file changed?" in report.notes[0]


def test_cli_glb_plain_needs_a_glb():
    res = CliRunner().invoke(app, ["arrange", "room.json", "bed", "--glb-plain"], terminal_width=200)
    assert res.exit_code != 0 and "--glb-plain: expected a --glb file, found none" in res.output, res.output


def test_vertex_colours_and_the_files_normals_are_kept_valid(tmp_path):
    import trimesh

    painted = trimesh.creation.box(extents=(0.5, 0.5, 0.5))
    painted.visual = trimesh.visual.ColorVisuals(painted, vertex_colors=np.tile([200, 120, 10, 255], (8, 1)))
    painted.export(tmp_path / "painted.ply")
    (tmp_path / "round.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0.5 0.6 0.5\nvn 0 1 0\nvn 0.3 0.9 0.1\n"
                                        "f 1//1 3//1 2//1\nf 1//1 4//1 3//1\nf 1//2 2//2 5//2\nf 2//2 3//2 5//2\n"
                                        "f 3//2 4//2 5//2\nf 4//2 1//2 5//2\n")
    items = [_item(MeshRef(str(tmp_path / "painted.ply"), file_type="ply"), "painted.ply"),
             _item(MeshRef(str(tmp_path / "round.obj"), file_type="obj"), "round.obj")]
    room = _room()
    for it, x in zip(items, (1.0, 3.0)):
        room.objects.append(PlacedObject(it.asset_key, it.label, [x, 0.0, 1.5], 0.7, it.size, name=it.name))
    report = export_glb(Arrangement(room, items, groups=[], report=None, seed=0), tmp_path / "a.glb")
    assert report.textured == [0, 1] and report.notes == []
    check = validate(tmp_path / "a.glb")
    assert check["errors"] == 0 and check["warnings"] == 0, check["messages"]
    parts, doc = read_glb((tmp_path / "a.glb").read_bytes())
    prims = {n["name"]: doc["meshes"][n["mesh"]]["primitives"] for n in doc["nodes"] if "mesh" in n}
    assert "COLOR_0" in prims["0:block"][0]["attributes"] and "NORMAL" in prims["1:block"][0]["attributes"]
    seen = _colours([p for p in parts if p.owner == "0:block"])["0:block"][0]
    assert np.abs(seen * 255 - (200, 120, 10)).max() < 3


def test_a_room_with_wall_records_is_walled_only_where_they_stand():
    from synthesis.room import Wall

    t = np.linspace(0.0, 1.0, 9)
    bow = np.stack([4.0 + 0.4 * np.sin(t * np.pi), 3.0 * t], axis=1)  # the floor's right side follows a round wall
    floor = np.vstack([[[0.0, 0.0]], bow, [[0.0, 3.0]]])
    room = Room("test/open", floor, height=2.5)
    room.walls = [Wall([0.0, -0.05], [4.0, -0.05], 0.1),  # z = 0, its centre line 5 cm outside the floor
                  Wall([4.05, 0.0], [4.05, 3.0], 0.1, centre=bow + [0.05, 0.0]),  # round: its chord is x = 4.05
                  Wall([-0.05, 3.0], [-0.05, 1.0], 0.1)]  # x = 0 from z 3 to 1 only; z = 3 has none (open plan)
    covered = lambda x, z, walls: any(_on_wall(w, np.array([x, 1.0, z])) for w in walls)  # noqa: E731
    walls = wall_parts(room)
    assert covered(2.0, 0.0, walls) and covered(0.0, 2.0, walls)
    assert not covered(0.0, 0.5, walls) and not covered(2.0, 3.0, walls)  # the open stretches
    top = (bow[4] + bow[5]) / 2.0
    assert covered(*top, walls)  # the round wall's middle, 0.4 m off its chord
    room.walls[1] = Wall([4.05, 0.0], [4.05, 3.0], 0.1)  # the same wall as its chord alone
    assert not covered(*top, wall_parts(room))


def _on_wall(part, point) -> bool:
    for tri in part.vertices[part.faces]:
        n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
        area = np.linalg.norm(n)
        if abs(np.dot(point - tri[0], n / area)) > 1e-6:
            continue
        if sum(np.linalg.norm(np.cross(tri[(k + 1) % 3] - point, tri[(k + 2) % 3] - point)) for k in range(3)) <= area * (1 + 1e-9):
            return True
    return False
