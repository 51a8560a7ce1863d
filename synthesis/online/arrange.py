"""Arranging a furniture list in a room: the online stage end to end.

:class:`Arranger` runs METHOD.md's online stage on a room (floor polygon,
doors, windows; any objects it holds are ignored) and a furniture list
(:func:`synthesis.online.items.resolve_items`):

1. class keys and collision proxies of the items;
2. groups: the connected components of ``M_adj`` over the priors' related
   pairs, each laid out around its dominant object from the templates
   (:mod:`synthesis.online.groups`);
3. each group placed from its dominant's wall prior, largest groups first,
   keeping clear of walls, door swings, windows and earlier groups
   (:mod:`synthesis.online.placement`);
4. template matching with collisions by position-based dynamics
   (:mod:`synthesis.online.pbd`), then a repair of what is left overlapping,
   and a wall-standing object that the solver pushed out into the room
   moved back to a free place along a wall (:meth:`Arranger._to_walls`).

An object with a mounting height of its own (a wall cabinet, a radiator: a
catalogue elevation, or one a mesh file borrowed) is hung on a wall: placed
where its group puts it, it is moved onto the nearest wall with its back on
it, facing the room (:func:`flush_to_wall`), kept there by a wall constraint
of stiffness 1 while its templates move it along the wall, and one that a
window's clearance pushed off the wall is moved along the walls by the repair
(:func:`off_wall`; what stays off is listed in ``Arrangement.problems``).
Ceiling lights hang from the ceiling instead (:func:`_mount_height`), and a
group led by one is placed out in the room, its centre :data:`CEILING_DISTANCE`
from a wall (``Arranger(ceiling=True)``, session 19: before, a pendant lamp
with no class of its own, or a floor lamp's borrowed, hung against a wall
at 1.7 m, in the place of a wall cabinet).

A sofa and the support of the TV it faces (a carried pair,
:func:`carried_templates`, whose samples put the support in front:
:func:`faces`) make a **view**: kept clear of the groups placed after
theirs (:func:`sight_line`), of the members of their own group
(:mod:`synthesis.online.groups` rule (c''), where the end drawn second
also faces the other), and judged after solving (:func:`view_faults`):
while a view is blocked or not faced the stage is drawn again
(``Arranger(view_draws=True)``); ``Arrangement.views`` says how each ended.

Items may be **fixed** (``Arranger.arrange(..., fixed={index: (position,
yaw)})``, ``furnish arrange --keep``): a sofa the user has already placed, a
built-in kitchen counter. A fixed item stands exactly where it is given and
never moves; the others are arranged around it and in relation to it (a
group with a fixed member is laid out around that member, and the solver's
templates pull only the free partner); what the fixed items do among
themselves (an overlap, a piece out of the room) is theirs, said in
``Arrangement.warnings``, not a problem of the arrangement.

Every random choice comes from ``numpy.random.default_rng(seed)``: one seed,
one arrangement.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numpy as np

from index.pose import voted_unsure

from ..errors import SynthesisError
from ..learn.graph import relative_transform
from ..learn.priors import SUPPORT_HEIGHT, puts_on_top, uniform_in_polygon
from ..learn.walls import inward_normals, nearest_wall
from ..room import PlacedObject, Room, box_corners, quads_overlap, shoelace_area, wrap_angle
from .access import ZONE_BOTTOM, ZONE_TOP, access_depths, front_report, front_zones
from .collide import obstacles_for_room, penetration_matrix, room_penetrations
from .groups import TemplateLookup, adjacency, apply_relative, groups as connected_groups, layout_group, faces_toward, view_boxes
from .items import Item, resolve_items
from .pbd import SolveReport, TemplateConstraint, WallConstraint, keep_on_top, solve
from .placement import (AGAINST_WALL, PASSAGE, WallPose, back_gaps, box_clean, group_poses, place_group, sample_wall_poses,
                        labelled_wall_prior, stands_against_wall, wall_scan_poses)
from .resting import base_box, over_share, resting_height

__all__ = ["Arranger", "Arrangement", "attach_supported", "top_fallbacks", "carried_templates", "sight_line", "choose_anchor",
           "crowding_warnings", "pose_warnings", "residual_problems", "SUPPORTED_HEIGHT", "CROWDED_SHARE"]

#: metres between a wall-standing object's back and the nearest wall beyond which it is moved back to
#: a wall after solving, when a free place along one exists (:meth:`Arranger._to_walls`)
STRANDED_GAP = 0.3
#: metres at most that a wall-standing member of a group is moved straight back to the wall behind it
BACK_SHIFT = 1.0
#: a wall-standing piece whose back is more than FLUSH_MIN and at most FLUSH_REACH metres from the wall
#: behind it, facing within FLUSH_ANGLE radians of its normal, is pushed onto it (:meth:`Arranger._flush`)
FLUSH_MIN, FLUSH_REACH, FLUSH_ANGLE = 0.005, 0.3, np.radians(10.0)
#: the same for the far end of a view from a sofa (the TV's stand; session 21: a stand the sofa's template
#: put 3.4 m away in a 6 m room stayed 1.6 m from the wall behind it), whose distance from the sofa matters
#: less than a member's from its partners (moving every member up to 2 m cost the sh3d priors' stress run
#: 81 of its 1840 template pairs met)
VIEW_BACK_SHIFT = 2.0
#: footprint share of the floor (floor-standing items) up to which free-standing groups keep a passage
#: (:data:`synthesis.online.placement.PASSAGE`) from the furniture placed before them
ROOMY_SHARE = 0.4
#: footprint share of the floor (floor-standing items) up to which the access zones are kept
#: (``Arranger(access=True)``, :mod:`synthesis.online.access`): a crowded room cannot spare them
ACCESS_SHARE = 0.5
#: metres: an object whose templates put it this high above a partner stands on furniture (a lamp on a
#: nightstand); the priors' rule for which classes carry others
SUPPORTED_HEIGHT = SUPPORT_HEIGHT
#: share of a support's top area that the objects standing on it may cover
TOP_FILL = 0.8
#: an object alone on a top may be this many times as long as the top along each side (centred on it:
#: iTHOR's TVs are 1.14 m wide on 1.01 m stands; it stood on the floor behind its stand)
OVERHANG = 1.25
#: metres above its support's mesh surface beyond which an object on a top is lowered onto it
#: (:func:`_rest_on_surfaces`)
RESTING_TOL = 0.002
#: steps in which an object whose drop onto its support would end inside the support slides towards the
#: support's centre at most (:func:`_rest_on_surfaces`)
SLIDE_STEPS = 8
#: metres below its resting height on the support's centre at which a slid object is not on the top yet
SLIDE_TOL = 0.01
#: least share of its foot an object on a top must have over the support's top
#: (:func:`synthesis.online.resting.over_share`); below it, it slides towards its support's centre as one
#: with nothing under it does (a vase the solver left in a corner of a round table's bounding-box top, its
#: middle past the rim)
HELD_SHARE = 0.6


#: metres beyond a partner's half diagonal from which an object on a top carries the relation to its
#: support (:func:`carried_templates`)
CARRY_REACH = 1.0
#: metres: the height band of the view between a sofa and its TV's support that later groups keep clear
#: (a coffee table, 0.45 m, stands below it; a dining table, 0.74 m, does not)
SIGHT_HEIGHTS = (0.55, 1.8)
#: metres the footprint of an object may reach into a view on each side and leave it clear (:func:`view_faults`)
VIEW_MARGIN = 0.05
#: radians: a carried relation's samples turn the object one way (60 % of them within this of their mean)
CARRY_TURN = np.radians(30.0)
#: metres a proxy may stand out of the room and still count as clean
CLEAN_TOL = 0.01
#: a related pair whose templates spread their samples' plan distances (10th to 90th percentile) over more
#: than this, metres, pins no layout down (:func:`loose_pairs`): 50 of the iTHOR priors' 80 related class
#: pairs (a TV stand anywhere from beside the dining table to 8 m from it; not the chairs at a table, the TV
#: before a sofa, the nightstands by a bed, the chair at a desk, the coffee table before a sofa), 28 of the
#: sh3d priors' 56
LOOSE_SPREAD = 2.0
#: the repair may displace floor objects whose footprint is below this share of the one it moves
DISPLACE_SHARE = 1.0
#: poses tried per object moved by the repair step (from its wall prior, and as many anywhere in the room)
REPAIR_CANDIDATES = 200

#: share of the floor the floor-standing footprints may cover before :meth:`Arranger.arrange` warns; human
#: layouts (floor objects over 3 cm tall, rugs and wall panels left out): SH3D homes median 0.35, 95th
#: percentile 0.54, most 0.63; iTHOR rooms median 0.22, most 0.56
CROWDED_SHARE = 0.6

#: labels hung from the ceiling when the model gives no mounting height
CEILING_LABELS = ("ceiling light", "ceiling lamp", "ceiling fan")
#: the wall prior a group led by a ceiling light is placed by (``Arranger(ceiling=True)``): out in the room,
#: its centre :data:`CEILING_DISTANCE` from a wall, not against one as a class with no prior (or a floor
#: lamp's, which pendant lamps borrow) would put it
CEILING_DISTANCE = 1.0
CEILING_PRIOR = {"against_wall": 0.0, "distance": {"values": [CEILING_DISTANCE], "weights": [1.0]}}
#: metres between a wall and the back of an object hung on it
WALL_GAP = 0.002
#: metres: a fixed item whose bottom is this close to a fixed item's top, over it, stands on it
FIXED_ON_TOL = 0.03
#: metres outside the floor a fixed item's footprint may lie (in a wall: an iTHOR mirror) before it is refused
FIXED_REACH = 0.5


def fixed_poses(fixed, items, room) -> tuple:
    """Check the ``fixed`` argument of :meth:`Arranger.arrange` and return it as arrays.

    Parameters
    ----------
    fixed : dict or None
        ``{item index: (position (3,), yaw)}``: world position of the
        footprint centre with y at the bottom (as ``PlacedObject.position``),
        yaw in radians.
    items : list of Item
    room : Room

    Returns
    -------
    mask : (n,) bool
    positions : (n, 3) float
        The fixed items' positions (zeros elsewhere).
    yaws : (n,) float

    Raises
    ------
    SynthesisError
        An index that is not an item's, a position that is not 3 finite
        numbers, a yaw that is not a finite number, or a footprint more than
        :data:`FIXED_REACH` outside the room's floor (naming the item and
        what was found; one partly out or in a wall, a mirror whose centre is
        in its wall, is kept and said in ``Arrangement.warnings``).
    """
    n = len(items)
    mask, pos, yaw = np.zeros(n, dtype=bool), np.zeros((n, 3)), np.zeros(n)
    if not fixed:
        return mask, pos, yaw
    import shapely

    floor = shapely.Polygon(np.asarray(room.floor, dtype=np.float64))
    for k, pose in dict(fixed).items():
        if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)) or not 0 <= int(k) < n:
            raise SynthesisError(f"fixed: expected item indices 0 to {n - 1}, found {k!r}")
        k = int(k)
        what = f"fixed[{k}] (item {k}, {items[k].name or items[k].spec})"
        try:
            p, y = pose
            p = np.asarray(p, dtype=np.float64).reshape(-1)
            y = float(y)
        except (TypeError, ValueError):
            raise SynthesisError(f"{what}: expected (position [x, y, z], yaw in radians), found {pose!r}") from None
        if p.shape != (3,) or not np.isfinite(p).all() or not np.isfinite(y):
            raise SynthesisError(f"{what}: expected a position of 3 finite numbers and a finite yaw, found {pose!r}")
        off = floor.distance(shapely.Polygon(box_corners(p, y, items[k].size)))
        if off > FIXED_REACH:
            raise SynthesisError(f"{what}: its footprint (centre x {p[0]:g}, z {p[2]:g}) lies {off:.2f} m outside the "
                                 f"floor of room {room.id!r} (expected at most {FIXED_REACH} m: in the room or its walls)")
        mask[k], pos[k], yaw[k] = True, p, wrap_angle(y)
    return mask, pos, yaw


def fixed_supports(mask, positions, yaws, sizes) -> list:
    """``[(i, j)]``: fixed item i standing on fixed item j as given (i's bottom within :data:`FIXED_ON_TOL`
    of j's top, or below it, and above j's bottom; i's centre over j's footprint): a TV kept on its stand."""
    out = []
    idx = np.flatnonzero(mask)
    for i in idx:
        for j in idx:
            if i == j:
                continue
            top = positions[j, 1] + sizes[j, 1]
            if not (positions[j, 1] + 0.5 * sizes[j, 1] < positions[i, 1] <= top + FIXED_ON_TOL):
                continue
            local = relative_transform(positions[j], yaws[j], positions[i], yaws[i])
            if abs(local[0]) <= sizes[j, 0] / 2.0 and abs(local[2]) <= sizes[j, 2] / 2.0:
                out.append((int(i), int(j)))
                break
    return out


def _mount_height(item, room) -> float:
    """Height of an item's bottom above the floor: its catalogue elevation, a ceiling
    light's ``room.height - its height`` when it has none, else 0. A "ceiling light"
    taller than half the room stands on the floor (a 1.8 m floor uplight, labelled by
    its name, hung 0.7 m above the floor)."""
    if item.elevation > 0:
        return float(item.elevation)
    if item.label in CEILING_LABELS and float(item.size[1]) <= float(room.height) / 2.0:
        return max(float(room.height) - float(item.size[1]), 0.0)
    return 0.0


def _wall_hung(item) -> bool:
    """An object hung on a wall: a mounting height of its own (catalogue elevation, or borrowed by a
    mesh file) that is not a ceiling light's."""
    return item.elevation > 0 and item.label not in CEILING_LABELS


