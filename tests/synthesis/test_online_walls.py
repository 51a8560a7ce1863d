"""Furniture that stands against a wall by its own label, whatever class its wall prior is borrowed from."""

import dataclasses

import numpy as np
import pytest

from synthesis.online.arrange import Arranger
from synthesis.online.placement import WALL_LABELS, back_gaps, labelled_wall_prior, stands_against_wall
from synthesis.room import Room

from test_online_groups import _handmade

#: a class the corpus stands 1.5 m out in the room (iTHOR's fridge, 47 % against a wall, is the real case)
FREE = {"n": 20, "against_wall": 0.2, "hung": 0.0, "on_top": 0.0,
        "distance": {"values": [1.5], "weights": [1.0]}, "gap": {"values": [1.2], "weights": [1.0]},
        "orientation": {"values": [1.0], "weights": [1.0]}}


def test_labelled_wall_prior_stands_wall_labels_against_a_wall():
    got = labelled_wall_prior(FREE, "dishwasher")
    assert stands_against_wall(got) and got["by_label"] is True
    assert not {"distance", "orientation"} & set(got)  # the free-standing draws are not the wall ones
    assert got["gap"] == {"values": [0.002], "weights": [1.0]}  # flush: inside the room by a hung piece's gap
    assert got["hung"] == 0.0 and got["n"] == 20 and got["free"] is FREE  # drawn from too where no wall pose is clear
    assert FREE["against_wall"] == 0.2  # the priors' own dict is not changed
    assert labelled_wall_prior(FREE, "chair") is FREE  # not a wall label: as it is
    walled = dict(FREE, against_wall=0.9)
    assert labelled_wall_prior(walled, "chair") is walled
    assert labelled_wall_prior(None, "dishwasher") is None  # no prior: against a wall already
    assert {"bed", "wardrobe", "fridge", "dishwasher", "toilet", "bookcase", "nightstand"} <= WALL_LABELS
    assert "chair" not in WALL_LABELS and "sofa" not in WALL_LABELS


def test_a_wall_label_standing_against_a_wall_draws_only_the_gaps_at_a_wall():
    mixed = dict(FREE, against_wall=0.7, gap={"values": [0.0, 0.04, 0.6, 1.3], "weights": [3.0, 1.0, 1.0, 1.0]})
    got = labelled_wall_prior(mixed, "bed")
    assert got["gap"]["values"] == [0.0, 0.04] and got["gap"]["weights"] == [3.0, 1.0]
    assert got["orientation"] is mixed["orientation"] and got["distance"] is mixed["distance"]  # its own draws
    assert "by_label" not in got and len(mixed["gap"]["values"]) == 4  # the priors' own dict is not changed
    off = dict(mixed, gap={"values": [0.5, 1.3], "weights": [1.0, 1.0]})
    assert labelled_wall_prior(off, "bed")["gap"]["values"] == [0.002]  # no gap at a wall among them: flush
    import shapely

    from synthesis.online.placement import sample_wall_poses
    from synthesis.room import box_corners

    room = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]])
    size = np.array([1.6, 0.5, 2.0])
    for prior, widest in ((got, 0.04), (mixed, 1.3)):
        poses = sample_wall_poses(prior, room, size, 300, np.random.default_rng(0))
        pos = np.column_stack([poses.positions[:, 0], np.zeros(len(poses.yaws)), poses.positions[:, 1]])
        boxes = shapely.polygons(box_corners(pos, poses.yaws, np.broadcast_to(size, (len(pos), 3))))
        gap = shapely.distance(boxes, shapely.LinearRing(room))
        assert gap.max() == pytest.approx(widest, abs=0.02)  # the wall label: never farther than its gaps at a wall


def _priors():
    pr = _handmade([], {}, {"cat:fridge": (0.6, 0.85, 0.6)})
    pr.corpus_ = "handmade"
    pr.walls_ = {"cat:fridge": dict(FREE)}
    return pr


