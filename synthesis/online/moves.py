"""Moving one object after solving: rays to the walls, carrying what stands on it, settling again.

The repair (:mod:`synthesis.online.repair`) and the moves back to the walls
(:mod:`synthesis.online.wallmoves`) move an object with what stands on it
(:func:`carried_moves`), find the wall behind it (:func:`ray_hit`) and settle
the state they reach with no template iterations (:func:`settled`).
"""

from __future__ import annotations

import numpy as np

from ..learn.graph import relative_transform
from ..room import Room, box_corners
from .pbd import solve
from .placement import box_clean, group_poses
from .state import Draw, Setup

__all__ = ["ray_to_walls", "ray_hit", "carried_moves", "clear_moves", "settled"]


def ray_to_walls(point, direction, floor) -> float:
    """Metres from ``point`` (2,) along unit ``direction`` (2,) to the first floor edge it meets (inf: none)."""
    return ray_hit(point, direction, floor)[0]


def ray_hit(point, direction, floor) -> tuple:
    """``(metres, edge)``: how far from ``point`` (2,) along unit ``direction`` (2,) the first floor edge is,
    and which (``(inf, -1)``: none)."""
    a = np.asarray(floor, dtype=np.float64)
    e = np.roll(a, -1, axis=0) - a
    q = a - np.asarray(point, dtype=np.float64)
    den = direction[0] * e[:, 1] - direction[1] * e[:, 0]
    ok = np.abs(den) > 1e-12
    t = np.where(ok, (q[:, 0] * e[:, 1] - q[:, 1] * e[:, 0]) / np.where(ok, den, 1.0), np.inf)
    u = np.where(ok, (q[:, 0] * direction[1] - q[:, 1] * direction[0]) / np.where(ok, den, 1.0), -1.0)
    hit = ok & (t >= 0) & (u >= 0) & (u <= 1)
    if not hit.any():
        return float("inf"), -1
    k = int(np.flatnonzero(hit)[np.argmin(t[hit])])
    return float(t[k]), k


def carried_moves(pos, yaw, sizes, k, supports, cxz, cyaw) -> tuple:
    """Object ``k`` moved to each candidate (x, z) ``cxz (c, 2)`` / yaw ``cyaw (c,)`` at its own height,
    with what stands on it (``supports``: ``(i, j)`` pairs, i on j) carried rigidly.

    Returns ``members (m,)`` (k first), ``others`` (every other object), ``boxes`` (their bounding
    boxes for :func:`~synthesis.online.placement.box_clean`), ``all_pos (c, m, 3)``, ``all_yaw (c, m)``.
    """
    members = np.r_[k, np.array([i for i, j in supports if j == k], dtype=int)]
    rel = np.stack([relative_transform(pos[k], yaw[k], pos[m], yaw[m]) for m in members])
    others = np.setdiff1d(np.arange(len(sizes)), members)
    boxes = (box_corners(pos[others], yaw[others], sizes[others]), pos[others, 1], pos[others, 1] + sizes[others, 1])
    dom = np.stack([cxz[:, 0], np.full(len(cxz), pos[k, 1]), cxz[:, 1]], axis=1)
    all_pos, all_yaw = group_poses(dom, cyaw, rel)
    return members, others, boxes, all_pos, all_yaw


def clear_moves(pos, yaw, setup: Setup, supports, k, cxz, cyaw, floor) -> tuple:
    """:func:`carried_moves` of object ``k`` to each candidate (``cxz (c, 2)``, ``cyaw (c,)``) and which of
    them stand clear of the room ``floor``, the openings' clearances and every other object by bounding
    boxes (:func:`~synthesis.online.placement.box_clean`). Returns ``members (m,)``, ``all_pos (c, m, 3)``,
    ``all_yaw (c, m)`` and ``clean (c,)`` bool."""
    members, _, boxes, all_pos, all_yaw = carried_moves(pos, yaw, setup.sizes, k, supports, cxz, cyaw)
    return members, all_pos, all_yaw, box_clean(all_pos, all_yaw, setup.sizes[members], floor, boxes, setup.obstacles)


def settled(room: Room, setup: Setup, got: Draw, pos, yaw, walls_hold: bool = False) -> tuple:
    """``solve`` with no iterations: ``(positions, yaws, report)`` of a state the repair moves reached
    (supports put on their tops; the report measures overlaps and template errors). ``walls_hold``:
    an object in an opening's clearance with no way out inside the room stays in it (the repair's
    settling; ``solve``)."""
    return solve(pos, yaw, setup.proxies, room.floor, setup.obstacles, got.templates, (), iterations=0, settle=0,
                 heights=got.heights, floor_y=room.floor_y, supports=got.supports, sizes=setup.sizes,
                 bases=setup.bases, walls_hold=walls_hold, fixed=setup.fixed)
