"""Room to use a piece of furniture from the front: its access zone.

A wardrobe's doors swing out, a dresser's drawers pull out, a cooker, a
fridge, a toilet or a washbasin are used standing in front of them: a plan
rectangle before each such object, as wide as the object and
:data:`ACCESS_DEPTH` metres deep (by its label), from
:data:`ZONE_BOTTOM` to :data:`ZONE_TOP` above the floor, should stay free of
the furniture of *other* groups (a desk's own chair stands in it by its
template; a wall cabinet above a counter does not reach down into it).

The paper's energy knows only templates and collisions: nothing in it keeps a
wardrobe from being placed with its doors against the bed's side, 10 cm
away, or a bookcase flush against a wall
facing it (the wall prior draws a class's orientation and its distance from
the wall apart, and iTHOR's shelving units face their nearest wall in a
third of its rooms).
:func:`synthesis.online.placement.place_group` adds to each candidate pose's
cost :data:`ACCESS_WEIGHT` per metre of zone depth it takes
(:func:`zone_intrusion`: its members standing in placed objects' zones,
placed objects or the walls in its members' own zones), beside the
penetration depth and the back term, and draws one more batch of candidates
while its best pose takes some (:data:`ACCESS_BATCHES`). The solver does
not see the zones; nothing is dropped or warned for a zone that stays taken
(a crowded room).

The depths are a designer's minimum for reaching in, below the 0.75-0.9 m
that planning guides give for walking past an open door, since a zone is
a preference weighed against the rest of the layout. A bed's is the floor
at its foot (its front), where the homes leave 1.4 m free (median).
"""

from __future__ import annotations

import numpy as np

from ..room import box_corners, front_vector, quads_overlap

__all__ = ["ACCESS_DEPTH", "HUNG_ACCESS", "ZONE_BOTTOM", "ZONE_TOP", "ACCESS_WEIGHT", "ACCESS_TOL", "ACCESS_BATCHES", "access_depths", "front_zones",
           "zone_intrusion", "front_report", "BLOCKED_SHARE"]

#: metres of floor kept free before the front of a piece with this label (index.labels' vocabulary)
ACCESS_DEPTH = {
    "wardrobe": 0.6, "dresser": 0.5, "cabinet": 0.5, "kitchen cabinet": 0.6, "tv unit": 0.4, "bookcase": 0.4,
    "fridge": 0.6, "cooker": 0.6, "dishwasher": 0.6, "washing machine": 0.6, "toilet": 0.5, "washbasin": 0.5,
    "bathtub": 0.5, "shower": 0.5, "piano": 0.5, "fireplace": 0.5, "desk": 0.5, "sofa": 0.4, "armchair": 0.4,
    "radiator": 0.5, "bed": 0.6, "bunk bed": 0.6,
}
#: labels of wall-hung pieces that keep a zone too (the homes leave 1.5 m of free floor before a radiator,
#: median; arranged without a zone, 0.8 m: a chest or a sofa stood against it)
HUNG_ACCESS = frozenset({"radiator"})
#: metres above the floor between which a zone is kept free (a rug passes under, a wall cabinet above)
ZONE_BOTTOM = 0.05
ZONE_TOP = 1.0
#: placement cost per metre of zone depth taken, beside a wall-standing dominant's back-gap cost per metre
ACCESS_WEIGHT = 1.0
#: metres of zone depth taken below which a pose counts as leaving the zones free
ACCESS_TOL = 0.02
#: candidate batches :func:`~synthesis.online.placement.place_group` draws at most while its best pose takes a zone
ACCESS_BATCHES = 2


def access_depths(labels, floor) -> np.ndarray:
    """``(n,)`` metres of access zone of each object: :data:`ACCESS_DEPTH` by its label where ``floor (n,)``
    bool (standing on the floor itself: not hung, not on a top) or the label is one of :data:`HUNG_ACCESS`,
    else 0."""
    return np.array([ACCESS_DEPTH.get(str(lab), 0.0) if f or lab in HUNG_ACCESS else 0.0 for lab, f in zip(labels, floor)],
                    dtype=np.float64)


