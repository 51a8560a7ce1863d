"""Access zones: the floor before a wardrobe, a cooker, a toilet kept free of other groups' furniture."""

import numpy as np
import pytest
import shapely

from synthesis.online.access import ACCESS_DEPTH, access_depths, front_zones, zone_intrusion
from synthesis.online.arrange import Arranger
from synthesis.room import Room, box_corners

from test_online_groups import _handmade


def test_front_zones_lie_before_the_front_edge():
    z = front_zones(np.zeros(3), 0.0, np.array([1.0, 2.0, 0.6]), 0.5)
    assert z.shape == (4, 2)
    np.testing.assert_allclose(z.min(axis=0), [-0.5, 0.3], atol=1e-12)  # yaw 0 faces +z
    np.testing.assert_allclose(z.max(axis=0), [0.5, 0.8], atol=1e-12)
    z = front_zones(np.array([[1.0, 0.0, 2.0]]), np.array([np.pi / 2]), np.array([[1.0, 2.0, 0.6]]), np.array([0.5]))
    np.testing.assert_allclose(z[0].min(axis=0), [1.3, 1.5], atol=1e-12)  # a quarter turn faces +x
    np.testing.assert_allclose(z[0].max(axis=0), [1.8, 2.5], atol=1e-12)
    assert shapely.Polygon(z[0]).exterior.is_ccw == shapely.Polygon(box_corners(np.zeros(3), 0.0, np.ones(3))).exterior.is_ccw


def test_access_depths_by_label_for_floor_pieces_and_radiators():
    got = access_depths(["wardrobe", "plant", "toilet", "wardrobe", "bed"], [True, True, True, False, True])
    np.testing.assert_allclose(got, [ACCESS_DEPTH["wardrobe"], 0.0, ACCESS_DEPTH["toilet"], 0.0, ACCESS_DEPTH["bed"]])
    assert ACCESS_DEPTH["bed"] > 0.0
    # a radiator hung on its wall keeps the floor before it free too; a painting does not
    got = access_depths(["radiator", "painting"], [False, False])
    np.testing.assert_allclose(got, [ACCESS_DEPTH["radiator"], 0.0])
    assert ACCESS_DEPTH["radiator"] > 0.0


def _one(pos, yaw, size):
    """One candidate, one member: quads (1, 1, 4, 2), bottoms and tops (1, 1)."""
    pos = np.asarray(pos, dtype=float)
    return box_corners(pos, yaw, size)[None, None], np.array([[pos[1]]]), np.array([[pos[1] + size[1]]])


def test_zone_intrusion_counts_depth_taken_both_ways_and_walls():
    size = np.array([1.0, 2.0, 0.6])
    zone = front_zones(np.zeros(3), 0.0, size, 0.5)  # x -0.5..0.5, z 0.3..0.8
    placed_zone = [(0.05, 1.0, zone, 1.0)]
    # a 1 m wide box reaching 0.2 m into the zone: 0.2 m of its depth taken
    quads, y0, y1 = _one([0.0, 0.0, 0.8 + 0.5 - 0.2], 0.0, np.array([1.0, 0.7, 1.0]))
    np.testing.assert_allclose(zone_intrusion(quads, y0, y1, None, np.zeros(1), placed_zone), [0.2], atol=1e-9)
    # hung above the zone: nothing taken
    quads_hi, y0_hi, y1_hi = _one([0.0, 1.5, 1.1], 0.0, np.array([1.0, 0.7, 1.0]))
    assert zone_intrusion(quads_hi, y0_hi, y1_hi, None, np.zeros(1), placed_zone)[0] == 0.0
    # the other way: the member's own zone holds a placed box
    own_q, oy0, oy1 = _one([0.0, 0.0, 0.0], 0.0, size)
    boxes = (box_corners(np.array([[0.0, 0.0, 1.1]]), np.zeros(1), np.array([[1.0, 0.7, 1.0]])), np.zeros(1), np.array([0.7]))
    got = zone_intrusion(own_q, oy0, oy1, zone[None, None], np.array([1.0]), (), boxes)
    np.testing.assert_allclose(got, [0.2], atol=1e-9)
    # and the walls: a floor ending 0.1 m before the zone's far side
    floor = np.array([[-3.0, -3.0], [3.0, -3.0], [3.0, 0.7], [-3.0, 0.7]])
    got = zone_intrusion(own_q, oy0, oy1, zone[None, None], np.array([1.0]), floor=floor)
    np.testing.assert_allclose(got, [0.1], atol=1e-9)


