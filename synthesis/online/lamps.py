"""Desk lamps at the back of their top, turned toward the room, as people set them.

In the example homes a desk lamp on a desk, nightstand or dresser stands at
the back of the top (its footprint 9 cm from the wall, median), turned 30 to
45 degrees off square toward the room (``faces room`` 0.71); placed by its
template it stands wherever the sample put it, 22 cm from the wall and
square to its support or turned any way. :func:`set_lamps` moves each desk
lamp on a top whose back stands against a wall after solving: to the back of
that top (:data:`BACK_MARGIN` from its back edge), at the same place across
it (kept on the top), turned :data:`TURN`, where the move stands clear of everything else by bounding boxes; turned toward the
floor piece beside its support when one stands within :data:`NEIGHBOUR` (a
nightstand's lamp toward the bed), else toward the middle of the top.
"""

from __future__ import annotations

import numpy as np

from ..room import Room, box_corners
from .moves import ray_hit, settled
from .placement import box_clean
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
        facing = np.array([np.sin(yaw[j]), np.cos(yaw[j])])  # the support's front
        side = np.array([np.cos(yaw[j]), -np.sin(yaw[j])])
        back = pos[j, [0, 2]] - sizes[j, 2] / 2.0 * facing
        if ray_hit(back, -facing, floor)[0] > AGAINST:
            continue
        rel = pos[i, [0, 2]] - pos[j, [0, 2]]
        across = float(rel @ side)
        # turned toward the nearest floor piece beside the support (a nightstand's bed), else toward the
        # middle of the top
        turn = -TURN if across > 0 else TURN
        beside = [k for k in range(len(pos)) if k not in (i, j) and k not in on and setup.mount[k] <= 0.0]
        if beside:
            gaps = np.hypot(*(pos[beside][:, [0, 2]] - pos[j, [0, 2]]).T) - (sizes[beside, 0] + sizes[j, 0]) / 2.0
            k = beside[int(np.argmin(gaps))]
            if gaps.min() <= NEIGHBOUR:
                turn = TURN if float((pos[k, [0, 2]] - pos[j, [0, 2]]) @ side) > 0 else -TURN
        new_yaw = float(yaw[j] + turn)
        w, d = float(sizes[i, 0]), float(sizes[i, 2])
        c, s = abs(np.cos(turn)), abs(np.sin(turn))
        half_across, half_deep = (w * c + d * s) / 2.0, (w * s + d * c) / 2.0
        room_across = sizes[j, 0] / 2.0 - half_across
        if room_across < 0 or sizes[j, 2] < 2 * half_deep + BACK_MARGIN:
            continue  # the top is too small to turn it on
        across = float(np.clip(across, -room_across, room_across))
        deep = -sizes[j, 2] / 2.0 + BACK_MARGIN + half_deep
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
