"""The passes after solving that set pieces as people do: ceiling lights, kitchen runs, desk lamps."""

import dataclasses

import numpy as np

from synthesis.online.arrange import Arranger
from synthesis.online.ceiling import hang_lights, light_spots
from synthesis.online.draw import draw_once, prepare
from synthesis.online.lamps import set_lamps
from synthesis.online.moves import settled
from synthesis.online.runs import RUN_REACH, close_runs
from synthesis.online.seeds import make_rng
from synthesis.online.state import Draw
from synthesis.room import Room

from test_online_groups import _handmade

SQUARE = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
LONG = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 3.0], [0.0, 3.0]])


def test_one_light_hangs_over_the_middle_and_two_share_a_long_room():
    rng = np.random.default_rng(0)
    assert np.allclose(light_spots(SQUARE, 1, rng)[0], [2.0, 2.0], atol=0.06)
    two = light_spots(LONG, 2, np.random.default_rng(1))
    # the halves of the floor at least 0.3 m from the walls: x 0.3-3.0 and 3.0-5.7
    assert np.allclose(sorted(two[:, 0]), [1.65, 4.35], atol=0.06) and np.allclose(two[:, 1], 1.5, atol=0.1)


def _state(priors, room, specs, poses, **options):
    """Setup and a draw of ``specs`` in ``room`` with the floor poses ``poses`` [(x, z, yaw)] set by hand."""
    a = Arranger(priors, **options)
    items = a.resolve(specs)
    setup = prepare(room, items, priors, a.options)
    got = draw_once(room, items, setup, priors, a.options, make_rng(0))
    pos, yaw = got.pos.copy(), got.yaw.copy()
    for k, (x, z, w) in enumerate(poses):
        if x is not None:
            pos[k, 0], pos[k, 2], yaw[k] = x, z, w
    pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return items, setup, got, pos, yaw, rep


def _priors(sizes):
    pr = _handmade([], {}, sizes)
    pr.corpus_ = "handmade"
    return pr


def test_a_ceiling_light_left_near_a_wall_is_hung_over_the_middle_of_the_room():
    room = Room("test/room", SQUARE)
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, ["ceiling light:0.5x0.6x0.5"], [(0.5, 0.5, 0.3)])
    assert setup.ceiling[0] and pos[0, 1] > 1.5  # hung from the ceiling
    p, y, _, moved = hang_lights(room, setup, got, pos, yaw, rep, [it.label for it in items], make_rng(0))
    assert moved == [0] and np.allclose(p[0, [0, 2]], [2.0, 2.0], atol=0.06)
    assert abs(y[0]) < 1e-9 and p[0, 1] == pos[0, 1]  # square, at its height


def test_a_light_hangs_over_a_table_out_in_the_room_but_not_over_one_at_a_wall():
    room = Room("test/room", SQUARE)
    specs = ["ceiling light:0.5x0.6x0.5", "dining table:1.2x0.75x0.9"]
    for table, over in (((1.2, 2.8, 0.0), True), ((2.0, 0.5, 0.0), False)):
        items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs, [(0.5, 0.5, 0.0), table])
        p, _, _, _ = hang_lights(room, setup, got, pos, yaw, rep, [it.label for it in items], make_rng(0))
        at_table = np.allclose(p[0, [0, 2]], table[:2], atol=1e-6)
        assert at_table == over


def test_a_light_hangs_over_open_floor_not_over_the_edge_of_the_bed():
    from synthesis.online.ceiling import FLOOR_CLEAR, SEARCH

    room = Room("test/room", SQUARE)
    specs = ["ceiling light:0.5x0.6x0.5", "bed:1.6x0.5x2.0"]
    # the bed against the wall z = 0, its side edge at x = 2.1: the middle of the floor is over its edge
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs, [(0.5, 0.5, 0.0), (2.9, 1.002, 0.0)])
    p, _, _, moved = hang_lights(room, setup, got, pos, yaw, rep, [it.label for it in items], make_rng(0))
    assert moved == [0]
    gap_x = 2.1 - (p[0, 0] + 0.25)  # the light's footprint to the left of the bed's edge
    assert gap_x >= FLOOR_CLEAR - 1e-6 or p[0, 2] - 0.25 >= 2.002 + FLOOR_CLEAR - 1e-6  # clear of the bed in plan
    assert np.hypot(p[0, 0] - 2.0, p[0, 2] - 2.0) <= SEARCH + 1e-6  # still near the middle


def _cabinets(gap, door=False):
    room = Room("test/room", LONG)
    specs = ["kitchen cabinet:0.6x0.85x0.6", "kitchen cabinet:0.6x0.85x0.6", "kitchen cabinet:0.6x0.85x0.6"]
    # three units on the wall z = 0, facing +z: at the corner x = 0, then gap metres apart each
    xs = [0.3, 0.9 + gap, 1.5 + 2 * gap]
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs, [(x, 0.302, 0.0) for x in xs])
    return room, items, setup, got, pos, yaw, rep


