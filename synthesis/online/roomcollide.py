"""Penetration of objects into the room: out of the floor polygon, through walls, into openings' clearances.

For every band hull vertex outside the floor polygon, its distance to the
boundary (right for concave, L-shaped rooms); for a reflex corner of the room
that pokes into a band hull, the distance that pushes the hull off it; for a
thin piece of wall right across a hull (no vertex of either inside the other),
the depth of the pieces outside the floor; and for doors and windows
(:func:`obstacles_for_room`), the band's penetration into the opening's
clearance box (:func:`room_penetration`, many objects at once:
:func:`room_penetrations`). Each comes with a push vector that undoes it (its
length the depth, except out of a clearance box or a thin wall, where the
shortest way out that stays in the room may be longer). The floor's edges are
kept per polygon (a small cache keyed by its bytes) and points are tested
against it with numpy (even-odd rule), not shapely: an arrangement asks
thousands of times.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..errors import RoomError
from ..room import normalise_polygon, shoelace_area
from .pairs import check_objects, world_bands
from .sat import check_polygon, convex_penetration, pad_polygons, sat

__all__ = ["EXIT_BISECTIONS", "THIN_MARGIN", "WALK_OUT_SILL", "WALK_OUT_TOP", "outside_depth", "room_penetration", "room_penetrations", "rings_cross",
           "near_boundary", "obstacles_for_room"]


#: bisection steps that cut a way out of an obstacle short where the walls stop it (:func:`_exit_move`)
EXIT_BISECTIONS = 12


def _closest_on_edges(points, s0, d, dd):
    """Closest point on the segments ``s0 + t d``, ``dd = |d|^2``, to each of ``points`` (k, 2):
    (k,) distance, (k, 2) point. The segments are shared by all points (``s0``, ``d`` (n, 2), ``dd``
    (n,)) or each point's own (``(k, n, 2)``, ``(k, n)``: a padded hull per point)."""
    px, pz = points[:, None, 0], points[:, None, 1]  # (k, 1)
    s0x, s0z, dx, dz = s0[..., 0], s0[..., 1], d[..., 0], d[..., 1]  # (n,) or (k, n)
    t = ((px - s0x) * dx + (pz - s0z) * dz) / np.where(dd > 0, dd, 1.0)  # (k, n)
    np.clip(t, 0.0, 1.0, out=t)
    cx, cz = s0x + t * dx, s0z + t * dz
    ex, ez = cx - px, cz - pz
    dist = np.sqrt(ex * ex + ez * ez)  # (k, n); np.linalg.norm's values, without its overhead
    m = dist.argmin(axis=1)
    k = np.arange(len(points))
    return dist[k, m], np.stack([cx[k, m], cz[k, m]], axis=1)


def _segment_closest(points, polygon):
    """Closest boundary point of ``polygon`` (n, 2) to each of ``points`` (k, 2): (k,) distance, (k, 2) point."""
    d = np.roll(polygon, -1, axis=0) - polygon
    return _closest_on_edges(points, polygon, d, np.einsum("nd,nd->n", d, d))


class _Floor:
    """A floor polygon's edges, kept for the many room tests of one arrangement."""

    __slots__ = ("ring", "s0", "s1", "d", "dd", "lo", "hi")

    def __init__(self, ring):
        self.ring = ring
        self.s0, self.s1 = ring, np.roll(ring, -1, axis=0)
        self.d = self.s1 - self.s0
        self.dd = np.einsum("nd,nd->n", self.d, self.d)
        self.lo, self.hi = np.minimum(self.s0, self.s1), np.maximum(self.s0, self.s1)

    def contains(self, pts) -> np.ndarray:
        """``(k,)`` bool: points inside (even-odd rule; points on the boundary may go either way,
        which no depth notices: their distance to the boundary is zero)."""
        x, z = pts[:, :1], pts[:, 1:]
        z0, z1 = self.s0[:, 1], self.s1[:, 1]
        up = (z0 > z) != (z1 > z)  # (k, n): the edge spans the point's z
        dz = np.where(z1 != z0, z1 - z0, 1.0)
        xi = self.s0[:, 0] + (z - z0) * self.d[:, 0] / dz
        return ((up & (x < xi)).sum(axis=1) % 2) == 1

    def closest(self, pts) -> tuple:
        """Nearest boundary point to each of ``pts (k, 2)``: ``(k,)`` distance, ``(k, 2)`` point."""
        return _closest_on_edges(pts, self.s0, self.d, self.dd)

    def depth(self, pts) -> tuple:
        """:func:`outside_depth` of ``pts (k, 2)``."""
        depth = np.zeros(len(pts))
        push = np.zeros((len(pts), 2))
        if len(pts):
            out = np.flatnonzero(~self.contains(pts))
            if len(out):
                depth[out], close = self.closest(pts[out])
                push[out] = close - pts[out]
        return depth, push


