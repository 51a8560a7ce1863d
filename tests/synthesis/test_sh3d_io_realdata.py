"""Sweet Home 3D in and out on the real data, checked with Sweet Home 3D's own reader.

An example home of the Sweet Home 3D jar is packaged the way Sweet Home 3D
saves a home (``Home.xml`` beside its content: each model in a folder of its
own, ``3/bed.obj``, each icon an entry ``4``). Its bedroom is re-furnished
with catalogue models (one of them turned by ``modelRotation``, one a
multi-part model with an MTL and textures), a box and a textured GLB file,
kept as it stands with two pieces added, and written as a ``.sh3d``; a plain
room is written as a new home; the command line writes both kinds. Every file
is read by ``com.eteks.sweethome3d.io.HomeFileRecorder`` (``tests/java/
ReadHome.java``, run with the jar of the fetched Debian package, headless),
whose pieces must stand where the arrangement put them, and read back by
furnish's own reader (poses within 1 mm and 0.1 degree).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import zipfile
from collections import Counter
from pathlib import Path
from xml.etree import ElementTree as ET

import defusedxml.ElementTree as DET
import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from synthesis.cli import app
from synthesis.online.export import object_world_mesh
from synthesis.readers.sh3d_file import read_sh3d
from synthesis.readers.sh3d_home import example_home_xml
from synthesis.readers.sh3d_place import piece_world_vertices
from synthesis.room import Opening, Room, wrap_angle
from synthesis.sh3d_out import write_sh3d

pytestmark = pytest.mark.realdata

READER = Path(__file__).resolve().parents[1] / "java" / "ReadHome.java"
HOME = "2BedroomApartment"
ROOM = "Bedroom #1"
CATALOGUE = ["eTeks#bed140x190", "eTeks#bedsideTable", "Blend Swap CC-BY#bedsideTable", "eTeks#wardrobe",
             "eTeks#chair", "eTeks#bath", "eTeks#workLamp"]


def sweet_home_3d_reads(paths, home_dir) -> list:
    """What Sweet Home 3D's reader finds in each file (one dict per file; ``{"error": ...}`` where it fails)."""
    from index.sources import source_path

    java = shutil.which("java")
    assert java, "no 'java' on PATH: scripts/bootstrap.sh installs default-jre-headless"
    jar = source_path("sweethome3d", "sweethome3d.jar")
    res = subprocess.run([java, f"-Duser.home={home_dir}", "-Djava.awt.headless=true", "-cp", str(jar), str(READER),
                          *map(str, paths)], capture_output=True, text=True, timeout=600)
    lines = [json.loads(line) for line in res.stdout.splitlines() if line.strip().startswith("{")]
    assert len(lines) == len(paths), f"java exited {res.returncode}: {res.stderr[-3000:]}"
    return lines


def package_example(name: str, path: Path) -> Path:
    """An example home as Sweet Home 3D saves one: every model in a numbered folder of its own (a model in a
    folder named after it with the whole folder), every icon or texture an entry of its own."""
    from index.meshio import open_zip
    from index.sources import source_path

    jar = open_zip(str(source_path("sweethome3d", "sweethome3d.jar")))
    root = DET.fromstring(example_home_xml(name))
    names, entries = {}, {}
    for el in root.iter():
        for attr in ("model", "icon", "planIcon", "image"):
            value = el.get(attr)
            if not value:
                continue
            if value not in names:
                n = str(len(names))
                folder, base = value.rsplit("/", 1)
                if attr != "model":
                    entries[n] = jar.read(value)
                    names[value] = n
                elif folder.rsplit("/", 1)[-1] == base.rsplit(".", 1)[0]:
                    for m in jar.names():
                        if m.startswith(folder + "/"):
                            entries[f"{n}/{m[len(folder) + 1:]}"] = jar.read(m)
                    names[value] = f"{n}/{base}"
                else:
                    entries[f"{n}/{base}"] = jar.read(value)
                    names[value] = f"{n}/{base}"
            el.set(attr, names[value])
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("Home.xml", ET.tostring(root, encoding="utf-8", xml_declaration=True))
        for entry, data in entries.items():
            z.writestr(entry, data)
    return path