def front_zones(positions, yaws, sizes, depths) -> np.ndarray:
    """``(..., 4, 2)`` (x, z) corners of the access zones of objects at ``positions (..., 3)``,
    ``yaws (...)``, ``sizes (..., 3)`` (w, h, d), ``depths (...)`` metres: the rectangle before each
    object's front edge, its width wide and ``depths`` deep (counter-clockwise, as
    :func:`synthesis.room.box_corners`)."""
    pos = np.asarray(positions, dtype=np.float64)
    size = np.asarray(sizes, dtype=np.float64)
    depth = np.asarray(depths, dtype=np.float64)
    ahead = front_vector(yaws) * (size[..., 2] / 2.0 + depth / 2.0)[..., None]  # (..., 2)
    centre = pos.copy()
    centre[..., 0] += ahead[..., 0]
    centre[..., 2] += ahead[..., 1]
    zsize = np.stack([size[..., 0], np.zeros_like(depth), depth], axis=-1)
    return box_corners(centre, yaws, zsize)


def _taken(quads, zones, widths, meets=None) -> np.ndarray:
    """``(p, z)`` metres of zone depth each pair of ``quads (p, 4, 2)`` and ``zones (z, 4, 2)`` (zone
    widths ``(z,)``) takes: their intersection area over the zone's width; 0 where they do not overlap or
    ``meets (p, z)`` is False (their height spans miss)."""
    import shapely

    hit = quads_overlap(quads[:, None], zones[None])
    if meets is not None:
        hit &= meets
    out = np.zeros(hit.shape)
    r, z = np.nonzero(hit)
    if len(r):
        area = shapely.area(shapely.intersection(shapely.polygons(quads[r]), shapely.polygons(zones[z])))
        out[r, z] = area / np.maximum(widths[z], 1e-9)
    return out


def zone_intrusion(quads, y0, y1, zones, zone_widths, placed_zones=(), placed_boxes=None, floor_y: float = 0.0,
                   floor=None) -> np.ndarray:
    """``(c,)`` metres of access-zone depth that each candidate pose of a group takes or has taken.

    Parameters
    ----------
    quads : (c, k, 4, 2) float
        The group members' footprint boxes in each candidate pose.
    y0, y1 : (c, k) float
        Their bottoms and tops (world heights).
    zones : (c, k, 4, 2) float or None
        The members' own access zones in each candidate pose (:func:`front_zones`).
    zone_widths : (k,) float
        Each member's zone width; 0 where a member has no zone.
    placed_zones : list of (y0, y1, polygon (4, 2), width)
        The zones of the objects already placed.
    placed_boxes : tuple, optional
        ``(corners (p, 4, 2), y0 (p,), y1 (p,))`` of the objects already placed.
    floor_y : float
        The floor's height: the members' own zones span :data:`ZONE_BOTTOM` to :data:`ZONE_TOP` above it.
    floor : (m, 2) float, optional
        The room's floor polygon: the part of a member's own zone out of it is taken too (a bookcase
        facing the wall it stands against).

    Returns
    -------
    (c,) float
        Summed over members: the depth they take of placed zones (where their height spans meet),
        and the depth that placed objects (and the walls, with ``floor``) take of their own zones.
    """
    import shapely

    quads = np.asarray(quads, dtype=np.float64)
    c, k = quads.shape[:2]
    out = np.zeros(c)
    if len(placed_zones):  # the members in the placed objects' zones, every pair at once
        zq = np.stack([np.asarray(p, dtype=np.float64) for _, _, p, _ in placed_zones])
        zy0, zy1, zw = (np.array([z[i] for z in placed_zones], dtype=np.float64) for i in (0, 1, 3))
        b, t = np.asarray(y0, dtype=np.float64).reshape(-1, 1), np.asarray(y1, dtype=np.float64).reshape(-1, 1)
        meets = (np.minimum(t, zy1) - np.maximum(b, zy0)) > 0.0  # (c k, z)
        out += _taken(quads.reshape(-1, 4, 2), zq, zw, meets).sum(axis=1).reshape(c, k).sum(axis=1)
    widths = np.asarray(zone_widths, dtype=np.float64)
    if zones is not None and placed_boxes is not None and len(placed_boxes[0]) and (widths > 0).any():
        pc, py0, py1 = (np.asarray(a, dtype=np.float64) for a in placed_boxes)
        members = np.flatnonzero(widths > 0)
        low = (np.minimum(py1, floor_y + ZONE_TOP) - np.maximum(py0, floor_y + ZONE_BOTTOM)) > 0.0  # low enough to block
        if low.any():
            z = np.asarray(zones, dtype=np.float64)[:, members].reshape(-1, 4, 2)  # (c m, 4, 2)
            # the placed boxes in each zone: rows are boxes, columns zones (widths per zone)
            got = _taken(pc[low], z, np.tile(widths[members], c))  # (p, c m)
            out += got.sum(axis=0).reshape(c, -1).sum(axis=1)
    if zones is not None and floor is not None and (widths > 0).any():
        members = np.flatnonzero(widths > 0)
        z = np.asarray(zones, dtype=np.float64)[:, members].reshape(-1, 4, 2)
        room = shapely.Polygon(np.asarray(floor, dtype=np.float64))
        shapely.prepare(room)
        # only a zone with a corner out of the room is measured (one inside but for a reflex corner counts as in)
        out_any = ~shapely.contains_xy(room, z[..., 0].ravel(), z[..., 1].ravel()).reshape(-1, 4).all(axis=1)
        outside = np.zeros(len(z))
        if out_any.any():
            polys = shapely.polygons(z[out_any])
            outside[out_any] = np.maximum(shapely.area(polys) - shapely.area(shapely.intersection(polys, room)), 0.0)
        out += (outside.reshape(c, -1) / widths[members][None, :]).sum(axis=1)
    return out


