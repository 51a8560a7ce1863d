"""The HTML page of an arrangement (synthesis.html_page, wall_panels, three_modules; ``furnish arrange --html``).

The page is loaded in headless Chromium (tests/headless.py; installed by scripts/bootstrap.sh, as three.js
is): it must draw with no console error, fetch nothing but its own file and its inlined ``data:`` parts,
show the room in its screenshot and name the objects under the mouse.
"""

from __future__ import annotations

import base64
import io
import json
import re

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from headless import load_page
from synthesis.cli import app
from synthesis.errors import PageError
from synthesis.html_page import FLOOR_COLOUR, page_html, write_html
from synthesis.online.arrange import Arranger
from synthesis.room import Opening, Room
from synthesis.three_modules import ENTRIES, THREE_VERSION, import_map, three_dir, three_modules
from synthesis.wall_panels import opening_panes, wall_panels
from test_online_arrange import priors  # noqa: F401  (the synthetic priors fixture)

WIDTH, HEIGHT = 1400, 860
#: what the page's script is asked after loading: what it drew
VIEW = "window.furnishView && {objects: furnishView.objects, floor: furnishView.floorColour, panels: furnishView.panels}"
#: where each object shows (its bounding box's top centre), the mouse moved to each in turn
POINTS = "furnishView.objects.map(o => furnishView.screenOf(o.index))"
#: what the page's ray casting finds at every 20th pixel of the 3D view: [x, y, object index, -1 the floor, null nothing]
GRID = ("(() => { const r = document.getElementById('scene').getBoundingClientRect(), out = []; "
        "for (let y = r.top + 10; y < r.bottom; y += 20) for (let x = r.left + 10; x < r.right; x += 20) "
        "out.push([x, y, furnishView.pick(x, y)]); return out; })()")


def _room() -> Room:
    """A 5 x 4.5 m room: a 0.9 m door in the wall z = 0, a 1.2 m window (sill 0.9 m) in the wall x = 5, a roof window."""
    room = Room("test/page", np.array([(0, 0), (5, 0), (5, 4.5), (0, 4.5)], dtype=float), height=2.5)
    room.doors.append(Opening("door", [2.5, 0.0, 0.0], 0.0, [0.9, 2.0, 0.1], name="door"))
    room.windows.append(Opening("window", [5.0, 0.9, 2.0], np.pi / 2, [1.2, 1.2, 0.1], name="window"))
    return room


def _covering(panels, wall: int, t: float, y: float, seg) -> int:
    """How many panels of edge ``wall`` cover the point ``t`` metres along it at height ``y``."""
    a, b = seg[wall]
    u = (b - a) / np.linalg.norm(b - a)
    n = 0
    for p in panels:
        if p.wall != wall:
            continue
        t0, t1 = float(np.dot(p.start - a, u)), float(np.dot(p.end - a, u))
        n += t0 < t < t1 and p.bottom < y < p.top
    return n


def test_wall_panels_cut_the_openings_out_and_cover_the_rest():
    room = _room()
    room.windows.append(Opening("window", [2.0, 2.4, 2.0], 0.0, [0.8, 0.1, 0.8], name="roof"))  # over the floor
    panels, seg = wall_panels(room), room.wall_segments()
    length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    # walls 0 (z = 0: the door) and 1 (x = 5: the window) lose exactly the openings' areas; walls 2, 3 are one panel each
    area = np.zeros(4)
    for p in panels:
        area[p.wall] += np.linalg.norm(p.end - p.start) * (p.top - p.bottom)
    assert area == pytest.approx(length * 2.5 - [0.9 * 2.0, 1.2 * 1.2, 0.0, 0.0])
    assert [sum(p.wall == k for p in panels) for k in (2, 3)] == [1, 1]
    # the door: open from 2.05 to 2.95 along wall 0, floor to 2.0 m; wall above it and beside it
    for t, y, want in [(2.5, 1.0, 0), (2.1, 0.1, 0), (2.5, 2.2, 1), (2.0, 1.0, 1), (3.0, 1.0, 1)]:
        assert _covering(panels, 0, t, y, seg) == want, (t, y)
    # the window: wall 1 runs (5, 0) -> (5, 4.5); open from 1.4 to 2.6 along it, 0.9 to 2.1 m up
    for t, y, want in [(2.0, 1.5, 0), (2.0, 0.5, 1), (2.0, 2.3, 1), (1.3, 1.5, 1), (2.7, 1.5, 1)]:
        assert _covering(panels, 1, t, y, seg) == want, (t, y)
    # every panel faces into the room
    import shapely

    floor = shapely.Polygon(room.floor)
    for p in panels:
        assert floor.contains(shapely.Point(*((p.start + p.end) / 2 + 0.05 * p.inward)))
    # the openings as panes: the door and the window in their walls, the roof window in none
    panes = opening_panes(room)
    assert [(q.kind, q.name, q.wall) for q in panes] == [("door", "door", 0), ("window", "window", 1), ("window", "roof", None)]
    assert np.allclose([panes[0].start, panes[0].end], [[2.05, 0.0], [2.95, 0.0]])
    assert (panes[1].bottom, panes[1].top) == pytest.approx((0.9, 2.1))