def flush_to_wall(xz, depth, floor):
    """Poses with the back on the nearest wall, facing the room (an object hung on a wall).

    Parameters
    ----------
    xz : (k, 2) float
        Where the objects are (or would be).
    depth : (k,) float
        Their depths (canonical z extent).
    floor : (m, 2) float

    Returns
    -------
    positions : (k, 2) float
        Each moved along its nearest wall's inward normal until its back is :data:`WALL_GAP` from
        the wall's line.
    yaws : (k,) float
        Facing along that normal.
    walls : (k,) int
        The floor edge each one hangs on.
    """
    floor = np.asarray(floor, dtype=np.float64)
    xz = np.asarray(xz, dtype=np.float64).reshape(-1, 2)
    w, _, heading = nearest_wall(xz, floor)
    nrm = inward_normals(floor)[w]
    along = np.einsum("kd,kd->k", xz - floor[w], nrm)
    target = np.asarray(depth, dtype=np.float64).reshape(-1) / 2.0 + WALL_GAP
    return xz + (target - along)[:, None] * nrm, heading, w


def _ray_to_walls(point, direction, floor) -> float:
    """Metres from ``point`` (2,) along unit ``direction`` (2,) to the first floor edge it meets (inf: none)."""
    return _ray_hit(point, direction, floor)[0]


def _ray_hit(point, direction, floor) -> tuple:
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


def _carried_moves(pos, yaw, sizes, k, supports, cxz, cyaw) -> tuple:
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


def _settled(room, setup: dict, got: dict, pos, yaw, walls_hold: bool = False) -> tuple:
    """``solve`` with no iterations: ``(positions, yaws, report)`` of a state the repair moves reached
    (supports put on their tops; the report measures overlaps and template errors). ``walls_hold``:
    an object in an opening's clearance with no way out inside the room stays in it (the repair's
    settling; ``solve``)."""
    return solve(pos, yaw, setup["proxies"], room.floor, setup["obstacles"], got["templates"], (), iterations=0, settle=0,
                 heights=got["heights"], floor_y=room.floor_y, supports=got["supports"], sizes=setup["sizes"],
                 bases=setup["bases"], walls_hold=walls_hold, fixed=setup["fixed"])


def off_wall(positions, yaws, sizes, hung, floor) -> np.ndarray:
    """``(n,)`` metres between each hung object's back (the middle of its back edge) and the nearest
    wall, beyond :data:`WALL_GAP`; 0 for the objects not ``hung (n,) bool``. A window's clearance
    can push a wall cabinet into the room, where it would hang in the air."""
    out = np.zeros(len(hung))
    idx = np.flatnonzero(hung)
    if len(idx):
        pos, yaw = np.asarray(positions, dtype=np.float64)[idx], np.asarray(yaws, dtype=np.float64)[idx]
        out[idx] = np.maximum(back_gaps(pos[:, [0, 2]], yaw, np.asarray(sizes, dtype=np.float64)[idx, 2], floor) - WALL_GAP, 0.0)
    return out


def choose_anchor(group, adj, sizes, rng) -> int:
    """The dominant object among ``group``'s members: maximum degree, the largest footprint among those.

    The arranger passes a group's floor-standing members (a lamp attached to a
    nightstand by :func:`attach_supported` is not a candidate, and does not
    count towards degrees).

    The paper draws the dominant uniformly among the members of maximum
    degree. With a bed and its nightstands all related to each other they
    tie, and a nightstand drawn as dominant hangs the bed off its own
    template (3 draws in 4 with three nightstands), so ties go to the member
    with the largest footprint (w x d), then uniformly (``rng``) among equals.
    """
    g = np.asarray(group, dtype=int)
    deg = np.asarray(adj, dtype=bool)[np.ix_(g, g)].sum(axis=1)  # degree among the candidates only
    top = g[deg == deg.max()]
    area = sizes[top, 0] * sizes[top, 2]
    big = top[area >= area.max() - 1e-9]
    return int(big[0]) if len(big) == 1 else int(rng.choice(big))


def attach_supported(adj, sizes, look, rng, mounted=None, rest=None):
    """Make objects that stand on furniture leaves of one floor object.

    ``M_adj`` relates classes, so two desk lamps are adjacent to the bed,
    both nightstands and the desk alike, and would chain the bedroom and the
    study into one group whose dominant is a lamp (the member of most
    relations). An object is **supported** when its template with some
    adjacent object puts it at least :data:`SUPPORTED_HEIGHT` above that
    object's floor (median ``py`` of the samples). Supported objects keep
    one relation only, to one adjacent floor-standing object: first one
    whose footprint holds most of the template's samples (the lamp stands
    *on* it), else any adjacent one; among those the one with the fewest
    supported objects attached so far, ties drawn by ``rng``. An object
    goes on top only if it has no mounting height of its own (``mounted``:
    a wall radiator whose templates, borrowed from a wall TV, put it on a
    dresser stays on its wall), its footprint fits on the support's top and the
    objects already there leave room (:data:`TOP_FILL` of the top area,
    and all of them side by side in a row across the top: :func:`_fit_in_a_row`);
    otherwise it stands on the floor beside the support it was attached to
    (eight plants drawn to one bedside table would pile up on it). Floor
    objects keep their relations to each other.

    Parameters
    ----------
    adj : (n, n) bool
    sizes : (n, 3) float
    look : TemplateLookup
    rng : numpy Generator
    mounted : (n,) bool, optional
        Objects with a mounting height of their own (a radiator, a wall
        cabinet): attached like the others, but never put on a top; they
        keep their height beside the object they are attached to.
    rest : (n, n) bool, optional
        ``rest[i, j]``: i may stand on j even where its template with j
        puts it beside j's footprint (:func:`top_fallbacks`).

    Returns
    -------
    adj : (n, n) bool
        The pruned adjacency (symmetric).
    on : (n,) int
        For each supported object the object it was attached to, -1 for floor objects.
    top : (n,) bool
        True where the object stands *on* the one it was attached to (then
        it is put exactly on its top, not at the template's height); an
        attached object with ``top`` False stands on the floor.
    """
    adj = np.asarray(adj, dtype=bool)
    n = len(adj)
    mounted = np.zeros(n, dtype=bool) if mounted is None else np.asarray(mounted, dtype=bool)
    supported = np.zeros(n, dtype=bool)
    rests = np.zeros((n, n), dtype=bool) if rest is None else np.array(rest, dtype=bool)  # rests[i, j]: i stands on j
    for i in range(n):
        for j in np.flatnonzero(adj[i]):
            t = look(int(j), int(i))
            if t is None or not len(t.samples):
                continue
            if np.median(t.samples[:, 1]) >= SUPPORTED_HEIGHT:
                supported[i] = True
                rests[i, j] |= puts_on_top(t.samples, sizes[j])
    out = adj.copy()
    out[supported] = False
    out[:, supported] = False
    on = np.full(n, -1)
    top = np.zeros(n, dtype=bool)
    load = np.zeros(n)
    free_top = sizes[:, 0] * sizes[:, 2] * TOP_FILL  # top area still free on each object
    tops = {}  # j -> footprints of the objects put on j so far
    carry = []  # (partner, support): candidate carried relations
    for i in np.flatnonzero(supported):
        floor_nb = np.flatnonzero(adj[i] & ~supported)
        if not len(floor_nb):
            continue  # related only to other supported objects: a group of its own
        # alone on a top it may overhang a little (centred); beside others it must fit their row and the free area
        fits = np.array([_fits_on(sizes[i], sizes[j]) if not tops.get(int(j)) else
                         (_fits_on(sizes[i], sizes[j], 1.0) and free_top[j] >= sizes[i][0] * sizes[i][2]
                          and _fit_in_a_row(tops[int(j)] + [sizes[i]], sizes[j])) for j in floor_nb])
        room = rests[i, floor_nb] & fits & ~mounted[i]
        near = rests[i, floor_nb] if mounted[i] else room  # a mounted object still goes with what it hangs over
        pick = floor_nb[near] if near.any() else floor_nb
        least = pick[load[pick] == load[pick].min()]
        j = int(least[rng.integers(len(least))])
        out[i, j] = out[j, i] = True
        on[i] = j
        top[i] = bool(room.any())
        if top[i]:
            free_top[j] -= sizes[i][0] * sizes[i][2]
            tops.setdefault(j, []).append(sizes[i])
            carry += [(int(q), j) for q in floor_nb if q != j]
        load[j] += 1
    # what an object on a top was related to besides its support now relates to the support (a sofa to the
    # dresser carrying its TV) where a template says how (carried_templates), unless something hangs on the
    # wall over that support (a radiator beside it): the carried relation would pull it off its wall
    hangs_by = {int(j) for j in on[mounted & (on >= 0)]}
    for q, j in carry:
        if j not in hangs_by and not out[q, j] and look(q, j) is not None:
            out[q, j] = out[j, q] = True
    return out, on, top


def _may_stand_on(i, j, sizes, rest, look) -> bool:
    """Whether object ``i`` may stand on ``j``'s top: its footprint fits there (:func:`_fits_on`) and
    ``rest[i, j]`` (:func:`top_fallbacks`) or j's template of i puts it on the top."""
    return _fits_on(sizes[i], sizes[j]) and bool(rest[i, j] or _on_top_of(look(int(j), int(i)), sizes[j]))