def _table_glb(path: Path) -> Path:
    from PIL import Image

    top = trimesh.creation.box(extents=[1.1, 0.04, 0.6])
    top.apply_translation([0.0, 0.43, 0.0])
    top.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(top.vertices), 2)),
                                              material=trimesh.visual.material.SimpleMaterial(
                                                  image=Image.new("RGB", (8, 8), (150, 90, 40))))
    legs = [trimesh.creation.box(extents=[0.05, 0.41, 0.05]) for _ in range(4)]
    for leg, (x, z) in zip(legs, [(-0.5, -0.25), (0.5, -0.25), (-0.5, 0.25), (0.5, 0.25)]):
        leg.apply_translation([x, 0.205, z])
    path.write_bytes(trimesh.Scene([top] + legs).export(file_type="glb"))
    return path


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """Every file written here, and what Sweet Home 3D's reader found in each."""
    from index import AssetIndex, load_default_catalogs
    from synthesis.learn.priors import LayoutPriors
    from synthesis.online.arrange import Arranger
    from synthesis.online.keep import kept_items
    from test_online_groups import _rooms

    tmp = tmp_path_factory.mktemp("sh3d")
    idx = AssetIndex.open(tmp / "idx")
    rep = idx.add([a for a in load_default_catalogs().assets if a.id in CATALOGUE])
    assert not rep.failed and len(idx) == len(CATALOGUE), rep.failed
    priors = LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic")  # the layout is not what is tested here
    arranger = Arranger(priors, idx)
    fixture = package_example(HOME, tmp / f"{HOME}.sh3d")
    home = read_sh3d(fixture)
    room = home.room(ROOM)
    glb = _table_glb(tmp / "low_table.glb")
    items = CATALOGUE + ["rug:1.6x0.01x1.2", f"{glb}=coffee table:up=y,front=z"]
    arr = arranger.arrange(room, items, seed=1)
    out = {"fixture": fixture, "home": write_sh3d(arr, tmp / "home.sh3d", home=home)}
    kept, poses = kept_items(room, arranger)
    keep = arranger.arrange(room, kept + arranger.resolve(["rug:1.2x0.01x0.8", "plant:0.4x1.0x0.4"]), seed=0,
                            fixed=dict(enumerate(poses)))
    out["keep"] = write_sh3d(keep, tmp / "keep.sh3d", home=home)
    plain = Room("my-living", np.array([[0, 0], [5, 0], [5, 4], [0, 4]], dtype=float), height=2.6, room_type="living room")
    plain.doors.append(Opening("door", [1.0, 0.0, 0.0], 0.0, [0.9, 2.1, 0.1]))
    plain.windows.append(Opening("window", [5.0, 0.9, 2.0], -math.pi / 2, [1.4, 1.2, 0.1]))
    fresh = arranger.arrange(plain, ["eTeks#bed140x190", "eTeks#wardrobe", "eTeks#chair"], seed=0)
    out["fresh"] = write_sh3d(fresh, tmp / "fresh.sh3d")
    damaged = tmp / "damaged.sh3d"  # the home written above, less one model: Sweet Home 3D must refuse it
    with zipfile.ZipFile(out["home"]) as src, zipfile.ZipFile(damaged, "w") as dst:
        gone = DET.fromstring(src.read("Home.xml")).findall("pieceOfFurniture")[-1].get("model")
        for n in src.namelist():
            if n != gone:
                dst.writestr(n, src.read(n))
    out["damaged"] = damaged
    pdir = priors.save(tmp / "priors")
    cli = ["--priors", str(pdir), "--index", str(idx.path), "--seed", "2"]
    res = CliRunner().invoke(app, ["arrange", str(fixture), "--room", ROOM, "eTeks#bed140x190", "eTeks#bedsideTable",
                                   "--out", str(tmp / "cli.json"), "--sh3d", str(tmp / "cli.sh3d")] + cli)
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(app, ["arrange", f"{HOME}/0-bedroom", "eTeks#wardrobe", "eTeks#chair",
                                   "--out", str(tmp / "corpus.json"), "--sh3d", str(tmp / "corpus.sh3d")] + cli)
    assert res.exit_code == 0, res.output
    out["cli"], out["corpus"] = tmp / "cli.sh3d", tmp / "corpus.sh3d"
    keys = list(out)
    read = dict(zip(keys, sweet_home_3d_reads([out[k] for k in keys], tmp / "java-home")))
    return {"files": out, "read": read, "arr": arr, "keep": keep, "fresh": fresh, "room": room, "home": home}


