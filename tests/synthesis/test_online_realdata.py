"""The online stage on real data: a Sweet Home 3D bedroom, emptied and re-furnished
with its own catalogue models by priors learned from the iTHOR/RoboTHOR rooms (as
``make demo`` does), judged on the meshes by the independent checker."""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.realdata


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from index import AssetIndex, load_default_catalogs
    from synthesis.corpus import find_room, load_rooms
    from synthesis.learn.priors import LayoutPriors

    rooms = load_rooms("sh3d-homes")
    room = find_room(rooms, "2BedroomApartment/0-bedroom")
    wanted = {o.asset_key for o in room.objects} | {"Blend Swap CC-BY#bedsideTable"}
    cat = load_default_catalogs()
    idx = AssetIndex.open(tmp_path_factory.mktemp("idx") / "idx")
    rep = idx.add([a for a in cat.assets if a.id in wanted])
    assert not rep.failed, rep.failed
    priors = LayoutPriors(by="category", seed=0).fit(load_rooms("ithor").rooms, corpus="ithor")  # about 25 s
    return room, idx, priors


def test_real_bedroom_is_refurnished_without_collisions(setup):
    from synthesis.online.arrange import Arranger
    from synthesis.online.meshcheck import mesh_collisions, mesh_outside_room

    room, idx, priors = setup
    ids = [o.asset_key for o in room.objects if o.asset_key in idx and o.size[1] > 0.03 and "texturable" not in o.asset_key] + ["Blend Swap CC-BY#bedsideTable"]
    arranger = Arranger(priors, idx)
    items = arranger.resolve(ids)
    assert {it.key_source for it in items} <= {"category", "label", "donor", "none", "own"}
    assert all(it.proxy.kind == "mesh" for it in items)
    meshes = [it.mesh for it in items]
    clean = 0
    for seed in range(3):
        arr = arranger.arrange(room, items, seed=seed)
        pos, yaw = arr.positions, arr.yaws
        pairs = mesh_collisions(meshes, pos, yaw, tol=0.01)
        clean += not pairs
        # whatever collides on the meshes was reported by the solver: nothing is hidden
        reported = {(i, j) for i, j, _ in arr.report.overlaps}
        hidden = [(arr.room.objects[i].name, arr.room.objects[j].name) for i, j, _ in pairs if (min(i, j), max(i, j)) not in reported]
        assert not hidden, f"seed {seed}: meshes collide where the solver saw no overlap: {hidden}"
        assert not mesh_outside_room(meshes, pos, yaw, room.floor, tol=0.02), f"seed {seed}: a mesh pokes out of the room"
        # desk lamps stand on something (nightstand or table), everything else on the floor
        for it, o in zip(items, arr.room.objects):
            if it.label == "desk lamp" and "on" in o.extra:
                under = arr.room.objects[o.extra["on"]]
                assert abs(o.position[1] - under.size[1]) < 0.05, f"{o.name} at {o.position[1]:.2f} m on a {under.size[1]:.2f} m {under.name}"
            elif it.label != "desk lamp":
                assert abs(o.position[1] - (room.floor_y + it.elevation)) < 1e-9
    # 13 pieces in 10.9 m2: measured 2 of 3 seeds free of any mesh collision (a few cm left in the third, reported)
    assert clean >= 2, f"only {clean} of 3 arrangements free of mesh collisions"
    # the nightstand the homes never use gets a class from its label or its similar models, not "none"
    assert items[-1].key_source != "none"
    # the three bedside tables end up beside the bed (within 0.5 m of its footprint), not scattered
    bed = next(o for o in arr.room.objects if o.category == "bed")
    import shapely

    near_bed = shapely.Polygon(bed.footprint()).buffer(0.5)
    stands = [o for o in arr.room.objects if o.category == "nightstand"]
    assert sum(near_bed.contains(shapely.Point(o.position[[0, 2]])) for o in stands) >= 2


def test_real_objects_on_tops_rest_on_the_support_mesh_with_their_foot_on_it(setup):
    """Rays of this test's own (open3d): the lowest points of each object standing on another are on
    the support's triangles (within 5 mm), and at least half of the object's foot is over them."""
    import open3d as o3d

    from synthesis.online.arrange import Arranger
    from synthesis.online.export import object_world_mesh

    room, idx, priors = setup
    ids = ["eTeks#bed", "eTeks#bedsideTable", "Blend Swap CC-BY#bedsideTable", "eTeks#workLamp", "eTeks#workLamp", "eTeks#wardrobe",
           "eTeks#squareTable", "eTeks#chair"]  # the list make demo arranges
    arranger = Arranger(priors, idx)
    items = arranger.resolve(ids)
    checked = 0
    for seed in range(8):  # seed 6 put a lamp half off its nightstand with the whole-box clip
        arr = arranger.arrange(room, items, seed=seed)
        for i, o in enumerate(arr.room.objects):
            j = o.extra.get("on")
            if j is None:
                continue
            v, _ = object_world_mesh(items[i].mesh[0], items[i].mesh[1], arr.positions[i], arr.yaws[i])
            sv, sf = object_world_mesh(items[j].mesh[0], items[j].mesh[1], arr.positions[j], arr.yaws[j])
            scene = o3d.t.geometry.RaycastingScene()
            scene.add_triangles(o3d.core.Tensor(sv.astype(np.float32)), o3d.core.Tensor(np.asarray(sf, dtype=np.uint32)))
            foot = v[v[:, 1] < v[:, 1].min() + 0.01]
            rays = np.hstack([foot + [0.0, 0.05, 0.0], np.tile([0.0, -1.0, 0.0], (len(foot), 1))]).astype(np.float32)
            t = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
            hit = np.isfinite(t)
            assert hit.mean() >= 0.5, f"seed {seed}: {o.name} has {hit.mean():.0%} of its foot over {arr.room.objects[j].name}"
            assert abs((t[hit] - 0.05).min()) < 0.005, f"seed {seed}: {o.name} is {(t[hit] - 0.05).min() * 100:.1f} cm above its support"
            checked += 1
    assert checked >= 8  # the two lamps, on their nightstands, in the arrangements that put them there