def test_kitchen_units_along_one_wall_are_pushed_side_by_side_into_the_corner():
    room, items, setup, got, pos, yaw, rep = _cabinets(0.25)
    p, _, _, moved = close_runs(room, setup, got, pos, yaw, rep, [it.label for it in items])
    assert sorted(moved) == [1, 2]
    assert np.allclose(np.sort(p[:, 0]), [0.3, 0.902, 1.504], atol=0.005)
    assert np.allclose(p[:, 2], pos[:, 2])  # along the wall only


def test_units_too_far_apart_are_left_where_they_are():
    room, items, setup, got, pos, yaw, rep = _cabinets(RUN_REACH + 0.1)
    p, _, _, moved = close_runs(room, setup, got, pos, yaw, rep, [it.label for it in items])
    assert moved == [] and np.allclose(p, pos)


def test_a_unit_that_cannot_go_the_whole_way_slides_up_to_what_stands_there():
    room = Room("test/room", LONG)
    specs = ["kitchen cabinet:0.6x0.85x0.6", "kitchen cabinet:0.6x0.85x0.6", "dresser:0.3x0.9x0.5"]
    # on the wall z = 0: a dresser in the corner x = 0 (to x = 0.3), a unit from x = 0.55, another from 1.4
    poses = [(0.85, 0.302, 0.0), (1.7, 0.302, 0.0), (0.15, 0.252, 0.0)]
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs, poses)
    p, _, _, moved = close_runs(room, setup, got, pos, yaw, rep, [it.label for it in items])
    assert sorted(moved) == [0, 1]  # the dresser is no run unit
    assert 0.3 < p[0, 0] - 0.3 < 0.34  # up to the dresser's side, not into it (a sixteenth of the way short at most)
    assert abs((p[1, 0] - 0.3) - (p[0, 0] + 0.3)) < 0.01  # and the next up to it


def test_a_lone_unit_near_a_corner_goes_into_it():
    room = Room("test/room", LONG)
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, ["fridge:0.6x1.8x0.6"], [(0.5, 0.302, 0.0)])
    p, _, _, moved = close_runs(room, setup, got, pos, yaw, rep, [it.label for it in items])
    assert moved == [0] and abs(p[0, 0] - 0.302) < 0.005


def _lamp_on_nightstand(bed_side: float):
    """A nightstand on the wall z = 0 (facing +z) with a desk lamp on it, a bed beside it on ``bed_side``."""
    room = Room("test/room", SQUARE)
    specs = ["nightstand:0.5x0.5x0.45", "desk lamp:0.15x0.45x0.2", "bed:1.6x0.5x2.0"]
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs,
                                              [(2.0, 0.227, 0.0), (None, None, None), (2.0 + bed_side * 1.1, 1.002, 0.0)])
    pos[1, [0, 2]], yaw[1], pos[1, 1] = [2.05, 0.3], 0.0, 0.5  # on the nightstand's top, out at its front
    heights = got.heights.copy()
    heights[1] = 0.5
    got = Draw(**{**got.__dict__, "supports": [(1, 0)], "heights": heights})
    return room, items, setup, got, pos, yaw, rep


def test_a_desk_lamp_goes_to_the_back_of_its_top_turned_toward_the_bed():
    for side in (1.0, -1.0):
        room, items, setup, got, pos, yaw, rep = _lamp_on_nightstand(side)
        p, y, _, moved = set_lamps(room, setup, got, pos, yaw, rep, [it.label for it in items])
        assert moved == [1]
        front = np.array([np.sin(y[1]), np.cos(y[1])])
        assert p[1, 2] < 0.3 and front[1] > 0.45 and np.sign(front[0]) == side  # back of the top, toward the bed
        assert 0.0 < p[1, 2] - 0.1 < 0.2  # on the top, which spans z 0.002-0.452


def test_a_desk_lamp_on_a_table_goes_to_the_edge_the_table_has_at_a_wall():
    room = Room("test/room", SQUARE)
    specs = ["dining table:1.2x0.75x0.8", "desk lamp:0.15x0.45x0.2"]
    # the table end-on to the wall x = 0: its back (z = 1.6) 1.6 m from a wall, its end x = 0.002 on one
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs, [(0.602, 2.0, 0.0), (None, None, None)])
    pos[1, [0, 2]], yaw[1], pos[1, 1] = [0.6, 2.2], 0.0, 0.75  # on the table's top, out in its middle
    heights = got.heights.copy()
    heights[1] = 0.75
    got = Draw(**{**got.__dict__, "supports": [(1, 0)], "heights": heights})
    p, y, _, moved = set_lamps(room, setup, got, pos, yaw, rep, [it.label for it in items])
    assert moved == [1]
    front = np.array([np.sin(y[1]), np.cos(y[1])])
    assert 0.0 < p[1, 0] - 0.002 < 0.3 and front[0] > 0.45  # at the wall end, turned into the room
    assert 1.4 < p[1, 2] < 2.6  # still on the top
    tall = dataclasses.replace(items[0], label="dresser")
    _, _, _, moved = set_lamps(room, setup, got, pos, yaw, rep, [tall.label, items[1].label])
    assert moved == []  # the test above can fail: a dresser's back (out in the room here) is its only back