def _check_pieces(pieces, objects, floor_y):
    """Sweet Home 3D's pieces stand where the arrangement put the objects (cm and radians, float precision)."""
    assert [p["name"] for p in pieces] == [o.name for o in objects]
    for p, o in zip(pieces, objects):
        assert p["x"] == pytest.approx(o.position[0] * 100, abs=0.01), p["name"]
        assert p["y"] == pytest.approx(o.position[2] * 100, abs=0.01), p["name"]
        assert p["elevation"] + p["levelElevation"] == pytest.approx(o.position[1] * 100, abs=0.01), p["name"]
        assert p["levelElevation"] == pytest.approx(floor_y * 100, abs=1e-6)
        assert abs(wrap_angle(-p["angle"] - o.yaw)) < 1e-5, p["name"]
        assert [p["width"], p["height"], p["depth"]] == pytest.approx(list(o.size * 100), abs=1e-3), p["name"]
        assert p["modelBytes"] > 0 and p["iconBytes"] > 0 and not p["doorOrWindow"]


def _round_trip(room, objects, names: bool = True):
    """furnish's own reader finds the objects where they were written (1 mm, 0.1 degree); ``names``: under
    their names too (a kept piece keeps its own name, which the arrangement may have called otherwise)."""
    key = lambda o: (round(o.position[0], 2), round(o.position[2], 2), round(o.position[1], 2))  # noqa: E731
    got, want = sorted(room.objects, key=key), sorted(objects, key=key)
    assert len(got) == len(want)
    if names:
        assert [o.name for o in got] == [o.name for o in want]
    for g, w in zip(got, want):
        np.testing.assert_allclose(g.position, w.position, atol=1e-3, err_msg=w.name)
        assert abs(wrap_angle(g.yaw - w.yaw)) < math.radians(0.1), w.name
        np.testing.assert_allclose(g.size, w.size, atol=1e-3, err_msg=w.name)


def test_the_packaged_example_home_is_one_sweet_home_3d_reads(made):
    fixture = made["read"]["fixture"]
    assert "error" not in fixture, fixture
    leaves = sum(1 for e in DET.fromstring(example_home_xml(HOME)).iter()
                 if e.tag in ("pieceOfFurniture", "light", "doorOrWindow"))
    assert len(fixture["furniture"]) == leaves and all(p["modelBytes"] > 0 for p in fixture["furniture"])


def test_the_arranged_room_replaces_its_own_furniture_and_the_home_stays(made):
    before, after, arr, room = made["read"]["fixture"], made["read"]["home"], made["arr"], made["room"]
    assert "error" not in after, after
    objects = arr.room.objects
    new = after["furniture"][-len(objects):]
    _check_pieces(new, objects, room.floor_y)
    assert {p["catalogId"] for p in new} >= set(CATALOGUE)
    # a catalogue light is a light, with the catalogue's light source
    assert {p["catalogId"]: p["lightSources"] for p in new}["eTeks#workLamp"] == 1
    assert all(p["lightSources"] == -1 for p in new if p["catalogId"] != "eTeks#workLamp")
    # the rest of the home: every other piece, the walls, the rooms, the levels
    rest = Counter(p["name"] for p in before["furniture"]) - Counter(o.name for o in room.objects)
    assert Counter(p["name"] for p in after["furniture"][:-len(objects)]) == rest
    assert (after["walls"], after["rooms"], after["levels"]) == (before["walls"], before["rooms"], before["levels"])
    # furnish's reader: the bedroom holds the arrangement, every other room what it held
    again = read_sh3d(made["files"]["home"])
    _round_trip(again.room(ROOM), objects)
    for old, new_room in zip(made["home"].rooms, again.rooms):
        if old.id != room.id:
            _round_trip(new_room, old.objects)
    # and the placement chain on what was written (centre, modelRotation, stretch) draws each mesh where it was placed
    for obj, item, piece in zip(objects, arr.items, sorted(again.room(ROOM).objects, key=lambda o: [x.name for x in objects].index(o.name))):
        if item.mesh is None:
            continue
        placed, _ = object_world_mesh(item.mesh[0], item.mesh[1], obj.position, obj.yaw)
        drawn = piece_world_vertices(piece)
        np.testing.assert_allclose(drawn.min(axis=0), placed.min(axis=0), atol=1e-3, err_msg=obj.name)
        np.testing.assert_allclose(drawn.max(axis=0), placed.max(axis=0), atol=1e-3, err_msg=obj.name)


