"""Wall attributes of placed objects: distance, orientation and position along a wall.

For an object with footprint centre ``c`` and yaw ``theta`` in a room whose
floor polygon has positive shoelace area (inside to the left of each edge in
a plot with x right and z up), the nearest wall is the polygon edge closest to
``c``. Attributes (all ``(n,)`` float64 arrays):

``distance``
    Distance from ``c`` to that edge, metres.
``gap``
    Distance from the object's footprint box to the edge (distance minus the
    box's half extent along the wall's normal); about 0 for an object standing
    against the wall, negative when the box crosses it.
``orientation``
    ``wrap(theta - heading(n))`` where ``n`` is the edge's inward normal and
    ``heading(dx, dz) = atan2(dx, dz)`` (so an object whose back is against
    the wall, facing into the room, has orientation 0).
``along``
    Position of the foot of the perpendicular along the edge, as a fraction
    in [0, 1] from the edge's start.
``wall_length``
    Length of that edge, metres.
``elevation``
    Height of the object's bottom above the floor, metres.
``supported``
    1.0 where the object stands on another one (its bottom within
    :data:`SUPPORT_TOL` of that one's top, its centre over that one's
    footprint box: a lamp on a nightstand, a TV on its stand), else 0.0. An
    object above the floor and on nothing hangs (a painting, a light switch,
    a wall cabinet).
"""

from __future__ import annotations

import numpy as np

from ..room import wrap_angle
from .graph import relative_transform

__all__ = ["point_segment_distance", "inward_normals", "nearest_wall", "wall_attributes", "WALL_FIELDS"]

WALL_FIELDS = ("distance", "gap", "orientation", "along", "wall_length", "elevation", "supported")
#: metres between an object's bottom and another's top for the one to stand on the other
SUPPORT_TOL = 0.03


def point_segment_distance(points, seg_a, seg_b):
    """Distances and projection fractions of points to segments.

    Parameters
    ----------
    points : (n, 2) float
    seg_a, seg_b : (m, 2) float

    Returns
    -------
    dist : (n, m) float
    t : (n, m) float in [0, 1]
    """
    p = np.asarray(points, dtype=np.float64)[:, None, :]
    a = np.asarray(seg_a, dtype=np.float64)[None]
    b = np.asarray(seg_b, dtype=np.float64)[None]
    ab = b - a
    denom = np.maximum((ab**2).sum(-1), 1e-18)
    t = np.clip(((p - a) * ab).sum(-1) / denom, 0.0, 1.0)
    foot = a + t[..., None] * ab
    return np.linalg.norm(p - foot, axis=-1), t


def inward_normals(polygon) -> np.ndarray:
    """Unit inward normals ``(m, 2)`` of a positive-area polygon's edges."""
    p = np.asarray(polygon, dtype=np.float64)
    e = np.roll(p, -1, axis=0) - p
    n = np.stack([-e[:, 1], e[:, 0]], axis=1)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-18)


def nearest_wall(points, polygon) -> tuple:
    """The edge of a positive-area ``polygon (m, 2)`` nearest each of ``points (k, 2)``.

    Returns
    -------
    wall : (k,) int
        Its index (the first of the nearest on ties).
    distance : (k,) float
        Metres to it.
    heading : (k,) float
        The yaw facing along its inward normal, into the room.
    """
    poly = np.asarray(polygon, dtype=np.float64)
    dist, _ = point_segment_distance(np.asarray(points, dtype=np.float64).reshape(-1, 2), poly, np.roll(poly, -1, axis=0))
    wall = np.argmin(dist, axis=1)
    normal = inward_normals(poly)[wall]
    return wall, dist[np.arange(len(wall)), wall], np.arctan2(normal[:, 0], normal[:, 1])


def wall_attributes(room) -> dict:
    """Wall attributes of every object in ``room``: ``{field: (n,) float64}``."""
    n = len(room.objects)
    if n == 0:
        return {f: np.zeros(0) for f in WALL_FIELDS}
    poly = room.floor
    a, b = poly, np.roll(poly, -1, axis=0)
    centres = np.stack([o.position[[0, 2]] for o in room.objects])
    yaw = np.array([o.yaw for o in room.objects])
    size = np.stack([o.size for o in room.objects])
    dist, t = point_segment_distance(centres, a, b)
    k = np.argmin(dist, axis=1)
    rows = np.arange(n)
    normal = inward_normals(poly)[k]
    heading = np.arctan2(normal[:, 0], normal[:, 1])
    orientation = wrap_angle(yaw - heading)
    # half extent of the footprint box along the wall normal
    c, s = np.cos(orientation), np.sin(orientation)
    half = 0.5 * (np.abs(c) * size[:, 2] + np.abs(s) * size[:, 0])
    pos = np.stack([o.position for o in room.objects]).astype(np.float64)
    bottom, top = pos[:, 1], pos[:, 1] + size[:, 1]
    # j supports i: i's bottom at j's top and i's centre inside j's footprint box (in j's frame)
    rel = relative_transform(pos[None, :], yaw[None, :], pos[:, None], yaw[:, None])  # (i, j, 4)
    over = (np.abs(rel[..., 0]) <= size[None, :, 0] / 2.0) & (np.abs(rel[..., 2]) <= size[None, :, 2] / 2.0)
    on = over & (np.abs(bottom[:, None] - top[None, :]) <= SUPPORT_TOL) & ~np.eye(n, dtype=bool)
    return {
        "distance": dist[rows, k],
        "gap": dist[rows, k] - half,
        "orientation": orientation,
        "along": t[rows, k],
        "wall_length": np.linalg.norm(b - a, axis=1)[k],
        "elevation": bottom - float(room.floor_y),
        "supported": on.any(axis=1).astype(np.float64),
    }