def loose_pairs(adj, look, sizes=None, rest=None, spread: float = LOOSE_SPREAD) -> np.ndarray:
    """``(n, n)`` bool: the related pairs of ``adj`` whose templates (``look(i, j)``, either way) all spread
    their samples' plan distances over more than ``spread`` metres (10th to 90th percentile): a TV stand
    anywhere from beside the dining table to 8 m from it. With ``sizes (n, 3)``, a pair where one may
    stand on the other (it fits on the other's top, and ``rest[i, j]`` or its template puts it there, as
    :func:`attach_supported` decides) is never loose: a plant on the table or on the floor beside it."""
    adj = np.asarray(adj, dtype=bool)
    n = len(adj)
    rest = np.zeros((n, n), dtype=bool) if rest is None else np.asarray(rest, dtype=bool)
    out = np.zeros_like(adj)
    for u, v in zip(*np.nonzero(np.triu(adj, 1))):
        if sizes is not None and (_may_stand_on(u, v, sizes, rest, look) or _may_stand_on(v, u, sizes, rest, look)):
            continue
        spans = []
        for t in (look(int(u), int(v)), look(int(v), int(u))):
            if t is not None and len(t.samples):
                r = np.hypot(t.samples[:, 0], t.samples[:, 2])
                spans.append(float(np.percentile(r, 90) - np.percentile(r, 10)))
        if spans and min(spans) > spread:
            out[u, v] = out[v, u] = True
    return out


def carried_templates(keys, sizes, adj, look, rest=None, mounted=None) -> dict:
    """Templates between a floor object and the support of an object both relate to.

    An object that stands on furniture keeps only its relation to its support
    (:func:`attach_supported`), so a TV put on a dresser forgot the sofa that
    should face it (iTHOR relates sofas and TVs, not sofas and dressers or TV
    stands). For each object ``i`` of the list that may stand on ``j`` (its
    template with ``j`` puts it on ``j``'s top, or ``rest[i, j]``) and is
    related to other floor objects that the priors do not relate to ``j``
    and whose templates put ``i`` across the room from them, turned one way
    (the median sample more than :data:`CARRY_REACH` beyond their half
    diagonal, 60 % of the samples' relative yaws within :data:`CARRY_TURN` of
    their mean: a TV 2-4 m in front of a sofa, facing it; not a plant by a
    dresser or on a table across the room, which would tie every group a
    plant touches into one), the largest of them, ``q``, gets the
    template ``(q, j)``: ``q``'s samples of ``i`` at floor level, so the
    support stands where its load should (centred under it, turned as it is).
    One partner only: a TV related to a sofa, an armchair and a dining table
    would otherwise join the living room and the dining group into one.
    Objects with a mounting height of their own (``mounted``) carry nothing.
    :func:`attach_supported` relates ``q`` and ``j`` when ``i`` ends on ``j``
    and nothing with a mounting height is attached to ``j`` (three radiators
    that borrowed a wall TV's class hung beside the dresser the sofa then drew
    into the room, off their walls).

    Returns
    -------
    dict {(key of q, key of j): (m, 4) samples}
        For :class:`~synthesis.online.groups.TemplateLookup` (already at the objects' sizes).
    """
    n = len(keys)
    adj = np.asarray(adj, dtype=bool)
    rest = np.zeros((n, n), dtype=bool) if rest is None else np.asarray(rest, dtype=bool)
    mounted = np.zeros(n, dtype=bool) if mounted is None else np.asarray(mounted, dtype=bool)
    area = sizes[:, 0] * sizes[:, 2]
    out = {}
    for i in np.flatnonzero(~mounted):
        def across(q):  # q's template puts i across the room from q, turned one way
            t = look(int(q), int(i))
            if t is None or not len(t.samples):
                return False
            reach = float(np.median(np.hypot(t.samples[:, 0], t.samples[:, 2])))
            turn = np.angle(np.mean(np.exp(1j * t.samples[:, 3])))  # the samples' mean relative yaw
            one_way = np.mean(np.abs(wrap_angle(t.samples[:, 3] - turn)) < CARRY_TURN) >= 0.6
            return one_way and reach >= float(np.hypot(sizes[q][0], sizes[q][2])) / 2.0 + CARRY_REACH
        supports = [j for j in np.flatnonzero(adj[i]) if _may_stand_on(i, j, sizes, rest, look)]
        partners = [q for q in np.flatnonzero(adj[i]) if not mounted[q] and q not in supports and across(q)]
        if not supports or not partners:
            continue
        q = max(partners, key=lambda q: area[q])
        for j in supports:
            if not adj[q, j] and (keys[q], keys[j]) not in out:
                samples = np.array(look(int(q), int(i)).samples, dtype=np.float64, copy=True)
                samples[:, 1] = 0.0
                out[(keys[q], keys[j])] = samples
    return out


def sight_line(pos_q, yaw_q, size_q, pos_j, size_j, heights=SIGHT_HEIGHTS):
    """The view from ``q`` (a sofa) to ``j`` (the dresser carrying the TV it faces) as an obstacle.

    ``(y0, y1, polygon (4, 2))`` for :func:`synthesis.online.placement.place_group`,
    as the openings' clearances are: the rectangle in ``q``'s frame from its
    front edge to ``j``'s near edge, as wide as the narrower of the two, from
    ``heights[0]`` (a coffee table below it stays) to ``heights[1]``; None when
    ``j`` is not in front of ``q``. ``pos_* (3,)``, ``size_* (3,)`` (w, h, d).
    """
    world, valid = view_boxes(np.r_[np.asarray(pos_q, dtype=np.float64)[:3], yaw_q], size_q,
                              np.r_[np.asarray(pos_j, dtype=np.float64)[:3], 0.0], size_j)
    if not valid:
        return None
    return float(heights[0]), float(heights[1]), world if shoelace_area(world) > 0 else world[::-1].copy()


def faces(samples) -> bool:
    """Whether a carried template's ``samples (m, 4)`` put the support in front of ``q``: at least half of
    them within :data:`~synthesis.online.groups.VIEW_FACING` of q's front (a TV's stand before the sofa;
    the views kept clear and faced are of such pairs only)."""
    s = np.asarray(samples, dtype=np.float64)
    return bool(len(s)) and float(np.mean(faces_toward(np.zeros(4), s[:, [0, 2]]))) >= 0.5


def view_faults(pos, yaw, sizes, heights, watch, on) -> list:
    """What is wrong with each view from a sofa to the support of the TV it faces, after solving.

    ``pos (n, 3)``, ``yaw (n,)``, ``sizes (n, 3)``, ``heights (n,)`` (each
    bottom above the floor), ``watch``: pairs ``(q, j)``, q watches j;
    ``on (n,)``: the support of each object (-1: none). For each pair, in
    order: None when ``j``'s centre lies within the angle of ``q``'s
    front (:data:`~synthesis.online.groups.VIEW_FACING`) and nothing but what stands on either reaches into the view
    (:func:`sight_line`, by footprints shrunk by :data:`VIEW_MARGIN` on each
    side, in the height band :data:`SIGHT_HEIGHTS`); else ``("not facing",
    [])`` or ``("blocked", [indices of what stands in it])``.
    """
    out = []
    for q, j in watch:
        view = sight_line(pos[q], yaw[q], sizes[q], pos[j], sizes[j])
        if view is None or not faces_toward(np.r_[pos[q], yaw[q]], pos[j, [0, 2]]):
            out.append(("not facing", []))
            continue
        y0, y1, poly = view
        who = [k for k in range(len(pos)) if k not in (q, j) and on[k] not in (q, j)
               and heights[k] < y1 and heights[k] + sizes[k, 1] > y0]
        if who:
            shrunk = np.maximum(sizes[who] - 2.0 * VIEW_MARGIN, 0.0)
            hit = quads_overlap(box_corners(pos[who], yaw[who], shrunk), poly[None])
            who = [k for k, h in zip(who, hit) if h]
        out.append(("blocked", who) if who else None)
    return out


def _on_top_of(t, size) -> bool:
    """Whether template ``t`` (or None) puts its member on the top of an object of ``size`` (w, h, d)."""
    return t is not None and puts_on_top(t.samples, size)


def top_fallbacks(keys, sizes, adj, look, priors, mounted=None) -> tuple:
    """Give objects that stand on furniture something to stand on when their templates find nothing.

    A class that stands on other objects' tops in the corpus
    (:meth:`~synthesis.learn.priors.LayoutPriors.stands_on_tops`: a desk lamp)
    whose templates with the list's objects put it on none of them (a lamp with
    a bed and a dresser but no nightstand: its bed template puts it beside the
    bed, at a nightstand's height; its dresser template half beside the
    dresser) would stand on the floor. Such an object may rest on every object
    of the list whose class carries others in the corpus
    (:meth:`~synthesis.learn.priors.LayoutPriors.support_classes`: the
    dresser) and whose top it fits: one it is related to keeps its template;
    one the priors do not relate it to at all is related to it with a template
    of one sample, centred on the top, facing the same way.
    :func:`attach_supported` (given ``rest``) then puts it on one of them.

    Parameters
    ----------
    keys : list of str
    sizes : (n, 3) float
    adj : (n, n) bool
    look : TemplateLookup
    priors : LayoutPriors
    mounted : (n,) bool, optional
        Objects with a mounting height of their own: neither moved onto a top nor carrying one.

    Returns
    -------
    adj : (n, n) bool
        ``adj`` with the new relations (symmetric).
    templates : dict {(support key, key): (1, 4) samples}
        The one-sample templates, for :class:`~synthesis.online.groups.TemplateLookup`.
    rest : (n, n) bool
        ``rest[i, j]``: i may stand on j (for :func:`attach_supported`).
    """
    adj = np.array(adj, dtype=bool, copy=True)
    n = len(keys)
    mounted = np.zeros(n, dtype=bool) if mounted is None else np.asarray(mounted, dtype=bool)
    on_tops = {k: priors.stands_on_tops(k) for k in set(keys)}
    carriers = set(priors.support_classes())
    extra, rest = {}, np.zeros((n, n), dtype=bool)

    def high(j, i):  # i's template with j puts it at a top's height (on j or beside it)
        t = look(int(j), int(i))
        return t is not None and len(t.samples) and np.median(t.samples[:, 1]) >= SUPPORTED_HEIGHT

    for i in range(n):
        if not on_tops[keys[i]] or mounted[i]:
            continue
        if any(_fits_on(sizes[i], sizes[j]) and _on_top_of(look(int(j), i), sizes[j]) for j in np.flatnonzero(adj[i])):
            continue  # its templates put it on one of them already
        for j in range(n):
            if j == i or keys[j] not in carriers or on_tops[keys[j]] or mounted[j] or not _fits_on(sizes[i], sizes[j]):
                continue
            if adj[i, j] and high(j, i):
                rest[i, j] = True
            elif priors.template(keys[j], keys[i]) is None:
                adj[i, j] = adj[j, i] = rest[i, j] = True
                extra[(keys[j], keys[i])] = np.array([[0.0, float(sizes[j][1]), 0.0, 0.0]])
    return adj, extra, rest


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


def _fit_in_a_row(items, support) -> bool:
    """Whether footprints ``items`` (each ``(w, h, d)``, either way round) fit side by side in one
    row across the top of ``support``, along its width or its depth (area alone lets two
    22 cm pots "fit" on a 38 cm bedside table, where they can only overlap)."""
    top = (float(support[0]), float(support[2]))
    for along, across in (top, top[::-1]):
        total = 0.0
        for it in items:
            ways = [a for a, c in ((it[0], it[2]), (it[2], it[0])) if c <= across + 1e-9]
            if not ways:
                break
            total += min(ways)
        else:
            if total <= along + 1e-9:
                return True
    return False