def _gaps(wall_labels: bool, label: str) -> np.ndarray:
    """The back gaps of a 0.6 m piece labelled ``label`` borrowing the free-standing class, over 6 seeds."""
    a = Arranger(_priors(), wall_labels=wall_labels)
    item = dataclasses.replace(a.resolve(["fridge:0.6x0.85x0.6"])[0], label=label)
    assert item.key == "cat:fridge"
    room = Room("test/room", np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]))
    out = []
    for seed in range(6):
        o = a.arrange(room, [item], seed=seed).room.objects[0]
        out.append(back_gaps(np.array([[o.position[0], o.position[2]]]), np.array([o.yaw]), o.size[2], room.floor)[0])
    return np.array(out)


def test_a_dishwasher_borrowing_a_free_standing_class_stands_at_a_wall():
    assert _gaps(True, "dishwasher").max() < 0.05


def test_a_chair_at_no_table_stands_at_a_wall():
    assert _gaps(True, "chair").max() < 0.05  # alone in its group: against a wall, as the homes' spare chairs


@pytest.mark.parametrize("case", [(False, "dishwasher"), (True, "other"), (False, "chair")])
def test_without_the_label_rule_it_stands_out_in_the_room(case):
    # the test above can fail: the borrowed prior alone (or a label not in WALL_LABELS) puts it 1.2 m out
    assert _gaps(*case).min() > 0.5


#: a class the corpus stands against a wall 15 cm off it (a drawn gap the solver leaves as it is)
OFF = {"n": 20, "against_wall": 0.9, "hung": 0.0, "on_top": 0.0,
       "distance": {"values": [0.45], "weights": [1.0]}, "gap": {"values": [0.15], "weights": [1.0]},
       "orientation": {"values": [0.0], "weights": [1.0]}}


def _flush_gaps(flush: bool) -> tuple:
    """Back gaps and yaws off square of a 0.8 x 0.6 m dresser of a class drawn 15 cm off its wall, 6 seeds."""
    pr = _handmade([], {}, {"cat:dresser": (0.8, 0.9, 0.6)})
    pr.corpus_ = "handmade"
    pr.walls_ = {"cat:dresser": dict(OFF)}
    a = Arranger(pr, flush=flush, wall_labels=False)  # the drawn gap as the prior gives it (a wall label: at its wall)
    item = a.resolve(["dresser:0.8x0.9x0.6"])[0]
    room = Room("test/room", np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]))
    gaps, off = [], []
    for seed in range(6):
        o = a.arrange(room, [item], seed=seed).room.objects[0]
        gaps.append(back_gaps(np.array([[o.position[0], o.position[2]]]), np.array([o.yaw]), o.size[2], room.floor)[0])
        off.append(abs((o.yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4))
    return np.array(gaps), np.array(off)


def test_a_piece_left_off_its_wall_is_pushed_flush_and_square():
    gaps, off = _flush_gaps(True)
    assert gaps.max() < 0.01 and off.max() < 1e-6


def test_without_the_push_it_stays_where_the_draw_put_it():
    gaps, _ = _flush_gaps(False)
    assert gaps.min() > 0.1  # the test above can fail


@pytest.mark.parametrize("spec", ["nope/chair.obj", "models/my sofa.glb", "sofa.GLB", "C:\\models\\bed.fbx"])
def test_a_mesh_path_that_does_not_exist_is_an_error_naming_it_not_a_box(spec):
    from synthesis.errors import SynthesisError

    a = Arranger(_priors())
    with pytest.raises(SynthesisError) as exc:
        a.resolve([spec])
    assert repr(spec) in str(exc.value) and "no such file" in str(exc.value)


def test_labels_and_sized_boxes_are_still_boxes():
    a = Arranger(_priors())
    got = a.resolve(["fridge:0.6x0.85x0.6", "tv/stand:1.2x0.5x0.4"])
    assert [it.asset_key for it in got] == ["box:fridge", "box:tv/stand"]
    with pytest.raises(Exception) as exc:  # a label without a size is read as a box (its size is what fails here)
        a.resolve(["wardrobe"])
    assert "no such file" not in str(exc.value) and "typical size" in str(exc.value)


def test_a_group_whose_anchor_stands_free_is_laid_out_from_its_wall_label():
    from types import SimpleNamespace

    from synthesis.online.draw import wall_anchor

    free, walled = dict(FREE, against_wall=0.3), dict(FREE, against_wall=0.9)
    setup = SimpleNamespace(walls=[free, walled, walled, free], mount=np.array([0.0, 0.0, 0.0, 0.0]),
                            hung=np.zeros(4, dtype=bool),
                            sizes=np.array([[2.0, 0.8, 0.9], [1.2, 0.7, 0.45], [1.6, 0.7, 0.5], [0.5, 0.9, 0.5]]))
    labels = ["sofa", "dresser", "tv unit", "chair"]
    assert wall_anchor(0, [0, 1, 2, 3], setup, labels) == 2  # the larger of the sofa's wall-label partners
    assert wall_anchor(0, [0, 3], setup, labels) == 0  # none: the sofa
    assert wall_anchor(1, [0, 1, 2, 3], setup, labels) == 1  # an anchor standing at a wall stays
    setup.hung[2] = True
    assert wall_anchor(0, [0, 1, 2, 3], setup, labels) == 1  # a hung piece is no anchor on the floor


def test_snap_to_walls_sets_the_back_on_the_nearest_wall_facing_the_room():
    from synthesis.online.wallsnap import WALL_GAP, snap_to_walls

    room = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]])
    sizes = np.array([[1.0, 0.8, 0.5], [1.0, 0.8, 0.5], [0.5, 0.6, 0.4]])
    xz = np.array([[2.5, 1.2],  # 1.2 m from the wall z=0, facing anywhere: onto it, facing +z
                   [0.2, 2.0],  # in the wall x=0: its centre kept along the wall, the back flush
                   [4.9, 3.9]])  # in a corner, facing -x: the wall x=5 (within WALL_CHOICE of the nearest, its heading)
    yaws = np.array([2.0, 0.3, -np.pi / 2])
    pos, yaw, walls, moved = snap_to_walls(xz, yaws, sizes, room)
    assert np.allclose(pos[0], [2.5, 0.25 + WALL_GAP]) and yaw[0] == pytest.approx(0.0) and walls[0] == 0
    assert np.allclose(pos[1], [0.25 + WALL_GAP, 2.0]) and yaw[1] == pytest.approx(np.pi / 2)
    assert walls[2] == 1 and yaw[2] == pytest.approx(-np.pi / 2)
    assert np.allclose(pos[2], [5.0 - 0.2 - WALL_GAP, 4.0 - 0.25])  # its width kept on that wall, off the corner
    assert moved[0] == pytest.approx(np.hypot(0.0, 1.2 - 0.25 - WALL_GAP))
    back = back_gaps(pos, yaw, sizes[:, 2], room)
    assert np.allclose(back, WALL_GAP)