def _bedroom_priors():
    sizes = {"cat:bed": (1.6, 0.5, 2.0), "cat:wardrobe": (1.2, 2.0, 0.6)}
    pr = _handmade([], {}, sizes)
    pr.corpus_ = "handmade"
    return pr


def _small_bedroom(width=2.7):
    return Room("test/bedroom", np.array([[0.0, 0.0], [width, 0.0], [width, 3.0], [0.0, 3.0]]))


def _blocked(arr) -> float:
    """Share of the wardrobe's 0.6 m access zone taken by the bed or lying out of the room."""
    objs = {o.category: o for o in arr.room.objects}
    w = objs["wardrobe"]
    zone = shapely.Polygon(front_zones(np.asarray(w.position), w.yaw, np.asarray(w.size), 0.6))
    bed = shapely.Polygon(objs["bed"].footprint())
    floor = shapely.Polygon(arr.room.floor)
    return (zone.intersection(bed).area + zone.difference(floor).area) / zone.area


@pytest.mark.parametrize("seed", range(6))
def test_a_wardrobe_is_placed_where_its_doors_can_open(seed):
    # a small bedroom, 2.7 x 3.0 m (48 % of its floor under the two footprints): the bed, placed first (the larger group), leaves wall for the wardrobe
    # both where its front faces the bed (or a wall) and where it faces the open floor
    a = Arranger(_bedroom_priors())
    arr = a.arrange(_small_bedroom(), a.resolve(["bed:1.6x0.5x2.0", "wardrobe:1.2x2.0x0.6"]), seed=seed)
    assert not arr.report.overlaps
    assert _blocked(arr) <= 0.1


def test_without_access_zones_some_wardrobe_faces_the_bed():
    # the test above can fail: without the zones the same draws leave some wardrobe facing the bed
    a = Arranger(_bedroom_priors(), access=False)
    items = a.resolve(["bed:1.6x0.5x2.0", "wardrobe:1.2x2.0x0.6"])
    assert max(_blocked(a.arrange(_small_bedroom(), items, seed=s)) for s in range(6)) > 0.3


def test_a_crowded_room_keeps_no_zones():
    # 2.6 x 3.0 m: the footprints cover more than ACCESS_SHARE of the floor; arranged as without zones
    from synthesis.online.draw import ACCESS_SHARE

    room = _small_bedroom(2.6)
    assert (1.6 * 2.0 + 1.2 * 0.6) / room.area > ACCESS_SHARE
    got = []
    for access in (True, False):
        a = Arranger(_bedroom_priors(), access=access)
        arr = a.arrange(room, a.resolve(["bed:1.6x0.5x2.0", "wardrobe:1.2x2.0x0.6"]), seed=0)
        got.append((arr.positions, arr.yaws))
    np.testing.assert_array_equal(got[0][0], got[1][0])
    np.testing.assert_array_equal(got[0][1], got[1][1])


def test_cli_arrange_no_access(tmp_path):
    import json

    from typer.testing import CliRunner

    from synthesis.cli import app

    pdir = _bedroom_priors().save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": _small_bedroom().floor.tolist()}))
    base = ["arrange", str(room), "bed:1.6x0.5x2.0", "wardrobe:1.2x2.0x0.6", "--priors", str(pdir), "--index",
            str(tmp_path / "noindex")]
    worst, said = {}, {}
    for flag in ([], ["--no-access"]):
        shares, said[bool(flag)] = [], []
        for seed in range(6):
            out = tmp_path / f"{len(flag)}_{seed}.json"
            res = CliRunner().invoke(app, base + flag + ["--seed", str(seed), "--out", str(out)])
            assert res.exit_code == 0, res.output
            said[bool(flag)].append("front of wardrobe:1.2x2.0x0.6 (item 1)" in res.output and "taken by" in res.output)
            objs = {o["label"]: o for o in json.loads(out.read_text())["arrangement"]["objects"]}
            w, b = objs["wardrobe"], objs["bed"]
            zone = shapely.Polygon(front_zones(np.asarray(w["position"]), w["yaw"], np.asarray(w["size"]), 0.6))
            bed = shapely.Polygon(box_corners(np.asarray(b["position"]), b["yaw"], np.asarray(b["size"])))
            floor = shapely.Polygon(_small_bedroom().floor)
            shares.append((zone.intersection(bed).area + zone.difference(floor).area) / zone.area)
        worst[bool(flag)] = max(shares)
    assert worst[False] <= 0.1 and worst[True] > 0.3, worst
    assert any(said[True]) and not any(said[False])  # the summary names a blocked front, only where there is one


