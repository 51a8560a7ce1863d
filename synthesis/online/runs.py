"""Kitchen runs: units along a wall pushed side by side, as fitted kitchens stand.

In the example homes the units of a kitchen stand in runs: a kitchen cabinet's
nearest side is 0 cm from the next unit (median) and its farther side 8 cm;
arranged one by one, each from its own wall prior and template, they keep
gaps of 5 to 60 cm between them, which a person reads at once as "not a
kitchen". :func:`close_runs` closes them after solving: the run pieces
(:data:`RUN_LABELS`) whose back stands on the same wall, square to it, at the
same level (floor units, or units hung on the wall), are taken in order along
that wall, and each one whose side is at most :data:`RUN_REACH` from the
previous one's is slid along the wall up to it (with what stands on it),
or the previous one to it, where the move stands clear of the room, the
openings' clearances and every other object by bounding boxes; where it
does not, as far as it does (:data:`SLIDE_STEPS`): up to the corner unit of
the next wall, or a fridge standing in the way.
"""

from __future__ import annotations

import numpy as np

from ..learn.walls import inward_normals
from ..room import Room
from .mounting import WALL_GAP
from .moves import clear_moves, ray_hit, settled
from .state import Draw, Setup

__all__ = ["RUN_LABELS", "RUN_REACH", "ON_WALL", "close_runs"]


#: labels of the units that stand side by side in a run along a wall (a washbasin: the homes' kitchen sink
#: units and bathroom vanities stand in their runs)
RUN_LABELS = frozenset({"kitchen cabinet", "cooker", "dishwasher", "fridge", "washing machine", "washbasin"})
#: metres of gap between two units of a run along one wall beyond which they are left apart (0.6 m left the
#: arranged units' second nearest neighbour 11 cm away, the homes' 0 cm)
RUN_REACH = 1.0
#: the slides tried for a unit that cannot go the whole way: that way in this many equal steps
SLIDE_STEPS = 16
#: metres under which a slide is not worth making
MIN_SLIDE = 0.005
#: metres from a unit's back to its wall within which it stands on that wall; radians off square
ON_WALL, SQUARE = 0.05, np.radians(3.0)


def _on_walls(setup: Setup, got: Draw, pos, yaw, labels, floor) -> dict:
    """``{(wall edge, level): [unit, ...]}``: the run units standing on each wall, square to it (level 0:
    on the floor, 1: hung on the wall)."""
    on = dict(got.supports)
    edges = np.roll(floor, -1, axis=0) - floor
    out = {}
    for k, lab in enumerate(labels):
        if lab not in RUN_LABELS or k in on or setup.fixed[k]:
            continue
        level = 1 if setup.hung[k] else 0
        if not level and setup.mount[k] > 0.0:
            continue
        facing = np.array([np.sin(yaw[k]), np.cos(yaw[k])])
        back = pos[k, [0, 2]] - setup.sizes[k, 2] / 2.0 * facing
        gap, e = ray_hit(back, -facing, floor)
        if gap > ON_WALL:
            continue
        along = edges[e] / max(np.linalg.norm(edges[e]), 1e-12)
        if abs(float(facing @ along)) > np.sin(SQUARE):  # square: facing straight across the wall
            continue
        out.setdefault((int(e), level), []).append(int(k))
    return out


def close_runs(room: Room, setup: Setup, got: Draw, pos, yaw, rep, labels, settle: bool = True) -> tuple:
    """Close the gaps of each run (module docstring): the run is packed toward the end of its wall
    nearer its units (a corner, where runs start), the unit at that end up to the wall there when it is
    at most :data:`RUN_REACH` from it, each next one up to the one before. Returns ``(positions, yaws,
    report, moved)``."""
    floor = np.asarray(room.floor, dtype=np.float64)
    runs = _on_walls(setup, got, pos, yaw, labels, floor)
    inward = inward_normals(floor)
    moved = []
    pos, yaw = pos.copy(), yaw.copy()
    sizes = setup.sizes
    for (e, _level), units in runs.items():
        along = floor[(e + 1) % len(floor)] - floor[e]
        along = along / max(np.linalg.norm(along), 1e-12)

        def span(k):
            t = float((pos[k, [0, 2]] - floor[e]) @ along)
            half = float(sizes[k, 0]) / 2.0  # square to the wall: its width runs along it
            return t - half, t + half

        def end_gap(k, sign):
            """Metres from unit k's side (sign -1: its start side) along the wall to the room's edge."""
            side = pos[k, [0, 2]] + sign * (float(sizes[k, 0]) / 2.0) * along
            return ray_hit(side - 0.01 * inward[e], sign * along, floor)[0]

        units = sorted(units, key=lambda k: span(k)[0])
        gaps = [end_gap(units[0], -1.0), end_gap(units[-1], 1.0)]
        sign = -1.0 if gaps[0] <= gaps[1] else 1.0  # packed toward the nearer end
        order = units if sign < 0 else units[::-1]
        for n, k in enumerate(order):
            if n == 0:
                gap = end_gap(k, sign)
            else:
                prev = order[n - 1]
                gap = span(k)[0] - span(prev)[1] if sign < 0 else span(prev)[0] - span(k)[1]
            if not (WALL_GAP < gap <= RUN_REACH):
                continue
            # the whole way first, else as far as it stands clear (up to what else is there: the corner
            # unit of the next wall, a fridge, an opening's clearance)
            slide = (gap - WALL_GAP) * np.linspace(1.0, 0.0, SLIDE_STEPS + 1)[:-1]
            cxz = pos[k, [0, 2]][None] + sign * slide[:, None] * along[None]
            members, all_pos, all_yaw, clean = clear_moves(pos, yaw, setup, got.supports, k, cxz,
                                                           np.full(len(slide), yaw[k]), floor)
            clean = np.flatnonzero(clean & (slide >= MIN_SLIDE))
            if len(clean):
                pos[members], yaw[members] = all_pos[clean[0]], all_yaw[clean[0]]
                moved.append(int(k))
    if moved and settle:  # else the caller settles once after every pass (``rep`` is then the state before)
        pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return pos, yaw, rep, moved
