"""Wall-standing objects back to their walls after solving.

A draw (and the repair after it) can leave a wall-standing piece out in the
room. :func:`adrift` counts them (the restarts draw again while a draw leaves
any: ``Arranger(walled_draws=True)``); :func:`to_walls` moves those it can
back to a free place along a wall; :func:`flush` pushes the pieces whose back
is near the wall behind them onto it, square to it, as people push furniture.
"""

from __future__ import annotations

import numpy as np

from ..learn.walls import inward_normals, nearest_wall
from ..room import Room, wrap_angle
from .mounting import WALL_GAP
from .moves import carried_moves, clear_moves, ray_hit, ray_to_walls, settled
from .placement import AGAINST_WALL, WallPose, back_gaps, box_clean, half_extents, stands_against_wall, wall_scan_poses
from .state import Draw, Setup
from .views import view_faults

__all__ = ["STRANDED_GAP", "BACK_SHIFT", "FLUSH_MIN", "FLUSH_REACH", "FLUSH_ANGLE", "ROUND_LABELS", "VIEW_BACK_SHIFT", "SNAP_ANGLE",
           "adrift", "to_walls", "flush", "square_up"]


#: metres between a wall-standing object's back and the nearest wall beyond which it is moved back to
#: a wall after solving, when a free place along one exists (:func:`to_walls`)
STRANDED_GAP = 0.3
#: metres at most that a wall-standing member of a group is moved straight back to the wall behind it
BACK_SHIFT = 1.0
#: a wall-standing piece whose back is more than FLUSH_MIN and at most FLUSH_REACH metres from the wall
#: behind it, facing within FLUSH_ANGLE radians of its normal, is pushed onto it (:func:`flush`)
FLUSH_MIN, FLUSH_REACH, FLUSH_ANGLE = 0.005, 0.3, np.radians(10.0)
#: labels of pieces whose front nobody sees, pushed onto their nearest wall whichever way they face (:func:`flush`):
#: the homes' plants stand 1 cm from a wall (median), the arranged 4 cm, often side-on to it
ROUND_LABELS = frozenset({"plant"})
#: the same for the far end of a view from a sofa (the TV's stand, which a sofa's template may put far
#: from the wall behind it), whose distance from the sofa matters less than a member's from its partners
#: (every member moved up to this far would break more template pairs)
VIEW_BACK_SHIFT = 2.0
#: radians off square to its nearest wall within which a floor piece is turned exactly square (:func:`square_up`)
SNAP_ANGLE = np.radians(8.0)
#: metres by which the turns may deepen the deepest overlap (or poke) of the solver's report
SNAP_TOL = 0.005


def adrift(room: Room, setup: Setup, got: Draw) -> int:
    """How many floor objects of wall-standing classes (wall prior's ``against_wall`` share at least
    :data:`AGAINST_WALL`) a draw leaves with the middle of their back more than :data:`STRANDED_GAP`
    from every wall. A class without a wall prior is not counted (placement puts it at a wall, but
    nothing says it belongs there), nor a piece at a wall by its own label only
    (:func:`~synthesis.online.placement.labelled_wall_prior`): placement puts it out in the room only
    where no wall pose was clear, and drawing again for it seldom finds one, at a high cost in time
    (the arrangement benchmark's "adrift" counts them)."""
    on = dict(got.supports)
    idx = [i for i, w in enumerate(setup.walls) if i not in on and setup.mount[i] <= 0.0 and not setup.hung[i]
           and not setup.fixed[i] and float((w or {}).get("against_wall", 0.0)) >= AGAINST_WALL
           and not (w or {}).get("by_label")]
    if not idx:
        return 0
    gaps = back_gaps(got.pos[idx][:, [0, 2]], got.yaw[idx], setup.sizes[idx, 2], room.floor)
    return int((gaps > STRANDED_GAP).sum())


