"""The repair: objects a draw left overlapping or out of the room moved to free spots.

When even the cleanest draw leaves an overlap (or an object hung off its wall),
:func:`repair` moves the objects concerned, with what stands on them, to poses
clear by bounding boxes and settles again, keeping the least bad state on the
way (:func:`~synthesis.online.diagnostics.badness`).
"""

from __future__ import annotations

import numpy as np

from ..learn.priors import uniform_in_polygon
from ..learn.walls import nearest_wall
from ..room import Room, wrap_angle
from .collide import penetration_matrix, room_penetrations
from .diagnostics import CLEAN_TOL, badness, in_trouble
from .mounting import flush_to_wall, off_wall
from .moves import carried_moves, settled
from .pbd import keep_on_top
from .placement import box_clean, sample_wall_poses, wall_scan_poses
from .state import Draw, Setup

__all__ = ["DISPLACE_SHARE", "REPAIR_CANDIDATES", "WALL_DISPLACE", "repair", "turn_on_support"]


#: the repair may displace floor objects whose footprint is below this share of the one it moves
DISPLACE_SHARE = 1.0
#: metres through a wall beyond which an object with no place inside the walls displaces smaller ones to take one
#: (a few centimetres in a wall do less harm than the clearance of a door it would be moved into)
WALL_DISPLACE = 0.1
#: poses tried per object moved by the repair step (from its wall prior, and as many anywhere in the room)
REPAIR_CANDIDATES = 200


def turn_on_support(pos, yaw, i, j, setup: Setup, floor):
    """``(position (3,), yaw)`` of object ``i`` on its support ``j``'s top turned to the quarter turn of
    ``j`` nearest its yaw (other than its own) at which its proxy stands clear of the room's walls, the
    openings' clearances and every other object (kept on the top, :func:`~synthesis.online.pbd.keep_on_top`);
    None when no quarter turn does. A TV turned to face the sofa on a kept chest at a wall reaches
    through the wall; square to the chest it stands inside."""
    proxies, sizes = setup.proxies, setup.sizes
    turns = wrap_angle(yaw[j] + np.arange(4) * (np.pi / 2.0))
    gap = np.abs(wrap_angle(turns - yaw[i]))
    others = np.array([k for k in range(len(pos)) if k not in (i, j)], dtype=int)
    for t in np.argsort(gap, kind="stable"):
        if gap[t] < 1e-9:
            continue  # where it is now: in trouble
        p, y = pos.copy(), yaw.copy()
        y[i] = turns[t]
        keep_on_top(p, y, [(i, j)], sizes, setup.bases)
        if room_penetrations([proxies[i]], p[i:i + 1], y[i:i + 1], floor, setup.obstacles, pushes=False)[0][0] > CLEAN_TOL:
            continue
        if len(others):
            sel = np.r_[i, others]
            d, _ = penetration_matrix([proxies[k] for k in sel], p[sel], y[sel])
            if float(d[0].max()) > CLEAN_TOL:
                continue
        return p[i].copy(), float(y[i])
    return None


