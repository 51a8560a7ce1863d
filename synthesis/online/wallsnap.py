"""Group members that stand at a wall by their label, moved onto one.

A group is laid out from its templates around its dominant, and a member's
relative pose is drawn from the corpus pairs: a dresser beside a bed stands
wherever some home's dresser stood from its bed, which in a room of
another shape is often out on the floor, 0.4 to 1.5 m from every wall. In
the Sweet Home 3D homes every floor-standing dresser, tv unit, dishwasher
and washbasin, and nine nightstands in ten, stand within 0.1 m of a wall.
:func:`snap_to_walls` moves such a member (a floor piece of
:data:`~synthesis.online.placement.WALL_LABELS`, not the dominant) onto a
wall near it, its back :data:`WALL_GAP` from the wall's line, facing the
room: the wall is the one, among those within :data:`WALL_CHOICE` of the
nearest to its centre, whose inward heading is nearest its own (a
nightstand by a bed's head in a corner keeps the bed's facing; a dresser
drawn sideways to its wall turns), its centre kept along the wall so that
its width stays on that edge. :func:`snap_members` does so for every
candidate pose of a group, leaving a member where its template put it
wherever the move would stand it in another member's box (a dresser
snapped behind the head of the bed it belongs with); the placement weighs
each candidate's moves (:data:`SNAP_WEIGHT`) and the moves it could not
make (:data:`STAY_WEIGHT`), and the solver holds each
member standing on its wall there (a wall constraint of stiffness 1) while
the templates slide it along.
"""

from __future__ import annotations

import numpy as np

from ..learn.walls import inward_normals, point_segment_distance
from ..room import box_corners, quads_overlap, wrap_angle

__all__ = ["WALL_GAP", "WALL_CHOICE", "SNAP_WEIGHT", "STAY_WEIGHT", "SNAPPED", "snap_to_walls", "snap_members"]

#: metres between a wall and the back of an object set on it
WALL_GAP = 0.002
#: metres beyond the nearest wall within which a wall is a member's choice (the nearest in heading wins)
WALL_CHOICE = 0.3
#: cost per metre a group member is moved onto a wall, beside the placement's penetration metres
SNAP_WEIGHT = 0.2
#: cost per metre a group member would have moved onto a wall but stays (the move stood it in another member)
STAY_WEIGHT = 0.5
#: metres from its pose on its wall within which a member stands on it (and is held there)
SNAPPED = 0.01


def snap_to_walls(xz, yaws, sizes, floor) -> tuple:
    """Poses with the back on a wall near each piece, facing the room.

    Parameters
    ----------
    xz : (n, 2) float
        Footprint centres (x, z).
    yaws : (n,) float
    sizes : (n, 3) float
        Each piece's (w, h, d).
    floor : (m, 2) float
        The room's floor polygon.

    Returns
    -------
    positions : (n, 2) float
    yaws : (n,) float
        The chosen wall's inward heading.
    walls : (n,) int
        The floor edge each piece stands on.
    moved : (n,) float
        Metres each centre moved.
    """
    xz = np.asarray(xz, dtype=np.float64).reshape(-1, 2)
    yaws = np.asarray(yaws, dtype=np.float64).reshape(-1)
    sizes = np.asarray(sizes, dtype=np.float64).reshape(-1, 3)
    floor = np.asarray(floor, dtype=np.float64)
    a, b = floor, np.roll(floor, -1, axis=0)
    dist, t = point_segment_distance(xz, a, b)  # (n, m)
    normal = inward_normals(floor)
    heading = np.arctan2(normal[:, 0], normal[:, 1])
    turn = np.abs(wrap_angle(yaws[:, None] - heading[None, :]))
    near = dist <= dist.min(axis=1, keepdims=True) + WALL_CHOICE
    wall = np.argmin(np.where(near, turn, np.inf), axis=1)
    rows = np.arange(len(xz))
    edge = b[wall] - a[wall]
    length = np.linalg.norm(edge, axis=1)
    unit = edge / np.maximum(length, 1e-12)[:, None]
    half = sizes[:, 0] / 2.0
    along = t[rows, wall] * length
    along = np.where(length >= 2.0 * half, np.clip(along, half, length - half), length / 2.0)
    out = a[wall] + along[:, None] * unit + (sizes[:, 2] / 2.0 + WALL_GAP)[:, None] * normal[wall]
    return out, heading[wall], wall, np.linalg.norm(out - xz, axis=1)


def snap_members(positions, yaws, sizes, snap, floor, min_overlap: float = 0.01) -> np.ndarray:
    """Move the ``snap`` members of candidate group poses onto walls, in place.

    Parameters
    ----------
    positions : (c, k, 3) float
        Candidate poses of a group's k members (changed in place).
    yaws : (c, k) float
        Changed in place.
    sizes : (k, 3) float
    snap : (k,) bool
        The members to move (:func:`snap_to_walls`); one whose moved box would
        overlap another member's (where their heights overlap by more than
        ``min_overlap``) stays.
    floor : (m, 2) float

    Returns
    -------
    moved : (c,) float
        Metres the members of each candidate moved, summed.
    left : (c,) float
        Metres the members that stayed would have moved, summed.
    """
    sizes = np.asarray(sizes, dtype=np.float64).reshape(-1, 3)
    s = np.flatnonzero(np.asarray(snap, dtype=bool))
    c, k = positions.shape[:2]
    if not len(s):
        return np.zeros(c), np.zeros(c)
    xz, y, _, moved = snap_to_walls(positions[:, s][..., [0, 2]].reshape(-1, 2), yaws[:, s].reshape(-1),
                                    np.tile(sizes[s], (c, 1)), floor)
    new_pos, new_yaw = positions.copy(), yaws.copy()
    new_pos[:, s, 0], new_pos[:, s, 2] = xz[:, 0].reshape(c, -1), xz[:, 1].reshape(c, -1)
    new_yaw[:, s] = y.reshape(c, -1)
    size = np.broadcast_to(sizes, (c, k, 3))
    quads = box_corners(new_pos, new_yaw, size)  # (c, k, 4, 2)
    y0, y1 = new_pos[..., 1], new_pos[..., 1] + size[..., 1]
    hit = quads_overlap(quads[:, s, None], quads[:, None, :]) & (
        (np.minimum(y1[:, s, None], y1[:, None, :]) - np.maximum(y0[:, s, None], y0[:, None, :])) > min_overlap)  # (c, |s|, k)
    hit[:, np.arange(len(s)), s] = False
    ok = ~hit.any(axis=2)  # (c, |s|)
    rows, cols = np.nonzero(ok)
    positions[rows, s[cols]] = new_pos[rows, s[cols]]
    yaws[rows, s[cols]] = new_yaw[rows, s[cols]]
    moved = moved.reshape(c, -1)
    return np.where(ok, moved, 0.0).sum(axis=1), np.where(ok, 0.0, moved).sum(axis=1)