def test_a_sofa_faces_its_tv_with_the_view_clear_in_a_living_room_of_boxes(setup):
    # armchairs, a side table, a floor lamp and a plant drawn around the sofa could stand between it and
    # the stand carrying its TV, or the sofa face elsewhere: the group layout weighs such draws down and
    # the arranger draws again while a view is faulty
    import shapely

    from synthesis.online.arrange import Arranger
    from synthesis.online.views import SIGHT_HEIGHTS, sight_line
    from synthesis.room import Opening, Room

    _, _, priors = setup
    room = Room("living", np.array([[0, 0], [4.0, 0], [4.0, 3.6], [0, 3.6]], float))
    room.doors.append(Opening("door", [0, 0, 1.0], np.pi / 2, [0.9, 2.0, 0.1]))
    arranger = Arranger(priors, None)
    items = arranger.resolve(["sofa", "tv", "tv stand", "coffee table", "armchair", "armchair", "plant", "floor lamp",
                              "side table"])
    verdicts = []
    for seed in range(16):
        arr = arranger.arrange(room, items, seed=seed)
        objs = arr.room.objects
        assert len(arr.views) == 1, arr.views  # the sofa watches the stand carrying the TV
        (view,) = arr.views
        q, j = view["from"], view["to"]
        assert objs[q].extra["key"] == "cat:sofa" and objs[1].extra.get("on") == j
        # judged again here, with shapely: j ahead within 30 degrees, nothing else in the band
        rel = objs[j].position[[0, 2]] - objs[q].position[[0, 2]]
        ahead = rel @ [np.sin(objs[q].yaw), np.cos(objs[q].yaw)] > np.cos(np.radians(30)) * np.linalg.norm(rel)
        line = sight_line(objs[q].position, objs[q].yaw, objs[q].size, objs[j].position, objs[j].size)
        if line is None or not ahead:
            verdicts.append("not facing")
        else:
            band = shapely.Polygon(line[2]).buffer(-0.05)
            who = [k for k, o in enumerate(objs) if k not in (q, j) and o.extra.get("on") not in (q, j)
                   and o.position[1] < SIGHT_HEIGHTS[1]
                   and o.position[1] + o.size[1] > SIGHT_HEIGHTS[0] and shapely.Polygon(o.footprint()).intersects(band)]
            verdicts.append("blocked" if who else None)
            if who:
                assert sorted(view["by"]) == who
        assert view["fault"] == verdicts[-1], (seed, view, verdicts[-1])
        assert arr.summary()["views"] == [{"from": q, "to": j, "fault": view["fault"], "by": view["by"]}]
    # measured 12 of 16 clear and faced, 4 blocked (without the arranger's draws again: 7 and 9)
    assert verdicts.count(None) >= 10 and verdicts.count("not facing") <= 1, verdicts


def test_cli_arrange_says_whether_the_view_from_the_sofa_is_clear(setup, tmp_path):
    import json
    import re

    from typer.testing import CliRunner

    from synthesis.cli import app

    _, _, priors = setup
    pdir = priors.save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4], [0, 4]]}))
    res = CliRunner().invoke(app, ["arrange", str(room), "sofa", "tv", "tv stand", "armchair", "--priors", str(pdir),
                                   "--index", str(tmp_path / "noindex"), "--out", str(tmp_path / "a.json")])
    assert res.exit_code == 0, res.output
    (view,) = json.loads((tmp_path / "a.json").read_text())["arrangement"]["views"]
    assert (view["from"], view["to"]) == (0, 2)
    said = {None: "clear", "not facing": "not faced"}.get(view["fault"], "blocked by")
    assert f"view from sofa (item 0) to tv stand (item 2): {said}" in res.output, res.output
    # several seeds: the summary table counts each arrangement's clear views
    res = CliRunner().invoke(app, ["arrange", str(room), "sofa", "tv", "tv stand", "armchair", "--priors", str(pdir),
                                   "--index", str(tmp_path / "noindex"), "--out", str(tmp_path / "m.json"), "--count", "2"])
    assert res.exit_code == 0 and "views clear" in res.output, res.output
    for k in (0, 1):
        (view,) = json.loads((tmp_path / f"m-seed{k}.json").read_text())["arrangement"]["views"]
        cells = [re.split(r"[│|]", line) for line in res.output.split("\n")]  # rich's box, or its ASCII fallback
        row = next("|".join(c) for c in cells if len(c) > 2 and c[1].strip() == str(k))
        assert f"{int(view['fault'] is None)} of 1" in row, res.output