def _fits_on(size_i, size_j, overhang: float = OVERHANG) -> bool:
    """Whether a footprint ``size_i`` fits on the top of ``size_j`` (either way round), each side at
    most ``overhang`` times the top's (a TV a little wider than its stand stands on it, centred)."""
    a, b = sorted((size_i[0], size_i[2])), sorted((size_j[0], size_j[2]))
    return a[0] <= overhang * b[0] and a[1] <= overhang * b[1]


@dataclass
class Arrangement:
    """The result of :meth:`Arranger.arrange`.

    Attributes
    ----------
    room : Room
        A copy of the input room holding the arranged objects (same order as
        ``items``); each object's ``extra`` says its class key, how the key
        was found, its group and its group's dominant, and for an object
        attached to another by :func:`attach_supported` either ``on`` (the
        index of the object it stands on) or ``beside`` (the one it stands
        next to, on the floor, when it did not fit on its top).
    items : list of Item
    groups : list of (k,) int arrays
        Object indices per group, the dominant first.
    report : SolveReport
        What the solver reached (residual overlaps are listed, never hidden);
        after the repair or the move back to the walls, of the state they
        left, its ``iterations`` the draw's and the settling's together.
    seed : int
    timings_ms : dict
        ``resolve``, ``setup``, ``groups``, ``placement``, ``solve`` (summed
        over attempts), ``repair`` (when it ran), ``total``.
    attempts : int
        Draws made: the first whose solver left no overlap and nothing outside
        the room, else the best of ``Arranger.restarts``.
    warnings : list of str
        What is known before arranging: mesh files whose recovered pose is
        unsure (:func:`pose_warnings`), a furniture list too large for the
        room (:func:`crowding_warnings`).
    problems : list of str
        What the arrangement left wrong, in plain words: pairs whose proxies
        still overlap beyond the solver's touching tolerance, objects more
        than :data:`CLEAN_TOL` out of the room or in an opening's clearance
        (:func:`residual_problems`); empty when it is clean.
    outside : list of float
        Per object, metres its proxy stands out of the room or into a door's or
        window's clearance (:func:`synthesis.online.collide.room_penetrations`;
        up to :data:`CLEAN_TOL` counts as clean).
    trouble : list of int
        The objects those problems are about (in an overlapping pair, or more
        than :data:`CLEAN_TOL` out of the room or in an opening's clearance),
        by index; hung-off-wall ones not included.
    dropped : list of dict
        Only with ``arrange(..., drop_unfit=True)``: the items left out so
        that the rest fit, in the order they were dropped: ``index`` (in the
        list given), ``item`` (its spec), ``name``, ``reason``. Empty
        otherwise; ``warnings`` names each one too.
    views : list of dict
        Each view from a sofa to the support of the TV it faces
        (:func:`view_faults`, on the final poses): ``from``, ``to`` (object
        indices), ``fault`` (None when clear and faced, ``"blocked"`` or
        ``"not facing"``) and ``by`` (the objects standing in it). A blocked
        view is no problem of ``problems`` (nothing collides); the draws
        avoid it (``Arranger(view_draws=True)``).
    fronts : list of dict
        Each floor piece used from the front (a wardrobe, a cooker, a
        toilet, a desk, a sofa: :data:`~synthesis.online.access.ACCESS_DEPTH`)
        and how much of the floor before it the final arrangement leaves
        taken by other groups' footprints or walls
        (:func:`~synthesis.online.access.front_report`): ``object``,
        ``depth``, ``taken`` (share), ``by`` (object indices), ``wall``,
        ``blocked`` (``taken`` over a fifth). Like a blocked view, no
        problem of ``problems``.
    """

    room: Room
    items: list
    groups: list
    report: SolveReport
    seed: int
    timings_ms: dict = field(default_factory=dict)
    attempts: int = 1
    warnings: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    outside: list = field(default_factory=list)
    trouble: list = field(default_factory=list)
    dropped: list = field(default_factory=list)
    views: list = field(default_factory=list)
    fronts: list = field(default_factory=list)

    @property
    def positions(self) -> np.ndarray:
        """``(n, 3)`` positions of the arranged objects."""
        return np.stack([o.position for o in self.room.objects]) if self.room.objects else np.zeros((0, 3))

    @property
    def yaws(self) -> np.ndarray:
        """``(n,)`` yaws of the arranged objects."""
        return np.array([o.yaw for o in self.room.objects])

    def summary(self) -> dict:
        """JSON-safe digest: per object key, group, position, yaw; solver residuals; timings."""
        rep = self.report
        return {
            "room": self.room.id,
            "seed": self.seed,
            "objects": [
                {"item": it.spec, "name": it.name, "label": it.label, "key": it.key, "key_source": it.key_source,
                 "donor": it.donor, "proxy": it.proxy.kind, "bands": len(it.proxy.bands),
                 "group": int(o.extra["group"]), "dominant": bool(o.extra["dominant"]),
                 "position": [round(float(x), 4) for x in o.position], "yaw": round(float(o.yaw), 4),
                 "size": [round(float(x), 4) for x in o.size], "pose": it.extra.get("pose"),
                 "elevation": round(float(it.elevation), 4), "elevation_from": it.extra.get("elevation_from"),
                 "size_from": it.extra.get("size_from"), "fixed": bool(o.extra.get("fixed", False)),
                 "borrowed": it.extra.get("borrowed")}
                for it, o in zip(self.items, self.room.objects)
            ],
            "groups": [[int(i) for i in g] for g in self.groups],
            "solver": {"iterations": rep.iterations, "template_cost": round(rep.template_cost, 4),
                       "template_error_m": [round(float(e), 4) for e in rep.template_error],
                       "template_plan_error_m": [round(float(e), 4) for e in rep.template_plan_error],
                       "max_overlap_m": round(rep.max_overlap, 4), "max_outside_m": round(rep.max_outside, 4),
                       "overlaps": [[int(i), int(j), round(d, 4)] for i, j, d in rep.overlaps]},
            "attempts": self.attempts,
            "trouble": [int(k) for k in self.trouble],
            "dropped": [dict(d) for d in self.dropped],
            "views": [{"from": int(v["from"]), "to": int(v["to"]), "fault": v["fault"], "by": [int(k) for k in v["by"]]}
                      for v in self.views],
            "fronts": [dict(f) for f in self.fronts],
            "warnings": list(self.warnings),
            "problems": list(self.problems),
            "timings_ms": {k: round(v, 2) for k, v in self.timings_ms.items()},
        }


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


def _in_trouble(report, outside) -> set:
    """Objects in a pair the report lists as overlapping, or more than :data:`CLEAN_TOL` out of the room
    (``outside (n,)``: :func:`synthesis.online.collide.room_penetrations` depths)."""
    return {i for i, j, _ in report.overlaps for i in (i, j)} | set(np.flatnonzero(np.asarray(outside) > CLEAN_TOL).tolist())


