"""The online stage end to end (synthesis.online: placement, pbd, arrange, export, the CLI).

Priors are fitted on the synthetic bedrooms and studies of ``test_online_groups``
(a bed with a nightstand 1.1 m to each side, a desk at a wall with a chair in
front of it); results are checked with shapely on the objects' footprint boxes,
independently of the collision code under test.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import shapely
from typer.testing import CliRunner

from synthesis.cli import app
from synthesis.errors import SynthesisError
from synthesis.learn.graph import relative_transform
from synthesis.learn.priors import LayoutPriors
from synthesis.online.arrange import Arranger
from synthesis.online.diagnostics import CLEAN_TOL
from synthesis.online.export import room_from_json, write_glb, write_room_json
from synthesis.online.items import parse_box
from synthesis.online.pbd import SolveReport, TemplateConstraint, WallConstraint, solve
from synthesis.online.placement import sample_wall_poses
from synthesis.online.proxy import box_proxy
from synthesis.online.repair import repair
from synthesis.online.state import Draw
from synthesis.online.wallmoves import to_walls
from synthesis.room import Opening, Room, box_corners, wrap_angle
from test_online_groups import _rooms

ITEMS = ["bed", "nightstand", "nightstand", "desk", "chair", "plant"]


@pytest.fixture(scope="module")
def priors():
    return LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic")


def _room(polygon=((0, 0), (5, 0), (5, 4.5), (0, 4.5)), door=True):
    room = Room("test/empty", np.asarray(polygon, dtype=float))
    if door:
        # a 0.9 m door in the wall z = 0, at x = 2.5
        room.doors.append(Opening("door", [2.5, 0.0, 0.0], 0.0, [0.9, 2.0, 0.1]))
    return room


def _boxes(arr):
    return [shapely.Polygon(o.footprint()) for o in arr.room.objects]


def _check_clean(arr, tol=0.01):
    """No two footprints overlap by more than tol deep (area test), all inside the floor."""
    floor = shapely.Polygon(arr.room.floor).buffer(tol)
    boxes = _boxes(arr)
    for i, b in enumerate(boxes):
        assert floor.contains(b), f"object {i} ({arr.room.objects[i].category}) pokes out of the room"
        for j in range(i + 1, len(boxes)):
            # boxes may touch, not overlap: shrink one by tol before the test
            if arr.room.objects[i].position[1] > 0.3 or arr.room.objects[j].position[1] > 0.3:
                continue  # one stands on something: heights apart
            assert not b.buffer(-tol).intersects(boxes[j].buffer(-tol)), f"objects {i} and {j} overlap"


def test_arrangement_is_clean_and_follows_the_templates(priors):
    arr = Arranger(priors).arrange(_room(), ITEMS, seed=3)
    assert len(arr.room.objects) == len(ITEMS)
    _check_clean(arr)
    objs = arr.room.objects
    bed = objs[0]
    # the two nightstands flank the bed, one each side, about 1.1 m out
    xs = [relative_transform(bed.position, bed.yaw, o.position, o.yaw)[0] for o in objs[1:3]]
    assert xs[0] * xs[1] < 0 and all(0.8 < abs(x) < 1.4 for x in xs), xs
    # the chair is in front of the desk, facing it
    desk, chair = objs[3], objs[4]
    rel = relative_transform(desk.position, desk.yaw, chair.position, chair.yaw)
    assert 0.3 < rel[2] < 0.9 and abs(rel[0]) < 0.3, rel
    # the bed stands with its back to a wall, like every bed of the corpus
    gap = shapely.Polygon(arr.room.floor).exterior.distance(shapely.Point(bed.position[[0, 2]] - 1.0 * np.array([np.sin(bed.yaw), np.cos(bed.yaw)])))
    assert gap < 0.15, f"bed back {gap:.2f} m from the wall"
    # nothing in the door's swing
    swing = shapely.box(2.05, 0.0, 2.95, 0.8)
    assert not any(b.buffer(-0.01).intersects(swing) for b in _boxes(arr))
    assert arr.report.max_overlap < 0.02 and arr.report.max_outside < 0.02
    assert sorted(int(i) for g in arr.groups for i in g) == list(range(len(ITEMS)))


def test_one_seed_one_arrangement(priors):
    a = Arranger(priors).arrange(_room(), ITEMS, seed=5)
    b = Arranger(priors).arrange(_room(), ITEMS, seed=5)
    c = Arranger(priors).arrange(_room(), ITEMS, seed=6)
    assert np.allclose(a.positions, b.positions) and np.allclose(a.yaws, b.yaws)
    assert not np.allclose(a.positions, c.positions)


def test_concave_room_keeps_everything_inside(priors):
    ell = ((0, 0), (6, 0), (6, 2.5), (2.5, 2.5), (2.5, 5), (0, 5))  # an L
    for seed in range(3):
        arr = Arranger(priors).arrange(_room(ell, door=False), ITEMS, seed=seed)
        _check_clean(arr)


def test_bad_items_say_what_is_wrong(priors):
    arr = Arranger(priors)
    with pytest.raises(SynthesisError, match="empty"):
        arr.arrange(_room(), [])
    with pytest.raises(SynthesisError, match="unicorn"):
        arr.arrange(_room(), ["unicorn"])
    with pytest.raises(SynthesisError, match="positive"):
        parse_box("bed:1x0x2")
    assert parse_box("bed:1.6x0.5x2")[0] == "bed" and np.allclose(parse_box("bed:1.6x0.5x2")[1], [1.6, 0.5, 2])
    # a box with an explicit size is fine even when the priors know nothing of it
    got = arr.arrange(_room(), ["bed", "unicorn:0.5x1.5x0.5"], seed=0)
    assert got.items[1].key_source == "none" and np.allclose(got.room.objects[1].size, [0.5, 1.5, 0.5])


def test_crowded_rooms_and_oversized_items_are_warned_about(priors):
    arr = Arranger(priors, restarts=1, repair=False)
    # the usual list in a 5 x 4.5 m room: no warning
    assert arr.arrange(_room(), ITEMS, seed=0).warnings == []
    assert arr.arrange(_room(), ITEMS, seed=0).summary()["warnings"] == []
    # fourteen 1.2 x 1.2 m boxes in a 4 x 4 m room cover 126 % of its floor
    small = _room(((0, 0), (4, 0), (4, 4), (0, 4)), door=False)
    got = arr.arrange(small, ["crate:1.2x0.8x1.2"] * 14, seed=0)
    assert len(got.warnings) == 1 and "covers 20.2 m2 of a 16.0 m2 floor" in got.warnings[0]
    # and what the arrangement then leaves wrong is listed too, pair by pair, as the report has it
    assert len(got.report.overlaps) > 0 and got.summary()["problems"] == got.problems
    assert sum("still overlap by" in p for p in got.problems) == len(got.report.overlaps)
    assert "does not fit as arranged" in got.problems[-1]
    assert Arranger(priors).arrange(_room(), ITEMS, seed=0).problems == []
    # a 5 m bed does not fit a 4 x 4 room in any quarter turn; a 3.9 x 0.5 m one does
    got = arr.arrange(small, ["bed:5.0x0.5x0.6", "bed:3.9x0.5x0.5"], seed=0)
    assert len(got.warnings) == 1 and "larger than the floor" in got.warnings[0] and "5.00 x 0.60" in got.warnings[0]
    # mounted or supported items take no floor: a diagonal fit in a rotated square counts as fitting
    from synthesis.online.diagnostics import crowding_warnings

    diamond = np.array([[0, -2], [2, 0], [0, 2], [-2, 0]], dtype=float)  # a square of side 2.83 m, turned 45 degrees
    assert crowding_warnings(diamond, [[2.7, 1, 0.4]], [True]) == []
    assert crowding_warnings(diamond, [[3.0, 1, 0.4]], [False]) == []
    assert len(crowding_warnings(diamond, [[3.0, 1, 0.4]], [True])) == 1


def test_drop_unfit_leaves_out_what_does_not_fit_and_says_so(priors):
    arr = Arranger(priors, restarts=2)
    small = _room(((0, 0), (4, 0), (4, 4), (0, 4)), door=False)
    crates = [f"crate:{w}x0.8x1.2" for w in (1.2, 1.0, 1.2, 0.9, 1.2, 1.1, 1.2, 1.2, 1.0, 1.2, 1.2, 1.2, 1.2, 1.2)]
    kept_all = arr.arrange(small, crates, seed=0)
    assert len(kept_all.room.objects) == len(crates) and kept_all.trouble and kept_all.dropped == []
    assert set(kept_all.trouble) == {k for i, j, _ in kept_all.report.overlaps for k in (i, j)} | \
        {k for k, d in enumerate(kept_all.outside) if d > CLEAN_TOL}
    got = arr.arrange(small, crates, seed=0, drop_unfit=True)
    # what is left is clean by the arranger's own test and by an independent one (shapely on the boxes)
    assert got.trouble == [] and got.problems == [] and got.report.overlaps == []
    _check_clean(got)
    # every item is either placed or listed as dropped, by its index in the list given, never both
    assert got.dropped and len(got.room.objects) + len(got.dropped) == len(crates)
    idx = [d["index"] for d in got.dropped]
    assert len(set(idx)) == len(idx) and all(0 <= i < len(crates) for i in idx)
    assert sorted(o.size[0] for o in got.room.objects) == sorted(
        float(c.split(":")[1].split("x")[0]) for k, c in enumerate(crates) if k not in idx)
    for d in got.dropped:
        assert d["item"] == crates[d["index"]] and d["reason"].startswith(("overlapped item", "stood "))
        assert any(w.startswith(f"item {d['index']} (") and "left out so that the rest fit" in w for w in got.warnings)
    assert got.summary()["dropped"] == got.dropped and kept_all.summary()["trouble"] == kept_all.trouble
    # a list that fits loses nothing
    fine = Arranger(priors).arrange(_room(), ITEMS, seed=0, drop_unfit=True)
    assert fine.dropped == [] and len(fine.room.objects) == len(ITEMS)
    assert np.allclose(fine.positions, Arranger(priors).arrange(_room(), ITEMS, seed=0).positions)


def test_unsure_poses_of_new_meshes_are_warned_about(priors):
    from synthesis.online.items import resolve_items

    items = resolve_items(["bed", "nightstand", "chair"], priors)
    items[0].extra["pose"] = {"up": "+z", "front": "-x", "confidence": 0.01, "sure": False, "method": "index-vote"}
    items[1].extra["pose"] = {"up": "+y", "front": "+z", "confidence": 0.30, "sure": True, "method": "index-vote"}
    items[2].extra["pose"] = {"up": "+y", "front": "+z", "confidence": 1.0, "sure": True, "method": "given"}
    arr = Arranger(priors).arrange(_room(), items, seed=0)
    pose = [w for w in arr.warnings if "pose" in w]
    assert len(pose) == 1 and pose[0].startswith("bed:") and "up +z, front -x" in pose[0] and "--up AXIS --front AXIS" in pose[0]
    assert arr.summary()["objects"][0]["pose"]["sure"] is False


def _two_in_a_room(priors, width, depth, specs, positions, yaws):
    """A ``width`` x ``depth`` m room with the two items ``specs`` at ``positions``/``yaws``, settled as a
    draw would leave them: ``(arranger, room, items, setup, draw)`` for :func:`synthesis.online.repair.repair`."""
    arr = Arranger(priors)
    room = _room(((0, 0), (width, 0), (width, depth), (0, depth)), door=False)
    items = arr.resolve(specs)
    setup = arr.prepare(room, items)
    pos, yaw = np.array(positions, dtype=float), np.array(yaws, dtype=float)
    _, _, rep = solve(pos, yaw, setup.proxies, room.floor, setup.obstacles, iterations=0, settle=0, max_extra=0)
    return arr, room, items, setup, Draw(pos, yaw, rep, np.zeros(2))


def _sofa_and_cube(priors, width, depth, positions):
    """:func:`_two_in_a_room` with a 2 m sofa turned across the room and a 0.5 m cube."""
    return _two_in_a_room(priors, width, depth, ["sofa:2.0x0.9x0.8", "cube:0.5x0.5x0.5"], positions, [np.pi / 2, 0.0])


def test_repair_displaces_a_smaller_object_when_no_spot_is_free(priors):
    # a 3 x 1 m room: a 2 m sofa turned across it (out of the room) and a 0.5 m cube in the middle;
    # every pose along the wall overlaps the cube, so the sofa takes one and the cube moves on
    arr, room, items, setup, got = _sofa_and_cube(priors, 3.0, 1.0, [[0.5, 0.0, 0.5], [1.5, 0.0, 0.5]])
    p, y, rep2, moved = repair(room, items, setup, got, np.random.default_rng(0))
    assert moved[:1] == [0] and 1 in moved
    boxes = [shapely.Polygon(box_corners(p[i], y[i], items[i].size)) for i in range(2)]
    floor = shapely.Polygon(room.floor).buffer(1e-3)
    assert all(floor.contains(b) for b in boxes) and boxes[0].intersection(boxes[1]).area < 1e-6
    # the list covers 62 % of this floor: the arranger would flag it as crowded and not displace
    assert arr.arrange(room, items, seed=0).warnings
    _, _, _, moved = repair(room, items, setup, got, np.random.default_rng(0), displace=False)
    assert 0 not in moved


def test_repair_displaces_an_object_nearly_as_large(priors, monkeypatch):
    # a 2.1 x 0.9 m room: a 0.8 m cabinet 0.2 m out of it and a 0.6 m cube in the middle leave no free 0.8 m;
    # the cube (0.56 of the cabinet's footprint) is displaced and makes way, as a washbasin for a toilet in a small bathroom
    import synthesis.online.repair as repair_module

    def run():
        arr, room, items, setup, got = _two_in_a_room(priors, 2.1, 0.9, ["cabinet:0.8x0.9x0.8", "cube:0.6x0.5x0.6"],
                                                      [[1.9, 0.0, 0.45], [1.05, 0.0, 0.45]], [0.0, 0.0])
        p, y, _, moved = repair(room, items, setup, got, np.random.default_rng(0))
        boxes = [shapely.Polygon(box_corners(p[i], y[i], items[i].size)) for i in range(2)]
        floor = shapely.Polygon(room.floor).buffer(1e-3)
        return moved, all(floor.contains(b) for b in boxes) and boxes[0].intersection(boxes[1]).area < 1e-6

    moved, clean = run()
    assert moved[:1] == [0] and clean
    monkeypatch.setattr(repair_module, "DISPLACE_SHARE", 0.5)  # only objects under half its size make way
    moved, clean = run()
    assert not clean


def test_repair_takes_a_door_clearance_rather_than_a_wall(priors):
    # a 1.3 x 1.0 m room whose 0.9 m door keeps 0.8 m in front of it clear: a 0.8 m square shower has
    # no pose clear of the clearance, and the draw left it 0.5 m through the far wall
    from synthesis.online.collide import room_penetrations

    arr = Arranger(priors)
    room = _room(((0, 0), (1.3, 0), (1.3, 1.0), (0, 1.0)), door=False)
    room.doors.append(Opening("door", [0.65, 0.0, 0.0], 0.0, [0.9, 2.0, 0.1]))
    items = arr.resolve(["shower:0.8x2.0x0.8"])
    setup = arr.prepare(room, items)
    pos, yaw = np.array([[0.65, 0.0, 1.1]]), np.zeros(1)
    _, _, rep = solve(pos, yaw, setup.proxies, room.floor, setup.obstacles, iterations=0, settle=0, max_extra=0)
    got = Draw(pos, yaw, rep, np.zeros(1))
    p, y, _, moved = repair(room, items, setup, got, np.random.default_rng(0))
    walls = room_penetrations(setup.proxies, p, y, room.floor, (), pushes=False)[0]
    both = room_penetrations(setup.proxies, p, y, room.floor, setup.obstacles, pushes=False)[0]
    assert moved == [0] and walls[0] <= CLEAN_TOL  # inside the walls now
    assert both[0] > 0.1  # in the door's clearance (there is no other place), which problems still names


def test_repair_displaces_furniture_to_bring_an_object_back_inside_the_walls(priors):
    # a 2.0 x 1.1 m room whose 1.0 m door keeps 0.8 m before it clear: every pose of a 1.9 m sofa inside the
    # walls reaches into the clearance and over a 0.2 m cube beside it; the draw left the sofa turned across
    # the room, 0.4 m through both walls. The cube is displaced rather than the sofa left in the walls
    from synthesis.online.collide import room_penetrations

    arr = Arranger(priors)
    room = _room(((0, 0), (2.0, 0), (2.0, 1.1), (0, 1.1)), door=False)
    room.doors.append(Opening("door", [1.0, 0.0, 0.0], 0.0, [1.0, 2.0, 0.1]))
    items = arr.resolve(["sofa:1.9x0.9x0.8", "cube:0.2x0.5x0.2"])
    setup = arr.prepare(room, items)
    pos, yaw = np.array([[1.0, 0.0, 0.55], [0.3, 0.0, 0.55]]), np.array([np.pi / 2, 0.0])
    _, _, rep = solve(pos, yaw, setup.proxies, room.floor, setup.obstacles, iterations=0, settle=0, max_extra=0)
    got = Draw(pos, yaw, rep, np.zeros(2))
    assert room_penetrations(setup.proxies, pos, yaw, room.floor, (), pushes=False)[0][0] > 0.3
    p, y, rep2, moved = repair(room, items, setup, got, np.random.default_rng(0))
    walls = room_penetrations(setup.proxies, p, y, room.floor, (), pushes=False)[0]
    assert moved[:1] == [0] and walls.max() <= CLEAN_TOL and not rep2.overlaps  # both inside the walls, apart
    _, _, _, moved = repair(room, items, setup, got, np.random.default_rng(0), displace=False)
    assert 0 not in moved  # not displacing (a crowded list), no pose inside the walls is clear of the cube


def test_wall_scan_poses_cover_every_wall_into_both_corners():
    from synthesis.online.placement import wall_scan_poses

    floor = np.array([[0, 0], [3, 0], [3, 1.0], [1.5, 1.0], [1.5, 2.0], [0, 2.0]], dtype=float)
    size = np.array([0.4, 0.6, 0.8])
    got = wall_scan_poses(None, floor, size, step=0.05, gap=0.002)
    room = shapely.Polygon(floor).buffer(1e-6)
    boxes = [shapely.Polygon(box_corners(np.array([x, 0.0, z]), y, size)) for (x, z), y in zip(got.positions, got.yaws)]
    assert all(room.contains(b) for b in boxes)
    edges = [shapely.LineString([floor[k], floor[(k + 1) % len(floor)]]) for k in range(len(floor))]
    for k, edge in enumerate(edges):
        mine = [b for b, w in zip(boxes, got.walls) if w == k]
        assert len(mine) >= int((edge.length - 0.4) / 0.05) + 1  # every wall here is long enough
        # backs 2 mm off their wall, and the two end poses flush with the wall's ends
        assert all(abs(b.distance(edge) - 0.002) < 1e-6 for b in mine)
        ends = [shapely.Point(floor[k]), shapely.Point(floor[(k + 1) % len(floor)])]
        assert all(min(b.distance(e) for b in mine) < 0.0021 for e in ends)
    # a prior's orientations with weight are scanned too; too short walls give none; the step is checked
    turned = wall_scan_poses({"orientation": {"values": [0.0, np.pi / 2], "weights": [0.5, 0.5]}}, floor, size)
    centre_off = [shapely.Point(*q).distance(edges[w]) for q, w in zip(turned.positions, turned.walls)]
    assert np.isclose(centre_off, 0.402).any() and np.isclose(centre_off, 0.202).any()  # back, then side to the wall
    assert len(wall_scan_poses(None, floor, [3.5, 1.0, 0.5]).yaws) == 0
    with pytest.raises(ValueError, match="step"):
        wall_scan_poses(None, floor, size, step=0.0)


def test_repair_moves_an_object_again_when_a_larger_one_needs_its_spot(priors, monkeypatch):
    # a 2.4 x 1.5 m room: a 2 m sofa turned across it (out of the room) and a 0.5 m cube beside it, in
    # the middle; the cube is repaired first (the smaller) to the spot nearest its own, which every pose
    # of the sofa overlaps: the sofa takes one all the same and the cube makes way
    import synthesis.online.moves as moves_module
    from synthesis.online.collide import room_penetrations
    from synthesis.online.diagnostics import badness

    arr, room, items, setup, got = _sofa_and_cube(priors, 2.4, 1.5, [[1.8, 0.0, 0.75], [1.2, 0.0, 0.75]])
    pos, yaw, rep = got.pos, got.yaw, got.rep
    states = []  # every state the repair's moves pass through

    def recording_solve(*args, **kw):
        out = solve(*args, **kw)
        states.append(out)
        return out

    monkeypatch.setattr(moves_module, "solve", recording_solve)
    p, y, rep2, moved = repair(room, items, setup, got, np.random.default_rng(0))
    assert moved[0] == 1 and 0 in moved
    boxes = [shapely.Polygon(box_corners(p[i], y[i], items[i].size)) for i in range(2)]
    floor = shapely.Polygon(room.floor).buffer(1e-3)
    assert all(floor.contains(b) for b in boxes) and boxes[0].intersection(boxes[1]).area < 1e-6
    # what it returns is the least bad of the draw and the states on the way

    def bad(q, w, r):
        return badness(r, room_penetrations(setup.proxies, q, w, room.floor, setup.obstacles, pushes=False)[0])

    assert len(states) == len(moved)
    assert bad(p, y, rep2) == min(bad(*s) for s in [(pos, yaw, rep)] + states)


def test_solver_separates_pushes_inside_and_pulls_to_templates():
    floor = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    prox = [box_proxy([1, 1, 1]), box_proxy([1, 1, 1])]
    # two overlapping boxes, one poking out of the room
    pos, yaw, rep = solve([[1.0, 0, 1.0], [1.4, 0, 1.2]], [0.0, 0.0], prox, floor, iterations=10, settle=10)
    a, b = shapely.Polygon(_fp(pos[0], yaw[0])), shapely.Polygon(_fp(pos[1], yaw[1]))
    assert a.intersection(b).area < 1e-3 and rep.max_overlap < 0.01
    pos, yaw, rep = solve([[0.2, 0, 2.0]], [0.0], prox[:1], floor, iterations=5, settle=5)
    assert pos[0, 0] >= 0.5 - 1e-6
    # a template pulls j to 1.5 m in front of i, turned to face it
    t = TemplateConstraint(0, 1, np.array([[0.0, 0.0, 1.5, np.pi]]))
    pos, yaw, rep = solve([[2.0, 0, 1.0], [3.0, 0, 2.0]], [0.0, 0.0], prox, floor, templates=[t], iterations=30, settle=0)
    rel = relative_transform(pos[0], yaw[0], pos[1], yaw[1])
    assert np.allclose(rel[[0, 2]], [0, 1.5], atol=0.05) and abs(abs(rel[3]) - np.pi) < 0.05
    assert rep.template_error[0] < 0.05
    # a wall constraint keeps i 0.5 m from edge 0 (z = 0), facing into the room
    w = WallConstraint(0, 0, 0.5, 0.0)
    pos, yaw, rep = solve([[2.0, 0, 1.5]], [1.0], prox[:1], floor, walls=[w], iterations=30, settle=0)
    assert abs(pos[0, 2] - 0.5) < 0.02 and abs(yaw[0]) < 0.02


def test_solver_turns_square_objects_to_their_walls_and_their_partners_follow():
    floor = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    prox = [box_proxy([1.2, 0.75, 0.8]), box_proxy([0.45, 0.9, 0.45])]
    # a table left 25 degrees askew (a template sample's yaw) and a chair whose template puts it 0.7 m in front
    t = TemplateConstraint(0, 1, np.array([[0.0, 0.0, 0.7, np.pi]]))
    start = ([[2.0, 0, 2.0], [2.5, 0, 3.0]], [np.radians(25.0), 0.0])
    pos, yaw, _ = solve(*start, prox, floor, templates=[t], iterations=30, settle=0, square=[True, False])
    assert abs(wrap_angle(yaw[0])) < 1e-9  # squared to the walls (the nearest multiple of 90 degrees)
    rel = relative_transform(pos[0], yaw[0], pos[1], yaw[1])
    assert np.allclose(rel[[0, 2]], [0.0, 0.7], atol=0.05) and abs(abs(rel[3]) - np.pi) < 0.05  # the chair followed
    pos, yaw, _ = solve(*start, prox, floor, templates=[t], iterations=30, settle=0)
    assert abs(np.degrees(yaw[0]) - 25.0) < 1e-6  # not square: left as drawn
    # each yaw goes to the nearest multiple of 90 degrees from its nearest wall's inward normal
    from synthesis.online.pbd import square_to_walls

    tri = np.array([[0, 0], [4, 0], [0, 4]], dtype=float)  # the hypotenuse's normal points at -135 degrees
    got = square_to_walls([[2.0, 0.1], [1.9, 1.9]], np.radians([80.0, -120.0]), tri)
    assert np.allclose(np.degrees(got), [90.0, -135.0])


def test_an_object_square_on_a_square_support_turns_with_its_support_not_its_own_wall():
    from synthesis.online.pbd import square_on_supports

    # a TV (0) on its stand (1) near a corner where a wall at 14 degrees meets a straight one: each squared
    # to a different wall, 14 degrees apart; the TV takes the multiple of 90 degrees nearest it from the stand
    yaws = np.radians([104.0, 90.0, 10.0])
    square_on_supports(yaws, [(0, 1)], np.array([True, True, True]))
    assert np.allclose(np.degrees(yaws), [90.0, 90.0, 10.0])
    yaws = np.radians([-170.0, 90.0])  # the nearest multiple of 90 degrees from the stand's yaw: -180
    square_on_supports(yaws, [(0, 1)], np.array([True, True]))
    assert np.isclose(abs(np.degrees(yaws[0])), 180.0)
    # nothing turns where either is not held square, nor where it is square to its support already
    for square in ([True, False], [False, True]):
        yaws = np.radians([104.0, 90.0])
        square_on_supports(yaws, [(0, 1)], np.array(square))
        assert np.allclose(np.degrees(yaws), [104.0, 90.0])
    yaws = np.array([np.pi / 2 + 1e-12, 0.0])
    square_on_supports(yaws, [(0, 1)], np.array([True, True]))
    assert yaws[0] == np.pi / 2 + 1e-12  # left exactly as it was: a room of square walls is not turned


def test_the_solver_keeps_a_square_object_square_on_its_square_support():
    from synthesis.online.pbd import square_to_walls

    # a trapezoid room whose left wall leans 14 degrees; a stand 1.0 m from the back wall z = 4 and 1.02 m
    # from the leaning wall (their nearest walls differ by a hair), a TV on it 3 cm to the left
    floor = np.array([[0, 0], [6, 0], [5, 4], [1, 4]], dtype=float)
    pos = np.array([[1.78, 0.75, 3.0], [1.81, 0.0, 3.0]])
    yaw = np.radians([100.0, 92.0])
    walls = np.degrees(square_to_walls(pos[:, [0, 2]], yaw, floor))
    assert abs(walls[0] - walls[1]) > 10.0  # squared to their own walls they part
    prox = [box_proxy([1.0, 0.5, 0.1]), box_proxy([1.2, 0.6, 0.45])]
    p, y, _ = solve(pos, yaw, prox, floor, supports=[(0, 1)], iterations=5, settle=0, square=[True, True],
                    sizes=np.array([[1.0, 0.5, 0.1], [1.2, 0.6, 0.45]]))
    assert abs(wrap_angle(y[0] - y[1])) < 1e-9


def test_template_plan_error_leaves_heights_out():
    from synthesis.online.pbd import template_cost, template_plan_error

    t = TemplateConstraint(0, 1, np.array([[1.0, 0.5, 0.0, 0.0], [3.0, 0.0, 3.0, 0.0]]))
    pos, yaw = np.array([[0.0, 0, 0.0], [1.0, 0, 0.1]]), np.zeros(2)  # 0.1 m off in plan, 0.5 m lower
    assert template_plan_error(pos, yaw, [t]) == pytest.approx([0.1])
    assert template_cost(pos, yaw, [t])[1][0] == pytest.approx(np.hypot(0.1, 0.5))


def test_solver_leaves_a_clearance_between_neighbours():
    from synthesis.online.pbd import CLEARANCE

    floor = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    prox = [box_proxy([1, 1, 1]), box_proxy([1, 1, 1])]
    start = ([[1.5, 0, 2.0], [2.496, 0, 2.0]], [0.0, 0.0])  # 4 mm into each other
    pos, yaw, rep = solve(*start, prox, floor, iterations=10, settle=10)
    gap = shapely.Polygon(_fp(pos[0], yaw[0])).distance(shapely.Polygon(_fp(pos[1], yaw[1])))
    assert gap >= CLEARANCE / 2 - 1e-9 and not rep.overlaps
    # without a clearance and without the extra passes (no polishing either) the old rule:
    # 4 mm is under the touching tolerance (5 mm), left as it is
    pos, yaw, rep = solve(*start, prox, floor, iterations=10, settle=10, clearance=0.0, max_extra=0)
    a, b = shapely.Polygon(_fp(pos[0], yaw[0])), shapely.Polygon(_fp(pos[1], yaw[1]))
    assert a.intersection(b).area > 0.003 and not rep.overlaps
    # with them, the polishing moves free the pair all the same
    pos, yaw, rep = solve(*start, prox, floor, iterations=10, settle=10, clearance=0.0)
    a, b = shapely.Polygon(_fp(pos[0], yaw[0])), shapely.Polygon(_fp(pos[1], yaw[1]))
    assert a.distance(b) > 0 and rep.max_overlap == 0.0


def test_solver_stops_settling_when_a_jam_stalls_and_reports_it():
    from synthesis.online.pbd import STALL_WINDOW

    # two 1 m boxes across a 1.6 m wide corridor: they cannot both fit, the walls push them back
    floor = np.array([[0, 0], [1.6, 0], [1.6, 6], [0, 6]], dtype=float)
    prox = [box_proxy([1, 1, 1]), box_proxy([1, 1, 1])]
    start = ([[0.5, 0, 3.0], [1.1, 0, 3.0]], [0.0, 0.0])
    pos, yaw, rep = solve(*start, prox, floor, iterations=10, settle=10, max_extra=200)
    assert rep.overlaps and rep.max_overlap > 0.3  # left overlapping, and said so
    assert rep.iterations < 10 + 3 * STALL_WINDOW < 10 + 200  # not 200 more iterations of the same pushes
    # a pair that is only being separated slowly is not a stall: it settles clean
    pos, yaw, rep = solve([[1.0, 0, 1.0], [1.4, 0, 1.2]], [0.0, 0.0], prox, np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float),
                          iterations=1, settle=1, max_extra=200)
    assert not rep.overlaps


def test_polishing_frees_a_chain_one_move_at_a_time_and_never_into_a_wall():
    from synthesis.online.pbd import POLISH_REACH, _polish

    floor = np.array([[0, 0], [10, 0], [10, 4], [0, 4]], dtype=float)
    prox = [box_proxy([1, 1, 1])] * 3
    yaw = np.zeros(3)
    w = np.array([0.0, 1.0, 1.0])  # 0 is fixed
    # fixed 0 | 1 overlaps it by 2 mm | 2 sits 1.5 mm left of 1: no single move of 1 is free,
    # but 1 can move into 2 by less than it frees, and then 2 moves left
    start = np.array([[2.9995, 0, 2.0], [2.0015, 0, 2.0], [1.0, 0, 2.0]])
    pos = start.copy()
    kept = _polish(pos, yaw, prox, floor, (), w)
    fps = [shapely.Polygon(_fp(p, 0.0)) for p in pos]
    assert kept >= 2 and np.array_equal(pos[0], start[0])
    assert min(fps[0].distance(fps[1]), fps[1].distance(fps[2])) > 1e-4  # clear, not merely touching
    assert np.abs(pos - start).max() <= 2 * POLISH_REACH and pos[2, 0] < start[2, 0]
    # the same with 2 against the wall: no move frees 1 without pushing 2 into the wall or 1 into
    # the fixed 0, so nothing moves (and the overlap stays for the report)
    start = np.array([[2.498, 0, 2.0], [1.499, 0, 2.0], [0.5, 0, 2.0]])  # 1 mm into each neighbour
    pos = start.copy()
    assert _polish(pos, yaw, prox, floor, (), w) == 0 and np.array_equal(pos, start)


def test_polishing_frees_a_pair_left_less_than_a_tenth_of_a_millimetre_deep():
    from synthesis.online.pbd import _polish

    floor = np.array([[0, 0], [10, 0], [10, 4], [0, 4]], dtype=float)
    prox = [box_proxy([1, 1, 1])] * 2
    yaw = np.zeros(2)
    # 0.03 mm into each other: no move can cut the overlap by 0.1 mm, but one frees the pair
    start = np.array([[2.0, 0, 2.0], [2.99997, 0, 2.0]])
    pos = start.copy()
    assert _polish(pos, yaw, prox, floor, (), np.ones(2)) == 1
    fps = [shapely.Polygon(_fp(p, 0.0)) for p in pos]
    assert fps[0].distance(fps[1]) > 1e-4 and np.abs(pos - start).max() < 0.005


def test_polishing_moves_an_object_on_a_top_only_within_the_top():
    from synthesis.online.pbd import _polish

    floor = np.array([[0, 0], [10, 0], [10, 4], [0, 4]], dtype=float)
    table, lamp = [1.0, 0.5, 0.5], [0.3, 0.4, 0.3]
    prox = [box_proxy(table), box_proxy(lamp), box_proxy(lamp)]
    sizes = np.array([table, lamp, lamp])
    yaw = np.zeros(3)
    w = np.array([1.0, 10.0, 10.0])
    supports = [(1, 0), (2, 0)]  # both lamps stand on the table (which carries them: it stays)
    # 2 mm into each other, room to spare on the 1 m top: freed, both still over the top
    start = np.array([[5.0, 0, 2.0], [4.851, 0.5, 2.0], [5.149, 0.5, 2.0]])
    pos = start.copy()
    assert _polish(pos, yaw, prox, floor, (), w, supports, sizes) >= 1 and np.array_equal(pos[0], start[0])
    lamps = [shapely.Polygon(box_corners(p, 0.0, lamp)) for p in pos[1:]]
    assert lamps[0].distance(lamps[1]) > 0
    top = shapely.Polygon(box_corners(pos[0], 0.0, table)).buffer(1e-9)
    assert all(top.contains(b) for b in lamps)
    # a 0.6 x 0.3 m top: one lamp at its left end, the other 2 mm into it and 1.5 mm from the right
    # end; every way out leaves the top, so nothing moves
    small = [0.6, 0.5, 0.3]
    prox[0], sizes[0] = box_proxy(small), small
    start = np.array([[5.0, 0, 2.0], [4.85, 0.5, 2.0], [5.1485, 0.5, 2.0]])
    pos = start.copy()
    assert _polish(pos, yaw, prox, floor, (), w, supports, sizes) == 0 and np.array_equal(pos, start)


def _fp(p, y):
    from synthesis.room import box_corners

    return box_corners(p, y, [1, 1, 1])


def test_wall_poses_stand_against_walls():
    floor = np.array([[0, 0], [5, 0], [5, 4], [0, 4]], dtype=float)
    prior = {"gap": {"values": [0.0], "weights": [1.0]}, "orientation": {"values": [0.0], "weights": [1.0]}, "against_wall": 0.9}
    got = sample_wall_poses(prior, floor, [1.6, 0.5, 2.0], 50, np.random.default_rng(0))
    boxes = [shapely.Polygon(_bed_corners(p, y)) for p, y in zip(got.positions, got.yaws)]
    ring = shapely.Polygon(floor).exterior
    for b in boxes:
        assert shapely.Polygon(floor).buffer(1e-6).contains(b)
        assert b.distance(ring) < 1e-6  # touching a wall


def _bed_corners(p, y):
    from synthesis.room import box_corners

    return box_corners([p[0], 0, p[1]], y, [1.6, 0.5, 2.0])


def test_room_json_round_trip_and_glb(priors, tmp_path):
    arr = Arranger(priors).arrange(_room(), ITEMS, seed=1)
    path = write_room_json(arr.room, tmp_path / "a.json", extra={"arrangement": arr.summary()})
    back = room_from_json(path)
    assert np.allclose(back.floor, arr.room.floor) and len(back.doors) == 1
    assert np.allclose([o.position for o in back.objects], arr.positions, atol=1e-5)
    assert json.loads(path.read_text())["arrangement"]["seed"] == 1
    import trimesh

    glb = write_glb(arr, tmp_path / "a.glb")
    scene = trimesh.load(glb)
    # the floor, the walls, and one node per object (named "<k>:<name>")
    assert {name.split(":")[0] for name in scene.geometry if name[0].isdigit()} == {str(k) for k in range(len(ITEMS))}
    assert "floor" in scene.geometry and any(name.startswith("walls") for name in scene.geometry)
    # each box sits where the arrangement says (its bounds centre over the object's position)
    for k, o in enumerate(arr.room.objects):
        g = [v for name, v in scene.geometry.items() if name.startswith(f"{k}:")][0]
        lo, hi = g.bounds
        assert abs(lo[1] - o.position[1]) < 1e-4 and np.allclose((lo + hi)[[0, 2]] / 2, o.position[[0, 2]], atol=1e-4)


def test_room_json_errors_name_the_field(tmp_path):
    bad = tmp_path / "r.json"
    bad.write_text(json.dumps({"format": "furnish-room", "floor": [[0, 0], [1, 0], [1, 1]], "doors": [{"position": [0, 0], "size": [1, 2, 0.1]}]}))
    with pytest.raises(SynthesisError, match=r"doors\[0\].*position"):
        room_from_json(bad)
    bad.write_text("{not json")
    with pytest.raises(SynthesisError, match="JSON"):
        room_from_json(bad)
    bad.write_text(json.dumps({"format": "other"}))
    with pytest.raises(SynthesisError, match="furnish-room"):
        room_from_json(bad)
    # a bow tie (the vertices out of order) is refused, with where it crosses; both orientations are fine
    bad.write_text(json.dumps({"format": "furnish-room", "floor": [[0, 0], [4, 3], [4, 0], [0, 4]]}))
    with pytest.raises(SynthesisError, match=r"r.json.*crosses itself \(Self-intersection\[2.28"):
        room_from_json(bad)
    bad.write_text(json.dumps({"format": "furnish-room", "floor": [[0, 0], [0, 4], [4, 3], [4, 0]]}))
    assert room_from_json(bad).area == pytest.approx(14.0)


def test_a_floor_that_only_touches_itself_is_a_room():
    from synthesis.errors import RoomError
    from synthesis.room import floor_crossing

    spike = [[0, 0], [4, 0], [4, 3], [2, 3], [2, 4], [2, 3], [0, 3]]  # a zero-width sliver, as a Sweet Home 3D attic has
    assert not shapely.Polygon(spike).is_valid and floor_crossing(spike) is None
    assert Room("attic", spike).area == pytest.approx(12.0)
    assert floor_crossing([[0, 0], [4, 3], [4, 0], [0, 3]]) is not None
    with pytest.raises(RoomError, match="crosses itself"):
        Room("bow", [[0, 0], [4, 3], [4, 0], [0, 4]])


def test_cli_arrange_writes_json_png_glb(priors, tmp_path):
    pdir = priors.save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]],
                                "doors": [{"position": [2.5, 0, 0], "yaw": 0, "size": [0.9, 2.0, 0.1]}]}))
    out = tmp_path / "o"
    res = CliRunner().invoke(app, ["arrange", str(room), "bed", "nightstand", "nightstand", "--priors", str(pdir),
                                   "--index", str(tmp_path / "noindex"), "--out", str(out / "a.json"),
                                   "--image", str(out / "a.png"), "--glb", str(out / "a.glb")])
    assert res.exit_code == 0, res.output
    data = json.loads((out / "a.json").read_text())
    assert len(data["objects"]) == 3 and data["arrangement"]["objects"][0]["key"] == "cat:bed"
    assert "up" in res.output.split("\n")[next(i for i, line in enumerate(res.output.split("\n")) if "class key" in line)]
    assert (out / "a.png").stat().st_size > 1000 and (out / "a.glb").stat().st_size > 1000
    res = CliRunner().invoke(app, ["arrange", str(room), "unicorn", "--priors", str(pdir), "--index", str(tmp_path / "noindex")])
    assert res.exit_code != 0 and "unicorn" in str(res.exception or res.output)
    # an oversized piece is arranged anyway, with a warning that says why it cannot fit
    res = CliRunner().invoke(app, ["arrange", str(room), "bed:6x0.5x6", "--priors", str(pdir), "--index", str(tmp_path / "noindex"),
                                   "--out", str(out / "b.json")])
    assert res.exit_code == 0 and "warning" in res.output and "larger than the floor" in res.output, res.output
    assert "larger than the floor" in json.loads((out / "b.json").read_text())["arrangement"]["warnings"][0]
    # and is said to stand out of the room once arranged
    assert "out of the room" in res.output and "does not fit as arranged" in res.output, res.output
    assert json.loads((out / "b.json").read_text())["arrangement"]["problems"]
    # --drop-unfit leaves it out instead, and says so
    res = CliRunner().invoke(app, ["arrange", str(room), "bed:6x0.5x6", "nightstand", "--priors", str(pdir), "--index",
                                   str(tmp_path / "noindex"), "--out", str(out / "c.json"), "--drop-unfit"])
    assert res.exit_code == 0 and "item 0 (bed) left out so that the rest fit" in res.output, res.output
    got = json.loads((out / "c.json").read_text())
    assert [d["index"] for d in got["arrangement"]["dropped"]] == [0] and len(got["objects"]) == 1
    assert got["arrangement"]["problems"] == []
    assert "larger than the floor" in got["arrangement"]["warnings"][0]  # what was known of the list as given stays


def test_cli_arrange_count_writes_one_arrangement_per_seed_as_single_runs_would(priors, tmp_path):
    pdir = priors.save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]]}))
    base = ["arrange", str(room), "bed", "nightstand", "desk", "chair", "--priors", str(pdir), "--index", str(tmp_path / "noindex")]
    res = CliRunner().invoke(app, base + ["--seed", "3", "--count", "3", "--out", str(tmp_path / "m" / "a.json"),
                                          "--image", str(tmp_path / "m" / "a.png")])
    assert res.exit_code == 0, res.output
    made = sorted(p.name for p in (tmp_path / "m").iterdir())
    assert made == ["a-seed3.json", "a-seed3.png", "a-seed4.json", "a-seed4.png", "a-seed5.json", "a-seed5.png"]
    assert "seed" in res.output and "deepest overlap" in res.output  # the summary table
    # each file is the arrangement a single run with that seed writes
    res = CliRunner().invoke(app, base + ["--seed", "4", "--out", str(tmp_path / "one.json")])
    assert res.exit_code == 0, res.output
    single = json.loads((tmp_path / "one.json").read_text())["objects"]
    batch = json.loads((tmp_path / "m" / "a-seed4.json").read_text())["objects"]
    assert [o["position"] for o in single] == [o["position"] for o in batch]
    seeds = [json.loads((tmp_path / "m" / f"a-seed{k}.json").read_text())["objects"] for k in (3, 5)]
    assert [o["position"] for o in seeds[0]] != [o["position"] for o in seeds[1]]
    res = CliRunner().invoke(app, base + ["--count", "0"])
    assert res.exit_code != 0 and "--count" in res.output


def test_cli_arrange_free_angles_turns_the_square_rule_off(priors, tmp_path, monkeypatch):
    import synthesis.online.arrange as arrange_module

    made = []

    class Recording(Arranger):
        def __init__(self, *a, **kw):
            made.append(kw)
            super().__init__(*a, **kw)

    monkeypatch.setattr(arrange_module, "Arranger", Recording)  # the command imports it when it runs
    pdir = priors.save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]]}))
    for flags, square in (([], True), (["--free-angles"], False)):
        res = CliRunner().invoke(app, ["arrange", str(room), "bed", "--priors", str(pdir), "--index", str(tmp_path / "noindex"),
                                       "--out", str(tmp_path / "a.json")] + flags)
        assert res.exit_code == 0, res.output
        assert made[-1]["square"] is square


# -- supported objects, the anchor, mounting heights ------------------------------------
def _lamp_priors():
    """Handmade priors: bed and nightstand related (nightstands both sides), a lamp
    related to both bed and nightstand, standing on the nightstand (py = 0.5)."""
    from test_online_groups import _handmade

    ns_side = np.array([[-1.1, 0.0, -0.75, 0.0], [1.1, 0.0, -0.75, 0.0]] * 6)
    lamp_on_ns = np.array([[0.0, 0.5, 0.0, 0.0]] * 10)
    lamp_by_bed = np.array([[-1.1, 0.5, -0.75, 0.0], [1.1, 0.5, -0.75, 0.0]] * 5)
    templates = {("cat:bed", "cat:nightstand"): (ns_side, np.zeros(12, dtype=int)),
                 ("cat:nightstand", "cat:lamp"): (lamp_on_ns, np.zeros(10, dtype=int)),
                 ("cat:bed", "cat:lamp"): (lamp_by_bed, np.zeros(10, dtype=int))}
    related = list(templates) + [("cat:nightstand", "cat:nightstand")]
    sizes = {"cat:bed": (1.6, 0.5, 2.0), "cat:nightstand": (0.4, 0.5, 0.4), "cat:lamp": (0.2, 0.4, 0.2)}
    return _handmade(related, templates, sizes)


def test_lamps_become_leaves_on_nightstands_and_the_bed_anchors():
    from synthesis.online.draw import choose_anchor
    from synthesis.online.supports import attach_supported
    from synthesis.online.groups import TemplateLookup, adjacency

    pr = _lamp_priors()
    keys = ["cat:bed", "cat:nightstand", "cat:nightstand", "cat:lamp", "cat:lamp"]
    sizes = np.array([pr.typical_size(k) for k in keys])
    adj = adjacency(keys, pr)
    assert adj[3, 0] and adj[3, 1] and adj[3, 2]  # class relations: each lamp to everything
    look = TemplateLookup(keys, pr, {i: sizes[i] for i in range(5)}, None)
    for seed in range(5):
        pruned, on, top = attach_supported(adj, sizes, look, np.random.default_rng(seed))
        assert top[3:].all() and not top[:3].any()
        # each lamp keeps one relation, to a nightstand (it stands on it), one lamp per nightstand
        assert sorted(on[3:].tolist()) == [1, 2] and (on[:3] == -1).all()
        assert pruned[3].sum() == 1 and pruned[4].sum() == 1
        assert pruned[0, 1] and pruned[1, 2]  # floor relations kept
        # the bed (largest footprint) anchors the group, though nightstands have as many relations
        assert choose_anchor(np.array([0, 1, 2]), pruned, sizes, np.random.default_rng(seed)) == 0
        # lamps with a mounting height of their own (wall lamps) are attached the same way, never put on top
        _, on_m, top_m = attach_supported(adj, sizes, look, np.random.default_rng(seed), mounted=np.arange(5) >= 3)
        assert not top_m.any() and sorted(on_m[3:].tolist()) == [1, 2]


def test_a_second_lamp_goes_to_the_desk_not_beside_the_first_on_the_one_nightstand():
    from test_online_groups import _handmade

    from synthesis.online.groups import TemplateLookup, adjacency
    from synthesis.online.supports import attach_supported

    # a desk the lamps are not related to (a loose relation, dropped), its template a lamp on its top
    lamp_on_desk = np.array([[-0.4, 0.75, 0.0, 0.0], [0.4, 0.75, 0.1, 0.0]] * 5)
    ns_side = np.array([[-1.1, 0.0, -0.75, 0.0], [1.1, 0.0, -0.75, 0.0]] * 6)
    templates = {("cat:bed", "cat:nightstand"): (ns_side, np.zeros(12, dtype=int)),
                 ("cat:nightstand", "cat:lamp"): (np.array([[0.0, 0.5, 0.0, 0.0]] * 10), np.zeros(10, dtype=int)),
                 ("cat:desk", "cat:lamp"): (lamp_on_desk, np.zeros(10, dtype=int))}
    related = [("cat:bed", "cat:nightstand"), ("cat:nightstand", "cat:lamp")]
    pr = _handmade(related, templates, {"cat:bed": (1.6, 0.5, 2.0), "cat:nightstand": (0.45, 0.5, 0.45),
                                        "cat:lamp": (0.15, 0.4, 0.15), "cat:desk": (1.2, 0.75, 0.6)})
    keys = ["cat:bed", "cat:nightstand", "cat:lamp", "cat:lamp", "cat:desk"]
    sizes = np.array([pr.typical_size(k) for k in keys])
    look = TemplateLookup(keys, pr, {i: sizes[i] for i in range(5)}, None)
    carriers = np.array([False, True, False, False, True])
    for seed in range(4):
        _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed))
        assert top[2:4].all() and (on[2:4] == 1).all()  # without the keys: both on the nightstand
        _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed), keys=keys,
                                      carriers=carriers)
        assert top[2:4].all() and sorted(on[2:4].tolist()) == [1, 4]  # one on the nightstand, one on the desk
        _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed), keys=keys,
                                      carriers=carriers, spread=np.zeros(5, dtype=bool))
        assert (on[2:4] == 1).all()  # the rule only for the objects it is asked for
    # with no desk the second lamp stays with the first
    keys3, sizes3 = keys[:4], sizes[:4]
    look3 = TemplateLookup(keys3, pr, {i: sizes3[i] for i in range(4)}, None)
    _, on, top = attach_supported(adjacency(keys3, pr), sizes3, look3, np.random.default_rng(0), keys=keys3,
                                  carriers=carriers[:4])
    assert top[2:4].all() and (on[2:4] == 1).all()


def test_two_pots_do_not_share_a_small_bedside_table():
    from synthesis.online.supports import attach_supported, fit_in_a_row
    from synthesis.online.groups import TemplateLookup, adjacency

    table, pot = np.array([0.38, 0.5, 0.38]), np.array([0.24, 0.49, 0.22])
    assert fit_in_a_row([pot], table) and not fit_in_a_row([pot, pot], table)  # 0.44 m of pots on 0.38 m
    assert fit_in_a_row([pot, pot], np.array([0.5, 0.5, 0.38]))  # a 50 cm top takes both, turned
    assert not fit_in_a_row([np.array([0.5, 0.1, 0.5])], table)
    pr = _lamp_priors()
    keys = ["cat:bed", "cat:nightstand", "cat:lamp", "cat:lamp"]
    sizes = np.array([pr.typical_size(k) for k in keys])
    sizes[1], sizes[2], sizes[3] = table, pot, pot  # one small table, two pots that each fit on it
    look = TemplateLookup(keys, pr, {i: sizes[i] for i in range(4)}, None)
    for seed in range(5):
        _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed))
        assert top[2:].sum() == 1 and (on[2:][top[2:]] == 1).all()  # one pot on the table's top, the other beside


def test_a_tv_a_little_wider_than_its_stand_stands_on_it_centred():
    from synthesis.online.supports import attach_supported
    from synthesis.online.groups import TemplateLookup, adjacency
    from synthesis.online.pbd import keep_on_top

    pr = _lamp_priors()
    keys = ["cat:bed", "cat:nightstand", "cat:lamp"]
    sizes = np.array([pr.typical_size(k) for k in keys])
    look = TemplateLookup(keys, pr, {i: sizes[i] for i in range(3)}, None)
    # the "lamp" is a 1.14 m TV on a 1.01 m stand (iTHOR's typical sizes): it overhangs by 13 cm, alone on the top
    sizes[1], sizes[2] = [1.01, 0.75, 0.39], [1.14, 0.81, 0.32]
    for seed in range(3):
        _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed))
        assert top[2] and on[2] == 1
    pos = np.array([[0, 0, 0], [2.0, 0, 1.0], [2.3, 0.75, 1.2]], dtype=float)
    keep_on_top(pos, np.zeros(3), [(2, 1)], sizes)
    assert np.allclose(pos[2, [0, 2]], [2.0, 1.0 + (0.39 - 0.32) / 2])  # centred along the width, inside across it
    # twice the stand's width is too much: it stands on the floor beside it
    sizes[2] = [2.1, 0.8, 0.32]
    _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(0))
    assert not top[2] and on[2] == 1


def test_the_larger_of_two_loads_claims_a_top_first():
    """A pot listed before a TV that only fits the stand alone (it overhangs): the TV goes on the top,
    the pot on the floor, whatever the list order."""
    from synthesis.online.supports import attach_supported
    from synthesis.online.groups import TemplateLookup, adjacency

    pr = _lamp_priors()
    keys = ["cat:bed", "cat:nightstand", "cat:lamp", "cat:lamp"]
    sizes = np.array([pr.typical_size(k) for k in keys])
    sizes[1], sizes[2], sizes[3] = [1.01, 0.75, 0.39], [0.24, 0.49, 0.22], [1.14, 0.81, 0.32]  # stand, pot, TV
    look = TemplateLookup(keys, pr, {i: sizes[i] for i in range(4)}, None)
    for seed in range(3):
        _, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed))
        assert top[3] and on[3] == 1  # the TV on the stand
        assert not top[2]  # the pot on the floor (beside the stand or the bed, the one with less on it)


def test_a_wall_standing_object_with_no_top_for_it_is_a_group_of_its_own():
    # two pots, one 0.38 m table: the second pot finds no room on the top; a pot whose class stands against a
    # wall (walled) is then not attached beside the table but left to its own wall prior
    from synthesis.online.supports import attach_supported
    from synthesis.online.groups import TemplateLookup, adjacency

    pr = _lamp_priors()
    keys = ["cat:bed", "cat:nightstand", "cat:lamp", "cat:lamp"]
    sizes = np.array([pr.typical_size(k) for k in keys])
    sizes[1], sizes[2], sizes[3] = [0.38, 0.5, 0.38], [0.24, 0.49, 0.22], [0.24, 0.49, 0.22]
    look = TemplateLookup(keys, pr, {i: sizes[i] for i in range(4)}, None)
    walled = np.array([False, False, True, True])
    for seed in range(5):
        adj, on, top = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed), walled=walled)
        assert top[2:].sum() == 1 and (on[2:][top[2:]] == 1).all()  # one pot still on the top
        alone = 2 + int(np.flatnonzero(~top[2:])[0])
        assert on[alone] == -1 and not adj[alone].any()  # the other stands by itself, not beside the table
        _, on_free, top_free = attach_supported(adjacency(keys, pr), sizes, look, np.random.default_rng(seed))
        assert (on_free[2:] >= 0).all()  # without the rule both are attached (one beside)


def test_lamps_stand_on_their_nightstands_in_the_arrangement():
    pr = _lamp_priors()
    arr = Arranger(pr).arrange(_room(), ["bed", "nightstand", "nightstand", "lamp", "lamp"], seed=2)
    objs = arr.room.objects
    for lamp in objs[3:]:
        under = objs[lamp.extra["on"]]
        assert abs(lamp.position[1] - (under.position[1] + under.size[1])) < 0.02, "lamp not on top of its nightstand"
        assert np.linalg.norm(lamp.position[[0, 2]] - under.position[[0, 2]]) < 0.1
        # its centre over the nightstand's top, inside its footprint
        assert shapely.Polygon(under.footprint()).contains(shapely.Point(lamp.position[[0, 2]]))
    assert all(o.position[1] == 0.0 for o in objs[:3])
    _check_clean(arr)


def test_an_object_attached_but_not_on_top_says_beside_not_on():
    # two 0.3 m lamps do not fit side by side on the one 0.4 m nightstand: one goes on it, one beside it
    arr = Arranger(_lamp_priors()).arrange(_room(), ["bed", "nightstand", "lamp:0.3x0.4x0.3", "lamp:0.3x0.4x0.3"], seed=0)
    lamps = arr.room.objects[2:]
    assert sorted(("on" in o.extra, "beside" in o.extra) for o in lamps) == [(False, True), (True, False)]
    for o in lamps:
        if "on" in o.extra:
            assert o.position[1] == pytest.approx(arr.room.objects[o.extra["on"]].size[1])
        else:
            assert o.extra["beside"] in (0, 1) and o.position[1] == 0.0  # on the floor, by the bed or the nightstand


def test_a_tall_ceiling_light_stands_on_the_floor():
    from synthesis.online.mounting import mount_height
    from synthesis.online.items import Item

    room = Room("r", np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float), height=2.5)
    pendant = Item("p", "p", "Pendant", "ceiling light", np.array([0.6, 0.8, 0.6]))
    uplight = Item("u", "u", "Floor uplight", "ceiling light", np.array([0.33, 1.81, 0.33]))
    assert mount_height(pendant, room) == pytest.approx(1.7) and mount_height(uplight, room) == 0.0


def test_mounted_and_ceiling_items_keep_their_height(priors):
    from synthesis.online.items import Item, resolve_items

    items = resolve_items(["bed", "nightstand"], priors)
    cabinet = Item("cab", "box:cabinet", "wall cabinet", "cabinet", np.array([0.6, 0.7, 0.35]), key="cat:cabinet",
                   proxy=box_proxy([0.6, 0.7, 0.35]), elevation=1.45)
    lamp = Item("pendant", "box:ceiling light", "pendant", "ceiling light", np.array([0.5, 0.6, 0.5]), key="cat:ceiling light",
                proxy=box_proxy([0.5, 0.6, 0.5]))
    room = _room()
    arr = Arranger(priors).arrange(room, items + [cabinet, lamp], seed=0)
    assert abs(arr.room.objects[2].position[1] - 1.45) < 1e-9
    assert abs(arr.room.objects[3].position[1] - (room.height - 0.6)) < 1e-9
    assert arr.room.objects[0].position[1] == 0.0


def test_box_screen_agrees_with_shapely():
    from synthesis.online.placement import box_clean
    from synthesis.room import box_corners

    rng = np.random.default_rng(4)
    ell = np.array([[0, 0], [6, 0], [6, 2.5], [2.5, 2.5], [2.5, 5], [0, 5]], dtype=float)
    size = np.array([[1.0, 0.8, 0.6], [0.5, 0.5, 0.5]])
    placed_pos = np.array([[1.5, 0.0, 1.0], [4.5, 0.0, 1.5]])
    placed_yaw = np.array([0.3, -1.0])
    placed_size = np.array([[1.2, 0.75, 0.8], [0.6, 2.0, 0.6]])
    boxes = (box_corners(placed_pos, placed_yaw, placed_size), placed_pos[:, 1], placed_pos[:, 1] + placed_size[:, 1])
    door = [(0.0, 2.0, np.array([[0.5, 0.0], [1.4, 0.0], [1.4, 0.8], [0.5, 0.8]]))]
    pos = np.zeros((300, 2, 3))
    pos[..., 0], pos[..., 2] = rng.uniform(-0.5, 6.5, (300, 2)), rng.uniform(-0.5, 5.5, (300, 2))
    yaw = rng.uniform(-np.pi, np.pi, (300, 2))
    got = box_clean(pos, yaw, size, ell, boxes, door)
    room = shapely.Polygon(ell)
    others = [shapely.Polygon(box_corners(p, y, s)) for p, y, s in zip(placed_pos, placed_yaw, placed_size)]
    for c in range(300):
        quads = [shapely.Polygon(box_corners(pos[c, m], yaw[c, m], size[m])) for m in range(2)]
        want = all(room.contains(q) for q in quads) and not any(
            q.intersection(o).area > 1e-9 for q in quads for o in others + [shapely.Polygon(door[0][2])])
        assert got[c] == want, c
    assert got.any() and not got.all()


def test_box_screen_sees_a_thin_wall_across_a_box():
    from synthesis.online.placement import box_clean
    from synthesis.room import box_corners

    slit = np.array([[0, 0], [6, 0], [6, 5], [0, 5], [0, 2.55], [3, 2.55], [3, 2.45], [0, 2.45]], dtype=float)
    size = np.array([[1.0, 0.8, 1.0]])
    none = (np.zeros((0, 4, 2)), np.zeros(0), np.zeros(0))
    # across the wall, every corner inside the room and no room corner inside the box
    assert not box_clean(np.array([[[1.5, 0.0, 2.5]]]), np.zeros((1, 1)), size, slit, none, [])[0]
    assert box_clean(np.array([[[1.5, 0.0, 1.5]]]), np.zeros((1, 1)), size, slit, none, [])[0]
    rng = np.random.default_rng(5)
    pos = np.zeros((400, 1, 3))
    pos[..., 0], pos[..., 2] = rng.uniform(0, 6, (400, 1)), rng.uniform(0, 5, (400, 1))
    yaw = rng.uniform(-np.pi, np.pi, (400, 1))
    got = box_clean(pos, yaw, size, slit, none, [])
    room = shapely.Polygon(slit)
    want = np.array([room.contains(shapely.Polygon(box_corners(p[0], y[0], size[0]))) for p, y in zip(pos, yaw)])
    assert (got == want).all() and got.any() and not got.all()


def test_mesh_proxies_of_indexed_assets_are_cached(tmp_path, monkeypatch, priors):
    import trimesh

    from index import AssetIndex
    from synthesis.online import items as items_mod

    mesh_file = tmp_path / "crate.obj"
    trimesh.creation.box(extents=[0.5, 0.4, 0.3]).export(mesh_file)
    idx = AssetIndex.open(tmp_path / "idx")
    from index.importer import import_paths

    import_paths([mesh_file], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    aid = idx.ids()[0]
    got = items_mod.resolve_items([aid], priors, idx)[0]
    assert got.extra["pose"] == idx.get(aid).extra["pose"]  # how `furnish add` posed it travels with the item
    first = got.proxy
    assert idx.cached(aid, items_mod.proxy_cache_kind(4)) is not None

    def boom(*a, **k):
        raise AssertionError("proxy recomputed although cached")

    monkeypatch.setattr(items_mod, "proxy_from_mesh", boom)
    again = items_mod.resolve_items([aid], priors, idx)[0].proxy
    assert again == first or (len(again.bands) == len(first.bands) and all(
        np.allclose(a.hull, b.hull) and a.y0 == b.y0 and a.y1 == b.y1 for a, b in zip(again.bands, first.bands)))
    # a damaged entry is recomputed, not trusted
    idx.cache(aid, items_mod.proxy_cache_kind(4), b"not json")
    monkeypatch.undo()
    assert len(items_mod.resolve_items([aid], priors, idx)[0].proxy.bands) == len(first.bands)
    # removing the asset removes its cache
    idx.remove(aid)
    assert idx.cached(aid, items_mod.proxy_cache_kind(4)) is None


def test_mesh_files_whose_names_say_they_hang_are_hung(tmp_path, priors):
    """A file called "kitchenUpperCabinet.obj" hangs at an upper cabinet's height, whether it is
    arranged as a file or added first and arranged by its id; a "kitchenCabinet.obj" of the same
    shape stands on the floor. The arrangement's JSON says where the height came from."""
    import trimesh

    from index import AssetIndex
    from index.importer import import_paths
    from synthesis.online import items as items_mod
    from synthesis.online.mounting import wall_hung

    for stem in ("kitchenUpperCabinet", "kitchenCabinet"):
        trimesh.creation.box(extents=[0.6, 0.7, 0.35]).export(tmp_path / f"{stem}.obj")
    idx = AssetIndex.open(tmp_path / "idx")  # empty: nothing similar to borrow a height from
    upper, base = items_mod.resolve_items([str(tmp_path / "kitchenUpperCabinet.obj"), str(tmp_path / "kitchenCabinet.obj")],
                                          priors, idx)
    assert upper.elevation == pytest.approx(1.45) and wall_hung(upper, _room())
    assert upper.extra["elevation_from"] == "name: wall cabinet" and upper.label == "kitchen cabinet"
    assert base.elevation == 0.0 and base.label == "kitchen cabinet" and not wall_hung(base, _room())
    said = []
    import_paths([tmp_path / "kitchenUpperCabinet.obj"], index=idx, up="y", front="z", unit="m", log=said.append)
    assert any("hangs at 1.45 m (name: wall cabinet)" in line for line in said), said
    aid = idx.ids()[0]
    added = items_mod.resolve_items([aid], priors, idx)[0]
    assert added.elevation == pytest.approx(1.45) and idx.get(aid).extra["elevation_from"] == "name: wall cabinet"
    box = items_mod.resolve_items(["wall cabinet:0.6x0.7x0.35"], priors, idx)[0]  # a box of that name hangs too
    assert box.elevation == pytest.approx(1.45) and box.extra["elevation_from"] == "name: wall cabinet"
    arr = Arranger(priors, idx).arrange(_room(), [upper, base], seed=0)
    assert arr.room.objects[0].position[1] == pytest.approx(1.45) and arr.room.objects[1].position[1] == 0.0
    assert arr.summary()["objects"][0]["elevation_from"] == "name: wall cabinet"


