"""A room's walls as flat panels with its doors and windows cut out, for drawing in 3D.

Each wall is an edge of the floor outline (:meth:`synthesis.room.Room.wall_segments`:
what the arranger keeps furniture inside of), from the floor (``room.floor_y``) to the
ceiling (``floor_y + height``). An opening cuts the wall it stands in: the edge its
centre is nearest, when that is within :data:`~synthesis.online.export.OPENING_WALL_DISTANCE`
and its width (local x) runs along it within :data:`~synthesis.online.export.OPENING_WALL_ANGLE`
(the rule a room file's openings are checked by). Along the wall it spans its width
about its centre's projection, clipped to the wall; up it spans from its bottom (a
door's from the floor, as :func:`~synthesis.online.roomcollide.opening_boxes` has it)
to its top, clipped to the wall's height. An opening standing in no wall (a roof
window over the floor) cuts nothing and is still listed, as an :class:`OpeningPane`
of its own.

What remains of a wall is split into rectangles (:class:`WallPanel`): the wall is cut
into columns at each opening's sides, each column keeps the spans between its
openings, and neighbouring columns that keep the same spans are one panel (a wall
without openings is one panel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .room import Room

__all__ = ["WallPanel", "OpeningPane", "wall_panels", "opening_panes"]

#: lengths (metres) below this are nothing: a column this narrow, a span this low
_EPS = 1e-6


@dataclass(frozen=True)
class WallPanel:
    """A solid rectangle of a wall, in the wall's vertical plane.

    Attributes
    ----------
    wall : int
        Index of the floor outline's edge it is part of.
    start, end : (2,) float
        Its bottom edge's ends, (x, z) metres, in the edge's direction.
    inward : (2,) float
        Unit (x, z) normal of the wall pointing into the room (left of the edge:
        the outline is counter-clockwise).
    bottom, top : float
        World heights (y) of its lower and upper edges.
    """

    wall: int
    start: np.ndarray
    end: np.ndarray
    inward: np.ndarray
    bottom: float
    top: float


@dataclass(frozen=True)
class OpeningPane:
    """A door or window as the rectangle it takes in its wall (or, standing in none, its own).

    Attributes
    ----------
    kind : str
        ``"door"`` or ``"window"``.
    name : str
    wall : int or None
        The edge it cuts, None when it stands in no wall.
    start, end : (2,) float
        Its bottom edge's ends, (x, z): along its wall, clipped to it, when it
        stands in one; else its own width about its centre.
    bottom, top : float
        World heights (y) of its lower and upper edges.
    inward : (2,) float or None
        Its wall's :attr:`WallPanel.inward`; None when it stands in no wall.
    """

    kind: str
    name: str
    wall: int | None
    start: np.ndarray
    end: np.ndarray
    bottom: float
    top: float
    inward: np.ndarray | None = None


def _wall_of(seg, o) -> tuple:
    """``(edge index or None, t0, t1)``: the edge of ``seg (n, 2, 2)`` opening ``o`` stands in
    and the span (metres from the edge's start) its width takes along it, clipped."""
    from .online.export import OPENING_WALL_ANGLE, OPENING_WALL_DISTANCE

    c = o.position[[0, 2]]
    d = seg[:, 1] - seg[:, 0]
    length = np.linalg.norm(d, axis=1)
    u = d / np.maximum(length[:, None], 1e-12)
    t = np.clip(np.einsum("ij,ij->i", c - seg[:, 0], u), 0.0, length)
    dist = np.linalg.norm(seg[:, 0] + u * t[:, None] - c, axis=1)
    width = np.array([np.cos(o.yaw), -np.sin(o.yaw)])  # local x in (x, z)
    along = np.abs(u @ width) >= np.cos(np.radians(OPENING_WALL_ANGLE))
    cand = np.flatnonzero((dist <= OPENING_WALL_DISTANCE) & along & (length > _EPS))
    if not len(cand):
        return None, 0.0, 0.0
    k = int(cand[np.argmin(dist[cand])])
    s = float(np.dot(c - seg[k, 0], u[k]))
    half = float(o.size[0]) / 2.0
    return k, max(0.0, s - half), min(float(length[k]), s + half)


def _spans(room: Room, o) -> tuple:
    """``(bottom, top)`` world heights of an opening, clipped to the wall's height."""
    floor, ceiling = float(room.floor_y), float(room.floor_y + room.height)
    bottom = floor if o.kind == "door" else float(o.position[1])
    top = float(o.position[1] + o.size[1])
    return min(max(bottom, floor), ceiling), min(max(top, floor), ceiling)


def opening_panes(room: Room) -> list:
    """Every door and window of ``room`` as an :class:`OpeningPane`, doors first."""
    seg = room.wall_segments()
    out = []
    for o in list(room.doors) + list(room.windows):
        k, t0, t1 = _wall_of(seg, o)
        bottom, top = _spans(room, o)
        inward = None
        if k is None:
            c, half = o.position[[0, 2]], float(o.size[0]) / 2.0
            width = np.array([np.cos(o.yaw), -np.sin(o.yaw)])
            start, end = c - half * width, c + half * width
        else:
            u = (seg[k, 1] - seg[k, 0]) / np.linalg.norm(seg[k, 1] - seg[k, 0])
            start, end, inward = seg[k, 0] + t0 * u, seg[k, 0] + t1 * u, np.array([-u[1], u[0]])
        out.append(OpeningPane(o.kind, o.name, k, start, end, bottom, top, inward))
    return out


def _solid(holes, bottom: float, top: float) -> tuple:
    """The spans of ``[bottom, top]`` outside the ``holes`` (a list of (lo, hi)), in order."""
    out, y = [], bottom
    for lo, hi in sorted(holes):
        if lo > y + _EPS:
            out.append((y, lo))
        y = max(y, hi)
    if top > y + _EPS:
        out.append((y, top))
    return tuple(out)


def wall_panels(room: Room) -> list:
    """The solid rest of every wall of ``room`` (module docstring), wall by wall, each
    wall's panels from its start to its end and bottom to top."""
    seg = room.wall_segments()
    floor, ceiling = float(room.floor_y), float(room.floor_y + room.height)
    cuts = {}  # edge -> [(t0, t1, bottom, top)]
    for o in list(room.doors) + list(room.windows):
        k, t0, t1 = _wall_of(seg, o)
        bottom, top = _spans(room, o)
        if k is not None and t1 > t0 + _EPS and top > bottom + _EPS:
            cuts.setdefault(k, []).append((t0, t1, bottom, top))
    out = []
    for k in range(len(seg)):
        a, b = seg[k]
        length = float(np.linalg.norm(b - a))
        if length <= _EPS:
            continue
        u = (b - a) / length
        inward = np.array([-u[1], u[0]])
        mine = cuts.get(k, [])
        edges = sorted({0.0, length, *(c[0] for c in mine), *(c[1] for c in mine)})
        columns = []  # (t0, t1, solid spans)
        for t0, t1 in zip(edges[:-1], edges[1:]):
            if t1 - t0 <= _EPS:
                continue
            mid = (t0 + t1) / 2.0
            spans = _solid([(c[2], c[3]) for c in mine if c[0] <= mid <= c[1]], floor, ceiling)
            if columns and columns[-1][2] == spans:
                columns[-1] = (columns[-1][0], t1, spans)
            else:
                columns.append((t0, t1, spans))
        for t0, t1, spans in columns:
            for lo, hi in spans:
                out.append(WallPanel(k, a + t0 * u, a + t1 * u, inward, lo, hi))
    return out