def test_an_opening_wider_than_its_wall_or_above_the_ceiling_is_clipped_to_it():
    room = Room("small", np.array([(0, 0), (2, 0), (2, 3), (0, 3)], dtype=float), height=2.0)
    room.doors.append(Opening("door", [1.0, 0.0, 0.0], 0.0, [3.0, 2.4, 0.1]))  # 3 m wide in a 2 m wall, above the ceiling
    panels = wall_panels(room)
    assert not any(p.wall == 0 for p in panels)  # nothing of wall 0 is left
    (pane,) = opening_panes(room)
    assert np.allclose([pane.start, pane.end], [[0, 0], [2, 0]]) and pane.top == pytest.approx(2.0)


def test_three_modules_inline_every_import_the_page_needs():
    modules = three_modules()
    names = [m.specifier for m in modules]
    assert names[: len(ENTRIES)] == list(ENTRIES) and len(set(names)) == len(names)
    assert "three/build/three.core.js" in names and "three/addons/utils/BufferGeometryUtils.js" in names
    # every import and re-export of every module names a module of the map; none is relative any more
    statement = re.compile(r"^\s*(?:import|export)\b[^;'\"]*?\bfrom\s*['\"]([^'\"]+)['\"]", re.M)
    for m in modules:
        targets = statement.findall(m.text)
        assert m.specifier == "three/build/three.core.js" or targets, m.specifier  # each of the others imports some
        assert set(targets) <= set(names), (m.specifier, set(targets) - set(names))
    urls = import_map(modules)["imports"]
    assert set(urls) == set(names) and all(u.startswith("data:text/javascript;base64,") for u in urls.values())


def test_a_missing_or_other_three_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("FURNISH_THREE", str(tmp_path / "nowhere"))
    with pytest.raises(PageError, match=r"three\.js is needed.*not found at FURNISH_THREE=.*nowhere.*bootstrap\.sh.*npm install"):
        three_dir()
    other = tmp_path / "three"
    other.mkdir()
    (other / "package.json").write_text(json.dumps({"name": "three", "version": "0.150.0"}))
    monkeypatch.setenv("FURNISH_THREE", str(other))
    with pytest.raises(PageError, match=rf"expected three {re.escape(THREE_VERSION)}.*found '0\.150\.0'"):
        three_dir()
    (other / "package.json").write_text(json.dumps({"name": "left-pad", "version": THREE_VERSION}))
    with pytest.raises(PageError, match="expected the npm package 'three', found 'left-pad'"):
        three_dir()


def test_cli_arrange_without_three_says_so_and_writes_nothing(priors, tmp_path, monkeypatch):  # noqa: F811
    pdir = priors.save(tmp_path / "priors")
    monkeypatch.setenv("FURNISH_THREE", str(tmp_path / "nowhere"))
    out = tmp_path / "o"
    res = CliRunner().invoke(app, ["arrange", str(_room_file(tmp_path)), "bed", "--priors", str(pdir), "--index",
                                   str(tmp_path / "noindex"), "--out", str(out / "a.json"), "--html", str(out / "a.html")])
    assert res.exit_code != 0 and isinstance(res.exception, PageError), res.output
    assert "bootstrap.sh" in str(res.exception)
    assert not out.exists() or not any(out.iterdir())


def _room_file(tmp_path):
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]],
                                "doors": [{"position": [2.5, 0, 0], "size": [0.9, 2.0, 0.1]}],
                                "windows": [{"position": [5, 0.9, 2], "size": [1.2, 1.2, 0.1]}]}))
    return room


def test_the_page_data_cannot_end_its_script_element(priors, tmp_path):  # noqa: F811
    room = _room()
    room.id = "a</script><script>alert(1)</script><!--"
    html = page_html(Arranger(priors).arrange(room, ["bed", "nightstand"], seed=0))
    # the page's own scripts only: import map, data, glTF, module
    assert html.count("</script") == 4 and html.count("<script") == 4
    assert "<!--" not in html
    data = re.search(r'<script type="application/json" id="furnish-data">(.*?)</script>', html, re.S).group(1)
    assert json.loads(data)["room"]["id"] == room.id