def to_walls(room: Room, setup: Setup, got: Draw, pos, yaw, rep) -> tuple:
    """Move wall-standing objects that solving left in the room back to a wall, where there is room.

    A floor object whose class stands against a wall (its wall prior's
    ``against_wall`` share at least :data:`AGAINST_WALL`) whose back ends
    more than :data:`STRANDED_GAP` from every wall is moved, with what
    stands on it:

    * alone in its group (a crowded kitchen's cabinets push one another
      out of the row): to the place nearest it along the walls
      (:func:`wall_scan_poses`);
    * a member of a group, not its dominant (a dresser carrying the TV
      where the sofa's template put it): straight back, facing as it did,
      to the wall behind it, when that is at most :data:`BACK_SHIFT` away
      (:data:`VIEW_BACK_SHIFT` for the support of a TV a sofa watches)
      and the move leaves no more views from a sofa to its TV's support
      faulty (:func:`view_faults`) than before (a dominant stays: its
      group is laid out around it);

    in both cases only to a place clear of the room, the openings'
    clearances and every other object by bounding boxes. Nothing else
    moves, so nothing collides that did not; without such a place it
    stays. Returns ``(positions, yaws, report, moved)``.
    """
    sizes = setup.sizes
    on = dict(got.supports)
    floor_objs = [i for i in range(len(sizes)) if i not in on and setup.mount[i] <= 0.0 and not setup.hung[i]]
    movable = [i for i in floor_objs if not setup.fixed[i]]
    group_of = got.group_of
    group_size = np.bincount(group_of[floor_objs], minlength=int(group_of.max(initial=0)) + 1)  # floor objects per group
    dominants = {int(lay.dominant) for lay, _, _ in got.layouts}
    watch = got.watch or []
    view_ends = {j for _, j in watch}  # the far ends of the views (the TVs' supports)
    faulty = lambda p, y: sum(f is not None for f in view_faults(p, y, sizes, got.heights, watch, got.on))  # noqa: E731
    faults = faulty(pos, yaw) if watch else 0  # faulty views of the poses so far
    moved = []
    for k in movable:
        prior = setup.walls[k]
        if not stands_against_wall(prior):
            continue
        grouped = group_size[group_of[k]] > 1
        if grouped and k in dominants:
            continue  # its group is laid out around it: moving it alone would break them all
        if back_gaps(pos[k:k + 1, [0, 2]], yaw[k:k + 1], sizes[k, 2], room.floor)[0] <= STRANDED_GAP:
            continue
        if grouped:  # its templates place it: only straight back, facing as it does, to the wall behind it
            facing = np.array([np.sin(yaw[k]), np.cos(yaw[k])])
            behind = ray_to_walls(pos[k, [0, 2]] - sizes[k, 2] / 2.0 * facing, -facing, room.floor)
            if not (STRANDED_GAP < behind <= (VIEW_BACK_SHIFT if k in view_ends else BACK_SHIFT)):
                continue
            scan = WallPose((pos[k, [0, 2]] - (behind - WALL_GAP) * facing)[None], np.array([yaw[k]]), np.zeros(1, dtype=int))
        else:
            scan = wall_scan_poses(prior, room.floor, sizes[k])
        if not len(scan.positions):
            continue
        members, all_pos, all_yaw, clean = clear_moves(pos, yaw, setup, got.supports, k, scan.positions, scan.yaws,
                                                       room.floor)
        if not clean.any():
            continue
        ok = np.flatnonzero(clean)
        c = int(ok[np.argmin(np.linalg.norm(scan.positions[ok] - pos[k, [0, 2]], axis=1))])
        new_pos, new_yaw = pos.copy(), yaw.copy()
        new_pos[members], new_yaw[members] = all_pos[c], all_yaw[c]
        if watch:
            after = faulty(new_pos, new_yaw)
            if grouped and after > faults:
                continue  # the wall behind it is not worth the view from the sofa (what now stands in it)
            faults = after
        pos, yaw = new_pos, new_yaw
        moved.append(int(k))
    if moved:
        pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return pos, yaw, rep, moved