def test_front_report_says_what_takes_a_zone():
    from synthesis.online.access import front_report

    pos = np.array([[0.0, 0.0, 0.3], [0.0, 0.0, 1.4], [0.0, 0.0, 3.0], [2.0, 0.0, 0.25]])
    sizes = np.array([[1.0, 2.0, 0.6], [1.0, 0.5, 1.0], [1.0, 0.5, 1.0], [0.5, 0.9, 0.5]])
    floor = np.array([[-3.0, 0.0], [3.0, 0.0], [3.0, 4.0], [-3.0, 4.0]])
    # a wardrobe facing +z with a bed reaching 0.3 m into its 0.6 m zone; a dresser (object 3) facing the wall
    got = front_report(pos, np.array([0.0, 0.0, 0.0, np.pi]), sizes, np.array([0.6, 0.0, 0.0, 0.5]),
                       np.array([0, 1, 2, 3]), np.full(4, -1), floor)
    assert [f["object"] for f in got] == [0, 3]
    assert got[0]["by"] == [1] and not got[0]["wall"] and got[0]["blocked"]
    np.testing.assert_allclose(got[0]["taken"], 0.5, atol=1e-3)
    assert got[1]["by"] == [] and got[1]["wall"] and got[1]["taken"] == pytest.approx(1.0, abs=1e-3)
    # the same bed in the wardrobe's own group (laid out by a template) does not count
    same = front_report(pos, np.zeros(4), sizes, np.array([0.6, 0.0, 0.0, 0.0]), np.array([0, 0, 2, 3]), np.full(4, -1), floor)
    assert same[0]["by"] == [] and same[0]["taken"] == 0.0 and not same[0]["blocked"]


def test_arrangement_reports_each_front():
    a = Arranger(_bedroom_priors(), access=False)
    items = a.resolve(["bed:1.6x0.5x2.0", "wardrobe:1.2x2.0x0.6"])
    worst = max((a.arrange(_small_bedroom(), items, seed=s) for s in range(6)), key=_blocked)
    assert sorted(f["object"] for f in worst.fronts) == [0, 1]  # the bed keeps the floor before its foot too
    (f,) = [f for f in worst.fronts if f["object"] == 1]  # the wardrobe
    assert f["blocked"]
    np.testing.assert_allclose(f["taken"], _blocked(worst), atol=1e-4)  # rounded to 4 places
    assert [g["object"] for g in worst.summary()["fronts"]] == [f["object"] for f in worst.fronts]


def test_a_second_look_frees_fronts_the_order_left_blocked():
    # two wardrobes, a dresser, a desk and a table in a 2.8 x 2.66 m room (half its floor under them): placed one
    # group after the other, the earlier ones sometimes stand where a later one's zone falls; placed again with
    # every other group in the room (Arranger(revisit=True), the default), they make way
    from test_online_groups import _handmade

    sizes = {"cat:wardrobe": (1.2, 2.0, 0.6), "cat:table": (1.1, 0.75, 0.9), "cat:dresser": (1.0, 0.8, 0.5),
             "cat:desk": (1.2, 0.75, 0.6)}
    pr = _handmade([], {}, sizes)
    pr.corpus_ = "handmade"
    room = Room("test/box room", np.array([[0.0, 0.0], [2.8, 0.0], [2.8, 2.66], [0.0, 2.66]]))
    specs = ["wardrobe:1.2x2.0x0.6", "wardrobe:1.2x2.0x0.6", "dresser:1.0x0.8x0.5", "desk:1.2x0.75x0.6", "table:1.1x0.75x0.9"]
    blocked = {}
    for revisit in (False, True):
        a = Arranger(pr, revisit=revisit)
        items = a.resolve(specs)
        arrs = [a.arrange(room, items, seed=s) for s in range(6)]
        assert not any(x.report.overlaps for x in arrs)
        blocked[revisit] = sum(f["blocked"] for x in arrs for f in x.fronts)
    assert blocked[False] >= 2 and blocked[True] < blocked[False], blocked
