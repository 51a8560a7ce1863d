"""benchmarks/room_shapes.py: the five floor plans; the box meshes its lists are judged on (export.box_mesh)."""

from __future__ import annotations

import numpy as np
import shapely
from bench_loader import load_benchmark

from synthesis.online.collide import obstacles_for_room

R = load_benchmark("room_shapes")


def test_the_five_rooms_are_valid_and_their_doors_stand_in_their_walls():
    plans = R.rooms()
    assert [r.id for r in plans] == ["shapes/rectangle", "shapes/trapezoid", "shapes/hexagon", "shapes/turned square", "shapes/U"]
    for r in plans:
        floor = shapely.Polygon(r.floor)
        assert floor.is_valid and floor.area > 10.0, r.id
        ring = shapely.LinearRing(r.floor)
        for o in r.doors + r.windows:
            assert ring.distance(shapely.Point(o.position[[0, 2]])) < 1e-9, (r.id, o.kind)
            # the opening runs along its wall: its ends are on the boundary too
            along = np.array([np.cos(o.yaw), -np.sin(o.yaw)]) * o.size[0] / 2.0
            for end in (o.position[[0, 2]] + along, o.position[[0, 2]] - along):
                assert ring.distance(shapely.Point(end)) < 1e-6, (r.id, o.kind)
        assert len(obstacles_for_room(r)) == len(r.doors) + len(r.windows)  # each clearance inside the room


def test_box_meshes_stand_on_the_floor_at_their_size():
    from synthesis.online.export import box_mesh

    v, f = box_mesh([1.2, 0.75, 0.6])
    assert f.shape == (12, 3)
    assert np.allclose(v.min(axis=0), [-0.6, 0.0, -0.3]) and np.allclose(v.max(axis=0), [0.6, 0.75, 0.3])


def test_every_list_is_labels_the_arranger_can_size():
    from synthesis.online.items import parse_box

    for name, labels in R.LISTS.items():
        assert len(labels) >= 5, name
        for spec in labels:
            label, size = parse_box(spec)
            assert label == spec and size is None