#: share of a zone taken above which :func:`front_report` calls a front blocked
BLOCKED_SHARE = 0.2


def front_report(positions, yaws, sizes, depths, groups, on, floor, floor_y: float = 0.0) -> list:
    """How much of each access zone the final arrangement leaves taken.

    Parameters
    ----------
    positions : (n, 3) float
    yaws : (n,) float
    sizes : (n, 3) float
        Footprint boxes and heights (w, h, d).
    depths : (n,) float
        Each object's zone depth (:func:`access_depths`; 0: none).
    groups : (n,) int
        Each object's group: a member of the object's own group does not count.
    on : (n,) int
        What each object stands on (-1: the floor): neither what stands on the object nor its support counts.
    floor : (m, 2) float
    floor_y : float

    Returns
    -------
    list of dict
        One per object with a zone: ``object`` (index), ``depth`` (metres), ``taken`` (share of the
        zone under other groups' footprints reaching between :data:`ZONE_BOTTOM` and :data:`ZONE_TOP`
        above the floor, or out of the room), ``by`` (those objects' indices), ``wall`` (whether part of
        it lies out of the room), ``blocked`` (``taken`` over :data:`BLOCKED_SHARE`).
    """
    import shapely

    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    size = np.asarray(sizes, dtype=np.float64).reshape(-1, 3)
    on = np.asarray(on, dtype=int).reshape(-1)
    groups = np.asarray(groups).reshape(-1)
    room = shapely.Polygon(np.asarray(floor, dtype=np.float64))
    boxes = shapely.polygons(box_corners(pos, np.asarray(yaws, dtype=np.float64), size))
    low = (np.minimum(pos[:, 1] + size[:, 1], floor_y + ZONE_TOP) - np.maximum(pos[:, 1], floor_y + ZONE_BOTTOM)) > 0.0
    out = []
    for i in np.flatnonzero(np.asarray(depths, dtype=np.float64) > 0):
        zone = shapely.Polygon(front_zones(pos[i], float(np.asarray(yaws)[i]), size[i], float(depths[i])))
        near = [j for j in range(len(pos)) if j != i and low[j] and groups[j] != groups[i] and on[j] != i and on[i] != j]
        parts = shapely.intersection(zone, boxes[near]) if near else np.zeros(0, dtype=object)
        hit = shapely.area(parts) > 1e-9
        others = [j for j, h in zip(near, hit) if h]
        out_part = zone.difference(room)
        taken = shapely.union_all(list(parts[hit]) + [out_part])
        share = float(taken.area / max(zone.area, 1e-12))
        out.append({"object": int(i), "depth": float(depths[i]), "taken": round(share, 4), "by": [int(j) for j in others],
                    "wall": bool(out_part.area > 1e-9), "blocked": share > BLOCKED_SHARE})
    return out
