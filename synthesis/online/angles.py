"""Armchairs turned toward the seating they belong to, as people set them.

In the example homes an armchair stands 30 to 40 degrees off square to its
nearest wall (33 median) and faces into the room (``faces room`` 0.74):
turned toward the sofa, the coffee table or the other armchairs it sits with.
Placed by its templates beside a sofa or a coffee table, it stands square
(3 degrees) and side-on to its nearest wall (0.04). :func:`turn_armchairs`
turns each floor armchair (:data:`ANGLED_LABELS`; not fixed, not mounted)
after solving toward the middle of the other floor pieces of its group, or
the middle of the floor when it has none, by at most :data:`MAX_TURN`, where
the turn (or, failing it, two thirds or half of it) stands clear of the room,
the openings' clearances and every other object by bounding boxes; a turn
under :data:`MIN_TURN` is not made.
"""

from __future__ import annotations

import numpy as np

from ..room import Room, wrap_angle
from .moves import clear_moves, settled
from .state import Draw, Setup

__all__ = ["ANGLED_LABELS", "MAX_TURN", "MIN_TURN", "turn_armchairs"]


#: labels of the seats turned toward their group
ANGLED_LABELS = frozenset({"armchair"})
#: radians an armchair is turned at most
MAX_TURN = np.radians(45.0)
#: radians under which a turn is not worth making (it already faces its group)
MIN_TURN = np.radians(10.0)
#: shares of the turn tried, the whole first, where the whole does not stand clear
SHARES = (1.0, 2.0 / 3.0, 0.5)


def turn_armchairs(room: Room, setup: Setup, got: Draw, pos, yaw, rep, labels, settle: bool = True) -> tuple:
    """Turn the armchairs toward their groups (module docstring). ``labels``: each item's label.
    Returns ``(positions, yaws, report, moved)``."""
    import shapely

    floor = np.asarray(room.floor, dtype=np.float64)
    sizes = setup.sizes
    on = dict(got.supports)
    standing = np.array([k not in on and setup.mount[k] <= 0.0 and not setup.hung[k] for k in range(len(sizes))])
    group_of = got.group_of if got.group_of is not None else np.arange(len(sizes))
    middle = np.asarray(shapely.Polygon(floor).centroid.coords[0])
    moved = []
    pos, yaw = pos.copy(), yaw.copy()
    for k, lab in enumerate(labels):
        if lab not in ANGLED_LABELS or not standing[k] or setup.fixed[k]:
            continue
        mates = np.flatnonzero(standing & (group_of == group_of[k]))
        mates = mates[mates != k]
        target = pos[mates][:, [0, 2]].mean(axis=0) if len(mates) else middle
        to = target - pos[k, [0, 2]]
        if np.hypot(*to) < 1e-6:
            continue
        turn = float(np.clip(wrap_angle(np.arctan2(to[0], to[1]) - yaw[k]), -MAX_TURN, MAX_TURN))
        if abs(turn) < MIN_TURN:
            continue
        cyaw = yaw[k] + turn * np.asarray(SHARES)
        members, all_pos, all_yaw, clean = clear_moves(pos, yaw, setup, got.supports, k,
                                                       np.repeat(pos[k, [0, 2]][None], len(cyaw), axis=0), cyaw, floor)
        clean = np.flatnonzero(clean)
        if len(clean):
            pos[members], yaw[members] = all_pos[clean[0]], all_yaw[clean[0]]
            moved.append(int(k))
    if moved and settle:  # else the caller settles once after every pass (``rep`` is then the state before)
        pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return pos, yaw, rep, moved
