"""The iTHOR/RoboTHOR floor rectangle trimmed to the walls (``synthesis.readers.ithor._trim_to_walls``).

Unit tests build a tiny metadata dict whose ``Floor`` box is 0.3 m too big;
the ``realdata`` tests read the cached procthor wheel (fetched on first use).
"""

from __future__ import annotations

import numpy as np
import pytest

from synthesis.learn.walls import wall_attributes
from synthesis.readers.ithor import (
    FLOOR_SIDES,
    METADATA_MEMBER,
    SCENE_KEYS,
    WALL_MOUNTED_TYPES,
    load_ithor,
    read_wheel_json,
    rooms_from_metadata,
    thor_label,
)

from test_ithor import _rec  # noqa: E402  (the same tiny-record builder)


def _data(records, key="bedrooms"):
    data = {k: [] for k in SCENE_KEYS}
    data[key] = [records]
    return data


def _walled_room():
    """Walls at Unity x = +-2.7 and z = +-1.7; the Floor box reaches 0.3 m further on every side.

    Our sides (x negated): Unity x = -2.7 is our x+ = 2.7, Unity x = +2.7 our x- = -2.7.
    """
    return [
        _rec("Floor", "Floor|0", [-3.0, -0.1, -2.0], [3.0, 0.0, 2.0]),
        # our x+ wall: a painting, its back on the wall
        _rec("Painting", "Painting|1", [-2.7, 1.2, -0.5], [-2.65, 1.8, 0.5], yaw=90.0),
        # our x- wall: a light switch, and a dresser whose box pokes 0.1 m into the wall
        _rec("LightSwitch", "LightSwitch|1", [2.68, 1.2, 0.0], [2.7, 1.3, 0.1], yaw=270.0),
        _rec("Dresser", "Dresser|1", [2.3, 0.0, 1.0], [2.8, 0.8, 1.5], yaw=270.0),
        # our z- wall: a mirror, and a chair standing free of it
        _rec("Mirror", "Mirror|1", [-0.5, 1.0, -1.7], [0.5, 1.8, -1.66]),
        _rec("Chair", "Chair|1", [-0.3, 0.0, -1.2], [0.3, 0.9, -0.7]),
        # our z+ wall: a bed against it (Unity z = 1.7) but nothing on the wall
        _rec("Bed", "Bed|1", [-1.0, 0.0, -0.3], [1.0, 0.6, 1.7], yaw=180.0),
        # a pickupable on the dresser
        _rec("Book", "Book|1", [2.4, 0.8, 1.1], [2.6, 0.85, 1.4], pickupable=True),
    ]


def _bounds(room):
    lo, hi = room.floor.min(axis=0), room.floor.max(axis=0)
    return lo, hi


def test_floor_shrinks_to_the_walls():
    res = rooms_from_metadata(_data(_walled_room()), source_name="tiny.json")
    room = res.rooms[0]
    lo, hi = _bounds(room)
    # painting on x+, mirror on z-: those sides move 0.3 m in, to the wall
    assert np.isclose(hi[0], 2.7) and np.isclose(lo[1], -1.7)
    assert np.isclose(room.extra["floor_trim_x+"], 0.3) and np.isclose(room.extra["floor_trim_z-"], 0.3)
    # x-: the light switch says -2.7, but the dresser reaches -2.8: the side stops at the dresser
    assert np.isclose(lo[0], -2.8) and np.isclose(room.extra["floor_trim_x-"], 0.2)
    # z+: no wall-mounted object or window: unchanged, though the bed shows the wall 0.3 m in
    assert np.isclose(hi[1], 2.0) and room.extra["floor_trim_z+"] == 0.0
    assert "z+ 0 (no evidence)" in room.extra["floor_trim"]
    assert "x+ 0.300 m (1 wall-mounted, 0 windows)" in room.extra["floor_trim"]
    assert room.extra["floor_from"] == "Floor object"
    assert np.isclose(room.area, 5.5 * 3.7)