def _member_gaps(wall_labels: bool) -> np.ndarray:
    """Back gaps of a dresser whose one template sample stands it 2 m before a 2 m wide bed, over 6 seeds."""
    bed, dresser = "cat:bed", "cat:dresser"
    pr = _handmade([(bed, dresser)], {(bed, dresser): (np.array([[0.0, 0.0, 2.2, 0.0]]), np.array([0]))},
                   {bed: (1.6, 0.5, 2.0), dresser: (1.0, 0.8, 0.5)})
    pr.corpus_ = "handmade"
    a = Arranger(pr, wall_labels=wall_labels)
    items = a.resolve(["bed:1.6x0.5x2.0", "dresser:1.0x0.8x0.5"])
    room = Room("test/room", np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0], [0.0, 5.0]]))
    out = []
    for seed in range(6):
        arr = a.arrange(room, items, seed=seed)
        assert not arr.report.overlaps
        o = next(o for o in arr.room.objects if o.category == "dresser")
        out.append(back_gaps(np.array([[o.position[0], o.position[2]]]), np.array([o.yaw]), o.size[2], room.floor)[0])
    return np.array(out)


def test_a_group_member_of_a_wall_label_stands_at_a_wall_not_where_its_template_leaves_it():
    assert _member_gaps(True).max() < 0.02


def test_without_the_label_rule_the_member_stands_where_its_template_puts_it():
    assert _member_gaps(False).min() > 0.3  # the test above can fail: 2.2 m before the bed's centre, out on the floor


