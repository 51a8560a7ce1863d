"""Diagnostics: what is known of a list before arranging it, and what an arrangement left wrong.

Warnings (:func:`crowding_warnings`, :func:`pose_warnings`) say what is known
before arranging; problems (:func:`residual_problems`) what the arrangement left
wrong, in plain words. :func:`in_trouble` and :func:`badness` measure a state
for the restarts and the repair; :func:`least_needed` picks the item
``arrange(..., drop_unfit=True)`` leaves out first.
"""

from __future__ import annotations

import numpy as np

from index.pose import voted_unsure

from ..room import shoelace_area

__all__ = ["CLEAN_TOL", "CROWDED_SHARE", "crowding_warnings", "pose_warnings", "in_trouble", "least_needed", "badness",
           "residual_problems"]


#: metres a proxy may stand out of the room and still count as clean
CLEAN_TOL = 0.01
#: share of the floor the floor-standing footprints may cover before
#: :meth:`~synthesis.online.arrange.Arranger.arrange` warns; human layouts (floor objects over 3 cm tall,
#: rugs and wall panels left out): SH3D homes median 0.35, 95th percentile 0.54, most 0.63; iTHOR rooms
#: median 0.22, most 0.56
CROWDED_SHARE = 0.6


def crowding_warnings(floor, sizes, floor_standing, names=None, share: float = CROWDED_SHARE) -> list:
    """Plain-language warnings when a furniture list cannot fit a room comfortably.

    Parameters
    ----------
    floor : (m, 2) float
        The room's floor polygon (x, z).
    sizes : (n, 3) float
        Item sizes (width, height, depth), metres.
    floor_standing : (n,) bool
        Items standing on the floor (not mounted, not on another's top).
    names : list of str, optional
        Item names for the messages (default ``item i``).
    share : float
        Footprint share of the floor above which the room counts as crowded.

    Returns
    -------
    list of str
        One message per problem: an item larger than the floor in every
        quarter turn, or floor-standing footprints covering more than
        ``share`` of the floor (the solver then has little room to move, and
        overlaps or objects out of the room become likely).
    """
    floor = np.asarray(floor, dtype=np.float64)
    sizes = np.asarray(sizes, dtype=np.float64).reshape(-1, 3)
    standing = np.asarray(floor_standing, dtype=bool)
    names = names or [f"item {i}" for i in range(len(sizes))]
    area = abs(shoelace_area(floor))
    out = []
    span = np.ptp(floor, axis=0)
    # the largest rectangle the floor can hold is bounded by the floor's extents along its own edges
    ext = []
    for a, b in zip(floor, np.roll(floor, -1, axis=0)):
        t = (b - a) / max(np.linalg.norm(b - a), 1e-12)
        n = np.array([-t[1], t[0]])
        ext.append((np.ptp(floor @ t), np.ptp(floor @ n)))
    ext = np.array(ext)
    for i in np.flatnonzero(standing):
        w, d = sizes[i, 0], sizes[i, 2]
        fits = ((ext[:, 0] >= w) & (ext[:, 1] >= d)) | ((ext[:, 0] >= d) & (ext[:, 1] >= w))
        if not fits.any() or w * d > area:
            out.append(f"{names[i]} ({w:.2f} x {d:.2f} m) is larger than the floor ({span[0]:.2f} x {span[1]:.2f} m): "
                       "it cannot stand inside the room")
    covered = float(np.sum(sizes[standing, 0] * sizes[standing, 2]))
    if area > 0 and covered > share * area:
        out.append(f"floor-standing furniture covers {covered:.1f} m2 of a {area:.1f} m2 floor ({covered / area:.0%}; "
                   f"human layouts stay under {share:.0%}): expect overlaps or objects pushed out of the room; "
                   "remove items or choose smaller models")
    return out


def pose_warnings(items) -> list:
    """A warning per item whose recovered pose is unsure (:attr:`index.pose.Pose.sure`): a mesh file, or an
    indexed model that ``furnish add`` posed without ``--up/--front``.

    A new mesh's up axis and front are chosen by the shape index
    (:meth:`index.store.AssetIndex.posed_query_asset`); below the confidence
    that makes a pose "sure" about a third of them are wrong (a chair on its
    back stands in the room as one), so the user is told which, and how to
    fix it.
    """
    out = []
    for it in items:
        p = it.extra.get("pose") or {}
        if voted_unsure(p):
            out.append(f"{it.spec}: its pose was recovered with low confidence (up {p.get('up')}, front {p.get('front')}, "
                       f"confidence {p.get('confidence', 0.0):.2f}): check the render; if it is wrong, add the file with "
                       f"'furnish add --up AXIS --front AXIS' and arrange its id")
    return out