def test_the_finishing_passes_can_be_switched_off():
    a = Arranger(_priors({}), lights=False, runs=False, lamps=False)
    assert not (a.options.lights or a.options.runs or a.options.lamps)
    room = Room("test/room", SQUARE)
    on = Arranger(_priors({})).arrange(room, Arranger(_priors({})).resolve(["ceiling light:0.5x0.6x0.5"]), seed=0)
    off = a.arrange(room, a.resolve(["ceiling light:0.5x0.6x0.5"]), seed=0)
    assert np.allclose(on.positions[0, [0, 2]], [2.0, 2.0], atol=0.06)
    assert not np.allclose(off.positions[0, [0, 2]], [2.0, 2.0], atol=0.3)  # placed 1 m from a wall without it


def test_a_chair_left_a_few_degrees_off_square_is_turned_square_but_not_one_set_at_an_angle():
    from synthesis.online.wallmoves import SNAP_ANGLE, square_up

    room = Room("test/room", SQUARE)
    specs = ["chair:0.45x0.9x0.45", "chair:0.45x0.9x0.45"]
    tilt = [np.radians(3.0), SNAP_ANGLE + np.radians(20.0)]
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs, [(1.0, 2.0, tilt[0]), (3.0, 2.0, tilt[1])])
    p, y, _, moved = square_up(room, setup, got, pos, yaw, rep)
    assert moved == [0] and abs(y[0]) < 1e-9 and abs(y[1] - tilt[1]) < 1e-9
    assert np.allclose(p[:, [0, 2]], pos[:, [0, 2]])  # turned where it stands


def test_lamps_in_rooms_of_one_seed_are_not_all_turned_alike():
    from synthesis.online.lamps import TURNS
    from synthesis.online.seeds import floor_key

    assert floor_key(SQUARE) == floor_key(SQUARE.copy()) and floor_key(SQUARE) != floor_key(LONG)
    turns = set()
    for shift in range(8):  # eight rooms, each a nightstand and its lamp, all arranged with seed 0
        room, items, setup, got, pos, yaw, rep = _lamp_on_nightstand(1.0)
        floor = SQUARE + [[0.0, 0.0], [0.01 * shift, 0.0], [0.01 * shift, 0.0], [0.0, 0.0]]
        rng = make_rng([0, 8, floor_key(floor)])
        _, y, _, moved = set_lamps(room, setup, got, pos, yaw, rep, [it.label for it in items], settle=False, rng=rng)
        assert moved == [1]
        turns.add(round(float(np.degrees(abs(y[1] - yaw[0]))), 3))
    assert turns <= set(np.round(np.degrees(TURNS), 3)) and len(turns) >= 2


def test_an_armchair_turns_toward_its_group_or_into_the_room():
    from synthesis.online.angles import MAX_TURN, turn_armchairs

    room = Room("test/room", SQUARE)
    # alone in a corner, facing along the wall x = 0: turned toward the middle of the floor, 45 degrees
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, ["armchair:0.8x0.9x0.8"], [(0.7, 0.7, 0.0)])
    p, y, _, moved = turn_armchairs(room, setup, got, pos, yaw, rep, [it.label for it in items])
    assert moved == [0] and abs(np.degrees(y[0]) - 45.0) < 1e-6 and np.allclose(p[0], pos[0])
    # beside a sofa and its coffee table, facing the table's end square: turned to face them both
    specs = ["sofa:2.0x0.8x0.9", "coffee table:1.0x0.45x0.6", "armchair:0.8x0.9x0.8"]
    items, setup, got, pos, yaw, rep = _state(_priors({}), room, specs,
                                              [(2.0, 0.452, 0.0), (2.0, 1.6, 0.0), (3.4, 1.6, -np.pi / 2)])
    got = Draw(**{**got.__dict__, "group_of": np.zeros(3, dtype=int)})
    p, y, _, moved = turn_armchairs(room, setup, got, pos, yaw, rep, [it.label for it in items])
    front = np.array([np.sin(y[2]), np.cos(y[2])])
    to = np.array([2.0, (0.452 + 1.6) / 2]) - p[2, [0, 2]]
    assert moved == [2] and abs(y[2] - yaw[2]) <= MAX_TURN + 1e-9
    assert front @ to / np.linalg.norm(to) > np.cos(np.radians(1.0))  # it was 22 degrees off them
    a = Arranger(_priors({}), armchairs=False)
    assert not a.options.armchairs
