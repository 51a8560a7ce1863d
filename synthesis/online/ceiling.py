"""Ceiling lights where people hang them: spread over the room, or over its table.

In the example homes a pendant lamp hangs over the middle of the room it
lights (its footprint 0.8 m from the nearest wall, median) or over the dining
table; several in one room share it out. Placed as a member of a group, a
ceiling light follows its template instead, which often puts it near a wall
(0.5 m) or straight over a bed or a sofa. :func:`hang_lights` moves each
ceiling-hung light (``Setup.ceiling``; not fixed, not on a wall) after solving:
the floor is split into as many parts as there are such lights (k-means over
a grid of the floor, seeded), each light goes to the middle of its part, or
over the middle of a table standing in that part (:data:`TABLE_LABELS`), at the
nearest place clear of every other object by bounding boxes, square to the
walls as a person inserts it; a light not over a table goes to the nearest such
place over open floor (:data:`FLOOR_CLEAR` from every floor piece in plan)
where its search finds one.
"""

from __future__ import annotations

import numpy as np

from ..room import Room, box_corners
from .moves import clear_moves, settled
from .pbd import square_to_walls
from .state import Draw, Setup

__all__ = ["TABLE_LABELS", "TABLE_WALL_GAP", "GRID", "SEARCH", "FLOOR_CLEAR", "light_spots", "hang_lights"]


#: labels of the tables a ceiling light hangs over when one stands in its part of the room
TABLE_LABELS = ("dining table", "table", "coffee table", "kitchen table", "round table")
#: metres a table's footprint stands clear of every wall for a light to hang over it (one pushed
#: against a wall, a desk's use, is not what a room's light is hung over)
TABLE_WALL_GAP = 0.3
#: metres between the grid points the floor is split over
GRID = 0.1
#: metres around its spot within which a light looks for a clear place
SEARCH = 0.8
#: metres of plan clearance from every floor piece a light not over a table keeps where its search finds
#: one (the homes' lights hang 0.23 m from the nearest piece in plan, median; the middle of a bedroom's floor
#: is often the edge of its bed)
FLOOR_CLEAR = 0.2
#: Lloyd iterations of the k-means
ROUNDS = 25


def _grid(floor: np.ndarray, margin: float) -> np.ndarray:
    """``(g, 2)`` grid points inside ``floor (m, 2)`` at least ``margin`` from its edges (all inside points
    when none is that far)."""
    import shapely

    poly = shapely.Polygon(floor)
    x0, z0, x1, z1 = poly.bounds
    xs, zs = np.meshgrid(np.arange(x0 + GRID / 2, x1, GRID), np.arange(z0 + GRID / 2, z1, GRID))
    pts = np.stack([xs.ravel(), zs.ravel()], axis=1)
    inner = poly.buffer(-margin)
    keep = shapely.contains_xy(inner, pts[:, 0], pts[:, 1]) if not inner.is_empty else np.zeros(len(pts), bool)
    if not keep.any():
        keep = shapely.contains_xy(poly, pts[:, 0], pts[:, 1])
    return pts[keep]


def light_spots(floor, k: int, rng, margin: float = 0.3) -> np.ndarray:
    """``(k, 2)`` places that share the floor polygon ``floor (m, 2)`` out among ``k`` lights: the centres
    of a k-means split of a grid of the floor (points at least ``margin`` from the walls), started
    k-means++ style with ``rng``."""
    pts = _grid(np.asarray(floor, dtype=np.float64), margin)
    if len(pts) == 0:
        return np.repeat(np.asarray(floor, dtype=np.float64).mean(axis=0)[None], k, axis=0)
    if k == 1:
        return pts.mean(axis=0)[None]
    centres = [pts[rng.integers(len(pts))]]
    for _ in range(1, k):
        d2 = np.min(((pts[:, None] - np.asarray(centres)[None]) ** 2).sum(-1), axis=1)
        centres.append(pts[rng.choice(len(pts), p=d2 / d2.sum())] if d2.sum() > 0 else pts[rng.integers(len(pts))])
    c = np.asarray(centres)
    for _ in range(ROUNDS):
        part = np.argmin(((pts[:, None] - c[None]) ** 2).sum(-1), axis=1)
        new = np.stack([pts[part == j].mean(axis=0) if (part == j).any() else c[j] for j in range(k)])
        if np.allclose(new, c):
            break
        c = new
    return c