def _canvas_pixels(png: bytes) -> np.ndarray:
    """The 3D view's pixels (left of the 420 px side column), (h, w, 3) uint8."""
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    assert img.shape[:2] == (HEIGHT, WIDTH), img.shape
    return img[:, : WIDTH - 420]


def _check_loaded(load, page, names):
    """The page drew with no error, fetched only itself and its data: parts, and shows the room."""
    assert load.state == "ready", (load.state, load.errors)
    assert load.errors == [], load.errors
    assert load.requests and load.requests[0] == page.resolve().as_uri(), load.requests[:1]
    assert all(u.startswith("data:") for u in load.requests[1:]), [u[:80] for u in load.requests if not u.startswith("data:")]
    view = load.values[VIEW]
    assert [o["item"] for o in view["objects"]] == names
    assert all(o["meshes"] >= 1 for o in view["objects"]), view["objects"]
    assert view["panels"] >= 4
    pixels = _canvas_pixels(load.screenshot)
    colours = np.unique(pixels.reshape(-1, 3), axis=0)
    assert len(colours) > 300, f"{len(colours)} distinct colours: a blank or flat view"
    # the floor: where the page's ray casting finds it, the screenshot shows it (not the background), in its colour
    grid = load.values[GRID]
    floor = np.array([(int(y), int(x)) for x, y, k in grid if k == -1])
    assert len(floor) > 0.08 * len(grid), f"the floor is under {len(floor)} of {len(grid)} points of the view"
    background = np.array([0xee, 0xf1, 0xf4])
    seen = pixels[floor[:, 0], floor[:, 1]].astype(int)
    assert float((np.abs(seen - background).max(axis=1) > 6).mean()) > 0.95, "the floor is not drawn where it is"
    if view["floor"] == FLOOR_COLOUR:  # not a material of the glTF's own
        want = np.array([int(FLOOR_COLOUR[k:k + 2], 16) for k in (1, 3, 5)])
        share = float((np.abs(seen - want).max(axis=1) <= 3).mean())
        assert share > 0.8, f"the floor colour {FLOOR_COLOUR} shows at {share:.0%} of the floor's points"
    else:
        assert view["floor"] == "glTF", view["floor"]
    # the objects: each is found by the ray casting somewhere, and the room fills the view
    assert {k for _, _, k in grid if k is not None and k >= 0} == set(range(len(names))), "an object is nowhere in view"
    assert float((np.abs(pixels.astype(int) - background).max(axis=2) <= 2).mean()) < 0.7
    return view


def test_page_loads_in_headless_chromium_and_names_the_objects(priors, tmp_path):  # noqa: F811
    pdir = priors.save(tmp_path / "priors")
    out = tmp_path / "o"
    items = ["bed", "nightstand", "nightstand", "desk", "chair", "plant"]
    res = CliRunner().invoke(app, ["arrange", str(_room_file(tmp_path)), *items, "--priors", str(pdir), "--index",
                                   str(tmp_path / "noindex"), "--seed", "3", "--out", str(out / "a.json"),
                                   "--image", str(out / "a.png"), "--glb", str(out / "a.glb"), "--html", str(out / "a.html")])
    assert res.exit_code == 0, res.output
    page = out / "a.html"
    html = page.read_text()
    # the PNG and glTF written beside it are the ones inlined
    assert base64.b64encode((out / "a.glb").read_bytes()).decode() in html
    assert base64.b64encode((out / "a.png").read_bytes()).decode() in html
    load = load_page(page, WIDTH, HEIGHT, evaluate=[VIEW, GRID, "furnishView.camera()"], hover=POINTS, read="furnishView.tip()",
                     drag=(300, 400, 600, 300), drag_read="[furnishView.camera(), furnishView.target()]")
    _check_loaded(load, page, items)
    # hovering each object's top names it (a point on another object in front names that one, never nothing)
    assert len(load.hovers) == len(items)
    named = [re.match(r"#(\d+) ", h) for h in load.hovers]
    assert all(named), load.hovers
    assert sum(int(m.group(1)) == k for k, m in enumerate(named)) >= len(items) - 1, load.hovers
    assert load.hovers[0].startswith("#0 bed") and "class key cat:bed, group 0 (dominant)" in load.hovers[0]
    # a drag orbits the camera about the room (as far from its target as before) and the view changes with it
    before = np.array(load.values["furnishView.camera()"])
    (after, target), after_png = load.dragged
    assert np.linalg.norm(np.subtract(after, before)) > 0.5, (before, after)
    assert np.linalg.norm(np.subtract(after, target)) == pytest.approx(np.linalg.norm(before - target), rel=1e-3)
    shot0, shot1 = _canvas_pixels(load.screenshot).astype(int), _canvas_pixels(after_png).astype(int)
    assert float((np.abs(shot0 - shot1).max(axis=2) > 10).mean()) > 0.2, "the view did not change with the drag"
    (tmp_path / "shot.png").write_bytes(load.screenshot)


