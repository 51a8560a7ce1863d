"""The judge of benchmarks/arrangement.py: its own check that objects on tops rest on them."""

from __future__ import annotations

import numpy as np
import trimesh
from bench_loader import load_benchmark

B = load_benchmark("arrangement")


def _box(w, h, d, x=0.0, y=0.0, z=0.0):
    m = trimesh.creation.box((w, h, d))
    m.apply_translation((x, y + h / 2.0, z))
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_floating_flags_a_gap_and_an_overhang_not_an_object_resting_on_the_top():
    table = _box(0.6, 0.5, 0.6)
    assert not B._floating(_box(0.2, 0.3, 0.2, y=0.5), table)  # on the top
    assert not B._floating(_box(0.2, 0.3, 0.2, y=0.505), table)  # 5 mm above: within the 1 cm allowed
    assert B._floating(_box(0.2, 0.3, 0.2, y=0.52), table)  # 2 cm above it
    assert B._floating(_box(0.2, 0.3, 0.2, x=0.35, y=0.5), table)  # three quarters off the edge
    assert not B._floating(_box(0.2, 0.3, 0.2, x=0.25, y=0.5), table)  # a quarter off: most of it holds


def test_door_test_looks_at_the_triangles_not_the_plan_hull():
    import shapely

    clearance = shapely.box(0.0, 0.0, 0.9, 0.8).buffer(-B.DOOR_TOL)
    # an L of two thin boxes whose plan hull crosses the clearance's corner while neither box reaches it
    legs = [_box(0.05, 1.0, 1.0, x=1.2, z=0.3), _box(1.0, 1.0, 0.05, x=0.5, z=1.2)]
    ell = (np.concatenate([legs[0][0], legs[1][0]]), np.concatenate([legs[0][1], legs[1][1] + len(legs[0][0])]))
    hull = shapely.MultiPoint(ell[0][:, [0, 2]]).convex_hull
    assert hull.buffer(-B.DOOR_TOL).intersects(clearance)  # the old test: in the door
    assert not B._mesh_reaches(ell, clearance)
    assert B._mesh_reaches(_box(0.3, 1.0, 0.3, x=0.9, z=0.5), clearance)  # 15 cm into it
    assert not B._mesh_reaches(_box(0.3, 1.0, 0.3, x=1.04, z=0.5), clearance)  # 1 cm into it: within the tolerance
    assert B._mesh_reaches(_box(3.0, 0.01, 3.0, x=0.45, z=0.4), clearance)  # one flat triangle holds it all


def test_view_is_clear_when_the_sofa_faces_the_tv_s_stand_with_nothing_tall_between():
    import shapely

    labels = ["sofa", "tv unit", "tv", "coffee table", "plant"]
    sizes = [np.array(s) for s in ([2.0, 0.9, 0.9], [1.2, 0.6, 0.5], [1.0, 0.6, 0.1], [1.0, 0.45, 0.6], [0.4, 1.0, 0.4])]
    pos = np.array([[0, 0, 0], [0, 0, 3.0], [0, 0.6, 3.0], [0, 0, 1.5], [2.0, 0, 1.5]], float)
    yaw = np.array([0.0, np.pi, np.pi, 0.0, 0.0])
    hulls = [shapely.box(p[0] - s[0] / 2, p[2] - s[2] / 2, p[0] + s[0] / 2, p[2] + s[2] / 2) for p, s in zip(pos, sizes)]
    spans = [(p[1], p[1] + s[1]) for p, s in zip(pos, sizes)]
    on = {2: 1}
    assert B._view(labels, pos, yaw, sizes, hulls, spans, on) == (1, True)  # the low table does not block
    hulls[4] = shapely.box(-0.2, 1.3, 0.2, 1.7)  # the plant moved between them
    assert B._view(labels, pos, yaw, sizes, hulls, spans, on) == (1, False)
    hulls[4] = shapely.box(2.0, 1.3, 2.4, 1.7)
    turned = yaw.copy()
    turned[0] = np.radians(45)  # the sofa turned away from the stand
    assert B._view(labels, pos, turned, sizes, hulls, spans, on) == (1, False)
    assert B._view(labels, pos, yaw, sizes, hulls, spans, {}) == (1, True)  # the TV alone, on nothing, 3 m ahead
    assert B._view(["sofa", "tv unit", "lamp", "coffee table", "plant"], pos, yaw, sizes, hulls, spans, on) == (0, False)


def test_front_is_blocked_by_another_group_or_a_wall_not_by_its_own_group():
    import shapely

    floor = np.array([[-2.0, -1.0], [2.0, -1.0], [2.0, 3.0], [-2.0, 3.0]])
    labels = ["wardrobe", "bed", "plant"]
    sizes = [np.array(s) for s in ([1.2, 2.0, 0.6], [1.6, 0.5, 2.0], [0.4, 1.0, 0.4])]
    # the wardrobe at the south wall facing +z; the bed's foot 0.2 m into its 0.5 m deep zone; a plant far away
    pos = np.array([[0.0, 0.0, -0.7], [0.0, 0.0, 0.9], [1.8, 0.0, 2.8]])  # the bed from z = -0.1, the zone -0.4..0.1
    yaw = np.zeros(3)
    hulls = [shapely.box(p[0] - s[0] / 2, p[2] - s[2] / 2, p[0] + s[0] / 2, p[2] + s[2] / 2) for p, s in zip(pos, sizes)]
    spans = [(p[1], p[1] + s[1]) for p, s in zip(pos, sizes)]
    args = (labels, [False] * 3, pos, yaw, sizes, floor)
    rest = (hulls, spans, {}, [True] * 3)
    assert B._fronts_blocked_at(*args, [0, 1, 2], *rest) == (1, 1)  # 0.2 of 0.5 m taken by another group's bed
    assert B._fronts_blocked_at(*args, [0, 0, 2], *rest) == (1, 0)  # the bed in the wardrobe's own group
    turned = yaw.copy()
    turned[0] = np.pi  # facing the wall: the whole zone out of the room
    assert B._fronts_blocked_at(labels, [False] * 3, pos, turned, sizes, floor, [0, 0, 2], *rest) == (1, 1)
    assert B._fronts_blocked_at(*args, [0, 1, 2], hulls, spans, {}, [False, True, True]) == (0, 0)  # not on the floor