def hang_lights(room: Room, setup: Setup, got: Draw, pos, yaw, rep, labels, rng, settle: bool = True) -> tuple:
    """Move the ceiling-hung lights to their spots (module docstring). ``labels``: each item's label.
    Returns ``(positions, yaws, report, moved)``."""
    lights = [i for i in np.flatnonzero(setup.ceiling) if not setup.fixed[i] and not setup.hung[i]]
    if not lights:
        return pos, yaw, rep, []
    floor = np.asarray(room.floor, dtype=np.float64)
    spots = light_spots(floor, len(lights), rng)
    tables = [i for i, lab in enumerate(labels) if lab in TABLE_LABELS and setup.mount[i] <= 0.0
              and _wall_gap(pos[i], yaw[i], setup.sizes[i], floor) >= TABLE_WALL_GAP]
    if tables:  # a table in a light's part of the room: the light hangs over it
        part = np.argmin(((pos[tables][:, None, [0, 2]] - spots[None]) ** 2).sum(-1), axis=1)
        for j in range(len(spots)):
            mine = [t for t, p in zip(tables, part) if p == j]
            if mine:
                big = max(mine, key=lambda t: float(setup.sizes[t, 0] * setup.sizes[t, 2]))
                spots[j] = pos[big, [0, 2]]
    # each light to the spot nearest where it is (a greedy matching, the largest light first)
    from scipy.optimize import linear_sum_assignment

    cost = ((pos[lights][:, None, [0, 2]] - spots[None]) ** 2).sum(-1)
    rows, cols = linear_sum_assignment(cost)
    pos, yaw = pos.copy(), yaw.copy()
    moved = []
    # square to the nearest wall, the quarter turn nearest yaw 0 (as a light is inserted)
    turns = square_to_walls(spots, np.zeros(len(spots)), floor)
    offsets = _search_offsets()
    over_table = {c for c in range(len(spots)) if tables and any(np.allclose(spots[c], pos[t, [0, 2]]) for t in tables)}
    for r, c in zip(rows, cols):
        k = lights[r]
        cand = spots[c][None] + offsets
        members, all_pos, all_yaw, clean = clear_moves(pos, yaw, setup, got.supports, k, cand,
                                                       np.full(len(cand), turns[c]), floor)
        if not clean.any():
            continue
        if c not in over_table:  # over open floor, not straddling the edge of a bed or a sofa, where it can
            clear = clean & (_plan_clearance(cand, turns[c], setup.sizes[k], pos, yaw, setup.sizes,
                                             _floor_pieces(setup, got, k)) >= FLOOR_CLEAR)
            clean = clear if clear.any() else clean
        first = int(np.flatnonzero(clean)[0])
        pos[members], yaw[members] = all_pos[first], all_yaw[first]
        moved.append(int(k))
    if moved and settle:  # else the caller settles once after every pass (``rep`` is then the state before)
        pos, yaw, rep = settled(room, setup, got, pos, yaw)
    return pos, yaw, rep, moved


def _floor_pieces(setup: Setup, got: Draw, light: int) -> np.ndarray:
    """Indices of the pieces standing on the floor (not hung, not on a top, not the light)."""
    on = dict(got.supports)
    return np.array([i for i in range(len(setup.sizes)) if i != light and i not in on and setup.mount[i] <= 0.0
                     and not setup.hung[i] and not setup.ceiling[i]], dtype=int)


def _plan_clearance(cand, turn: float, size, pos, yaw, sizes, pieces) -> np.ndarray:
    """``(c,)`` metres in plan from a light's footprint at each candidate centre ``cand (c, 2)`` (turned
    ``turn``, ``size (3,)``) to the nearest footprint of ``pieces`` (inf when there are none)."""
    import shapely

    if not len(pieces):
        return np.full(len(cand), np.inf)
    mine = shapely.polygons(box_corners(np.column_stack([cand[:, 0], np.zeros(len(cand)), cand[:, 1]]),
                                        np.full(len(cand), turn), np.broadcast_to(size, (len(cand), 3))))
    theirs = shapely.union_all(shapely.polygons(box_corners(pos[pieces], yaw[pieces], sizes[pieces])))
    return shapely.distance(mine, theirs)


def _wall_gap(p, yaw, size, floor) -> float:
    """Metres from an object's footprint (position ``p (3,)``, ``yaw``, ``size (3,)``) to the nearest wall."""
    import shapely

    corners = box_corners(p[None], np.array([yaw]), size[None])[0]
    return float(shapely.Polygon(corners).distance(shapely.LinearRing(floor)))


def _search_offsets() -> np.ndarray:
    """``(s, 2)`` plan offsets within :data:`SEARCH` of a spot on a :data:`GRID` grid, the nearest first."""
    r = np.arange(-SEARCH, SEARCH + 1e-9, GRID)
    dx, dz = np.meshgrid(r, r)
    off = np.stack([dx.ravel(), dz.ravel()], axis=1)
    off = off[np.hypot(off[:, 0], off[:, 1]) <= SEARCH + 1e-9]
    return off[np.argsort(np.hypot(off[:, 0], off[:, 1]), kind="stable")]