def test_pruned_candidate_scoring_picks_what_full_scoring_picks(priors, monkeypatch):
    """place_group measures the room term best lower bound first and stops early: in a room too
    small for its furniture (no candidate clear by boxes, so the scoring path runs) the
    arrangement is exactly the one scoring every candidate gives."""
    from synthesis.online import placement

    calls = []
    real = placement.room_penetrations

    def counted(proxies, *a, **k):
        calls.append(len(proxies))
        return real(proxies, *a, **k)

    monkeypatch.setattr(placement, "room_penetrations", counted)
    room = _room(((0, 0), (3.2, 0), (3.2, 1.6), (1.6, 1.6), (1.6, 3.0), (0, 3.0)))
    items = ["bed", "nightstand", "nightstand", "desk", "chair", "plant", "bed", "desk", "chair"]
    arranger = Arranger(priors, restarts=1, repair=False)
    pruned = arranger.arrange(room, items, seed=4)
    assert calls, "the scoring path did not run: the room is not crowded enough for the test"
    n_pruned = sum(calls)
    calls.clear()
    monkeypatch.setattr(placement, "PRUNE_CHUNK", 10 ** 6)
    full = arranger.arrange(room, items, seed=4)
    assert np.array_equal(pruned.positions, full.positions) and np.array_equal(pruned.yaws, full.yaws)
    assert n_pruned < sum(calls)  # and it measured fewer poses


