"""Fixed items: furniture already in the room stays where it is, the rest is arranged around it.

``Arranger.arrange(..., fixed=...)``, :mod:`synthesis.online.keep` and
``furnish arrange --keep``, on the synthetic bedroom/study priors of
``test_online_groups``.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
import shapely
import trimesh
from typer.testing import CliRunner

from synthesis.cli import app
from synthesis.errors import SynthesisError
from synthesis.learn.graph import relative_transform
from synthesis.learn.priors import LayoutPriors
from synthesis.online.arrange import Arranger
from synthesis.online.fixed import fixed_supports
from synthesis.online.items import Item, resize_item
from synthesis.online.keep import kept_items, object_spec
from synthesis.online.proxy import box_proxy, proxy_from_mesh
from synthesis.room import Opening, PlacedObject, Room, wrap_angle
from test_online_groups import _rooms


@pytest.fixture(scope="module")
def priors():
    return LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic")


def _room():
    room = Room("test/empty", np.array([[0, 0], [5, 0], [5, 4.5], [0, 4.5]], dtype=float))
    room.doors.append(Opening("door", [2.5, 0.0, 0.0], 0.0, [0.9, 2.0, 0.1]))
    return room


#: a bed against the wall x = 0 (its back there), facing +x, away from where placement would put it
BED = (np.array([1.0, 0.0, 3.0]), np.pi / 2)


def test_a_fixed_item_stays_exactly_and_its_partners_relate_to_it(priors):
    arranger = Arranger(priors)
    for seed in range(3):
        arr = arranger.arrange(_room(), ["bed", "nightstand", "nightstand", "desk", "chair"], seed=seed, fixed={0: BED})
        bed = arr.room.objects[0]
        assert np.array_equal(bed.position, BED[0]) and bed.yaw == pytest.approx(BED[1], abs=1e-12)
        assert bed.extra["fixed"] is True and not any(o.extra.get("fixed") for o in arr.room.objects[1:])
        summary = arr.summary()
        assert [o["fixed"] for o in summary["objects"]] == [True, False, False, False, False]
        # the nightstands flank the fixed bed, one to each side (its templates: 1.1 m out)
        xs = [relative_transform(bed.position, bed.yaw, o.position, o.yaw)[0] for o in arr.room.objects[1:3]]
        assert xs[0] * xs[1] < 0 and all(0.8 < abs(x) < 1.4 for x in xs), (seed, xs)
        # the group is laid out around the fixed bed, which is its dominant
        group = next(g for g in arr.groups if 0 in g)
        assert group[0] == 0 and 1 in group and 2 in group
        assert not arr.problems and not arr.trouble, arr.problems
        assert arr.report.max_overlap < 0.02 and arr.report.max_outside < 0.02


def test_without_fixed_items_the_arrangement_is_the_same_as_with_an_empty_mapping(priors):
    arranger = Arranger(priors)
    a = arranger.arrange(_room(), ["bed", "nightstand", "desk", "chair", "plant"], seed=4)
    b = arranger.arrange(_room(), ["bed", "nightstand", "desk", "chair", "plant"], seed=4, fixed={})
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.yaws, b.yaws)


def test_free_items_keep_clear_of_a_fixed_one_and_never_move_it(priors):
    # a big fixed box in the middle of the room: everything else must go round it
    arranger = Arranger(priors)
    block = (np.array([2.5, 0.0, 2.25]), 0.0)
    items = ["counter:1.2x0.9x0.8", "bed", "nightstand", "desk", "chair", "plant"]
    for seed in range(3):
        arr = arranger.arrange(_room(), items, seed=seed, fixed={0: block})
        objs = arr.room.objects
        assert np.array_equal(objs[0].position, block[0]) and objs[0].yaw == 0.0
        fixed_fp = shapely.Polygon(objs[0].footprint()).buffer(-0.01)
        for o in objs[1:]:
            assert not shapely.Polygon(o.footprint()).intersects(fixed_fp), (seed, o.category)
        assert not arr.problems, arr.problems


def test_a_fixed_item_keeps_its_height_and_a_fixed_tv_on_a_fixed_stand_stands_on_it(priors):
    arranger = Arranger(priors)
    stand = (np.array([2.5, 0.0, 4.2]), np.pi)
    tv = (np.array([2.5, 0.6, 4.2]), np.pi)  # on the stand's top (0.6 m high)
    arr = arranger.arrange(_room(), ["stand:1.2x0.6x0.5", "tv:1.0x0.6x0.1", "bed"], seed=0, fixed={0: stand, 1: tv})
    assert arr.room.objects[1].position[1] == pytest.approx(0.6)
    assert arr.room.objects[1].extra["on"] == 0
    sizes = np.array([[1.2, 0.6, 0.5], [1.0, 0.6, 0.1]])
    assert fixed_supports(np.array([True, True]), np.array([stand[0], tv[0]]), np.array([np.pi, np.pi]), sizes) == [(1, 0)]
    # beside it, not on it: no support
    assert fixed_supports(np.array([True, True]), np.array([stand[0], tv[0] + [2.0, 0, 0]]), np.array([np.pi, np.pi]), sizes) == []
    assert not arr.warnings and not arr.problems, (arr.warnings, arr.problems)


def test_what_fixed_items_do_among_themselves_is_a_warning_not_a_problem(priors):
    arranger = Arranger(priors)
    a = (np.array([2.0, 0.0, 2.0]), 0.0)
    b = (np.array([2.3, 0.0, 2.0]), 0.0)  # 0.3 m into the first
    arr = arranger.arrange(_room(), ["box:1.0x0.8x1.0", "box:1.0x0.8x1.0", "bed", "nightstand"], seed=1, fixed={0: a, 1: b})
    assert any("both fixed, overlap" in w for w in arr.warnings), arr.warnings
    assert not any("item 0" in p and "item 1" in p for p in arr.problems), arr.problems
    assert 0 not in arr.trouble and 1 not in arr.trouble
    assert np.array_equal(arr.room.objects[0].position, a[0]) and np.array_equal(arr.room.objects[1].position, b[0])
    # one standing into the wall: said once, as given
    out = (np.array([0.3, 0.0, 2.0]), 0.0)  # 1 m wide: 0.2 m through the wall x = 0
    arr = arranger.arrange(_room(), ["box:1.0x0.8x1.0", "bed"], seed=0, fixed={0: out})
    assert any("fixed, stands" in w and "as given" in w for w in arr.warnings), arr.warnings
    assert not arr.problems and arr.trouble == [], arr.problems


def test_drop_unfit_never_leaves_a_fixed_item_out(priors):
    arranger = Arranger(priors)
    room = Room("test/small", np.array([[0, 0], [2.2, 0], [2.2, 2.2], [0, 2.2]], dtype=float))
    items = ["bed", "bed", "desk", "nightstand"]
    arr = arranger.arrange(room, items, seed=0, drop_unfit=True, fixed={1: (np.array([1.1, 0.0, 1.1]), 0.0)})
    assert arr.dropped and all(d["index"] != 1 for d in arr.dropped), arr.dropped
    kept = [o for o in arr.room.objects if o.extra.get("fixed")]
    assert len(kept) == 1 and np.array_equal(kept[0].position, [1.1, 0.0, 1.1])


def test_bad_fixed_entries_say_what_is_wrong(priors):
    arranger = Arranger(priors)
    items = ["bed", "nightstand"]
    for fixed, words in [({2: BED}, "indices 0 to 1"), ({"0": BED}, "indices"), ({0: ([1.0, 3.0], 0.0)}, "3 finite"),
                         ({0: ([1.0, 0.0, np.nan], 0.0)}, "3 finite"), ({0: ([1.0, 0.0, 3.0], "left")}, "expected"),
                         ({0: ([9.0, 0.0, 3.0], 0.0)}, "outside the floor"), ({1: 5}, "expected (position")]:
        with pytest.raises(SynthesisError) as exc:
            arranger.arrange(_room(), items, fixed=fixed)
        assert words in str(exc.value), (fixed, str(exc.value))
        assert "fixed" in str(exc.value)


def _cube_item(size=(1.0, 1.0, 1.0)):
    box = trimesh.creation.box(extents=size)
    box.apply_translation([0, size[1] / 2.0, 0])  # canonical: footprint centre, bottom at y 0
    v, f = np.asarray(box.vertices), np.asarray(box.faces)
    return Item("cube.obj", "cube.obj", "cube", "box", np.array(size, dtype=float), mesh=(v, f),
                proxy=proxy_from_mesh(v, f))


def test_resize_item_stretches_the_mesh_and_its_proxy():
    item = _cube_item()
    big = resize_item(item, [2.0, 0.5, 1.0])
    lo, hi = big.mesh[0].min(axis=0), big.mesh[0].max(axis=0)
    assert np.allclose(hi - lo, [2.0, 0.5, 1.0]) and lo[1] == pytest.approx(0.0)
    assert np.allclose(big.proxy.footprint().max(axis=0) - big.proxy.footprint().min(axis=0), [2.0, 1.0], atol=1e-6)
    assert item.size.tolist() == [1.0, 1.0, 1.0] and big.extra["resized_from"] == [1.0, 1.0, 1.0]  # the original stays
    boxed = resize_item(Item("plant", "box:plant", "plant", "plant", np.ones(3), proxy=box_proxy(np.ones(3))), [0.3, 1.2, 0.3])
    assert boxed.size.tolist() == [0.3, 1.2, 0.3] and boxed.mesh is None
    with pytest.raises(SynthesisError, match="positive"):
        resize_item(item, [1.0, 0.0, 1.0])


def test_kept_items_read_what_each_object_is(priors):
    room = _room()
    room.objects = [
        PlacedObject("box:sofa", "sofa", [2.0, 0.0, 4.0], np.pi, [2.0, 0.8, 0.9], extra={"item": "sofa:2x0.8x0.9"}),
        PlacedObject("Sofa_3", "sofa", [2.0, 0.0, 1.0], 0.0, [1.8, 0.7, 0.8], name="an iTHOR sofa"),  # no index: a box
    ]
    assert object_spec(room.objects[0]) == "sofa:2x0.8x0.9" and object_spec(room.objects[1]) == "sofa:1.8x0.7x0.8"
    items, poses = kept_items(room, Arranger(priors))
    assert [it.size.tolist() for it in items] == [[2.0, 0.8, 0.9], [1.8, 0.7, 0.8]]
    assert np.array_equal(poses[0][0], [2.0, 0.0, 4.0]) and abs(poses[0][1]) == pytest.approx(np.pi)
    room.objects.append(PlacedObject("", "", [1.0, 0.0, 1.0], 0.0, [0.0, 0.5, 0.5], name="flat"))
    with pytest.raises(SynthesisError, match=r"objects\[2\] \(flat\).*positive"):
        kept_items(room, Arranger(priors))


def test_cli_keep_arranges_new_items_around_an_earlier_arrangement(priors, tmp_path):
    pdir = priors.save(tmp_path / "priors")
    room = tmp_path / "room.json"
    # a bed already in the room (a box of its category and size), its back on the wall z = 4.5
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]],
                                "doors": [{"position": [2.5, 0, 0], "size": [0.9, 2.0, 0.1]}],
                                "objects": [{"category": "bed", "position": [2.5, 0, 3.5], "yaw": 3.141592653589793,
                                             "size": [1.6, 0.5, 2.0]}]}))
    common = ["--priors", str(pdir), "--index", str(tmp_path / "noindex")]
    first = tmp_path / "a.json"
    res = CliRunner().invoke(app, ["arrange", str(room), "--keep", "nightstand", *common, "--out", str(first)])
    assert res.exit_code == 0, res.output
    assert "keeping 1 objects" in res.output and "(kept)" in res.output
    second = tmp_path / "b.json"
    res = CliRunner().invoke(app, ["arrange", str(first), "--keep", "nightstand", "desk", "chair", *common, "--out", str(second)])
    assert res.exit_code == 0, res.output
    assert "keeping 2 objects" in res.output
    a, b = json.loads(first.read_text()), json.loads(second.read_text())
    assert len(a["objects"]) == 2 and len(b["objects"]) == 5
    assert a["objects"][0]["extra"]["item"] == "bed:1.6x0.5x2" and a["objects"][0]["position"] == [2.5, 0, 3.5]
    for old, new in zip(a["objects"], b["objects"][:2]):
        # the same pose (a yaw of -pi written to 6 decimals reads back as +pi)
        assert new["position"] == old["position"] and abs(wrap_angle(new["yaw"] - old["yaw"])) < 1e-5
        assert new["extra"]["fixed"] is True
        assert new["extra"]["item"] == old["extra"]["item"]
    assert not any(o["extra"].get("fixed") for o in b["objects"][2:])
    assert [o["fixed"] for o in b["arrangement"]["objects"]] == [True, True, False, False, False]
    assert b["arrangement"]["problems"] == []
    # the kept nightstand stands beside the kept bed, and the new one takes the bed's other side
    bed = b["objects"][0]
    xs = [relative_transform(np.array(bed["position"]), bed["yaw"], np.array(o["position"]), o["yaw"])[0]
          for o in (b["objects"][1], b["objects"][2])]
    assert xs[0] * xs[1] < 0 and all(0.8 < abs(x) < 1.4 for x in xs), xs
    # nothing to keep and nothing to arrange
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps({"format": "furnish-room", "id": "bare", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]]}))
    res = CliRunner().invoke(app, ["arrange", str(bare), "--keep", *common, "--out", str(tmp_path / "c.json")])
    assert res.exit_code != 0 and "holds no furniture to keep" in res.output, res.output
    res = CliRunner().invoke(app, ["arrange", str(bare), *common, "--out", str(tmp_path / "c.json")])
    assert res.exit_code != 0 and "at least one item" in res.output, res.output


def test_an_object_on_a_fixed_top_poking_through_a_wall_turns_square_to_its_top():
    from synthesis.online.diagnostics import CLEAN_TOL
    from synthesis.online.repair import turn_on_support
    from synthesis.online.collide import room_penetrations
    from synthesis.online.proxy import box_proxy

    floor = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], dtype=float)
    sizes = np.array([[1.5, 0.8, 0.6], [1.2, 0.8, 0.3], [0.5, 0.9, 0.5]])  # a kept chest, a TV, a chair
    proxies = [box_proxy(s) for s in sizes]
    # the chest against the wall z = 3, facing the room; the TV on it turned a quarter (to face a sofa):
    # its 1.2 m width across the chest's 0.6 m depth, through the wall
    pos = np.array([[2.0, 0.0, 2.69], [2.0, 0.8, 2.69], [3.5, 0.0, 0.5]])
    yaw = np.array([np.pi, np.pi / 2, 0.0])
    setup = SimpleNamespace(proxies=proxies, sizes=sizes, bases=None, obstacles=[])  # the fields of a Setup it reads
    assert room_penetrations(proxies[1:2], pos[1:2], yaw[1:2], floor, pushes=False)[0][0] > 0.2
    got = turn_on_support(pos, yaw, 1, 0, setup, floor)
    assert got is not None
    p, y = got
    assert abs(np.cos(y - yaw[0])) == pytest.approx(1.0)  # square to the chest: its way or the other
    assert room_penetrations(proxies[1:2], p[None], np.array([y]), floor, pushes=False)[0][0] <= CLEAN_TOL
    assert np.allclose(p, pos[1])  # on the top where it stood
    # no quarter turn stands clear (a chair where the TV would reach): nothing to offer
    pos[2] = [2.0, 0.8, 2.69]
    sizes[2] = [1.6, 0.5, 0.6]
    proxies[2] = box_proxy(sizes[2])
    assert turn_on_support(pos, yaw, 1, 0, setup, floor) is None