def test_objects_stay_inside_and_nothing_is_dropped():
    records = _walled_room()
    for include in (False, True):
        res = rooms_from_metadata(_data(records), include_pickupable=include)
        room = res.rooms[0]
        lo, hi = _bounds(room)
        for o in room.objects:
            fp = o.footprint()
            assert np.all(fp >= lo - 1e-9) and np.all(fp <= hi + 1e-9), o.name
        # every record is the floor, a kept object or a skipped item
        assert 1 + len(room.objects) + len(res.skipped) == len(records)
    # the wall-mounted objects stand with their backs on the new edges
    room = rooms_from_metadata(_data(records)).rooms[0]
    att = wall_attributes(room)
    gaps = {o.extra["objectType"]: g for o, g in zip(room.objects, att["gap"])}
    assert abs(gaps["Painting"]) < 1e-6 and abs(gaps["Mirror"]) < 1e-6
    assert np.isclose(gaps["Bed"], 0.3)  # its wall had no evidence


def test_window_inner_face_is_the_wall_and_deep_windows_are_ignored():
    base = [
        _rec("Floor", "Floor|0", [-2.0, -0.1, -2.0], [2.0, 0.0, 2.0]),
        _rec("Sofa", "Sofa|1", [-1.0, 0.0, -0.5], [1.0, 0.8, 0.5]),
    ]
    # a 0.2 m deep window in the wall at Unity z = -1.8 (inner face -1.7): our z- moves 0.3 m
    window = _rec("Window", "Window|1", [-0.5, 0.9, -1.9], [0.5, 2.0, -1.7])
    # a 1.0 m deep window box on Unity z = +2: says nothing, z+ stays
    deep = _rec("Window", "Window|2", [-0.5, 0.9, 1.0], [0.5, 2.0, 2.0])
    room = rooms_from_metadata(_data(base + [window, deep], key="living_rooms")).rooms[0]
    lo, hi = _bounds(room)
    assert np.isclose(lo[1], -1.7) and np.isclose(hi[1], 2.0)
    assert np.isclose(lo[0], -2.0) and np.isclose(hi[0], 2.0)
    assert "z- 0.300 m (0 wall-mounted, 1 windows)" in room.extra["floor_trim"]
    assert len(room.windows) == 2


def test_thick_or_oblique_wall_objects_are_no_evidence():
    # a painting whose box is as deep as it is wide (a leaning canvas, a corner piece) says nothing
    records = [
        _rec("Floor", "Floor|0", [-2.0, -0.1, -2.0], [2.0, 0.0, 2.0]),
        _rec("Painting", "Painting|1", [-1.8, 1.0, -1.8], [-1.5, 1.5, -1.5]),
        _rec("Bed", "Bed|1", [0.0, 0.0, 0.0], [1.0, 0.6, 1.0]),
    ]
    room = rooms_from_metadata(_data(records)).rooms[0]
    assert all(room.extra[f"floor_trim_{s}"] == 0.0 for s in FLOOR_SIDES)
    assert np.isclose(room.area, 16.0)


def test_robothor_extent_is_kept():
    # no Floor object: the rectangle is the extent of all objects; paintings make it, so nothing moves
    records = [
        _rec("Painting", "Painting|1", [-3.0, 1.2, -0.5], [-2.96, 1.8, 0.5], yaw=90.0),
        _rec("Painting", "Painting|2", [-0.5, 1.2, 1.96], [0.5, 1.8, 2.0]),
        _rec("Sofa", "Sofa|1", [1.0, 0.0, -2.0], [3.0, 0.8, -1.0]),
        _rec("Bed", "Bed|1", [-2.0, 0.0, 0.0], [0.0, 0.6, 1.9]),
    ]
    room = rooms_from_metadata(_data(records, key="robothor")).rooms[0]
    lo, hi = _bounds(room)
    assert np.allclose(lo, [-3.0, -2.0]) and np.allclose(hi, [3.0, 2.0])
    assert all(room.extra[f"floor_trim_{s}"] == 0.0 for s in FLOOR_SIDES)
    assert room.extra["floor_from"] == "extent of all objects (no Floor object)"


# ---------------------------------------------------------------------------
# real data


@pytest.fixture(scope="module")
def corpus():
    return load_ithor()