def test_a_donor_far_from_the_item_s_size_lends_no_class(monkeypatch):
    from types import SimpleNamespace

    import synthesis.online.items as items_mod
    from synthesis.online.items import Item, _class_key

    prio = SimpleNamespace(classes_=["cat:chair", "cat:bed"])

    class Index:  # two indexed models, none of them a model: class of the priors
        def __len__(self):
            return 2

    def match(aid, label, size, score=0.99):
        return SimpleNamespace(asset_id=aid, score=score, label=label, size=tuple(size))

    stairs = Item("stairs.obj", "stairs.obj", "stairs", "staircase", np.array([1.0, 3.0, 2.6]),
                  mesh=(np.zeros((3, 3)), np.zeros((1, 3), int)))
    near = [match("beach_chair", "chair", [0.6, 0.9, 1.0]), match("bunk", "bed", [1.0, 1.8, 2.0])]
    # the nearest, a chair, is 3.3 times smaller along y: the next, a bunk bed within 3 times on every axis, lends
    assert _class_key(stairs, prio, Index(), 0.95, 10, matches=near) == ("cat:bed", "donor", "bunk")
    assert _class_key(stairs, prio, Index(), 0.95, 10, matches=near[:1]) == ("cat:staircase", "none", "")
    monkeypatch.setattr(items_mod, "DONOR_SIZE_RATIO", 1e9)  # no size test: the chair lends its class
    assert _class_key(stairs, prio, Index(), 0.95, 10, matches=near)[0] == "cat:chair"