def test_a_plant_side_on_to_its_wall_is_pushed_onto_it_keeping_its_turn():
    from synthesis.online.draw import draw_once, prepare
    from synthesis.online.moves import settled
    from synthesis.online.seeds import make_rng
    from synthesis.online.wallmoves import flush

    pr = _handmade([], {}, {"cat:plant": (0.6, 1.0, 0.4)})
    pr.corpus_ = "handmade"
    pr.walls_ = {"cat:plant": dict(OFF)}
    a = Arranger(pr)
    items = a.resolve(["plant:0.6x1.0x0.4"])
    room = Room("test/room", np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]))
    setup = prepare(room, items, pr, a.options)
    got = draw_once(room, items, setup, pr, a.options, make_rng(0))
    pos, yaw = got.pos.copy(), got.yaw.copy()
    pos[0, [0, 2]], yaw[0] = (2.0, 0.45), np.pi / 2  # its box 15 cm off the wall z = 0 (0.6 m across it), side-on to it
    pos, yaw, rep = settled(room, setup, got, pos, yaw)
    _, _, _, moved = flush(room, setup, got, pos, yaw, rep)
    assert moved == []  # the test below can fail: its back is toward no wall within reach
    p, y, _, moved = flush(room, setup, got, pos, yaw, rep, labels=["plant"])
    assert moved == [0] and p[0, 2] == pytest.approx(0.3 + 0.002, abs=1e-6) and p[0, 0] == pytest.approx(2.0)
    assert y[0] == pytest.approx(np.pi / 2, abs=1e-9)  # turned as it was: a plant has no front


def test_edge_gaps_measure_a_table_at_a_wall_by_any_of_its_sides():
    from synthesis.online.placement import edge_gaps

    room = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]])
    size = np.array([2.0, 0.75, 1.0])  # 2 m wide (local x), 1 m deep
    # along the wall z = 0 facing in (yaw 0: front +z, back on the wall), then end on (yaw pi/2: its width
    # runs across the room, one end on the wall), then out in the room
    pos = np.array([[2.5, 0.5], [2.5, 1.0], [2.5, 2.0]])
    yaw = np.array([0.0, np.pi / 2, 0.0])
    np.testing.assert_allclose(edge_gaps(pos, yaw, size, room), [0.0, 0.0, 1.5], atol=1e-9)
    # a back is only a back: end on, the back edge's middle is a metre from that wall
    back = back_gaps(pos, yaw, size[2], room)
    assert back[1] > 0.4 and back[0] == pytest.approx(0.0, abs=1e-9)


def test_a_table_at_a_wall_stands_end_on_as_its_draw_says():
    """A wall-standing table drawn end on to its wall costs nothing there (any_side); a piece with a back
    drawn so pays its back's distance (the least near a corner, its back toward the other wall)."""
    from synthesis.online.placement import place_group
    from synthesis.online.proxy import box_proxy

    room = Room("test/empty", np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]]))
    sizes = np.array([[2.0, 0.75, 1.0]])
    proxies = [box_proxy(s) for s in sizes]
    end_on = {"n": 20, "against_wall": 0.9, "hung": 0.0, "on_top": 0.0, "gap": {"values": [0.0], "weights": [1.0]},
              "orientation": {"values": [np.pi / 2], "weights": [1.0]}}
    costs = {}
    for any_side in (False, True):
        _, _, costs[any_side] = place_group([0], np.zeros((1, 4)), end_on, proxies, sizes, room, [], [],
                                            np.random.default_rng(0), any_side=any_side)
    assert costs[True] == pytest.approx(0.0, abs=1e-6)
    assert costs[False] > 0.005  # the back edge off every wall, weighed


def test_the_side_term_pulls_into_corners_not_beside_placed_furniture():
    from synthesis.online.placement import side_gaps

    room = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]])
    pos, yaw = np.array([[3.0, 0.3], [0.5, 0.3], [4.7, 2.0]]), np.array([0.0, 0.0, np.pi / 2])
    # mid-wall (its sides 0.3 m from the back wall), in the corner, and turned, its sides 0.3 m from the east wall
    np.testing.assert_allclose(side_gaps(pos, yaw, 1.0, room), [0.3, 0.0, 0.3], atol=1e-9)