def test_a_multi_part_model_travels_with_its_materials(made):
    with zipfile.ZipFile(made["files"]["home"]) as z:
        root = DET.fromstring(z.read("Home.xml"))
        names = z.namelist()
    piece = next(e for e in root.iter("pieceOfFurniture") if e.get("catalogId") == "Blend Swap CC-BY#bedsideTable")
    folder = piece.get("model").split("/")[0]
    files = {n.split("/", 1)[1] for n in names if n.startswith(folder + "/")}
    assert piece.get("model").endswith(".obj") and any(f.endswith(".mtl") for f in files)
    assert any(f.lower().endswith((".jpg", ".png")) for f in files), files
    bath = next(e for e in root.iter("pieceOfFurniture") if e.get("catalogId") == "eTeks#bath")
    assert [float(v) for v in bath.get("modelRotation").split()] == [0, 0, -1, 0, 1, 0, 1, 0, 0]  # the catalogue's


def test_kept_furniture_stays_as_sweet_home_3d_had_it(made):
    before, after, keep, room = made["read"]["fixture"], made["read"]["keep"], made["keep"], made["room"]
    assert "error" not in after, after
    assert len(after["furniture"]) == len(before["furniture"]) + 2
    fields = ("name", "x", "y", "elevation", "angle", "width", "depth", "height", "model")
    strip = lambda p: tuple(p[k] if k != "model" else p[k].split("!/")[-1] for k in fields)  # noqa: E731
    assert Counter(map(strip, after["furniture"][:-2])) == Counter(map(strip, before["furniture"]))
    _check_pieces(after["furniture"][-2:], keep.room.objects[-2:], room.floor_y)
    _round_trip(read_sh3d(made["files"]["keep"]).room(ROOM), keep.room.objects, names=False)


def test_a_room_alone_becomes_a_home_with_walls_doors_and_windows(made):
    got, fresh = made["read"]["fresh"], made["fresh"]
    assert "error" not in got, got
    assert got["version"] == 7000 and got["walls"] == 4 and got["levels"] == []
    assert [(r["name"], r["points"]) for r in got["rooms"]] == [("Living room", 4)]
    assert got["rooms"][0]["area"] == pytest.approx(200000.0, rel=1e-6)
    openings = [p for p in got["furniture"] if p["doorOrWindow"]]
    assert sorted(p["catalogId"] for p in openings) == ["eTeks#door", "eTeks#window85x123"]
    _check_pieces([p for p in got["furniture"] if not p["doorOrWindow"]], fresh.room.objects, 0.0)
    room = read_sh3d(made["files"]["fresh"]).room("living room")
    assert room.area == pytest.approx(20.0) and len(room.walls) == 4
    assert (len(room.doors), len(room.windows)) == (1, 1)
    # the door stands in its wall, along it, as wide and as tall as the room file said
    door = room.doors[0]
    assert abs(door.position[0] - 1.0) < 1e-6 and -0.1 < door.position[2] < 0.0
    np.testing.assert_allclose(door.size[:2], [0.9, 2.1], atol=1e-6)
    _round_trip(room, fresh.room.objects)


def test_sweet_home_3d_refuses_a_home_missing_a_model(made):
    assert "error" in made["read"]["damaged"] and "DamagedHome" in made["read"]["damaged"]["error"]


def test_the_command_line_writes_homes_sweet_home_3d_reads(made):
    cli, corpus = made["read"]["cli"], made["read"]["corpus"]
    assert "error" not in cli and "error" not in corpus, (cli, corpus)
    arranged = json.loads((made["files"]["cli"].parent / "cli.json").read_text())
    _check_pieces(cli["furniture"][-2:], _objects(arranged), made["room"].floor_y)
    # a corpus room of an example home: the whole home written, its bedroom furnished anew
    assert [r["name"] for r in corpus["rooms"]] == [r["name"] for r in made["read"]["fixture"]["rooms"]]
    _check_pieces(corpus["furniture"][-2:], _objects(json.loads((made["files"]["corpus"].parent / "corpus.json").read_text())),
                  made["room"].floor_y)
    assert len(read_sh3d(made["files"]["corpus"]).room(ROOM).objects) == 2


def _objects(doc):
    from synthesis.room import PlacedObject

    return [PlacedObject(o["asset_key"], o["category"], o["position"], o["yaw"], o["size"], name=o["name"]) for o in doc["objects"]]