def test_mesh_files_borrow_a_mounting_height_from_similar_models():
    from types import SimpleNamespace

    from synthesis.online.items import Item, _like_similar

    heights = {"wall1": 1.45, "wall2": 1.5, "wall3": 1.4, "base": 0.0, "far": 1.45}
    index = SimpleNamespace(get=lambda aid: SimpleNamespace(elevation=heights[aid]))

    def match(aid, score, label="kitchen cabinet"):
        return SimpleNamespace(asset_id=aid, score=score, label=label)

    def item(label="other"):
        return Item("piece.obj", "piece.obj", "piece", label, np.array([0.6, 0.7, 0.35]))

    # the three nearest (scoring at least the cut-off) all hang on a wall: it hangs at their median
    it = item()
    _like_similar(it, index, [match("wall1", 0.99), match("wall2", 0.98), match("wall3", 0.97), match("base", 0.96)], 0.95)
    assert it.elevation == pytest.approx(1.45) and it.label == "other"  # the label is index.classify's
    assert it.extra["borrowed"] == {"elevation": ["wall1", "wall2", "wall3"]}
    # one of them stands on the floor: it stands on the floor too; a name's label is kept
    it = item("cabinet")
    _like_similar(it, index, [match("wall1", 0.99), match("base", 0.98), match("wall3", 0.97)], 0.95)
    assert it.elevation == 0.0 and it.label == "cabinet" and "borrowed" not in it.extra
    # models below the cut-off lend nothing
    it = item()
    _like_similar(it, index, [match("far", 0.90), match("wall1", 0.80)], 0.95)
    assert it.elevation == 0.0 and it.label == "other"
    # the arrangement says what was borrowed
    it = item()
    _like_similar(it, index, [match("wall2", 0.99)], 0.95)
    assert it.elevation == 1.5 and it.extra["borrowed"]["elevation"] == ["wall2"]
    # a height its name gave (index.meshfiles.elevation_from_name) stays
    it = item("kitchen cabinet")
    it.elevation = 1.45
    _like_similar(it, index, [match("wall2", 0.99)], 0.95)
    assert it.elevation == 1.45 and "borrowed" not in it.extra


