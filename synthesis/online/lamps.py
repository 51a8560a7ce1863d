"""Desk lamps at the back of their top, turned toward the room, as people set them.

In the example homes a desk lamp on a desk, nightstand or dresser stands at
the back of the top (its footprint 9 cm from the wall, median), turned 30 to
45 degrees off square toward the room (``faces room`` 0.71); placed by its
template it stands wherever the sample put it, 22 cm from the wall and
square to its support or turned any way. :func:`set_lamps` moves each desk
lamp on a top whose back stands against a wall after solving (for a table,
which has no back, its edge nearest a wall) to the back of that top
(:data:`BACK_MARGIN` from its back edge), at the same place across it (kept
on the top), turned :data:`TURN`, where the move stands clear of everything
else by bounding boxes; turned toward the floor piece beside its support
when one stands within :data:`NEIGHBOUR` (a nightstand's lamp toward the
bed), else toward the middle of the top.
"""

from __future__ import annotations

import numpy as np

from ..room import Room, box_corners
from .moves import ray_hit, settled
from .placement import SIDELESS_LABELS, box_clean
from .state import Draw, Setup

__all__ = ["LAMP_LABELS", "BACK_MARGIN", "TURN", "AGAINST", "NEIGHBOUR", "set_lamps"]


#: labels of the lamps set at the back of their top
LAMP_LABELS = frozenset({"desk lamp"})
#: metres between a lamp's footprint and its top's back edge
BACK_MARGIN = 0.08
#: radians a lamp is turned off its support's facing, toward the middle of the top
TURN = np.radians(35.0)
#: metres from a support's back to the wall within which it stands against the wall
AGAINST = 0.1
#: metres from its support within which the nearest floor piece (a nightstand's bed) is what a lamp turns to
NEIGHBOUR = 1.5


def set_lamps(room: Room, setup: Setup, got: Draw, pos, yaw, rep, labels, settle: bool = True) -> tuple:
    """Move the desk lamps to the back of their tops (module docstring). Returns ``(positions, yaws,
    report, moved)``."""
    floor = np.asarray(room.floor, dtype=np.float64)
    sizes = setup.sizes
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
        # turned toward the nearest floor piece beside the support (a nightstand's bed), else toward the
        # middle of the top
        turn = -TURN if across > 0 else TURN
        beside = [k for k in range(len(pos)) if k not in (i, j) and k not in on and setup.mount[k] <= 0.0]
        if beside:
            gaps = np.hypot(*(pos[beside][:, [0, 2]] - pos[j, [0, 2]]).T) - (sizes[beside, 0] + wide_j) / 2.0
            k = beside[int(np.argmin(gaps))]
            if gaps.min() <= NEIGHBOUR:
                turn = TURN if float((pos[k, [0, 2]] - pos[j, [0, 2]]) @ side) > 0 else -TURN
        new_yaw = heading + turn
        w, d = float(sizes[i, 0]), float(sizes[i, 2])
        c, s = abs(np.cos(turn)), abs(np.sin(turn))
        half_across, half_deep = (w * c + d * s) / 2.0, (w * s + d * c) / 2.0
        room_across = wide_j / 2.0 - half_across
        if room_across < 0 or deep_j < 2 * half_deep + BACK_MARGIN:
            continue  # the top is too small to turn it on
        across = float(np.clip(across, -room_across, room_across))
        deep = -deep_j / 2.0 + BACK_MARGIN + half_deep
        xz = pos[j, [0, 2]] + across * side + deep * facing
        others = np.setdiff1d(np.arange(len(pos)), [i, j])
        boxes = (box_corners(pos[others], yaw[others], sizes[others]), pos[others, 1], pos[others, 1] + sizes[others, 1])
        cand = pos[i][None, None].copy()
        cand[0, 0, 0], cand[0, 0, 2] = xz
        if box_clean(cand, np.array([[new_yaw]]), sizes[[i]], floor, boxes, setup.obstacles)[0]:
            pos[i, [0, 2]], yaw[i] = xz, new_yaw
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
