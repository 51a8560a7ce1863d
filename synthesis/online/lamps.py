"""Desk lamps at the back of their top, turned toward the room, as people set them.

In the example homes a desk lamp on a desk, nightstand or dresser stands at
the back of the top (its footprint 9 cm from the wall, median), turned 30,
45 or 60 degrees off its support toward the room (``faces room`` 0.71), a
nightstand's toward the bed; placed by its template it stands wherever the
sample put it, 22 cm from the wall and square to its support or turned any
way. :func:`set_lamps` moves each desk lamp on a top whose back stands
against a wall after solving (for a table, which has no back, its edge
nearest a wall) to the back of that top (:data:`BACK_MARGIN` from its back
edge, or what a shallower top leaves), turned by one of :data:`TURNS`, where
the move stands clear of everything else by bounding boxes: turned toward the
floor piece nearest its support when one stands within :data:`NEIGHBOUR` of
its footprint (a nightstand's lamp toward the bed), near the middle of the top
a little toward it (:data:`TOWARD`); else at the same place across the top
(kept on it), turned toward its middle.
"""

from __future__ import annotations

import numpy as np

from ..room import Room, box_corners
from .moves import ray_hit, settled
from .placement import SIDELESS_LABELS, box_clean
from .state import Draw, Setup

__all__ = ["LAMP_LABELS", "BACK_MARGIN", "TURNS", "TOWARD", "AGAINST", "NEIGHBOUR", "set_lamps"]


#: labels of the lamps set at the back of their top
LAMP_LABELS = frozenset({"desk lamp"})
#: metres between a lamp's footprint and its top's back edge
BACK_MARGIN = 0.08
#: radians a lamp may be turned off its support's facing, toward the bed beside it or the middle of the top:
#: the homes turn theirs by 30, 45 or 60 degrees (a lamp turned by one fixed angle is told by it)
TURNS = np.radians([30.0, 45.0, 60.0])
#: share of the room across its top by which a lamp stands off the middle toward the partner it turns to
TOWARD = 0.2
#: metres from a support's back to the wall within which it stands against the wall
AGAINST = 0.1
#: metres from its support within which the nearest floor piece (a nightstand's bed) is what a lamp turns to
NEIGHBOUR = 1.5


def set_lamps(room: Room, setup: Setup, got: Draw, pos, yaw, rep, labels, settle: bool = True, rng=None) -> tuple:
    """Move the desk lamps to the back of their tops (module docstring), each turned by one of
    :data:`TURNS` drawn with ``rng`` (a numpy Generator; None: seed 0), a smaller one where that does not
    fit the top. Returns ``(positions, yaws, report, moved)``."""
    import shapely

    floor = np.asarray(room.floor, dtype=np.float64)
    sizes = setup.sizes
    rng = np.random.default_rng(0) if rng is None else rng
    moved = []
    pos, yaw = pos.copy(), yaw.copy()
    on = dict(got.supports)
    for i, j in got.supports:
        if labels[i] not in LAMP_LABELS or setup.fixed[i]:
            continue
        got_back = _back_at_wall(pos[j, [0, 2]], yaw[j], sizes[j], floor, labels[j] in SIDELESS_LABELS)
        if got_back is None:
            continue
        facing, deep_j, wide_j = got_back  # the support's front away from the wall, its extent along and across it
        side = np.array([facing[1], -facing[0]])
        heading = float(np.arctan2(facing[0], facing[1]))
        rel = pos[i, [0, 2]] - pos[j, [0, 2]]
        across = float(rel @ side)
        # turned toward the floor piece nearest the support's footprint (a nightstand's bed), else toward the
        # middle of the top
        sign, partner = (-1.0 if across > 0 else 1.0), False
        beside = [k for k in range(len(pos)) if k not in (i, j) and k not in on and setup.mount[k] <= 0.0]
        if beside:
            feet = shapely.polygons(box_corners(pos[beside + [j]], yaw[beside + [j]], sizes[beside + [j]]))
            gaps = shapely.distance(feet[:-1], feet[-1])
            k = beside[int(np.argmin(gaps))]
            if gaps.min() <= NEIGHBOUR:
                sign = 1.0 if float((pos[k, [0, 2]] - pos[j, [0, 2]]) @ side) > 0 else -1.0
                partner = True
        drawn = float(TURNS[rng.integers(len(TURNS))])
        # candidates, the first clear one kept: the drawn turn, then smaller ones; at each, beside a partner
        # near the middle of the top a little toward it (the homes' lamps stand a tenth of the half width
        # toward the bed, median: turned toward it, it lights the bed, not the wall beside it), then where the
        # template put it across the top (clear of what else stands there)
        w, d = float(sizes[i, 0]), float(sizes[i, 2])
        xzs, yaws = [], []
        for turn in [drawn] + sorted(t for t in TURNS if t < drawn)[::-1]:
            c, s = abs(np.cos(turn)), abs(np.sin(turn))
            half_across, half_deep = (w * c + d * s) / 2.0, (w * s + d * c) / 2.0
            room_across, spare = wide_j / 2.0 - half_across, deep_j - 2 * half_deep
            if room_across < 0 or spare < 0:
                continue  # the top is too small to turn it on so far
            deep = -deep_j / 2.0 + min(BACK_MARGIN, spare) + half_deep  # a shallow top keeps what margin it has
            for at in ([TOWARD * sign * room_across] if partner else []) + [float(np.clip(across, -room_across, room_across))]:
                xzs.append(pos[j, [0, 2]] + at * side + deep * facing)
                yaws.append(heading + sign * turn)
        if not xzs:
            continue
        others = np.setdiff1d(np.arange(len(pos)), [i, j])
        boxes = (box_corners(pos[others], yaw[others], sizes[others]), pos[others, 1], pos[others, 1] + sizes[others, 1])
        cand = np.repeat(pos[i][None, None], len(xzs), axis=0)
        cand[:, 0, 0], cand[:, 0, 2] = np.asarray(xzs)[:, 0], np.asarray(xzs)[:, 1]
        clear = np.flatnonzero(box_clean(cand, np.asarray(yaws)[:, None], sizes[[i]], floor, boxes, setup.obstacles))
        if len(clear):
            pos[i, [0, 2]], yaw[i] = xzs[clear[0]], yaws[clear[0]]
            moved.append(int(i))
    if moved and settle:  # else the caller settles once after every pass (``rep`` is then the state before)
        pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return pos, yaw, rep, moved


def _back_at_wall(xz, yaw: float, size, floor, any_side: bool):
    """The edge of a support's footprint (centre ``xz (2,)``, ``yaw``, ``size (3,)``) within :data:`AGAINST`
    of a wall: its back, or with ``any_side`` (a table) whichever edge is nearest a wall. Returns
    ``(facing (2,), depth, width)``, the unit vector from that edge into the top and the footprint's extent
    along and across it, or None when no such edge stands at a wall."""
    front = np.array([np.sin(yaw), np.cos(yaw)])
    side = np.array([np.cos(yaw), -np.sin(yaw)])
    w, d = float(size[0]), float(size[2])
    edges = [(front, d, w)] + ([(-front, d, w), (side, w, d), (-side, w, d)] if any_side else [])
    best, best_gap = None, AGAINST
    for facing, deep, wide in edges:
        gap = ray_hit(xz - deep / 2.0 * facing, -facing, floor)[0]
        if gap <= best_gap:
            best, best_gap = (facing, deep, wide), gap
    return best