def test_flush_to_wall_puts_backs_on_the_nearest_wall_facing_the_room():
    from synthesis.online.mounting import WALL_GAP, flush_to_wall, off_wall

    floor = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], dtype=float)
    xz, yaw, w = flush_to_wall([[1.0, 0.7], [3.5, 2.0], [2.0, 2.9]], [0.4, 0.2, 0.1], floor)
    assert np.allclose(xz, [[1.0, 0.2 + WALL_GAP], [3.9 - WALL_GAP, 2.0], [2.0, 2.95 - WALL_GAP]])
    # each faces the room: local +z along the wall's inward normal
    assert np.allclose(np.stack([np.sin(yaw), np.cos(yaw)], 1), [[0, 1], [-1, 0], [0, -1]], atol=1e-12)
    pos = np.stack([xz[:, 0], np.zeros(3), xz[:, 1]], axis=1)
    sizes = np.array([[0.6, 0.5, 0.4], [0.6, 0.5, 0.2], [0.6, 0.5, 0.1]])
    assert np.allclose(off_wall(pos, yaw, sizes, np.ones(3, bool), floor), 0.0, atol=1e-12)
    pos[0, 2] += 0.3  # pushed 30 cm into the room
    assert off_wall(pos, yaw, sizes, np.array([True, True, False]), floor) == pytest.approx([0.3, 0.0, 0.0])