def in_trouble(report, outside) -> set:
    """Objects in a pair the report lists as overlapping, or more than :data:`CLEAN_TOL` out of the room
    (``outside (n,)``: :func:`synthesis.online.collide.room_penetrations` depths)."""
    return {i for i, j, _ in report.overlaps for i in (i, j)} | set(np.flatnonzero(np.asarray(outside) > CLEAN_TOL).tolist())


def least_needed(arr) -> int:
    """Index of the object :meth:`~synthesis.online.arrange.Arranger.arrange` leaves out first when ``drop_unfit``: of those in
    ``arr.trouble``, the one in the most problems (each overlapping pair it is in, and standing out of
    the room), then one that is not the dominant of a group with other members, then the smallest
    footprint, then the later in the list."""
    involved = {int(k): int(arr.outside[k] > CLEAN_TOL) for k in arr.trouble}  # a fixed item is never in trouble
    for i, j, _ in arr.report.overlaps:
        for k in (int(i), int(j)):
            if k in involved:
                involved[k] += 1
    group_size = {int(m): len(g) for g in arr.groups for m in g}
    objs = arr.room.objects

    def key(k):
        leads = bool(objs[k].extra.get("dominant")) and group_size.get(k, 1) > 1
        return (-involved[k], leads, float(objs[k].size[0] * objs[k].size[2]), -k)

    return min(involved, key=key)


def badness(report, outside, hanging=None, walls=None) -> tuple:
    """``(objects overlapping or out of the room, objects through a wall, objects hung off their wall,
    total depth)`` of a state (``outside`` as for :func:`in_trouble`, ``hanging``: :func:`~synthesis.online.mounting.off_wall`
    distances, ``walls``: the depths out of the walls alone, the openings' clearances left out): the
    repair keeps the state that is least bad by this, fewer objects in trouble first; a cabinet
    floating off its wall is never traded for a collision, and of two states with as many objects in
    trouble the one with fewer through a wall wins (a shower in a door's clearance can be stood
    there, one through the wall cannot)."""
    out = np.asarray(outside)
    hang = np.zeros(len(out)) if hanging is None else np.asarray(hanging)
    through = 0 if walls is None else int((np.asarray(walls) > CLEAN_TOL).sum())
    return (len(in_trouble(report, out)), through, int((hang > CLEAN_TOL).sum()),
            float(sum(d for _, _, d in report.overlaps) + out[out > CLEAN_TOL].sum() + hang[hang > CLEAN_TOL].sum()))


def residual_problems(report, outside, names, hanging=None, unheld=()) -> list:
    """Plain-language list of what an arrangement left wrong.

    Parameters
    ----------
    report : SolveReport
        Its ``overlaps`` (pairs beyond the touching tolerance) are listed.
    outside : (n,) float
        Each object's depth out of the room or into an opening's clearance,
        metres (:func:`synthesis.online.collide.room_penetrations`); those
        beyond :data:`CLEAN_TOL` are listed.
    names : list of str
        Item names; each message gives the item's index too (two chairs).
    hanging : (n,) float, optional
        :func:`~synthesis.online.mounting.off_wall` distances; objects hung more than :data:`CLEAN_TOL` off their wall are listed.
    unheld : list of (i, j)
        Objects left on j's bounding-box top, not on its surface: beside it, or where dropping them
        onto it would put them inside it (:func:`~synthesis.online.surfaces.rest_on_surfaces`).

    Returns
    -------
    list of str
    """
    tag = [f"item {i} ({n})" for i, n in enumerate(names)]
    out = [f"{tag[i]} and {tag[j]} still overlap by {d * 100:.1f} cm" for i, j, d in report.overlaps]
    out += [f"{tag[i]} stands {outside[i] * 100:.1f} cm out of the room or inside a door's or window's clearance"
            for i in np.flatnonzero(np.asarray(outside) > CLEAN_TOL)]
    if hanging is not None:
        out += [f"{tag[i]} hangs {hanging[i] * 100:.1f} cm off the wall (no free stretch of wall took it)"
                for i in np.flatnonzero(np.asarray(hanging) > CLEAN_TOL)]
    out += [f"{tag[i]} is left on {tag[j]}'s bounding box, not on its surface: no place towards its centre takes it"
            for i, j in unheld]
    if out:
        out.append("the list does not fit as arranged: try another seed, fewer or smaller items, or a larger room")
    return out