def _least_needed(arr) -> int:
    """Index of the object :meth:`Arranger.arrange` leaves out first when ``drop_unfit``: of those in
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


def _badness(report, outside, hanging=None, walls=None) -> tuple:
    """``(objects overlapping or out of the room, objects through a wall, objects hung off their wall,
    total depth)`` of a state (``outside`` as for :func:`_in_trouble`, ``hanging``: :func:`off_wall`
    distances, ``walls``: the depths out of the walls alone, the openings' clearances left out): the
    repair keeps the state that is least bad by this, fewer objects in trouble first; a cabinet
    floating off its wall is never traded for a collision, and of two states with as many objects in
    trouble the one with fewer through a wall wins (a shower in a door's clearance can be stood
    there, one through the wall cannot)."""
    out = np.asarray(outside)
    hang = np.zeros(len(out)) if hanging is None else np.asarray(hanging)
    through = 0 if walls is None else int((np.asarray(walls) > CLEAN_TOL).sum())
    return (len(_in_trouble(report, out)), through, int((hang > CLEAN_TOL).sum()),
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
        :func:`off_wall` distances; objects hung more than :data:`CLEAN_TOL` off their wall are listed.
    unheld : list of (i, j)
        Objects left on j's bounding-box top, not on its surface: beside it, or where dropping them
        onto it would put them inside it (:func:`_rest_on_surfaces`).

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


def _rest_on_surfaces(pos, yaw, items, supports) -> tuple:
    """Lower each object ``i`` of ``supports`` (``(i, j)`` pairs, i on j) straight down until its mesh
    meets j's (:func:`~synthesis.online.resting.resting_height`; in place on ``pos``). Returns
    ``({i: metres lowered}, [(i, j) left on j's box top]``; the first without the objects left where
    they were (j's surface is its box top under i, or either has no mesh).

    A drop that would end with i's mesh inside j's (:func:`_sinks_into`: the solver keeps i on j's
    bounding-box top, whose corners a round top does not reach, and a vase past the rim falls onto
    the table's foot, into the top) is not made, and an object with nothing of j under it at all
    (beside a round top, in the air), or with less than :data:`HELD_SHARE` of its foot over j's top
    (:func:`~synthesis.online.resting.over_share`: its middle past a round top's rim), is not left
    there: i first slides straight towards j's centre, in :data:`SLIDE_STEPS` steps, to the first
    place where it rests as high as on j's centre (within :data:`SLIDE_TOL`), drops clear of j, has
    that share of its foot over j's top and its proxy overlaps no other object more than where it
    was; when there is none it stays where the solver put it, not lowered, among the second list
    (``Arrangement.problems`` names it)."""
    from shapesim.views import RayScene

    scenes, out, unheld = {}, {}, []
    proxies = [it.proxy for it in items]
    for i, j in supports:
        if items[i].mesh is None or items[j].mesh is None:
            continue
        for k in (i, j):
            if k not in scenes:
                scenes[k] = RayScene(*items[k].mesh)
        rel = relative_transform(pos[j], yaw[j], pos[i], yaw[i])

        def rest_at(r):  # i's resting height on j at relative pose r (x, y, z, yaw in j's frame)
            return resting_height(items[j].mesh, items[i].mesh, r[[0, 2, 3]], scene=scenes[j], obj_scene=scenes[i])

        def held(r, h):  # the share of i's foot over j's top at relative pose r, its bottom h above j's
            return over_share(items[j].mesh, items[i].mesh, r[[0, 2, 3]], h, scene=scenes[j], obj_scene=scenes[i])

        h = rest_at(rel)
        # nothing of j under i (the solver's box top reaches past a round top), a drop into j, or i mostly off j
        if h is None or (pos[i, 1] - (pos[j, 1] + h) > RESTING_TOL and _sinks_into(items, pos, yaw, i, j, pos[j, 1] + h)) \
                or held(rel, h) < HELD_SHARE:
            others = np.array([k for k in range(len(items)) if k not in (i, j)], dtype=int)

            def worst(p):
                if not len(others):
                    return 0.0
                sel = np.r_[i, others]
                d, _ = penetration_matrix([proxies[k] for k in sel], p[sel], yaw[sel])
                return float(d[0].max())

            before, found = worst(pos), None
            centre = rel.copy()
            centre[[0, 2]] = 0.0
            floor_h = rest_at(centre)  # as high as on j's centre: onto the top, not a round table's foot past its rim
            for t in np.arange(1, SLIDE_STEPS + 1) / SLIDE_STEPS:
                r = rel.copy()
                r[[0, 2]] *= 1.0 - t
                h2 = rest_at(r)
                if h2 is None or (floor_h is not None and h2 < floor_h - SLIDE_TOL):
                    continue
                trial = pos.copy()
                trial[i, [0, 2]] = apply_relative(pos[j], yaw[j], r)[0][[0, 2]]
                if not _sinks_into(items, trial, yaw, i, j, pos[j, 1] + h2) and worst(trial) <= before + 1e-4 \
                        and held(r, h2) >= HELD_SHARE:
                    found = trial[i, [0, 2]], h2
                    break
            if found is None:
                unheld.append((int(i), int(j)))
                continue
            pos[i, [0, 2]], h = found
        drop = float(pos[i, 1] - (pos[j, 1] + h))
        if drop > RESTING_TOL:  # only ever down, onto the surface: the solver's height is the box top
            pos[i, 1] -= drop
            out[int(i)] = drop
    return out, unheld


def _turn_on_support(pos, yaw, i, j, setup: dict, floor):
    """``(position (3,), yaw)`` of object ``i`` on its support ``j``'s top turned to the quarter turn of
    ``j`` nearest its yaw (other than its own) at which its proxy stands clear of the room's walls, the
    openings' clearances and every other object (kept on the top, :func:`~synthesis.online.pbd.keep_on_top`);
    None when no quarter turn does. A TV turned to face the sofa on a kept chest at a wall reaches
    through the wall; square to the chest it stands inside."""
    proxies, sizes = setup["proxies"], setup["sizes"]
    turns = wrap_angle(yaw[j] + np.arange(4) * (np.pi / 2.0))
    gap = np.abs(wrap_angle(turns - yaw[i]))
    others = np.array([k for k in range(len(pos)) if k not in (i, j)], dtype=int)
    for t in np.argsort(gap, kind="stable"):
        if gap[t] < 1e-9:
            continue  # where it is now: in trouble
        p, y = pos.copy(), yaw.copy()
        y[i] = turns[t]
        keep_on_top(p, y, [(i, j)], sizes, setup["bases"])
        if room_penetrations([proxies[i]], p[i:i + 1], y[i:i + 1], floor, setup["obstacles"], pushes=False)[0][0] > CLEAN_TOL:
            continue
        if len(others):
            sel = np.r_[i, others]
            d, _ = penetration_matrix([proxies[k] for k in sel], p[sel], y[sel])
            if float(d[0].max()) > CLEAN_TOL:
                continue
        return p[i].copy(), float(y[i])
    return None


def _sinks_into(items, pos, yaw, i, j, y) -> bool:
    """Whether object ``i``'s mesh, at ``pos[i]``'s plan position and height ``y``, collides with ``j``'s
    (exact, on the triangles; touching within 5 mm is not colliding: :func:`synthesis.online.meshcheck.mesh_collisions`)."""
    from .meshcheck import mesh_collisions

    at = np.array([pos[j], [pos[i, 0], y, pos[i, 2]]])
    return bool(mesh_collisions([items[j].mesh, items[i].mesh], at, np.array([yaw[j], yaw[i]]), tol=0.005))


class Arranger:
    """The online stage with fixed priors, index and parameters.

    Parameters
    ----------
    priors : LayoutPriors
        Fitted priors.
    index : AssetIndex, optional
        For items given as asset ids or mesh files.
    proxy : str
        ``"mesh"`` (default; height bands of convex footprints) or ``"box"``.
    candidates : int
        Dominant poses tried per group (:func:`place_group`).
    iterations, settle, settle_extra : int
        Solver iterations, how many of the last ones only resolve collisions,
        and the most further settling iterations while anything is still
        being pushed (:func:`synthesis.online.pbd.solve`).
    cutoff : float
        Score a similar indexed model needs to lend its class to an unseen one.
    restarts : int
        Whole draws tried at most: when the solver leaves two proxies
        overlapping or one out of the room (a crowded room, an unlucky
        placement), the stage is drawn again with the seeds ``[seed, k]``
        and the cleanest draw is kept (the first clean one ends the search).
    walled_draws : bool
        Also draw again while the draws so far are clean but leave a
        wall-standing object (:meth:`_adrift`: a bed, a desk, a wardrobe)
        with its back more than :data:`STRANDED_GAP` from every wall; of the
        clean draws the one with the fewest such objects is kept (within
        ``restarts``). Session 18: :meth:`_to_walls` cannot move a group's
        dominant, so a bed placed in the middle of a crowded bedroom stayed
        there.
    views : bool
        Keep the view from a sofa to the support of the TV it faces clear
        inside its own group too (:mod:`synthesis.online.groups` rule
        (c'')), not only of the groups placed after it (session 19: a plant
        or the dining table of the same group stood between them in a third
        of the living rooms arranged from plain boxes).
    view_draws : bool
        Also draw again while the draws so far are clean and leave no
        wall-standing object adrift but leave a view from a sofa to its TV's
        support blocked or not faced (:func:`view_faults`); of those the
        draw with the fewest faulty views is kept (within ``restarts``).
        Session 20, on the 120 box living-room arrangements of ``views``:
        with the view's ends weighed in the group layout too, 106 clear, 14
        blocked, 0 not facing (without these draws 86 / 34 / 0).
    loose_relations : bool
        Let every related pair join its objects' groups, as METHOD.md's
        groups do (connected components of the related pairs). Default
        False: a related pair whose templates pin no layout down
        (:func:`loose_pairs`: the partner anywhere over more than
        :data:`LOOSE_SPREAD` metres of distance, never an object and what
        it may stand on) joins no group and has no template constraint.
        Session 22: iTHOR relates the dining table to the TV stand (its
        partner from beside the table to 8 m away) and to the TV, so a
        living room's sofa, TV, coffee table and dining set were one group
        laid out around the dining table (the TV stand against the dining
        chairs, mid-room); cut, the sofa's group takes the TV stand (through
        the TV it carries) and the dining set is a group of its own.
    access : bool
        Keep the floor before the pieces used from the front (wardrobes,
        dressers, cookers, toilets, desks, sofas...:
        :data:`~synthesis.online.access.ACCESS_DEPTH`) free of the other
        groups and of the walls where the placement can
        (:mod:`synthesis.online.access`). Session 23: of the pieces used
        from the front, those left with the floor before them taken by other
        groups or a wall 34 -> 18 % on the stress benchmark's 314
        arrangements (15 % with ``revisit``). False: as before.
    revisit : bool
        With the access zones, take a second look at each front the
        placement left blocked (:meth:`_revisit`): the groups standing in it,
        then its own group, placed once more with every other group in the
        room, each keeping its pose unless a drawn one costs less. Found by
        the demo's bedroom: the bed, placed first, stood in the wardrobe's
        zone, which the wardrobe, placed last, could only take. False: one
        pass, in order.
    wall_labels : bool
        Place a floor piece whose own label stands against a wall
        (:data:`~synthesis.online.placement.WALL_LABELS`: wardrobes,
        dressers, kitchen cabinets, fridges, cookers, dishwashers,
        washbasins, toilets, bathtubs, bookcases, radiators...) against one
        even where the class it borrows its wall prior from does not stand
        there (:func:`~synthesis.online.placement.labelled_wall_prior`):
        with the iTHOR priors a dishwasher or a kitchen cabinet borrows the
        fridge (within 10 cm of a wall in 47 % of iTHOR's kitchens, whose
        counters are structure), a washbasin the sink (24 %), a bookcase
        the shelving unit (37 %), and they stood out in the room. Where no
        pose along the walls is clear the borrowed prior's draws are tried
        too (:func:`~synthesis.online.placement.place_group`). Session 25:
        on the stress benchmark's 314 arrangements, such pieces more than
        0.3 m from every wall 11.4 -> 2.8 %, fronts blocked 15.3 -> 15.0 %,
        failed unwarned 1.0 -> 1.7 % (tight rooms whose lists do not fit).
        False: the borrowed prior alone, as before.
    flush : bool
        After solving, push each wall-standing floor piece whose back is
        within :data:`FLUSH_REACH` of the wall behind it back onto that
        wall, square to it, where the move stands clear (:meth:`_flush`).
    ceiling : bool
        Place a group led by a ceiling light (:data:`CEILING_LABELS`, hung
        from the ceiling) by :data:`CEILING_PRIOR`, out in the room, where
        its class's wall prior would put it against a wall (none, or the
        floor lamp's a pendant lamp borrows from the iTHOR priors); a
        learned prior that keeps it off the walls (the sh3d priors' pendant
        lamp) is kept. Of the 63 ceiling lights of the
        arrangement benchmark's lists, seed 0: 61 -> 15 within 0.5 m of a
        wall.
    repair : bool
        When even the cleanest draw leaves an overlap, move the objects
        concerned to free spots and settle again (:meth:`_repair`; the
        objects moved are marked ``extra["repaired"]``).
    square : bool
        Hold objects of classes that stand square to their walls in the
        corpus square to their nearest wall (``solve(square=...)``); False
        leaves them at the angles templates and placement give.
    tops : bool
        Put objects of classes that stand on furniture on a top in the list
        when their templates find none (:func:`top_fallbacks`).
    carry : bool
        Relate the support of an object on a top to the object's other
        partners (a sofa to the dresser carrying its TV: :func:`carried_templates`).
    to_walls : bool
        Move a wall-standing object that solving left more than
        :data:`STRANDED_GAP` from every wall back to a free place along one
        (:meth:`_to_walls`; marked ``extra["repaired"]`` too).
    surfaces : bool
        Lower each object standing on another's top from the support's
        bounding-box top, where the solver puts it, straight down until its
        mesh meets the support's (:func:`synthesis.online.resting.resting_height`;
        a TV on a unit whose sides rise past its shelf); the amount is
        ``extra["lowered"]``. Objects or supports without meshes stay. The
        solver's report is of the state before: once lowered, the object's
        proxy bands may reach into its support's top band (proxies are convex
        hulls), while its mesh rests on the support's, so that pair is no
        collision.
    """

    def __init__(self, priors, index=None, proxy: str = "mesh", candidates: int = 48, iterations: int = 40,
                 settle: int = 15, cutoff: float = 0.95, restarts: int = 4, repair: bool = True, settle_extra: int = 40,
                 square: bool = True, tops: bool = True, carry: bool = True, to_walls: bool = True,
                 surfaces: bool = True, walled_draws: bool = True, views: bool = True, ceiling: bool = True,
                 view_draws: bool = True, loose_relations: bool = False, access: bool = True, revisit: bool = True,
                 wall_labels: bool = True, flush: bool = True):
        self.priors = priors
        self.index = index
        self.proxy = proxy
        self.candidates = candidates
        self.iterations = iterations
        self.settle = settle
        self.cutoff = cutoff
        self.restarts = restarts
        self.repair = repair
        self.settle_extra = settle_extra
        self.square = square
        self.tops = tops
        self.carry = carry
        self.to_walls = to_walls
        self.surfaces = surfaces
        self.walled_draws = walled_draws
        self.view_draws = view_draws
        self.views = views
        self.ceiling = ceiling
        self.loose_relations = loose_relations
        self.access = access
        self.revisit = revisit
        self.wall_labels = wall_labels
        self.flush = flush

    def resolve(self, specs) -> list:
        """Items from specs (asset ids, mesh files, ``LABEL[:WxHxD]``); :class:`Item` objects pass through."""
        todo = [s for s in specs if not isinstance(s, Item)]
        got = iter(resolve_items(todo, self.priors, self.index, cutoff=self.cutoff, proxy=self.proxy) if todo else [])
        return [s if isinstance(s, Item) else next(got) for s in specs]

    def _setup(self, room: Room, items: list, fixed=None) -> dict:
        """What every draw shares: class keys, sizes, proxies, the template lookup (cached),
        ``M_adj``, the openings' clearances, the mounting heights and the fixed items
        (``fixed``: :func:`fixed_poses` of :meth:`arrange`'s argument)."""
        keys = [it.key for it in items]
        sizes = np.stack([it.size for it in items])
        mount = np.array([_mount_height(it, room) for it in items])
        pinned, pin_pos, pin_yaw = fixed_poses(fixed, items, room)
        # a fixed item keeps the height it is given (a TV kept on its stand; attach_supported puts none on a top)
        mount[pinned] = np.maximum(pin_pos[pinned, 1] - float(room.floor_y), 0.0)
        by_size = {i: sizes[i] for i in range(len(items))}
        adj = adjacency(keys, self.priors)
        extra, rest = {}, None
        if self.tops:
            adj, extra, rest = top_fallbacks(keys, sizes, adj, TemplateLookup(keys, self.priors, by_size, None), self.priors,
                                             mounted=mount > 0)
        # a passage around free-standing groups only where the floor can spare it: spread early, the
        # groups of a crowded room leave no place for the later ones
        floor_share = float(np.sum((sizes[:, 0] * sizes[:, 2])[mount <= 0.0])) / max(room.area, 1e-9)
        look = TemplateLookup(keys, self.priors, by_size, extra)  # before the carried templates join it
        if not self.loose_relations:  # loose relations tie no groups together (a dining set to the sofa's TV stand)
            adj = adj & ~loose_pairs(adj, look, sizes, rest)
        carried = {}
        if self.carry:
            carried = carried_templates(keys, sizes, adj, look, rest, mounted=mount > 0)
            extra = {**carried, **extra}
        return {"keys": keys, "sizes": sizes, "proxies": [it.proxy for it in items],
                "walls": [labelled_wall_prior(self.priors.wall_prior(k), it.label if self.wall_labels else None)
                          for k, it in zip(keys, items)],
                "look": TemplateLookup(keys, self.priors, by_size, extra), "templates": extra,
                "watched": {pair for pair, samples in carried.items() if faces(samples)},  # q faces j: views kept clear
                "adj": adj, "rest": rest, "obstacles": obstacles_for_room(room), "mount": mount,
                "hung": np.array([_wall_hung(it) for it in items], dtype=bool) & ~pinned,  # fixed: where given
                "bases": np.stack([base_box(None if it.mesh is None else it.mesh[0], it.size) for it in items]),
                "square": np.array([self.square and self.priors.stands_square(k) for k in keys], dtype=bool),
                "passage": PASSAGE if floor_share <= ROOMY_SHARE else 0.0,
                "access": access_depths([it.label for it in items], mount <= 0.0) * float(self.access and floor_share <= ACCESS_SHARE),
                "fixed": pinned, "fixed_pos": pin_pos, "fixed_yaw": pin_yaw,
                "ceiling": np.array([self.ceiling and it.label in CEILING_LABELS and m > 0 and not _wall_hung(it)
                                     for it, m in zip(items, mount)], dtype=bool),
                "fixed_on": fixed_supports(pinned, pin_pos, pin_yaw, sizes)}

    def _attempt(self, room: Room, items: list, setup: dict, rng) -> dict:
        """One draw of the whole stage (groups, placement, solver) with ``rng``."""
        t1 = time.perf_counter()
        keys, sizes, proxies, look, obstacles = (setup[k] for k in ("keys", "sizes", "proxies", "look", "obstacles"))
        pinned = setup["fixed"]
        adj, on, top = attach_supported(setup["adj"], sizes, look, rng, mounted=(setup["mount"] > 0) | pinned,
                                        rest=setup["rest"])
        # the views: q (a sofa) watches j (the support of the TV it faces), row-major
        watch = [(int(q), int(j)) for q, j in zip(*np.nonzero(adj)) if (keys[q], keys[j]) in setup["watched"]]
        # every bottom's height above the floor is known: floor 0, mounted (catalogue elevation), on a top
        heights = setup["mount"].copy()
        heights[top] = heights[on[top]] + sizes[on[top], 1]  # a lamp on its nightstand: on its top
        layouts = []
        for g in connected_groups(adj):
            floor_members = g[on[g] < 0] if (on[g] < 0).any() else g
            given = None
            if pinned[g].any():  # laid out around a fixed member, the others fixed where they are: the group is there
                held = g[pinned[g] & (on[g] < 0)] if (pinned[g] & (on[g] < 0)).any() else g[pinned[g]]
                d = choose_anchor(held, adj, sizes, rng)
                given = {int(m): relative_transform(setup["fixed_pos"][d], setup["fixed_yaw"][d], setup["fixed_pos"][m],
                                                    setup["fixed_yaw"][m]) for m in g[pinned[g]] if m != d}
            else:
                d = choose_anchor(floor_members, adj, sizes, rng)
            # views inside the group kept clear (a plant or the dining table between the sofa and the TV's support)
            views = [(q, j, frozenset(int(i) for i in g if top[i] and on[i] in (q, j)))
                     for q, j in watch if q in g] if self.views else []
            tall = {int(i) for i in g if heights[i] < SIGHT_HEIGHTS[1] and heights[i] + sizes[i, 1] > SIGHT_HEIGHTS[0]}
            lay = layout_group(g, adj, keys, self.priors, rng, sizes={int(i): sizes[i] for i in g}, templates=setup["templates"],
                               dominant=d, given=given, views=views, tall=tall)
            order = [lay.dominant] + [m.index for m in lay.members]
            rel = np.stack([np.zeros(4)] + [np.asarray(m.relative, dtype=np.float64) for m in lay.members])
            rel[:, 1] = heights[order] - heights[order[0]]  # members keep their own height, whatever py a sample says
            layouts.append((lay, np.asarray(order), rel))
        t2 = time.perf_counter()
        # groups with a fixed member first (they are in the room already), then the largest first (total footprint area)
        layouts.sort(key=lambda x: (not pinned[x[1]].any(), -float(np.sum(sizes[x[1], 0] * sizes[x[1], 2]))))
        n = len(items)
        pos = np.zeros((n, 3))
        yaw = np.zeros(n)
        access = setup["access"].copy()
        access[top | setup["ceiling"] | setup["hung"]] = 0.0  # on a top or hung: no floor of its own to keep free
        watched = set(watch)
        group_of = np.zeros(n, dtype=int)
        # what each placed group leaves the groups placed after it: its objects, access zones, views, wall constraints
        g_placed, g_zones, g_sights, g_walls = {}, {}, {}, {}

        def others(store, gi):
            return [v for gj, vs in store.items() if gj != gi for v in vs]

        def place(gi, keep=None):
            lay, order, rel = layouts[gi]
            prior = setup["walls"][lay.dominant]
            if setup["ceiling"][lay.dominant] and stands_against_wall(prior):
                prior = CEILING_PRIOR  # hangs from the ceiling: out in the room, not against a wall as its prior says
            if pinned[lay.dominant]:  # around its fixed dominant; its other fixed members where they are given
                d = lay.dominant
                dom = np.array([[setup["fixed_pos"][d, 0], room.floor_y + heights[d], setup["fixed_pos"][d, 2]]])
                p, y = (a[0] for a in group_poses(dom, setup["fixed_yaw"][d:d + 1], rel))
                p[pinned[order]], y[pinned[order]] = setup["fixed_pos"][order[pinned[order]]], setup["fixed_yaw"][order[pinned[order]]]
            else:
                p, y, _ = place_group(order, rel, prior, proxies, sizes, room, obstacles + others(g_sights, gi),
                                         others(g_placed, gi), rng, candidates=self.candidates,
                                         elevation=float(heights[lay.dominant]), passage=setup["passage"],
                                         access=access[order], zones=others(g_zones, gi), keep=keep)
            pos[order], yaw[order] = p, y
            # the groups placed after keep out of its members' access zones (and keep theirs free of it)
            g_zones[gi] = [(room.floor_y + ZONE_BOTTOM, room.floor_y + ZONE_TOP,
                            front_zones(pos[i], yaw[i], sizes[i], access[i]), float(sizes[i, 0]))
                           for i in order if access[i] > 0]
            # the view between a sofa and the support of the TV it faces stays clear of the groups placed after
            views = (sight_line(pos[q], yaw[q], sizes[q], pos[j], sizes[j]) for q in order for j in order
                     if (q, j) in watched)
            g_sights[gi] = [v for v in views if v is not None]
            g_walls[gi] = []
            hung = order[setup["hung"][order]]
            if len(hung):  # hung on the wall nearest the place its template (or wall prior) gave it, and kept
                xz, yaw[hung], on_wall = flush_to_wall(pos[hung][:, [0, 2]], sizes[hung, 2], room.floor)
                pos[hung, 0], pos[hung, 2] = xz[:, 0], xz[:, 1]
                # there: the back on that wall (stiffness 1), along it where the templates pull
                g_walls[gi] += [WallConstraint(int(i), int(w), float(sizes[i, 2] / 2.0 + WALL_GAP), 0.0, stiffness=1.0)
                                for i, w in zip(hung, on_wall)]
            group_of[order] = gi
            g_placed[gi] = [(int(i), pos[i].copy(), float(yaw[i])) for i in order]
            if stands_against_wall(prior) and not setup["hung"][lay.dominant] and not pinned[lay.dominant]:
                d = lay.dominant
                (w,), (dist,), (heading,) = nearest_wall(pos[d:d + 1, [0, 2]], room.floor)
                g_walls[gi].append(WallConstraint(d, int(w), float(dist), float(wrap_angle(yaw[d] - heading))))

        for gi in range(len(layouts)):
            place(gi)
        if self.revisit and (access > 0).any():
            self._revisit(layouts, place, pos, yaw, sizes, access, group_of, on, pinned | setup["hung"], room)
        walls = [w for gi in range(len(layouts)) for w in g_walls[gi]]
        t3 = time.perf_counter()
        templates = []
        for lay, order, _ in layouts:
            # every related pair of the group (the energy sums over M_adj), dominant-side first
            first = {int(i): r for r, i in enumerate(order)}
            for u in order:
                for v in order:
                    if first[int(u)] < first[int(v)] and adj[u, v]:
                        t = look(int(u), int(v))
                        if t is not None and len(t.samples):
                            templates.append(TemplateConstraint(int(u), int(v), t.samples))
        pos, yaw, rep = solve(pos, yaw, proxies, room.floor, obstacles, templates, walls,
                              iterations=self.iterations, settle=self.settle, max_extra=self.settle_extra,
                              heights=heights, floor_y=room.floor_y,
                              supports=[(int(i), int(on[i])) for i in np.flatnonzero(top)], sizes=sizes,
                              square=setup["square"], bases=setup["bases"], fixed=pinned)
        t4 = time.perf_counter()
        return {"pos": pos, "yaw": yaw, "rep": rep, "layouts": layouts, "on": on, "group_of": group_of, "watch": watch,
                "templates": templates, "walls": walls, "supports": [(int(i), int(on[i])) for i in np.flatnonzero(top)],
                "heights": heights,
                "ms": {"groups": (t2 - t1) * 1000.0, "placement": (t3 - t2) * 1000.0, "solve": (t4 - t3) * 1000.0}}

    @staticmethod
    def _revisit(layouts, place, pos, yaw, sizes, access, group_of, on, stuck, room) -> list:
        """Place again the groups a blocked access zone involves; returns the groups placed again.

        The placement puts groups in order (the largest first), each seeing
        only those before it, so a group placed early may stand where a later
        one's zone falls, which the later group cannot undo. For each front
        that the placement left blocked (:func:`~synthesis.online.access.front_report`,
        in object order), the groups of the objects standing in it, and then
        its own group if it is still blocked, are placed once more by
        ``place(gi, keep=...)`` with every other group in the room, their
        zones and views, the group's current pose among the candidates: a
        pose is given up only for one of lower cost (penetration, back term,
        zones), so each move lowers the sum of the groups' placement costs.
        A group is placed again at most once; groups with a fixed or hung
        member (``stuck (n,)`` bool) stay.
        """
        moved = []

        def blocked():
            return [f for f in front_report(pos, yaw, sizes, access, group_of, on, room.floor, room.floor_y) if f["blocked"]]

        seen = set()
        fronts = blocked()
        while True:
            f = next((f for f in fronts if f["object"] not in seen), None)
            if f is None:
                break
            seen.add(f["object"])
            own = int(group_of[f["object"]])
            here = False  # whether a group moved for this front (the report is measured again only then)
            for gi in dict.fromkeys([int(group_of[j]) for j in f["by"]] + [own]):
                if gi in moved or stuck[layouts[gi][1]].any():
                    continue
                if gi == own and here and not any(g["object"] == f["object"] for g in blocked()):
                    break  # freed by the others' moves
                d = layouts[gi][0].dominant
                place(gi, keep=(pos[d, [0, 2]].copy(), float(yaw[d])))
                moved.append(gi)
                here = True
            if here:
                fronts = blocked()
        return moved

    def _repair(self, room: Room, items: list, setup: dict, got: dict, rng, displace: bool = True) -> tuple:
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
        in ``problems`` as before), and the settling after each move pushes
        nothing out of a clearance through a wall (``walls_hold``). An
        object in trouble on the top of a fixed item, which cannot move, is
        first turned to the quarter turn of its support nearest its yaw that
        stands clear (:func:`_turn_on_support`: a TV turned to face the sofa
        on a kept chest at a wall reached through the wall). Of the
        states the moves pass through, the
        least bad (:func:`_badness`: fewer objects overlapping or out, then
        fewer through a wall, then fewer hung off their wall, then less
        depth) is returned, the draw
        itself when no move helped. An object hung on a wall (a mounting
        height of its own) that a window's clearance pushed off its wall is in
        trouble too, and moves along the walls (:func:`flush_to_wall`).
        Returns ``(positions, yaws, report, moved)``.
        """
        pos, yaw = got["pos"].copy(), got["yaw"].copy()
        proxies, sizes, obstacles = setup["proxies"], setup["sizes"], setup["obstacles"]
        area = sizes[:, 0] * sizes[:, 2]
        tried, moved, turned = set(), [], set()
        rep = got["rep"]
        # only what stands *on* an object moves with it; an attached object on the floor beside it moves alone
        under = dict(got["supports"])
        best = None
        for step in range(2 * len(items) + 1):
            outside = room_penetrations(proxies, pos, yaw, room.floor, obstacles, pushes=False)[0]
            walls = room_penetrations(proxies, pos, yaw, room.floor, (), pushes=False)[0]
            hanging = off_wall(pos, yaw, sizes, setup["hung"], room.floor)  # a cabinet off its wall is in trouble too
            score = _badness(rep, outside, hanging, walls)
            if best is None or score < best[0]:
                best = (score, pos.copy(), yaw.copy(), rep, list(moved))
            trouble = _in_trouble(rep, np.maximum(outside, hanging))
            # an object on a fixed top cannot leave it: first turned square to it where that stands clear
            spun = [i for i in sorted(trouble) if i in under and setup["fixed"][under[i]] and not setup["fixed"][i]
                    and i not in turned]
            if spun and step < 2 * len(items):
                turned.add(spun[0])
                got_turn = _turn_on_support(pos, yaw, spun[0], under[spun[0]], setup, room.floor)
                if got_turn is not None:
                    pos[spun[0]], yaw[spun[0]] = got_turn
                    moved.append(int(spun[0]))
                    pos, yaw, rep = _settled(room, setup, got, pos, yaw, walls_hold=True)
                continue
            bad = sorted(under.get(i, i) for i in trouble)
            todo = [i for i in bad if i not in tried and not setup["fixed"][i]]  # a fixed item stays
            if not todo or step == 2 * len(items):
                break
            k = min(todo, key=lambda i: area[i])
            tried.add(k)
            prior = setup["walls"][k]
            wall = sample_wall_poses(prior, room.floor, sizes[k], REPAIR_CANDIDATES, rng)
            free = uniform_in_polygon(room.floor, REPAIR_CANDIDATES, rng)
            free_yaw = nearest_wall(free, room.floor)[2]  # turned to the nearest wall
            scan = wall_scan_poses(prior, room.floor, sizes[k])  # and every place along the walls, into the corners
            cxz = np.concatenate([wall.positions, scan.positions, free])
            cyaw = np.concatenate([wall.yaws, scan.yaws, free_yaw])
            if setup["hung"][k]:  # an object hung on a wall moves along the walls
                cxz, cyaw, _ = flush_to_wall(cxz, np.full(len(cxz), sizes[k, 2]), room.floor)
            members, others, boxes, all_pos, all_yaw = _carried_moves(pos, yaw, sizes, k, got["supports"], cxz, cyaw)
            # smaller floor objects may be displaced (each is repaired in its turn, again if it was already)
            movable = np.array([under.get(o, o) == o and area[o] < DISPLACE_SHARE * area[k] and not setup["fixed"][o]
                                for o in others], dtype=bool)
            clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, boxes, obstacles)
            if not clean.any() and displace and movable.any():  # no free spot: one clear of the room and the larger furniture
                fixed = ~movable
                clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, tuple(x[fixed] for x in boxes), obstacles)
            if not clean.any() and walls[k] > CLEAN_TOL:
                # through a wall and no free spot: one inside the walls, if only in a door's or window's clearance
                clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, boxes, ())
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
            pos, yaw, rep = _settled(room, setup, got, pos, yaw, walls_hold=True)  # not back through a wall
        return best[1:]  # the least bad state on the way (the draw itself when every move made it worse)

    def _adrift(self, room: Room, setup: dict, got: dict) -> int:
        """How many floor objects of wall-standing classes (wall prior's ``against_wall`` share at least
        :data:`AGAINST_WALL`) a draw leaves with the middle of their back more than :data:`STRANDED_GAP`
        from every wall. A class without a wall prior is not counted (placement puts it at a wall, but
        nothing says it belongs there), nor a piece at a wall by its own label only
        (:func:`~synthesis.online.placement.labelled_wall_prior`): placement puts it out in the room only
        where no wall pose was clear, and drawing again for it seldom finds one (session 25: counting
        them, the arrangement benchmark's median arrangement took 184 -> 299 ms for 2 fewer pieces
        off the walls of 490; the benchmark's "adrift" counts them)."""
        on = dict(got["supports"])
        idx = [i for i, w in enumerate(setup["walls"]) if i not in on and setup["mount"][i] <= 0.0 and not setup["hung"][i]
               and not setup["fixed"][i] and float((w or {}).get("against_wall", 0.0)) >= AGAINST_WALL
               and not (w or {}).get("by_label")]
        if not idx:
            return 0
        gaps = back_gaps(got["pos"][idx][:, [0, 2]], got["yaw"][idx], setup["sizes"][idx, 2], room.floor)
        return int((gaps > STRANDED_GAP).sum())

    def _to_walls(self, room: Room, setup: dict, got: dict, pos, yaw, rep) -> tuple:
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
        sizes, keys = setup["sizes"], setup["keys"]
        on = dict(got["supports"])
        floor_objs = [i for i in range(len(sizes)) if i not in on and setup["mount"][i] <= 0.0 and not setup["hung"][i]]
        movable = [i for i in floor_objs if not setup["fixed"][i]]
        group_of = got["group_of"]
        group_size = np.bincount(group_of[floor_objs], minlength=int(group_of.max(initial=0)) + 1)  # floor objects per group
        dominants = {int(lay.dominant) for lay, _, _ in got["layouts"]}
        watch = got.get("watch") or []
        view_ends = {j for _, j in watch}  # the far ends of the views (the TVs' supports)
        faulty = lambda p, y: sum(f is not None for f in view_faults(p, y, sizes, got["heights"], watch, got["on"]))  # noqa: E731
        faults = faulty(pos, yaw) if watch else 0  # faulty views of the poses so far
        moved = []
        for k in movable:
            prior = setup["walls"][k]
            if not stands_against_wall(prior):
                continue
            grouped = group_size[group_of[k]] > 1
            if grouped and k in dominants:
                continue  # its group is laid out around it: moving it alone would break them all
            if back_gaps(pos[k:k + 1, [0, 2]], yaw[k:k + 1], sizes[k, 2], room.floor)[0] <= STRANDED_GAP:
                continue
            if grouped:  # its templates place it: only straight back, facing as it does, to the wall behind it
                facing = np.array([np.sin(yaw[k]), np.cos(yaw[k])])
                behind = _ray_to_walls(pos[k, [0, 2]] - sizes[k, 2] / 2.0 * facing, -facing, room.floor)
                if not (STRANDED_GAP < behind <= (VIEW_BACK_SHIFT if k in view_ends else BACK_SHIFT)):
                    continue
                scan = WallPose((pos[k, [0, 2]] - (behind - WALL_GAP) * facing)[None], np.array([yaw[k]]), np.zeros(1, dtype=int))
            else:
                scan = wall_scan_poses(prior, room.floor, sizes[k])
            if not len(scan.positions):
                continue
            members, _, boxes, all_pos, all_yaw = _carried_moves(pos, yaw, sizes, k, got["supports"], scan.positions, scan.yaws)
            clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, boxes, setup["obstacles"])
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
            pos, yaw, rep = _settled(room, setup, got, pos, yaw)
        return pos, yaw, rep, moved

    def _flush(self, room: Room, setup: dict, got: dict, pos, yaw, rep) -> tuple:
        """Push wall-standing pieces back onto the wall behind them, square to it, as people push furniture.

        A floor piece (not fixed, hung or on a top) whose class stands against a wall (its wall prior,
        :func:`~synthesis.online.placement.labelled_wall_prior` included) and whose back edge's middle
        is more than :data:`FLUSH_MIN` and at most :data:`FLUSH_REACH` from the wall straight behind it,
        facing within :data:`FLUSH_ANGLE` of that wall's normal, is turned square to the wall and moved
        straight back until its back is :data:`WALL_GAP` from it (or, where the turn does not stand
        clear, only moved back), with what stands on it; only to a place clear of the room, the
        openings' clearances and every other object by bounding boxes, so nothing collides that did
        not. In the example homes a wall-standing piece's back is 1 cm from its wall (median); the
        solver leaves them where the drawn gaps and the pushes put them. Returns ``(positions, yaws,
        report, moved)``."""
        sizes = setup["sizes"]
        on = dict(got["supports"])
        normals = inward_normals(room.floor)
        moved = []
        for k in range(len(sizes)):
            if k in on or setup["mount"][k] > 0.0 or setup["hung"][k] or setup["fixed"][k]:
                continue
            if not stands_against_wall(setup["walls"][k]):
                continue
            facing = np.array([np.sin(yaw[k]), np.cos(yaw[k])])
            back = pos[k, [0, 2]] - sizes[k, 2] / 2.0 * facing
            gap, e = _ray_hit(back, -facing, room.floor)
            if not (FLUSH_MIN < gap <= FLUSH_REACH):
                continue
            square = float(np.arctan2(normals[e, 0], normals[e, 1]))
            if abs(float(wrap_angle(yaw[k] - square))) > FLUSH_ANGLE:
                continue
            along = float((pos[k, [0, 2]] - room.floor[e]) @ normals[e])
            flush = pos[k, [0, 2]] + (sizes[k, 2] / 2.0 + WALL_GAP - along) * normals[e]
            cxz = np.stack([flush, pos[k, [0, 2]] - (gap - WALL_GAP) * facing])
            members, _, boxes, all_pos, all_yaw = _carried_moves(pos, yaw, sizes, k, got["supports"], cxz,
                                                                 np.array([square, yaw[k]]))
            clean = box_clean(all_pos, all_yaw, sizes[members], room.floor, boxes, setup["obstacles"])
            if not clean.any():
                continue
            c = int(np.flatnonzero(clean)[0])
            pos, yaw = pos.copy(), yaw.copy()
            pos[members], yaw[members] = all_pos[c], all_yaw[c]
            moved.append(int(k))
        if moved:
            pos, yaw, rep = _settled(room, setup, got, pos, yaw)
        return pos, yaw, rep, moved

    @staticmethod
    def _own(setup: dict, rep, outside) -> tuple:
        """``(report, outside (n,))`` of a state as the arrangement's own: the report without the pairs of
        two fixed items, and ``outside`` (each object's depth out of the room or into an opening's
        clearance) with the fixed items' set to 0 (what the fixed items do is as given:
        :meth:`_fixed_warnings`)."""
        pinned = setup["fixed"]
        if not pinned.any():
            return rep, outside
        own = copy.copy(rep)
        own.overlaps = [(i, j, d) for i, j, d in rep.overlaps if not (pinned[i] and pinned[j])]
        return own, np.where(pinned, 0.0, outside)

    @staticmethod
    def _fixed_warnings(setup: dict, rep, outside, names) -> list:
        """What the fixed items do as given: pairs of them overlapping (one standing on the other left
        out: :func:`fixed_supports`), and those out of the room or in an opening's clearance."""
        pinned, resting = setup["fixed"], {frozenset(p) for p in setup["fixed_on"]}
        tag = lambda i: f"item {i} ({names[i]})"  # noqa: E731
        out = [f"{tag(i)} and {tag(j)}, both fixed, overlap by {d * 100:.1f} cm as given"
               for i, j, d in rep.overlaps if pinned[i] and pinned[j] and frozenset((i, j)) not in resting]
        out += [f"{tag(i)}, fixed, stands {outside[i] * 100:.1f} cm out of the room or inside a door's or window's "
                f"clearance as given" for i in np.flatnonzero(pinned & (np.asarray(outside) > CLEAN_TOL))]
        return out

    def arrange(self, room: Room, items, seed: int = 0, drop_unfit: bool = False, fixed=None) -> Arrangement:
        """Arrange ``items`` in ``room`` (its own objects are ignored).

        Parameters
        ----------
        room : Room
        items : list
            Asset ids, mesh files, ``LABEL[:WxHxD]`` boxes or resolved :class:`Item` objects.
        seed : int
        drop_unfit : bool
            False (default): every item is placed, and what the arrangement
            leaves wrong is listed in ``problems``. True: while objects still
            overlap or stand out of the room (``trouble``), leave one of them
            out and arrange the rest again with the same seed, until the rest
            is clean (or one item is left): the one in the most problems,
            then one that no group is laid out around, then the smallest
            footprint. Each is listed in ``Arrangement.dropped`` and in
            ``warnings`` (after the warnings about the list as given, which
            stay), never left out silently. For lists that must come out
            collision-free (synthetic scene datasets). A fixed item is never
            left out.
        fixed : dict, optional
            ``{item index: (position (3,), yaw)}``: items that stand exactly
            there (footprint centre, y at the bottom, world coordinates as
            ``PlacedObject.position``; yaw in radians) and never move: the
            user's own furniture already in the room (module docstring).
            Their objects carry ``extra["fixed"]``; a fixed item standing on
            another fixed one as given (:func:`fixed_supports`) carries
            ``extra["on"]``.

        Raises
        ------
        SynthesisError
            An empty furniture list, a bad item (:func:`resolve_items`) or a
            bad ``fixed`` entry (:func:`fixed_poses`).
        """
        t0 = time.perf_counter()
        items = self.resolve(list(items))
        if not items:
            raise SynthesisError("items: the furniture list is empty")
        fixed = dict(fixed or {})
        pinned = fixed_poses(fixed, items, room)[0]  # checked before any work
        arr = self._arrange(room, items, seed, t0, fixed)
        if not drop_unfit:
            return arr
        before = list(arr.warnings)  # about the list as given (crowding, unsure poses), kept whatever is dropped
        kept, dropped, spent = list(range(len(items))), [], dict(arr.timings_ms)
        while arr.trouble and int((~pinned[kept]).sum()) > 1:
            k = _least_needed(arr)
            name = lambda j: f"item {kept[j]} ({items[kept[j]].name or items[kept[j]].spec})"  # noqa: E731
            why = [f"overlapped {name(b if a == k else a)} by {d * 100:.1f} cm" for a, b, d in arr.report.overlaps if k in (a, b)]
            if arr.outside[k] > CLEAN_TOL:
                why.insert(0, f"stood {arr.outside[k] * 100:.1f} cm out of the room or in a door's or window's clearance")
            i = kept.pop(k)
            dropped.append({"index": i, "item": items[i].spec, "name": items[i].name or items[i].spec, "reason": "; ".join(why)})
            arr = self._arrange(room, [items[j] for j in kept], seed, time.perf_counter(),
                                {r: fixed[j] for r, j in enumerate(kept) if j in fixed})
            for key, v in arr.timings_ms.items():  # every draw's stages summed; resolving was done once
                if key not in ("resolve", "total"):
                    spent[key] = spent.get(key, 0.0) + v
        arr.dropped = dropped
        arr.timings_ms = {**spent, "total": (time.perf_counter() - t0) * 1000.0}
        arr.warnings = before + [f"item {d['index']} ({d['name']}) left out so that the rest fit: {d['reason']}"
                                 for d in dropped]
        return arr

    def _arrange(self, room: Room, items: list, seed: int, t0: float, fixed=None) -> Arrangement:
        """One arrangement of resolved ``items`` (:meth:`arrange`'s work; ``t0``: when resolving began)."""
        t1 = time.perf_counter()
        setup = self._setup(room, items, fixed)
        best, spent = None, {"setup": (time.perf_counter() - t1) * 1000.0, "groups": 0.0, "placement": 0.0, "solve": 0.0}
        for k in range(max(1, self.restarts)):
            got = self._attempt(room, items, setup, np.random.default_rng(seed if k == 0 else [seed, k]))
            for key, v in got["ms"].items():
                spent[key] += v
            got["attempt"] = k
            if setup["fixed"].any():  # what the fixed items do among themselves is not the draw's
                out = room_penetrations(setup["proxies"], got["pos"], got["yaw"], room.floor, setup["obstacles"],
                                        pushes=False)[0]
                own, out = self._own(setup, got["rep"], out)
                deepest, poking = max((d for _, _, d in own.overlaps), default=0.0), float(out.max(initial=0.0))
                got["bad"] = deepest + poking if (own.overlaps or poking > CLEAN_TOL) else 0.0
            else:
                bad = got["rep"].max_overlap + got["rep"].max_outside
                got["bad"] = bad if (got["rep"].overlaps or got["rep"].max_outside > CLEAN_TOL) else 0.0
            got["adrift"] = self._adrift(room, setup, got) if self.walled_draws else 0
            got["views"] = sum(f is not None for f in view_faults(got["pos"], got["yaw"], setup["sizes"], got["heights"],
                                                                   got["watch"], got["on"])) if self.view_draws else 0
            if best is None or (got["bad"], got["adrift"], got["views"]) < (best["bad"], best["adrift"], best["views"]):
                best = got
            if best["bad"] == 0.0 and best["adrift"] == 0 and best["views"] == 0:
                break
        pos, yaw, rep, layouts, on, group_of = (best[k] for k in ("pos", "yaw", "rep", "layouts", "on", "group_of"))
        moved = []
        standing = (on < 0) & (setup["mount"] <= 0.0)
        names = [it.name or it.spec for it in items]
        crowded = crowding_warnings(room.floor, setup["sizes"], standing, names)
        # an object hung on a wall that a window's clearance pushed off it is the repair's too (not worth a new draw)
        hanging = off_wall(pos, yaw, setup["sizes"], setup["hung"], room.floor).max(initial=0.0) > CLEAN_TOL
        if (best["bad"] > 0.0 or hanging) and self.repair:
            t_r = time.perf_counter()
            # displacing smaller objects helps a room that can hold its list; in an overfull one it cascades
            pos, yaw, rep, moved = self._repair(room, items, setup, best, np.random.default_rng([seed, 999]),
                                                displace=not crowded)
            spent["repair"] = (time.perf_counter() - t_r) * 1000.0
        if self.to_walls:
            pos, yaw, rep, back = self._to_walls(room, setup, best, pos, yaw, rep)
            moved = moved + [k for k in back if k not in moved]
        if self.flush:
            pos, yaw, rep, _ = self._flush(room, setup, best, pos, yaw, rep)
        if rep is not best["rep"]:  # settled again after the repair or the move back to the walls: count the draw's too
            rep = copy.copy(rep)
            rep.iterations = best["rep"].iterations + rep.iterations
        lowered, unheld = _rest_on_surfaces(pos, yaw, items, best["supports"]) if self.surfaces else ({}, [])
        t4 = time.perf_counter()
        out = copy.copy(room)
        out.objects = []
        dominants = {int(lay.dominant) for lay, _, _ in layouts}
        stands_on = {**dict(setup["fixed_on"]), **dict(best["supports"])}
        for i, it in enumerate(items):
            extra = {"item": it.spec, "key": it.key, "key_source": it.key_source, "group": int(group_of[i]),
                     "dominant": i in dominants, "proxy": it.proxy.kind}
            if i in stands_on:
                extra["on"] = int(stands_on[i])
                if lowered.get(i):
                    extra["lowered"] = round(lowered[i], 4)
            elif on[i] >= 0:
                extra["beside"] = int(on[i])  # attached to it, on the floor: no contact with it is excused
            if it.donor:
                extra["donor"] = it.donor
            if i in moved:
                extra["repaired"] = True
            if setup["fixed"][i]:
                extra["fixed"] = True
            out.objects.append(PlacedObject(it.asset_key, it.label, pos[i],
                                            float(yaw[i]), it.size, name=it.name, extra=extra))
        ms = lambda a, b: (b - a) * 1000.0
        timings = {"resolve": ms(t0, t1), **spent, "total": ms(t0, t4)}
        outside = room_penetrations(setup["proxies"], pos, yaw, room.floor, setup["obstacles"], pushes=False)[0]
        own, own_out = self._own(setup, rep, outside)
        warnings = pose_warnings(items) + crowded + self._fixed_warnings(setup, rep, outside, names)
        problems = residual_problems(own, own_out, names, off_wall(pos, yaw, setup["sizes"], setup["hung"], room.floor),
                                     unheld=unheld)
        views = [{"from": q, "to": j, "fault": None if f is None else f[0], "by": [] if f is None else f[1]}
                 for (q, j), f in zip(best["watch"], view_faults(pos, yaw, setup["sizes"], best["heights"], best["watch"], on))]
        # every floor piece used from the front, whether or not its zone was kept (Arranger(access=False), a crowded room)
        support = np.array([stands_on.get(i, -1) for i in range(len(items))], dtype=int)
        depths = access_depths([it.label for it in items], (setup["mount"] <= 0.0) & (support < 0) & ~setup["ceiling"])
        fronts = front_report(pos, yaw, setup["sizes"], depths, group_of, support, room.floor, room.floor_y)
        return Arrangement(out, items, [order for _, order, _ in layouts], rep, seed, timings, attempts=best["attempt"] + 1,
                           warnings=warnings, problems=problems, outside=[float(x) for x in outside], views=views,
                           fronts=fronts,
                           trouble=sorted(int(k) for k in _in_trouble(own, own_out) if not setup["fixed"][k]))