def test_objects_hung_on_a_wall_end_on_a_wall(priors):
    """Objects with a mounting height of their own (a wall planter, a wall shelf of the chair class,
    whose template puts it 0.6 m in front of the desk) end with their back on a wall, facing the
    room, at their height and out of the window's clearance, or the arrangement says so."""
    from synthesis.online.mounting import off_wall

    arr = Arranger(priors)
    room = _room()
    room.windows.append(Opening("window", [0.0, 0.9, 2.2], np.pi / 2, [1.2, 1.2, 0.1]))  # in the wall x = 0
    items = arr.resolve(["bed", "nightstand", "desk", "chair:0.5x0.3x0.3", "plant:0.3x0.4x0.2"])
    items[3].elevation, items[4].elevation = 1.0, 1.2
    hung = np.array([0, 0, 0, 1, 1], dtype=bool)
    for seed in range(4):
        got = arr.arrange(room, items, seed=seed)
        hang = off_wall(got.positions, got.yaws, np.stack([it.size for it in items]), hung, room.floor)
        assert hang.max() < 0.01, (seed, hang, got.problems)
        for i in (3, 4):
            assert abs(got.positions[i, 1] - items[i].elevation) < 1e-9
        assert not got.problems


def test_a_nameless_file_is_keyed_by_the_label_its_shape_gives(tmp_path, priors):
    import trimesh

    from index import AssetIndex
    from index.importer import import_paths
    from synthesis.online.items import resolve_items

    lib = tmp_path / "lib"
    lib.mkdir()
    # three radiators (a class these priors do not know) and an unrelated pole, in the index
    for k, (w, h) in enumerate([(0.6, 0.6), (1.0, 0.55), (0.8, 0.7)]):
        fins = [trimesh.creation.box(extents=[0.03, h, 0.1]) for _ in range(int(w / 0.06))]
        for i, fin in enumerate(fins):
            fin.apply_translation([i * 0.06, h / 2, 0.0])
        trimesh.util.concatenate(fins).export(lib / f"radiator{k}.obj")
    trimesh.creation.cylinder(radius=0.05, height=2.0).export(lib / "pole.obj")
    idx = AssetIndex.open(tmp_path / "idx")
    import_paths([lib], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    fins = [trimesh.creation.box(extents=[0.03, 0.62, 0.1]) for _ in range(11)]
    for i, fin in enumerate(fins):
        fin.apply_translation([i * 0.06, 0.31, 0.0])
    piece = tmp_path / "piece_007.obj"  # no name to read a label from
    trimesh.util.concatenate(fins).export(piece)
    it = resolve_items([str(piece)], priors, idx)[0]
    assert it.label == "radiator" and it.extra["class"]["source"] == "shape"
    assert it.extra["class"]["confidence"] > 0.5
    assert (it.key, it.key_source) == ("cat:radiator", "none")


def test_a_wall_standing_object_left_in_the_room_goes_back_to_a_free_wall(priors):
    from types import SimpleNamespace

    from synthesis.learn.walls import nearest_wall
    from synthesis.online.wallmoves import BACK_SHIFT

    # a desk (its class stands at a wall in the corpus) alone in its group, left in the middle of a 5 x 4.5 m room
    arr, room, items, setup, got = _two_in_a_room(priors, 5.0, 4.5, ["desk:1.2x0.75x0.6", "plant:0.3x1.0x0.3"],
                                                  [[2.5, 0.0, 2.25], [1.0, 0.0, 3.5]], [0.3, 0.0])
    got.group_of, got.layouts = np.array([0, 1]), []

    def back_gap(p, y):
        back = p[0, [0, 2]] - 0.3 * np.array([np.sin(y[0]), np.cos(y[0])])
        return float(nearest_wall(back[None], room.floor)[1][0])

    p, y, rep, moved = to_walls(room, setup, got, got.pos, got.yaw, got.rep)
    assert moved == [0] and back_gap(p, y) < 0.01
    np.testing.assert_allclose(p[1], got.pos[1])  # nothing else moves
    desk = shapely.Polygon(box_corners(p[0], y[0], items[0].size))
    assert shapely.Polygon(room.floor).buffer(1e-3).contains(desk) and not rep.overlaps
    # a member of a group (its templates place it) only moves straight back, facing as it did, to the wall behind it
    got.group_of = np.array([0, 0])
    start = got.pos.copy()
    start[0] = [2.5, 0.0, 1.1]  # its back 0.8 m from the wall z = 0, facing +z
    p, y, _, moved = to_walls(room, setup, got, start, np.array([0.0, 0.0]), got.rep)
    assert moved == [0] and y[0] == 0.0 and p[0, 0] == 2.5 and abs(p[0, 2] - 0.3) < 0.01
    # not when the wall behind it is more than BACK_SHIFT away, nor when it is its group's dominant
    far = start.copy()
    far[0] = [2.5, 0.0, 0.3 + BACK_SHIFT + 0.1]  # its back BACK_SHIFT + 0.1 m from the wall z = 0
    assert to_walls(room, setup, got, far, np.array([0.0, 0.0]), got.rep)[3] == []
    got.layouts = [(SimpleNamespace(dominant=0), None, None)]
    assert to_walls(room, setup, got, start, np.array([0.0, 0.0]), got.rep)[3] == []
    # with no free place along any wall, it stays
    arr2, room2, items2, setup2, got2 = _two_in_a_room(priors, 1.5, 1.5, ["desk:1.2x0.75x0.6", "plant:1.3x1.0x1.3"],
                                                       [[0.75, 0.0, 0.75], [0.75, 0.0, 0.75]], [0.0, 0.0])
    got2.group_of, got2.layouts = np.array([0, 1]), []
    assert to_walls(room2, setup2, got2, got2.pos, got2.yaw, got2.rep)[3] == []
    # and the arranger can be told not to
    assert Arranger(priors, to_walls=False).to_walls is False


def test_a_member_goes_back_to_its_wall_unless_that_puts_it_behind_something_in_a_view(priors):
    from types import SimpleNamespace

    from synthesis.online.views import view_faults
    from synthesis.online.wallmoves import BACK_SHIFT, VIEW_BACK_SHIFT

    # a 6 x 4 m room: a wide chair (the watcher, its group's dominant) against the wall x = 6 facing -x, and a
    # desk (a wall-standing class here) of its group 1.8 m from the wall x = 0 behind it, facing the chair
    arr = Arranger(priors)
    room = _room(((0, 0), (6, 0), (6, 4), (0, 4)), door=False)
    items = arr.resolve(["chair:2.0x0.85x0.9", "desk:1.2x0.75x0.5", "plant:0.4x1.0x0.4"])
    setup = arr.prepare(room, items)

    def draw(plant):
        pos, yaw = np.array([[5.5, 0.0, 2.0], [2.05, 0.0, 2.0], plant], dtype=float), np.array([-np.pi / 2, np.pi / 2, 0.0])
        _, _, rep = solve(pos, yaw, setup.proxies, room.floor, setup.obstacles, iterations=0, settle=0, max_extra=0)
        return Draw(pos, yaw, rep, np.zeros(3), on=np.full(3, -1), watch=[(0, 1)], group_of=np.array([0, 0, 1]),
                    layouts=[(SimpleNamespace(dominant=0), None, None)])

    faults = lambda g, p, y: view_faults(p, y, setup.sizes, g.heights, g.watch, g.on)  # noqa: E731
    assert BACK_SHIFT < 1.8 <= VIEW_BACK_SHIFT  # farther than any other member goes back
    got = draw([0.4, 0.0, 3.6])  # the plant in a corner, out of the way
    assert faults(got, got.pos, got.yaw) == [None]
    p, y, _, moved = to_walls(room, setup, got, got.pos, got.yaw, got.rep)
    assert moved == [1] and y[1] == got.yaw[1] and p[1, 2] == 2.0 and p[1, 0] < 0.3
    assert faults(got, p, y) == [None]
    # a member no sofa watches stays, 1.8 m from its wall
    unwatched = dataclasses.replace(got, watch=[])
    assert to_walls(room, setup, unwatched, got.pos, got.yaw, got.rep)[3] == []
    # a plant between the desk and its wall: the view is clear where the desk stands, blocked at the wall
    got = draw([1.1, 0.0, 2.0])
    assert faults(got, got.pos, got.yaw) == [None]
    at_wall = got.pos.copy()
    at_wall[1] = p[1]
    assert faults(got, at_wall, got.yaw) == [("blocked", [2])]
    assert to_walls(room, setup, got, got.pos, got.yaw, got.rep)[3] == []


def test_a_curved_wall_is_taken_as_chords_for_poses_along_it(monkeypatch):
    import synthesis.online.placement as placement
    from synthesis.learn.walls import point_segment_distance
    from synthesis.online.placement import CHORD_TOL, chord_walls, wall_scan_poses
    from synthesis.room import normalise_polygon

    square = np.array([[0, 0], [4, 0], [4, 3], [0, 3.0]])
    assert chord_walls(square) is square
    niche = normalise_polygon([[0, 0], [4, 0], [4, 3], [2.4, 3], [2.4, 3.3], [1.6, 3.3], [1.6, 3], [0, 3]])
    np.testing.assert_array_equal(chord_walls(niche), niche)  # a niche of three short edges is no curve
    # a room closed by a half circle of radius 2 m cut into 40 edges of 0.16 m
    t = np.linspace(0.0, np.pi, 41)
    apse = normalise_polygon(np.r_[[[0.0, 0.0], [4.0, 0.0]], np.c_[2 + 2 * np.cos(t), 3 + 2 * np.sin(t)]])
    got = chord_walls(apse)
    assert 4 < len(got) < len(apse)
    assert all(any(np.allclose(v, w) for w in apse) for v in got)  # vertices of the floor only
    dist, _ = point_segment_distance(apse, got, np.roll(got, -1, axis=0))
    assert dist.min(axis=1).max() <= CHORD_TOL + 1e-9
    # a 0.6 m cabinet finds places along the curve only through its chords
    size = np.array([0.6, 0.85, 0.6])
    assert (wall_scan_poses(None, apse, size).positions[:, 1] > 3.2).any()
    monkeypatch.setattr(placement, "chord_walls", lambda floor, **kw: np.asarray(floor, dtype=float))
    assert not (wall_scan_poses(None, apse, size).positions[:, 1] > 3.2).any()  # no single edge of the curve holds it


def test_clearances_between_footprints():
    from synthesis.online.placement import clearances

    placed = box_corners(np.array([[0.0, 0.0, 0.0]]), np.zeros(1), np.array([[1.0, 0.5, 1.0]]))  # x, z in [-0.5, 0.5]
    pos = np.array([[[2.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], [[0.0, 0.0, 1.5]], [[1.5, 0.0, 1.5]]])  # (4 candidates, 1 member, 3)
    got = clearances(pos, np.zeros((4, 1)), np.array([[1.0, 0.5, 1.0]]), placed)
    np.testing.assert_allclose(got, [1.0, 0.0, 0.5, np.sqrt(0.5)], atol=1e-9)
    # a turned candidate: its corner is what comes nearest
    turned = clearances(np.array([[[2.0, 0.0, 0.0]]]), np.full((1, 1), np.pi / 4), np.array([[1.0, 0.5, 1.0]]), placed)
    np.testing.assert_allclose(turned, [1.5 - np.sqrt(0.5)], atol=1e-9)


def test_a_free_standing_group_keeps_a_passage_from_placed_furniture(priors, monkeypatch):
    import synthesis.online.placement as placement
    from synthesis.online.placement import PASSAGE, clearances, place_group
    from synthesis.online.proxy import box_proxy

    room = _room(((0, 0), (6, 0), (6, 5), (0, 5)), door=False)
    sizes = np.array([[2.0, 0.8, 1.0], [1.0, 0.75, 1.0]])
    proxies = [box_proxy(s) for s in sizes]
    placed = [(0, np.array([3.0, 0.0, 2.5]), 0.0)]  # a 2 x 1 m piece in the middle of the room
    prior = {"against_wall": 0.0, "distance": {"values": [1.0, 1.5, 2.0, 2.5], "weights": [0.25] * 4}}
    corners = box_corners(np.array([[3.0, 0.0, 2.5]]), np.zeros(1), sizes[:1])

    def gaps():
        out = []
        for seed in range(12):
            pos, yaw, cost = place_group([1], np.zeros((1, 4)), prior, proxies, sizes, room, [], placed,
                                         np.random.default_rng(seed))
            assert cost == 0.0
            out.append(float(clearances(pos[None], yaw[None], sizes[1:], corners)[0]))
        return np.array(out)

    kept = gaps()
    assert (kept >= PASSAGE - 1e-9).all()
    monkeypatch.setattr(placement, "PASSAGE", 0.0)  # without the preference some draws end nearer
    assert (gaps() < PASSAGE).any()


def test_the_passage_is_kept_only_where_the_floor_can_spare_it(priors, monkeypatch):
    import synthesis.online.draw as draw_module
    from synthesis.online.placement import PASSAGE

    asked = []
    real = draw_module.place_group

    def spy(*args, **kwargs):
        asked.append(kwargs.get("passage"))
        return real(*args, **kwargs)

    monkeypatch.setattr(draw_module, "place_group", spy)
    arr = Arranger(priors)
    arr.arrange(_room(), ["desk", "chair", "plant"], seed=0)  # a few pieces in 22.5 m2
    assert asked and set(asked) == {PASSAGE}
    asked.clear()
    arr.arrange(_room(((0, 0), (3, 0), (3, 2.5), (0, 2.5))), ["bed", "desk", "sofa:2.0x0.9x0.9"], seed=0)  # half the floor
    assert asked and set(asked) == {0.0}


def test_a_box_without_a_size_takes_the_priors_class_size_else_the_index_models(tmp_path):
    import trimesh

    from index import AssetIndex
    from index.importer import import_paths
    from synthesis.online.items import resolve_items

    lib = tmp_path / "lib"
    lib.mkdir()
    trimesh.creation.box(extents=[0.5, 0.9, 0.5]).export(lib / "chair.obj")
    for k, (w, h, d) in enumerate([(0.6, 0.6, 0.1), (1.0, 0.5, 0.12), (0.8, 0.7, 0.08)]):  # a class no priors know
        trimesh.creation.box(extents=[w, h, d]).export(lib / f"radiator{k}.obj")
    idx = AssetIndex.open(tmp_path / "idx")
    import_paths([lib], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    rooms = _rooms(12)
    for room in rooms:  # the homes use the indexed chair, by id
        for o in room.objects:
            o.asset_key = "lib#chair" if o.category == "chair" else o.asset_key
    by_model = LayoutPriors(by="model", seed=0).fit(rooms, corpus="synthetic")
    assert "model:lib#chair" in by_model.classes_ and "cat:chair" not in by_model.classes_
    # priors learned per model know "chair" only through the index's label of their model
    chair = resolve_items(["chair"], by_model, idx, proxy="box")[0]
    assert chair.key == "model:lib#chair" and chair.extra["size_from"] == "priors:model:lib#chair"
    np.testing.assert_allclose(chair.size, by_model.typical_size("model:lib#chair"))
    with pytest.raises(SynthesisError, match="pass --index"):  # without the index there is no way to tell
        resolve_items(["chair"], by_model, None, proxy="box")
    # a class the priors never saw: the median size of the index's models of that label (the name rules read it too)
    for spec in ("radiator", "Radiators"):
        rad = resolve_items([spec], by_model, idx, proxy="box")[0]
        assert rad.extra["size_from"] == "index:3 models labelled radiator"
        np.testing.assert_allclose(rad.size, [0.8, 0.6, 0.1], atol=1e-6)
    with pytest.raises(SynthesisError, match="the index has no model labelled 'unicorn' either"):
        resolve_items(["unicorn"], by_model, idx, proxy="box")
    # a given size is the caller's
    assert "size_from" not in resolve_items(["radiator:0.5x0.5x0.1"], by_model, idx, proxy="box")[0].extra


def test_room_json_openings_run_along_their_walls(tmp_path):
    path = tmp_path / "r.json"
    room = {"format": "furnish-room", "floor": [[0, 0], [5, 0], [5, 4], [0, 4]],
            "doors": [{"position": [1.0, 0, 0], "size": [0.9, 2.1, 0.1]}],
            "windows": [{"position": [5, 0.9, 2.0], "size": [1.4, 1.2, 0.1]}]}
    path.write_text(json.dumps(room))
    got = room_from_json(path)
    # no yaw: the wall's, facing into the room
    for o, inward in ((got.doors[0], [0, 1]), (got.windows[0], [-1, 0])):
        np.testing.assert_allclose([np.sin(o.yaw), np.cos(o.yaw)], inward, atol=1e-9)
    # a yaw along the wall is taken as given, either way round
    room["windows"][0]["yaw"] = np.pi / 2
    path.write_text(json.dumps(room))
    assert room_from_json(path).windows[0].yaw == pytest.approx(np.pi / 2)
    # degrees are refused, with the radians meant
    room["windows"][0]["yaw"] = 90
    path.write_text(json.dumps(room))
    with pytest.raises(SynthesisError, match=r"windows\[0\]: yaw 90 \(radians\) turns it 27 degrees off.*is 1.5708"):
        room_from_json(path)
    room["windows"][0]["yaw"] = "east"
    path.write_text(json.dumps(room))
    with pytest.raises(SynthesisError, match=r"windows\[0\]: 'yaw' must be a number"):
        room_from_json(path)
    # an opening far from every wall (a roof window) is left as it is
    room["windows"][0].update(position=[2.5, 2.0, 2.0], yaw=0.7)
    path.write_text(json.dumps(room))
    assert room_from_json(path).windows[0].yaw == pytest.approx(0.7)


def test_draws_that_leave_a_wall_standing_object_adrift_count_against_them(priors):
    from synthesis.online.wallmoves import STRANDED_GAP, adrift

    arr = Arranger(priors)
    room = _room()
    items = arr.resolve(["bed", "plant"])
    setup = arr.prepare(room, items)
    assert float(priors.wall_prior(items[0].key)["against_wall"]) >= 0.5  # beds stand against a wall in these rooms
    rep, zeros = SolveReport(0, 0.0, np.zeros(0), 0.0, 0.0), np.zeros(2)
    against = Draw(np.array([[2.5, 0.0, 1.0 + 0.01], [1.0, 0.0, 3.0]]), np.zeros(2), rep, zeros)
    assert adrift(room, setup, against) == 0  # its back (z = 0.01) on the wall z = 0; the plant is no wall-stander
    middle = Draw(np.array([[2.5, 0.0, 1.0 + STRANDED_GAP + 0.2], [1.0, 0.0, 3.0]]), np.zeros(2), rep, zeros)
    assert adrift(room, setup, middle) == 1
    turned = Draw(against.pos, np.array([np.pi, 0.0]), rep, zeros)  # its back to the room's middle
    assert adrift(room, setup, turned) == 1


def _priors_with_beds_out():
    """The synthetic priors, with a third of the beds (and their nightstands) 1.2 m out from the wall."""
    rooms = _rooms()
    for k, r in enumerate(rooms):
        if r.id.startswith("synthetic/bed") and k % 3 == 0:
            for o in r.objects:
                if o.category in ("bed", "nightstand"):
                    o.position = o.position + np.array([0.0, 0.0, 1.2])
    return LayoutPriors(seed=0).fit(rooms, corpus="synthetic")


@pytest.fixture(scope="module")
def beds_out():
    return _priors_with_beds_out()


def test_walled_draws_bring_beds_back_to_the_walls(beds_out):
    from synthesis.online.wallmoves import STRANDED_GAP
    from synthesis.online.placement import back_gaps

    pr = beds_out
    assert 0.5 <= pr.wall_prior("cat:bed")["against_wall"] < 1.0  # still a class that stands against a wall

    def stranded(arr):
        return float(back_gaps(arr.positions[:1, [0, 2]], arr.yaws[:1], arr.items[0].size[2], arr.room.floor)[0]) > STRANDED_GAP

    got = {}
    for walled in (False, True):  # the bed by its class's prior alone (a wall label draws its gaps at a wall)
        arr = Arranger(pr, walled_draws=walled, fault_draws=4, wall_labels=False)
        items = arr.resolve(["bed", "nightstand", "nightstand", "plant"])
        res = [arr.arrange(_room(), items, seed=s) for s in range(12)]
        assert all(not r.report.overlaps for r in res)
        got[walled] = [stranded(r) for r in res]
        if not walled:
            assert all(r.attempts == 1 for r in res)  # the first clean draw is kept
    # with these priors: 11 of 12 beds off the wall with the first clean draw, 5 of 12 with the walled draws
    assert sum(got[True]) < sum(got[False]) - 3
    assert all(a or not b for a, b in zip(got[False], got[True]))  # no bed that stood at a wall is taken from it
    # by default the first clean draw is kept, and beds (a wall label) are drawn at their wall: fewer off
    # it than with the walled draws of the prior alone
    arr = Arranger(pr)
    items = arr.resolve(["bed", "nightstand", "nightstand", "plant"])
    res = [arr.arrange(_room(), items, seed=s) for s in range(12)]
    assert arr.options.fault_draws == 1 and all(r.attempts == 1 for r in res)
    assert sum(stranded(r) for r in res) < sum(got[True])


def test_cli_arrange_walled_or_first_clean_draw(beds_out, tmp_path, monkeypatch):
    pdir = beds_out.save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]],
                                "doors": [{"position": [2.5, 0, 0], "size": [0.9, 2.0, 0.1]}]}))
    items = ["bed", "nightstand", "nightstand", "plant"]
    base = ["arrange", str(room), *items, "--priors", str(pdir), "--index", str(tmp_path / "noindex"), "--seed", "2"]
    made = []
    init = Arranger.__init__

    def recording(self, *args, **kwargs):
        init(self, *args, **kwargs)
        made.append(self.options)

    monkeypatch.setattr(Arranger, "__init__", recording)
    got = {}
    for flag in ("--walled-draws", "--first-clean-draw"):
        res = CliRunner().invoke(app, base + [flag, "--out", str(tmp_path / f"{flag}.json")])
        assert res.exit_code == 0, res.output
        got[flag] = json.loads((tmp_path / f"{flag}.json").read_text())["arrangement"]
        again = flag == "--walled-draws"
        opts = made[-1]
        assert (opts.walled_draws, opts.view_draws, opts.fault_draws) == ((True, True, 4) if again else (False, False, 1))
        api = Arranger(beds_out, walled_draws=again, view_draws=again, fault_draws=4 if again else 1).arrange(
            room_from_json(room), items, seed=2)
        np.testing.assert_allclose([o["position"] for o in got[flag]["objects"]], api.positions, atol=1e-3)
        assert got[flag]["attempts"] == api.attempts
    assert got["--first-clean-draw"]["attempts"] == 1
    res = CliRunner().invoke(app, base + ["--out", str(tmp_path / "default.json")])
    assert res.exit_code == 0, res.output
    assert made[-1].fault_draws == 1 and not made[-1].walled_draws  # the first clean draw by default


