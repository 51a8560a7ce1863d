"""The online stage on real data: a Sweet Home 3D bedroom, emptied and re-furnished
with its own catalogue models, judged on the meshes by the independent checker."""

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
    priors = LayoutPriors(by="category", seed=0).fit(rooms.rooms, corpus="sh3d-homes")
    return room, idx, priors


def test_real_bedroom_is_refurnished_without_collisions(setup):
    from synthesis.online.arrange import Arranger
    from synthesis.online.meshcheck import mesh_collisions, mesh_outside_room

    room, idx, priors = setup
    ids = [o.asset_key for o in room.objects if o.asset_key in idx and o.size[1] > 0.03] + ["Blend Swap CC-BY#bedsideTable"]
    arranger = Arranger(priors, idx)
    items = arranger.resolve(ids)
    assert {it.key_source for it in items} <= {"category", "label", "donor", "none", "own"}
    assert all(it.proxy.kind == "mesh" for it in items)
    meshes = [it.mesh for it in items]
    for seed in range(3):
        arr = arranger.arrange(room, items, seed=seed)
        pos, yaw = arr.positions, arr.yaws
        pairs = mesh_collisions(meshes, pos, yaw, tol=0.01)
        assert not pairs, f"seed {seed}: meshes collide: {[(arr.room.objects[i].name, arr.room.objects[j].name) for i, j, _ in pairs]}"
        assert not mesh_outside_room(meshes, pos, yaw, room.floor, tol=0.02), f"seed {seed}: a mesh pokes out of the room"
        # desk lamps stand on something (nightstand or table), everything else on the floor
        for it, o in zip(items, arr.room.objects):
            if it.label == "desk lamp" and "on" in o.extra:
                under = arr.room.objects[o.extra["on"]]
                assert abs(o.position[1] - under.size[1]) < 0.05, f"{o.name} at {o.position[1]:.2f} m on a {under.size[1]:.2f} m {under.name}"
            elif it.label != "desk lamp":
                assert abs(o.position[1] - (room.floor_y + it.elevation)) < 1e-9
    # the nightstand the homes never use gets a class from its label or its similar models, not "none"
    assert items[-1].key_source != "none"