def repair(room: Room, items: list, setup: Setup, got: Draw, rng, displace: bool = True) -> tuple:
    """Move the objects a draw left overlapping to free spots, then settle.

    The smallest floor-standing object of each remaining overlap (or the
    object out of the room) is moved, with what stands on it, to a pose
    drawn from its wall prior (or anywhere in the room, turned to its
    nearest wall) that is clear by bounding boxes, the one nearest its
    current place; then collisions and walls are settled once more. When
    no pose is clear and ``displace`` (the arranger passes it for lists
    the crowding warning does not flag: in an overfull room the moves
    cascade and more objects end in trouble), one clear of the room and of
    the furniture at least half its size is taken, and the smaller objects
    it lands on are moved in their turn (two single beds in a tight L),
    those already moved too (a corner sofa taking the place a table was
    moved to). Its templates may break (that shows in ``template_error``):
    a free room comes first. An object through a wall with no pose clear
    by boxes takes one clear of the walls and the furniture that stands in
    a door's or window's clearance, where there is one (a shower in a
    tiny bathroom: in the door's swing rather than through the wall; said
    in ``problems``); one more than :data:`WALL_DISPLACE` through a wall
    with none of those takes one clear of the walls and the larger
    furniture, the smaller moving on; and the settling after each move pushes
    nothing out of a clearance through a wall (``walls_hold``). An
    object in trouble on the top of a fixed item, which cannot move, is
    first turned to the quarter turn of its support nearest its yaw that
    stands clear (:func:`turn_on_support`: a TV turned to face the sofa
    on a kept chest at a wall reaches through the wall). Of the
    states the moves pass through, the
    least bad (:func:`badness`: fewer objects overlapping or out, then
    fewer through a wall, then fewer hung off their wall, then less
    depth) is returned, the draw
    itself when no move helped. An object hung on a wall (a mounting
    height of its own) that a window's clearance pushed off its wall is in
    trouble too, and moves along the walls (:func:`flush_to_wall`).
    Returns ``(positions, yaws, report, moved)``.
    """
    pos, yaw = got.pos.copy(), got.yaw.copy()
    proxies, sizes, obstacles = setup.proxies, setup.sizes, setup.obstacles
    area = sizes[:, 0] * sizes[:, 2]
    tried, moved, turned = set(), [], set()
    rep = got.rep
    # only what stands *on* an object moves with it; an attached object on the floor beside it moves alone
    under = dict(got.supports)
    best = None
    for step in range(2 * len(items) + 1):
        outside = room_penetrations(proxies, pos, yaw, room.floor, obstacles, pushes=False)[0]
        walls = room_penetrations(proxies, pos, yaw, room.floor, (), pushes=False)[0]
        hanging = off_wall(pos, yaw, sizes, setup.hung, room.floor)  # a cabinet off its wall is in trouble too
        score = badness(rep, outside, hanging, walls)
        if best is None or score < best[0]:
            best = (score, pos.copy(), yaw.copy(), rep, list(moved))
        trouble = in_trouble(rep, np.maximum(outside, hanging))
        # an object on a fixed top cannot leave it: first turned square to it where that stands clear
        spun = [i for i in sorted(trouble) if i in under and setup.fixed[under[i]] and not setup.fixed[i]
                and i not in turned]
        if spun and step < 2 * len(items):
            turned.add(spun[0])
            got_turn = turn_on_support(pos, yaw, spun[0], under[spun[0]], setup, room.floor)
            if got_turn is not None:
                pos[spun[0]], yaw[spun[0]] = got_turn
                moved.append(int(spun[0]))
                pos, yaw, rep = settled(room, setup, got, pos, yaw, walls_hold=True)
            continue
        bad = sorted(under.get(i, i) for i in trouble)
        todo = [i for i in bad if i not in tried and not setup.fixed[i]]  # a fixed item stays
        if not todo or step == 2 * len(items):
            break
        k = min(todo, key=lambda i: area[i])
        tried.add(k)
        prior = setup.walls[k]
        wall = sample_wall_poses(prior, room.floor, sizes[k], REPAIR_CANDIDATES, rng)
        free = uniform_in_polygon(room.floor, REPAIR_CANDIDATES, rng)
        free_yaw = nearest_wall(free, room.floor)[2]  # turned to the nearest wall
        scan = wall_scan_poses(prior, room.floor, sizes[k])  # and every place along the walls, into the corners
        cxz = np.concatenate([wall.positions, scan.positions, free])
        cyaw = np.concatenate([wall.yaws, scan.yaws, free_yaw])
        if setup.hung[k]:  # an object hung on a wall moves along the walls
            cxz, cyaw, _ = flush_to_wall(cxz, np.full(len(cxz), sizes[k, 2]), room.floor)
        members, others, boxes, all_pos, all_yaw = carried_moves(pos, yaw, sizes, k, got.supports, cxz, cyaw)
        # smaller floor objects may be displaced (each is repaired in its turn, again if it was already)
        movable = np.array([under.get(o, o) == o and area[o] < DISPLACE_SHARE * area[k] and not setup.fixed[o]
                            for o in others], dtype=bool)
        larger = tuple(x[~movable] for x in boxes)  # what it may not displace
        may_displace = displace and movable.any()
        clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, boxes, obstacles)
        if not clean.any() and may_displace:  # no free spot: one clear of the room and the larger furniture
            clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, larger, obstacles)
        if not clean.any() and walls[k] > CLEAN_TOL:
            # through a wall and no free spot: one inside the walls, if only in a door's or window's clearance
            clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, boxes, ())
            if not clean.any() and may_displace and walls[k] > WALL_DISPLACE:
                # deep in a wall: clear of the larger furniture only (the smaller moves on)
                clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, larger, ())
        if not clean.any():
            continue
        ok = np.flatnonzero(clean)
        c = int(ok[np.argmin(np.linalg.norm(cxz[ok] - pos[k, [0, 2]], axis=1))])
        pos[members], yaw[members] = all_pos[c], all_yaw[c]
        moved.append(int(k))
        for o in others[movable]:  # an object already repaired that it lands on is repaired again
            if int(o) in tried and not box_clean(all_pos[c:c + 1], all_yaw[c:c + 1], sizes[members], room.floor,
                                                 (boxes[0][others == o], boxes[1][others == o], boxes[2][others == o]), ()):
                tried.discard(int(o))
        pos, yaw, rep = settled(room, setup, got, pos, yaw, walls_hold=True)  # not back through a wall
    return best[1:]  # the least bad state on the way (the draw itself when every move made it worse)
