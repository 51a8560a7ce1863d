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