def test_the_report_counts_the_draw_s_iterations_when_a_later_pass_settled_again(priors, monkeypatch):
    from synthesis.online import arrange as arrange_module
    from synthesis.online.moves import settled

    def settle_again(room, setup, got, pos, yaw, rep):  # as the move back to the walls does when it moved one
        return (*settled(room, setup, got, pos, yaw), [])

    monkeypatch.setattr(arrange_module, "to_walls", settle_again)
    arranger = Arranger(priors)
    arr = arranger.arrange(_room(), ITEMS, seed=3)
    # the settling pass alone runs no template iterations; the draw before it ran at least Arranger.iterations
    assert arr.report.iterations >= arranger.iterations
    assert arr.summary()["solver"]["iterations"] == arr.report.iterations


def test_a_ceiling_light_hangs_out_in_the_room_not_against_a_wall(priors):
    from synthesis.online.mounting import CEILING_DISTANCE

    room = _room()
    items = ["bed", "nightstand", "ceiling light:0.5x0.3x0.5"]
    ring = shapely.Polygon(room.floor).exterior
    gaps = {}
    for ceiling in (True, False):
        arranger = Arranger(priors, ceiling=ceiling)
        gaps[ceiling] = []
        for seed in range(4):
            arr = arranger.arrange(room, items, seed=seed)
            light = arr.room.objects[2]
            assert light.position[1] == pytest.approx(room.height - 0.3)  # from the ceiling, either way
            gaps[ceiling].append(ring.distance(shapely.Point(light.position[[0, 2]])))
    # its centre a metre from the wall it was placed by (nearer a corner, less from the next wall)
    assert min(gaps[True]) > CEILING_DISTANCE / 2 and max(gaps[True]) > CEILING_DISTANCE - 0.05, gaps
    assert max(gaps[False]) < 0.3, gaps  # the old way: against a wall, as a class with no wall prior