@pytest.fixture(scope="module")
def floor_boxes():
    """``{(key, index): (lo, hi)}`` of the raw iTHOR ``Floor`` boxes in our (x, z)."""
    data = read_wheel_json(METADATA_MEMBER)
    out = {}
    for key in SCENE_KEYS:
        for i, room in enumerate(data[key]):
            for rec in room:
                if rec["objectType"] == "Floor":
                    pts = np.asarray(rec["axisAlignedBoundingBox"]["cornerPoints"], float)[:, [0, 2]]
                    pts[:, 0] *= -1.0
                    out[(key, i)] = (pts.min(axis=0), pts.max(axis=0))
                    break
    return out


WALL_LABELS = {thor_label(t) for t in WALL_MOUNTED_TYPES}


@pytest.mark.realdata
def test_wall_mounted_objects_touch_the_trimmed_walls(corpus):
    gaps, beds = [], []
    for r in corpus.rooms:
        if r.source != "ithor":
            continue
        att = wall_attributes(r)
        for o, g in zip(r.objects, att["gap"]):
            if o.category in WALL_LABELS:
                gaps.append(g)
            elif o.category == "bed":
                beds.append(g)
    # measured: 385 wall-mounted objects, median gap 0.299 m on the Floor box, 0.012 m trimmed;
    # beds (32) 0.333 m -> 0.108 m
    assert len(gaps) > 350 and len(beds) == 32
    assert np.median(gaps) < 0.05
    assert np.mean(np.abs(gaps) < 0.1) > 0.6
    assert np.median(beds) < 0.2


@pytest.mark.realdata
def test_trim_moves_objects_nowhere_outside(corpus, floor_boxes):
    n_in = n_moved = 0
    for r in corpus.rooms:
        lo, hi = r.floor.min(axis=0), r.floor.max(axis=0)
        assert r.extra["floor_trim"].count(";") == 3
        moved = [r.extra[f"floor_trim_{s}"] for s in FLOOR_SIDES]
        assert all(m >= 0.0 for m in moved)
        if r.source == "robothor":
            assert max(moved) < 0.01  # the paintings already make the extent
            continue
        n_moved += sum(m > 0.01 for m in moved)
        old_lo, old_hi = floor_boxes[(r.extra["scene_key"], r.extra["scene_index"])]
        assert np.all(lo >= old_lo - 1e-9) and np.all(hi <= old_hi + 1e-9)  # never grows
        assert np.isclose(lo[0] - old_lo[0], moved[0]) and np.isclose(old_hi[1] - hi[1], moved[3])
        for o in r.objects:
            c = o.position[[0, 2]]
            if np.all(c >= old_lo) and np.all(c <= old_hi):
                n_in += 1
                assert np.all(c >= lo - 1e-9) and np.all(c <= hi + 1e-9), (r.id, o.name)
    assert n_in > 1400
    assert n_moved > 250  # measured 309 of 480 iTHOR sides


def _gap_to_boundary(points: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Distance of each (x, z) point to the nearest edge of the floor polygon."""
    a, b = floor, np.roll(floor, -1, axis=0)
    ab = b - a
    t = np.clip(((points[:, None, :] - a[None]) * ab[None]).sum(-1) / (ab * ab).sum(-1)[None], 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=-1).min(axis=1)


@pytest.mark.realdata
def test_bed_backs_face_the_walls_after_the_front_turn(corpus):
    """Every bed family ends with its headboard at local -z (the back, against a wall)."""
    back_nearer, turned, n = 0, 0, 0
    for r in corpus.rooms:
        floor = np.asarray(r.floor, dtype=float)
        for o in r.objects:
            if o.category != "bed":
                continue
            c = np.array([o.position[0], o.position[2]])
            f = np.array([np.sin(o.yaw), np.cos(o.yaw)])
            half = o.size[2] / 2.0
            back, front = _gap_to_boundary(np.stack([c - f * half, c + f * half]), floor)
            back_nearer += back < front
            turned += "front_turn_deg" in o.extra
            n += 1
    # measured: 82 beds, 49 of them Bed_* models turned by pi; backs nearer a wall for 60 (29 before the turn)
    assert n >= 60 and turned >= 30
    assert back_nearer / n >= 0.65, f"{back_nearer} of {n} beds have their back nearer a wall"