def test_count_gives_each_seed_its_page(priors, tmp_path):  # noqa: F811
    pdir = priors.save(tmp_path / "priors")
    res = CliRunner().invoke(app, ["arrange", str(_room_file(tmp_path)), "bed", "nightstand", "--priors", str(pdir), "--index",
                                   str(tmp_path / "noindex"), "--seed", "1", "--count", "2", "--out", str(tmp_path / "m" / "a.json"),
                                   "--html", str(tmp_path / "m" / "a.html")])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["a-seed1.html", "a-seed1.json", "a-seed2.html", "a-seed2.json"]
    for k in (1, 2):
        html = (tmp_path / "m" / f"a-seed{k}.html").read_text()
        data = json.loads(re.search(r'id="furnish-data">(.*?)</script>', html, re.S).group(1))
        assert data["seed"] == k and data["title"] == f"mine arranged (seed {k})"
        positions = json.loads((tmp_path / "m" / f"a-seed{k}.json").read_text())["objects"]
        assert [o["item"] for o in data["objects"]] == ["bed", "nightstand"] and len(positions) == 2


def test_write_html_makes_its_own_plan_and_scene(priors, tmp_path):  # noqa: F811
    result = Arranger(priors).arrange(_room(), ["bed", "nightstand"], seed=0)
    path = write_html(result, tmp_path / "p" / "page.html")
    html = path.read_text()
    assert 'src="data:image/png;base64,iVBOR' in html  # a PNG's signature, base64
    glb = re.search(r'id="furnish-glb">([^<]*)</script>', html).group(1)
    assert base64.b64decode(glb)[:4] == b"glTF"
    assert [p.name for p in (tmp_path / "p").iterdir()] == ["page.html"]  # no temporary left beside it


@pytest.mark.realdata
def test_real_bedroom_page_with_catalogue_models(tmp_path):
    from index import AssetIndex, load_default_catalogs
    from synthesis.corpus import load_rooms
    from synthesis.learn.priors import LayoutPriors

    out = tmp_path / "o"
    items = ["eTeks#bed", "eTeks#bedsideTable", "eTeks#wardrobe", "eTeks#chair"]
    idx = AssetIndex.open(tmp_path / "idx")  # an index of the four models, priors of iTHOR's bedrooms: no cache needed
    assert not idx.add([a for a in load_default_catalogs().assets if a.id in set(items)]).failed
    bedrooms = [r for r in load_rooms("ithor").rooms if r.room_type == "bedroom"]
    pdir = LayoutPriors(by="category", seed=0).fit(bedrooms, corpus="ithor").save(tmp_path / "priors")
    res = CliRunner().invoke(app, ["arrange", "2BedroomApartment/0-bedroom", *items, "--priors", str(pdir), "--index",
                                   str(idx.path), "--seed", "1", "--out", str(out / "b.json"), "--html", str(out / "b.html")])
    assert res.exit_code == 0, res.output
    load = load_page(out / "b.html", WIDTH, HEIGHT, evaluate=[VIEW, GRID], hover=POINTS, read="furnishView.tip()")
    _check_loaded(load, out / "b.html", items)
    assert load.hovers[0].startswith("#0 eTeks#bed (Bed)"), load.hovers


def test_the_benchmark_splits_a_page_into_parts_that_add_up_to_it(priors, tmp_path):  # noqa: F811
    from bench_loader import load_benchmark
    from synthesis.online.export import write_glb

    bench = load_benchmark("html_page")
    result = Arranger(priors).arrange(_room(), ["bed"], seed=0)
    glb = write_glb(result, tmp_path / "s.glb")
    html = page_html(result, plan=b"not really a PNG", glb=glb)
    parts = bench._parts(html)
    assert sum(parts.values()) == len(html.encode())
    assert parts["three.js"] == len(("\n" + json.dumps(import_map(three_modules())) + "\n").encode())
    assert parts["scene (glTF, base64)"] == len(base64.b64encode(glb.read_bytes()))
    assert parts["plan (PNG, base64)"] == len(base64.b64encode(b"not really a PNG"))
    assert 0 < parts["rest"] < 100_000