def test_loose_pairs_are_the_relations_whose_templates_pin_nothing_down():
    from types import SimpleNamespace

    from synthesis.online.supports import LOOSE_SPREAD, loose_pairs

    rng = np.random.default_rng(0)
    ring = lambda r0, r1, n=40: np.c_[(r := rng.uniform(r0, r1, n)) * np.cos(a := rng.uniform(0, 2 * np.pi, n)),  # noqa: E731
                                      np.zeros(n), r * np.sin(a), np.zeros(n)]
    tight, loose = ring(0.5, 0.9), ring(0.5, 0.5 + LOOSE_SPREAD * 2.0)
    t = {(0, 1): tight, (1, 0): tight, (1, 2): loose, (2, 1): loose, (0, 2): loose, (2, 0): tight}
    look = lambda i, j: SimpleNamespace(samples=t[(i, j)]) if (i, j) in t else None  # noqa: E731
    adj = np.ones((3, 3), dtype=bool) & ~np.eye(3, dtype=bool)
    cut = loose_pairs(adj, look)
    assert cut[1, 2] and cut[2, 1]  # loose both ways
    assert not cut[0, 1] and not cut[1, 0]  # tight both ways
    assert not cut[0, 2]  # tight one way: the pair pins something down
    assert not loose_pairs(np.zeros((3, 3), dtype=bool), look).any()  # only related pairs are cut
    sizes = np.array([[1.0, 0.7, 1.0], [0.3, 0.5, 0.3], [1.2, 0.7, 1.2]])
    rest = np.zeros((3, 3), dtype=bool)
    rest[1, 2] = True  # 1 may stand on 2 (a plant on the table, or on the floor anywhere near it)
    assert not loose_pairs(adj, look, sizes, rest)[1, 2]
    assert loose_pairs(adj, look, sizes)[1, 2]
    assert loose_pairs(adj, look, sizes[[0, 2, 1]], rest)[1, 2]  # 2 would not fit on 1: loose again


def _loose_priors():
    """Handmade priors: a bed with its nightstand, a desk with its chair (tight templates), and the bed
    related to the desk anywhere 1.5-5.5 m from it (a loose template)."""
    from test_online_groups import _handmade

    from synthesis.online.supports import LOOSE_SPREAD

    rng = np.random.default_rng(1)
    ns_side = np.array([[-1.1, 0.0, -0.75, 0.0], [1.1, 0.0, -0.75, 0.0]] * 6)
    chair = np.array([[0.0, 0.0, 0.6, np.pi]] * 10) + np.c_[rng.normal(0, 0.02, (10, 3)), np.zeros(10)]
    r, a = rng.uniform(1.5, 1.5 + 2.0 * LOOSE_SPREAD, 30), rng.uniform(0, 2 * np.pi, 30)
    desk_anywhere = np.c_[r * np.cos(a), np.zeros(30), r * np.sin(a), rng.uniform(-np.pi, np.pi, 30)]
    templates = {("cat:bed", "cat:nightstand"): (ns_side, np.zeros(12, dtype=int)),
                 ("cat:desk", "cat:chair"): (chair, np.zeros(10, dtype=int)),
                 ("cat:bed", "cat:desk"): (desk_anywhere, np.zeros(30, dtype=int))}
    sizes = {"cat:bed": (1.6, 0.5, 2.0), "cat:nightstand": (0.4, 0.5, 0.4), "cat:desk": (1.2, 0.75, 0.6),
             "cat:chair": (0.5, 0.9, 0.5)}
    pr = _handmade(list(templates), templates, sizes)
    pr.corpus_ = "handmade"
    return pr


def test_a_loose_relation_ties_no_groups_together_unless_asked():
    pr = _loose_priors()
    groups = {}
    for loose in (False, True):
        arr = Arranger(pr, loose_relations=loose)
        res = arr.arrange(_room(), arr.resolve(["bed", "nightstand", "desk", "chair"]), seed=0)
        g = [o.extra["group"] for o in res.room.objects]
        assert g[0] == g[1] and g[2] == g[3]  # the nightstand with its bed, the chair with its desk
        groups[loose] = g
        assert not res.report.overlaps
    assert groups[False][0] != groups[False][2]  # the bed's loose relation to the desk cut: two groups
    assert groups[True][0] == groups[True][2]  # kept (plain connected components): one


def test_cli_arrange_loose_relations(tmp_path):
    pdir = _loose_priors().save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]]}))
    base = ["arrange", str(room), "bed", "nightstand", "desk", "chair", "--priors", str(pdir), "--index",
            str(tmp_path / "noindex")]
    groups = {}
    for flag in ([], ["--loose-relations"]):
        out = tmp_path / f"{len(flag)}.json"
        res = CliRunner().invoke(app, base + flag + ["--out", str(out)])
        assert res.exit_code == 0, res.output
        groups[bool(flag)] = {o["group"] for o in json.loads(out.read_text())["arrangement"]["objects"]}
    assert len(groups[False]) == 2 and len(groups[True]) == 1


def test_a_ceiling_light_whose_top_stays_under_the_ceiling_hangs_on_a_wall():
    """A wall uplight or a spotlight labelled "ceiling light", with a catalogue height of its own whose top
    stays well under the ceiling, hangs on a wall; a pendant lamp reaching the ceiling hangs from it."""
    from types import SimpleNamespace

    from synthesis.online.mounting import CEILING_REACH, wall_hung

    room = _room()
    light = lambda elevation, height: SimpleNamespace(label="ceiling light", elevation=elevation,  # noqa: E731
                                                      size=np.array([0.3, height, 0.2]))
    assert wall_hung(light(1.65, 0.26), room)  # top 1.91 m under a 2.5 m ceiling
    assert not wall_hung(light(room.height - 0.8, 0.8), room)  # a pendant lamp hanging from the ceiling
    assert not wall_hung(light(room.height - 0.5 - CEILING_REACH / 2, 0.5), room)  # its top within reach of it
    assert not wall_hung(light(0.0, 0.3), room)  # no height of its own: mount_height hangs it from the ceiling