def flush(room: Room, setup: Setup, got: Draw, pos, yaw, rep, labels=None) -> tuple:
    """Push wall-standing pieces back onto the wall behind them, square to it, as people push furniture.

    A floor piece (not fixed, hung or on a top) whose class stands against a wall (its wall prior,
    :func:`~synthesis.online.placement.labelled_wall_prior` included) and whose back edge's middle
    is more than :data:`FLUSH_MIN` and at most :data:`FLUSH_REACH` from the wall straight behind it,
    facing within :data:`FLUSH_ANGLE` of that wall's normal, is turned square to the wall and moved
    straight back until its back is :data:`WALL_GAP` from it (or, where the turn does not stand
    clear, only moved back), with what stands on it; only to a place clear of the room, the
    openings' clearances and every other object by bounding boxes, so nothing collides that did
    not. In the example homes a wall-standing piece's back is 1 cm from its wall (median); the
    solver leaves them where the drawn gaps and the pushes put them. A piece whose front nobody sees
    (``labels`` of :data:`ROUND_LABELS`: a potted plant) is pushed onto the wall nearest its centre
    instead, keeping the turn it was drawn with (its box's edge nearest the wall on it). Returns ``(positions, yaws,
    report, moved)``."""
    sizes = setup.sizes
    on = dict(got.supports)
    normals = inward_normals(room.floor)
    moved = []
    for k in range(len(sizes)):
        if k in on or setup.mount[k] > 0.0 or setup.hung[k] or setup.fixed[k]:
            continue
        if not stands_against_wall(setup.walls[k]):
            continue
        if labels is not None and labels[k] in ROUND_LABELS:  # onto the nearest wall, turned as it was drawn
            (e,), _, (heading,) = nearest_wall(pos[k, [0, 2]][None], room.floor)
            rel = float(yaw[k] - heading)
            reach = float(half_extents(sizes[k], rel)[0])  # its box along the normal
            along = float((pos[k, [0, 2]] - room.floor[e]) @ normals[e])
            gap = along - reach  # its box's gap to that wall
            if not (FLUSH_MIN < gap <= FLUSH_REACH):
                continue
            cxz = (pos[k, [0, 2]] - (gap - WALL_GAP) * normals[e])[None]
            cyaw = np.array([yaw[k]])
        else:
            facing = np.array([np.sin(yaw[k]), np.cos(yaw[k])])
            back = pos[k, [0, 2]] - sizes[k, 2] / 2.0 * facing
            gap, e = ray_hit(back, -facing, room.floor)
            if not (FLUSH_MIN < gap <= FLUSH_REACH):
                continue
            square = float(np.arctan2(normals[e, 0], normals[e, 1]))
            if abs(float(wrap_angle(yaw[k] - square))) > FLUSH_ANGLE:
                continue
            along = float((pos[k, [0, 2]] - room.floor[e]) @ normals[e])
            flush = pos[k, [0, 2]] + (sizes[k, 2] / 2.0 + WALL_GAP - along) * normals[e]
            cxz = np.stack([flush, pos[k, [0, 2]] - (gap - WALL_GAP) * facing])
            cyaw = np.array([square, yaw[k]])
        members, all_pos, all_yaw, clean = clear_moves(pos, yaw, setup, got.supports, k, cxz, cyaw, room.floor)
        if not clean.any():
            continue
        c = int(np.flatnonzero(clean)[0])
        pos, yaw = pos.copy(), yaw.copy()
        pos[members], yaw[members] = all_pos[c], all_yaw[c]
        moved.append(int(k))
    if moved:
        pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return pos, yaw, rep, moved


def square_up(room: Room, setup: Setup, got: Draw, pos, yaw, rep) -> tuple:
    """Turn floor pieces that stand nearly square to their nearest wall (within :data:`SNAP_ANGLE`)
    exactly square, with what stands on them, where the turn stands clear by bounding boxes: people
    line a chair up with the room, a solver leaves it 2 degrees off (in the example homes a chair
    stands 0.2 degrees off square, median; arranged, 1.7). Returns ``(positions, yaws, report, moved)``."""
    from .pbd import square_to_walls

    sizes = setup.sizes
    on = dict(got.supports)
    moved = []
    pos0, yaw0 = pos, yaw
    for k in range(len(sizes)):
        if k in on or setup.mount[k] > 0.0 or setup.hung[k] or setup.fixed[k]:
            continue
        square = float(square_to_walls(pos[k, [0, 2]][None], yaw[k:k + 1], room.floor)[0])
        off = abs(float(wrap_angle(square - yaw[k])))
        if not (1e-6 < off <= SNAP_ANGLE):
            continue
        members, others, boxes, all_pos, all_yaw = carried_moves(pos, yaw, sizes, k, got.supports,
                                                                 pos[k, [0, 2]][None], np.array([square]))
        # what it already overlaps by its box (a chair tucked under its table) is judged by the solver's report
        apart = ~_boxes_overlap(pos[k], yaw[k], sizes[k], pos[others], yaw[others], sizes[others])
        kept = (boxes[0][apart], boxes[1][apart], boxes[2][apart])
        if box_clean(all_pos, all_yaw, sizes[members], room.floor, kept, setup.obstacles)[0]:
            pos, yaw = pos.copy(), yaw.copy()
            pos[members], yaw[members] = all_pos[0], all_yaw[0]
            moved.append(int(k))
    if moved:
        before = (rep.max_overlap, rep.max_outside)
        turned = settled(room, setup, got, pos, yaw)
        if turned[2].max_overlap > before[0] + SNAP_TOL or turned[2].max_outside > before[1] + SNAP_TOL:
            return pos0, yaw0, rep, []  # a turn pressed into what it stood against: none is kept
        pos, yaw, rep = turned
    return pos, yaw, rep, moved


def _boxes_overlap(p, y, size, others_pos, others_yaw, others_size) -> np.ndarray:
    """``(m,)`` whether the plan box of one object (``p (3,)``, ``y``, ``size (3,)``) overlaps each other's
    (height ranges included)."""
    import shapely

    from ..room import box_corners

    mine = shapely.Polygon(box_corners(p[None], np.array([y]), size[None])[0])
    theirs = shapely.polygons(box_corners(others_pos, others_yaw, others_size))
    low = np.maximum(p[1], others_pos[:, 1])
    high = np.minimum(p[1] + size[1], others_pos[:, 1] + others_size[:, 1])
    return shapely.intersects(mine, theirs) & (high > low)