_FLOORS: dict = {}


def _floor_of(floor, name: str) -> _Floor:
    """The :class:`_Floor` of a validated polygon, cached by its bytes (an arrangement asks thousands of times)."""
    ring = check_polygon(floor, name)
    key = ring.tobytes()
    got = _FLOORS.get(key)
    if got is None:
        if len(_FLOORS) >= 64:
            _FLOORS.clear()
        got = _FLOORS[key] = _Floor(ring.copy())
    return got


def outside_depth(points, polygon) -> tuple:
    """How far points lie outside a (possibly concave) polygon.

    Parameters
    ----------
    points : (k, 2) float
    polygon : (n, 2) float
        Simple polygon (an L-shaped room works), either orientation.

    Returns
    -------
    depth : (k,) float64
        Distance of each outside point to the polygon's boundary; 0 inside
        and on the boundary.
    push : (k, 2) float64
        The vector that moves each outside point onto the boundary (its
        nearest boundary point minus the point); zeros inside.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    fl = _floor_of(polygon, "outside_depth polygon")
    if not np.isfinite(pts).all():
        raise RoomError("outside_depth points: expected finite values, found NaN or infinite values")
    return fl.depth(pts)


def room_penetration(proxy, position, yaw: float, floor, obstacles=(), min_overlap: float = 0.01) -> tuple:
    """Penetration of one placed object into the walls and the openings' clearances.

    Four measures, the deepest wins (the first listed on ties):

    * every band hull vertex outside ``floor``: its distance to the boundary
      (:func:`outside_depth`), push onto the boundary;
    * every floor vertex strictly inside a band hull (a reflex corner of a
      concave room poking into the object, which no hull vertex shows): the
      distance from it to the hull's boundary, push moving the hull off it;
    * a thin piece of wall right across a band hull, with no vertex of either
      inside the other (hull edges cross floor edges), or with only the
      corners of its end inside the hull, which the previous measure finds
      barely in (a 7.5 cm wall stub's end 0.6 mm into a cooker, a metre of
      it through): the separating-axis depth of the hull and each
      piece of it outside the floor (where a floor vertex is inside, only
      one deeper than it by :data:`THIN_MARGIN`);
    * every obstacle ``(y0, y1, polygon)`` (convex, world) whose height range
      overlaps a band by more than ``min_overlap``: :func:`convex_penetration`
      (obstacle as ``a``, the band as ``b``).

    For the last two the push is the shortest translation clear of the piece
    or obstacle that takes no vertex of the object farther out of the room
    (:func:`_exit_move`), so it may be longer than the depth: a door's
    clearance box reaching a wall does not push the object through the wall.

    Parameters
    ----------
    proxy : CollisionProxy
    position : (3,) float
    yaw : float
    floor : (n, 2) float
        The room's floor polygon (concave allowed).
    obstacles : sequence of (y0, y1, (k, 2) polygon)
        See :func:`obstacles_for_room`.
    min_overlap : float

    Returns
    -------
    depth : float
        0.0 when the object is inside the room and clear of every obstacle.
    push : (2,) float64
        The (x, z) translation that fixes the deepest penetration.
    """
    pos = np.asarray(position, dtype=np.float64).reshape(-1)
    if pos.shape != (3,) or not np.isfinite(pos).all() or not np.isfinite(yaw):
        raise RoomError(f"room_penetration position: expected finite (3,) and yaw, found {pos.tolist()}, {yaw!r}")
    depth, push = room_penetrations([proxy], pos[None], [float(yaw)], floor, obstacles, min_overlap=min_overlap)
    return float(depth[0]), push[0]


def _obstacle_arrays(obstacles):
    """``(polygons (o, K, 2) padded, counts (o,), heights (o, 2), lo (o, 2), hi (o, 2))`` of validated obstacles."""
    polys = [check_polygon(poly, f"obstacle {o}") for o, (_, _, poly) in enumerate(obstacles)]
    padded, counts = pad_polygons(polys)
    heights = np.array([[y0, y1] for y0, y1, _ in obstacles], dtype=np.float64)
    return padded, counts, heights, padded.min(axis=1), padded.max(axis=1)


def room_penetrations(proxies, positions, yaws, floor, obstacles=(), min_overlap: float = 0.01,
                      pushes: bool = True, walls_hold: bool = False) -> tuple:
    """:func:`room_penetration` of many placed objects at once (one vectorised pass).

    Parameters
    ----------
    proxies : list of CollisionProxy, length n
    positions : (n, 3) float
    yaws : (n,) float
    floor, obstacles, min_overlap
        As for :func:`room_penetration`.
    pushes : bool
        False: depths only (the pushes out of obstacles and thin walls,
        which search for a way that stays in the room, are left at zero).
    walls_hold : bool
        Out of an obstacle with no way out that stays in the room: True
        pushes only as far as the walls let it (it stays partly in the
        clearance), False takes the shortest way out, through the wall
        (:func:`_exit_move`).

    Returns
    -------
    depths : (n,) float64
    pushes : (n, 2) float64
    """
    fl = _floor_of(floor, "room_penetration floor")
    pos, yaw = check_objects(proxies, positions, yaws)
    n = len(proxies)
    depth, push = np.zeros(n), np.zeros((n, 2))
    if n == 0:
        return depth, push
    ys, hulls, counts, owner, _ = world_bands(proxies, pos, yaw)
    nb, k = hulls.shape[:2]
    real = np.arange(k)[None, :] < counts[:, None]  # (B, K) the padding left out
    verts = hulls[real]  # band after band
    vband = np.repeat(np.arange(nb), counts)
    vowner = owner[vband]
    blo, bhi = hulls.min(axis=1), hulls.max(axis=1)
    # every vertex within proxy.radius of the centre: a centre inside the room and farther than that
    # from every wall leaves nothing for the three wall measures to find
    radius = np.array([p.radius for p in proxies])
    walled = (fl.closest(pos[:, [0, 2]])[0] <= radius + 1e-9) | ~fl.contains(pos[:, [0, 2]])
    if walled.any():
        _wall_measures(fl, hulls, counts, owner, verts, vband, vowner, blo, bhi, walled, depth, push, pushes)
    if len(obstacles):
        opoly, ocount, oy, olo, ohi = _obstacle_arrays(obstacles)
        hit = ((np.minimum(oy[:, None, 1], ys[None, :, 1]) - np.maximum(oy[:, None, 0], ys[None, :, 0])) > min_overlap) & ~(
            (blo[None] > ohi[:, None]).any(axis=2) | (olo[:, None] > bhi[None]).any(axis=2))  # (o, B)
        oi, bi = np.nonzero(hit)  # obstacle after obstacle, bands in order
        if len(oi):
            dd, _ = sat(opoly[oi], ocount[oi], hulls[bi], counts[bi])
            obj = owner[bi]
            for i in np.unique(obj[dd > depth[obj]]):  # objects an obstacle goes deeper into than the walls
                rows = np.flatnonzero(obj == i)
                j = rows[int(np.argmax(dd[rows]))]
                depth[i] = dd[j]
                poly = opoly[oi[j], : ocount[oi[j]]]
                push[i] = _exit_move(poly, hulls[bi[j], : counts[bi[j]]], verts[vowner == i], fl,
                                     walls_hold)[1] if pushes else 0.0
    return depth, push


#: metres above the floor up to which a window's sill, and from which its top, make it a way out (a French window;
#: not the low glazing of a balcony's rail), kept clear as a door (:func:`obstacles_for_room`)
WALK_OUT_SILL, WALK_OUT_TOP = 0.3, 1.8
#: metres by which a piece of wall through a band hull must outreach the floor vertices inside it to be measured instead
THIN_MARGIN = 1e-4


def _wall_measures(fl, hulls, counts, owner, verts, vband, vowner, blo, bhi, walled, depth, push, pushes=True) -> None:
    """The first three measures of :func:`room_penetration` (the walls) for the ``walled`` objects, into
    ``depth (n,)`` and ``push (n, 2)`` (in place)."""
    sel = walled[vowner]
    d = np.zeros(len(verts))
    p = np.zeros((len(verts), 2))
    d[sel], p[sel] = fl.depth(verts[sel])
    # deepest vertex of each object (the first on ties)
    order = np.lexsort((np.arange(len(d)), -d, vowner))
    head = order[np.r_[True, vowner[order][1:] != vowner[order][:-1]]]
    for j in head[d[head] > depth[vowner[head]]]:
        depth[vowner[j]], push[vowner[j]] = d[j], p[j]
    out = np.zeros(len(hulls), dtype=bool)
    out[vband[d > 0]] = True
    # floor vertices strictly inside each band hull (the padding's zero-length edges do not count),
    # tested only where the vertex is inside the band's bounding box
    bands = np.flatnonzero(walled[owner])
    h = hulls[bands]
    e = np.roll(h, -1, axis=1) - h  # (b, K, 2)
    real = np.abs(e).sum(axis=2) > 0
    boxed = ((fl.ring[None] > blo[bands, None]) & (fl.ring[None] < bhi[bands, None])).all(axis=2)  # (b, m)
    rr, mm = np.nonzero(boxed)
    rel = fl.ring[mm][:, None, :] - h[rr]  # (P, K, 2)
    cross = e[rr, :, 0] * rel[..., 1] - e[rr, :, 1] * rel[..., 0]
    inside = ((cross > 1e-12) | ~real[rr]).all(axis=1)  # (P,)
    rr, mm = rr[inside], mm[inside]
    held_any = np.zeros(len(bands), dtype=bool)
    held_any[rr] = True
    if len(rr):
        # each such vertex's distance to its hull's boundary (padding edges have zero length: their
        # point is the first vertex, never nearer than the real edges), the farthest per band
        er = e[rr]
        dist, close = _closest_on_edges(fl.ring[mm], h[rr], er, np.einsum("pkd,pkd->pk", er, er))
        order = np.lexsort((mm, -dist, rr))
        head = order[np.r_[True, rr[order][1:] != rr[order][:-1]]]
        far_dist = np.zeros(len(bands))
        far_push = np.zeros((len(bands), 2))
        far_dist[rr[head]] = dist[head]
        far_push[rr[head]] = fl.ring[mm[head]] - close[head]
    spans = ((fl.lo[None] < bhi[bands, None]).all(axis=2) & (fl.hi[None] > blo[bands, None]).all(axis=2)).any(axis=1)
    # a thin piece of wall across the hull: no vertex showing it, or the corners of its end only, barely inside
    # (their distance to the hull's boundary is not how far the wall reaches through it)
    thin = ~out[bands] & spans
    if thin.any():  # the hulls' padding edges have zero length: they cross nothing
        thin[thin] = rings_cross(h[thin], fl.ring)
    for r in np.flatnonzero(held_any | thin):  # the few bands with something to measure, in order
        b = bands[r]
        i = owner[b]
        if held_any[r]:
            if far_dist[r] > depth[i]:
                depth[i], push[i] = float(far_dist[r]), far_push[r]
        if thin[r]:
            # a thin piece of wall crosses the hull (with no vertex on either side showing it, or with only the
            # corners of its end inside): the separating-axis depth of each piece of the hull out of the room;
            # where a floor vertex was measured, only a piece deeper by THIN_MARGIN counts (a reflex corner's
            # own wedge gives its vertex's depth again)
            hull = hulls[b, : counts[b]]
            floor_depth = depth[i] + (THIN_MARGIN if held_any[r] else 0.0)
            for piece in _outside_pieces(hull, fl.ring):
                dd, _ = convex_penetration(piece, hull)
                if dd > max(depth[i], floor_depth):
                    depth[i] = dd
                    push[i] = _exit_move(piece, hull, verts[vowner == i], fl)[1] if pushes else 0.0


def rings_cross(polys, ring, eps: float = 1e-12) -> np.ndarray:
    """``(...)`` bool: where an edge of a closed polygon of ``polys (..., k, 2)`` properly crosses an
    edge of the closed polygon ``ring (m, 2)`` (each pair of edges strictly on both sides of the
    other's line, by more than ``eps`` in the cross products)."""
    p0 = polys[..., :, None, :]  # (..., k, 1, 2)
    p1 = np.roll(polys, -1, axis=-2)[..., :, None, :]
    r0 = ring[None, :, :]  # (1, m, 2)
    r1 = np.roll(ring, -1, axis=0)[None, :, :]

    def side(o, d, p):  # cross(d, p - o)
        return d[..., 0] * (p[..., 1] - o[..., 1]) - d[..., 1] * (p[..., 0] - o[..., 0])

    dp, dr = p1 - p0, r1 - r0
    s1, s2 = side(p0, dp, r0), side(p0, dp, r1)
    s3, s4 = side(r0, dr, p0), side(r0, dr, p1)
    return ((s1 * s2 < -eps) & (s3 * s4 < -eps)).any(axis=(-2, -1))


def _outside_pieces(hull, floor) -> list:
    """Convex hulls ``(k, 2)`` of the parts of convex ``hull`` outside ``floor`` (shapely)."""
    rest = shapely.Polygon(hull).difference(shapely.Polygon(floor))
    out = []
    for g in getattr(rest, "geoms", [rest]):
        if g.is_empty or g.area <= 1e-10:
            continue
        ring = np.asarray(g.convex_hull.exterior.coords)[:-1]
        if len(ring) >= 3:
            out.append(ring)
    return out


def _exit_move(poly, hull, verts, fl, walls_hold: bool = False) -> tuple:
    """The shortest translation of ``hull`` clear of convex ``poly`` that keeps the object in the room.

    Candidates are the separating translations along every edge normal of the
    two polygons, both ways; the shortest one after which no vertex of the
    object (``verts``, all its band hulls) is farther outside the floor than
    before wins; when every one leaves the room, the plain shortest (the
    separating axis test's answer). Without this a clearance box that
    reaches a wall pushes an object through the wall, and the wall pushes it
    back in: it never settles. With ``walls_hold`` (the repair's settling),
    when every one leaves the room each is instead cut short
    where the walls stop it (:data:`EXIT_BISECTIONS` bisection steps) and
    the one that leaves the object least deep in the obstacle is taken (no
    move when none gets anywhere): a shower with no place clear of a tiny
    bathroom's door clearance stays in the door's swing, inside the walls.

    Parameters
    ----------
    poly, hull : (k, 2) float
        Convex polygons.
    verts : (v, 2) float
        The object's vertices.
    fl : _Floor

    Returns ``(length, push (2,))``.
    """
    axes = []
    for q in (poly, hull):
        e = np.roll(q, -1, axis=0) - q
        n = np.stack([-e[:, 1], e[:, 0]], axis=1)
        ln = np.linalg.norm(n, axis=1)
        axes.append(n[ln > 1e-12] / ln[ln > 1e-12, None])
    ax = np.concatenate(axes)
    pa, pb = ax @ poly.T, ax @ hull.T
    plus = pa.max(axis=1) - pb.min(axis=1)  # move hull along +axis by this
    minus = pb.max(axis=1) - pa.min(axis=1)  # or along -axis
    moves = np.concatenate([ax * plus[:, None], -ax * minus[:, None]])
    dist = np.concatenate([plus, minus])
    order = np.argsort(dist, kind="stable")
    order = order[dist[order] > 0]
    if len(order):
        allowed = float(fl.depth(verts)[0].max(initial=0.0)) + 1e-4  # no farther out than it already is

        def out_after(shifts):  # (c,) how far out of the floor the object's deepest vertex is after each shift (c, 2)
            moved = (verts[None] + shifts[:, None, :]).reshape(-1, 2)
            return fl.depth(moved)[0].reshape(len(shifts), len(verts)).max(axis=1)

        for chunk in (order[:1], order[1:4], order[4:]):  # the shortest move usually does
            if not len(chunk):
                continue
            ok = np.flatnonzero(out_after(moves[chunk]) <= allowed)
            if len(ok):
                k = int(chunk[ok[0]])
                return float(dist[k]), moves[k]
        if walls_hold:
            # each way out as far as the walls let it (bisection on the share of the move taken)
            t_lo, t_hi = np.zeros(len(order)), np.ones(len(order))
            for _ in range(EXIT_BISECTIONS):
                t = (t_lo + t_hi) / 2.0
                fits = out_after(t[:, None] * moves[order]) <= allowed
                t_lo, t_hi = np.where(fits, t, t_lo), np.where(fits, t_hi, t)
            k = int(np.argmin(dist[order] * (1.0 - t_lo)))  # the least left in the obstacle
            if t_lo[k] <= 0.0:
                return 0.0, np.zeros(2)
            return float(dist[order[k]] * t_lo[k]), moves[order[k]] * t_lo[k]
    k = int(np.argmin(dist))  # the first of the shortest, as the stable sort's head
    return float(max(dist[k], 0.0)), moves[k]


def near_boundary(positions, proxies, floor, obstacles=()) -> np.ndarray:
    """``(n,)`` bool: objects that may penetrate the room, i.e. whose bounding
    circle (``proxy.radius`` about the position) reaches a wall or an
    obstacle's bounding box, or whose centre is outside the floor. The others
    need no :func:`room_penetration` (a cheap, conservative cull)."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    fl = _floor_of(floor, "near_boundary floor")
    xz = pos[:, [0, 2]]
    radius = np.array([p.radius for p in proxies])
    need = (fl.closest(xz)[0] <= radius) | ~fl.contains(xz)
    if len(obstacles):
        _, _, _, lo, hi = _obstacle_arrays(obstacles)
        gap = np.linalg.norm(np.maximum(np.maximum(lo[None] - xz[:, None], xz[:, None] - hi[None]), 0.0), axis=2)
        need |= (gap <= radius[:, None]).any(axis=1)
    return need


def obstacles_for_room(room, door_clearance: float = 0.8, window_depth: float = 0.4) -> list:
    """Doors and windows as fixed obstacles: their clearance boxes inside the room.

    A door keeps a rectangle of its width clear, ``door_clearance`` metres
    into the room from its wall line, from the floor to the door's top (its
    swing and a walkway). A window keeps a rectangle of its width,
    ``window_depth`` deep, from its sill (``position[1]``) to its top; one
    whose sill is at most :data:`WALK_OUT_SILL` above the floor and whose
    top at least :data:`WALK_OUT_TOP` (a French window, a balcony's sliding
    window: people walk through it) is kept as a door is. "Into
    the room" is the side of the opening's centre line where the floor is: the
    side whose rectangle centre lies inside the floor polygon (when both or
    neither do, the side whose rectangle overlaps the floor more); the
    opening's yaw sign is not trusted (readers differ).

    Parameters
    ----------
    room : synthesis.room.Room
    door_clearance, window_depth : float
        Metres, positive.

    Returns
    -------
    list of (y0, y1, polygon)
        ``polygon`` is a ``(4, 2)`` world (x, z) rectangle with positive area.
    """
    for name, val in (("door_clearance", door_clearance), ("window_depth", window_depth)):
        if not (np.isfinite(val) and val > 0):
            raise RoomError(f"obstacles_for_room {name}: expected positive metres, found {val!r}")
    floor = shapely.Polygon(normalise_polygon(room.floor, name=f"room {room.id!r} floor"))
    out = []
    for kind, openings, depth0 in (("door", room.doors, door_clearance), ("window", room.windows, window_depth)):
        for o in openings:
            # a window down to the floor (a French window, a balcony's slider) is a way out: kept as a door is
            sill = float(o.position[1]) - float(room.floor_y)
            walk = kind == "window" and sill <= WALK_OUT_SILL and sill + float(o.size[1]) >= WALK_OUT_TOP
            depth = door_clearance if walk else depth0
            c = o.position[[0, 2]]
            co, si = np.cos(o.yaw), np.sin(o.yaw)
            u = np.array([co, -si])  # local x (along the wall)
            f = np.array([si, co])  # local front (across the wall)
            half = float(o.size[0]) / 2.0
            rects = []
            for sgn in (1.0, -1.0):
                g = sgn * f * depth
                r = np.array([c - half * u, c + half * u, c + half * u + g, c - half * u + g])
                rects.append(r if shoelace_area(r) > 0 else r[::-1].copy())
            inside = [floor.contains(shapely.Point(*(c + sgn * f * depth / 2.0))) for sgn in (1.0, -1.0)]
            if inside[0] != inside[1]:
                rect = rects[0] if inside[0] else rects[1]
            else:
                over = [floor.intersection(shapely.Polygon(r)).area for r in rects]
                rect = rects[0] if over[0] >= over[1] else rects[1]
            if kind == "door" or walk:
                y0, y1 = float(room.floor_y), float(o.position[1] + o.size[1])
            else:
                y0, y1 = float(o.position[1]), float(o.position[1] + o.size[1])
            out.append((y0, y1, rect))
    return out
