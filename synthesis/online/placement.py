"""Placing groups in a room from the wall priors (the online stage's step 3, ``docs/design.md``).

A group's dominant object gets its pose from its class's wall prior
(:meth:`~synthesis.learn.priors.LayoutPriors.wall_prior`): a wall is drawn
with probability proportional to its usable length, a position along it
uniformly where the object fits, its orientation relative to the wall's
inward normal from the prior's ``orientation`` values, and its distance
from the wall from ``gap`` (the footprint box's distance to the wall) when
the class mostly stands against a wall (``against_wall >= 0.5``), else from
``distance`` (its centre's distance). A class without a wall prior stands
against a wall facing into the room. The other members follow from their
relative transforms (:mod:`synthesis.online.groups`).

:func:`place_group` draws ``candidates`` such poses for the dominant and
keeps the one where the whole group collides least with the room's walls,
its doors' and windows' clearances (:func:`synthesis.online.collide.obstacles_for_room`)
and the groups placed before it (largest groups first), plus
``back_weight`` times the distance from a wall-standing dominant's back
edge to the nearest wall. The wall prior only knows the *nearest* wall, so
a bed drawn with its long side against a wall would otherwise as often
stand with its head in the open room as in the corner; the back term makes
the corner (head against the other wall) win among the candidates without
changing the orientation distribution drawn; and ``side_weight`` times the
gap between its nearer side edge and a wall, so that wall furniture stands
into corners as people put it (a small bedroom's two wardrobes, bookcase
and bed only fit that way), but not side by side with what was placed
before it: in the example homes a wardrobe's nearest piece stands 0.41 m
away (median), a dresser's 0.27 m (docs/design.md); a piece with no back (a
table, :data:`SIDELESS_LABELS`) measures its nearest edge instead of its
back, and has no side term; and, with the access zones
(:mod:`synthesis.online.access`), the depth of the floor
before the pieces used from the front that the pose takes or leaves taken.
A piece whose own label stands against a wall (:data:`WALL_LABELS`) is
placed against one whatever prior it borrows (:func:`labelled_wall_prior`);
where no pose along the walls is clear of the furniture placed
before it, every second batch is drawn from the borrowed prior, without the
back term, so a crowded kitchen's last unit stands where it fits rather
than in another's place.
Ties go to the candidate drawn first, so a seed fixes the result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..learn.walls import inward_normals, point_segment_distance
from ..room import box_corners, quads_overlap, wrap_angle
from .access import ACCESS_BATCHES, ACCESS_TOL, ACCESS_WEIGHT, front_zones, zone_intrusion
from .collide import cross_penetration, near_boundary, rings_cross, room_penetrations
from .groups import apply_relative
from .wallsnap import SNAP_WEIGHT, STAY_WEIGHT, WALL_GAP, snap_members

__all__ = ["WallPose", "chord_walls", "sample_wall_poses", "wall_scan_poses", "place_group", "back_gaps", "draw_discrete", "AGAINST_WALL", "BACK_WEIGHT", "SIDE_WEIGHT", "side_gaps",
           "box_clean", "group_poses", "stands_against_wall", "WALL_LABELS", "labelled_wall_prior",
           "at_a_wall", "half_extents", "LONE_WALL_LABELS", "SEATLESS_WALL_LABELS", "SIDELESS_LABELS", "edge_gaps"]

#: share of a class's corpus objects within ``wall_gap`` of a wall above which it is placed against one
AGAINST_WALL = 0.5
#: metres: the gap between a footprint and its wall under which a corpus object counts as at the wall (the
#: learning's ``wall_gap``); a piece of a wall label draws its gap among those (:func:`labelled_wall_prior`)
AT_WALL_GAP = 0.1


def stands_against_wall(prior: dict | None) -> bool:
    """Whether a wall prior places its class against a wall: its ``against_wall`` share at least
    :data:`AGAINST_WALL`; a class without a prior (None) is placed against one, facing the room."""
    return prior is None or float(prior.get("against_wall", 1.0)) >= AGAINST_WALL


#: labels (index.labels' vocabulary) of furniture that stands against a wall whatever class it borrows its
#: wall prior from: a dishwasher or an upper cabinet borrowing iTHOR's fridge (within 10 cm of a wall in 47 %
#: of its rooms: the counters beside it are structure there) would stand out in a crowded kitchen. In the Sweet Home 3D
#: homes every floor-standing one of these labels but the kitchen cabinets (78 %, islands) and cookers (89 %)
#: ends within 0.3 m of a wall; their nightstands stand 1 cm from the wall (median), where a nightstand that
#: borrows iTHOR's side tables (45 % against a wall: many stand beside sofas) stood 0.1 m off it.
WALL_LABELS = frozenset({"bed", "bunk bed", "wardrobe", "dresser", "cabinet", "kitchen cabinet", "tv unit", "bookcase", "fridge", "cooker",
                         "dishwasher", "washing machine", "toilet", "washbasin", "bathtub", "shower", "piano", "fireplace",
                         "radiator", "nightstand"})


def labelled_wall_prior(prior: dict | None, label: str | None) -> dict | None:
    """``prior`` for a piece labelled ``label``: as it is, unless the label is one of :data:`WALL_LABELS`.

    Such a piece stands at a wall. When ``prior`` does not stand its class against a wall: against a
    wall, facing the room, flush (:data:`FLUSH_GAP`; the prior's distance, gap and orientation draws are those of the
    free-standing corpus objects), its hanging and top shares kept, marked ``"by_label": True``, the
    prior itself under ``"free"``: where no pose along the walls is clear (a crowded kitchen),
    :func:`place_group` draws from it too. When it does, its gap draws are kept to those of the corpus
    objects at a wall (:data:`AT_WALL_GAP`), its orientations as they are: the others are the class's
    free-standing objects (a fifth of the beds and dressers of the iTHOR rooms and the homes stand 0.1 m
    or more off every wall, none of the homes' own), which a piece of a wall label is not."""
    if label not in WALL_LABELS:
        return prior
    if stands_against_wall(prior):
        if prior is None or not (prior.get("gap") or {}).get("values"):
            return prior
        gap = prior["gap"]
        values, weights = np.asarray(gap["values"], dtype=np.float64), np.asarray(gap["weights"], dtype=np.float64)
        keep = values < AT_WALL_GAP
        out = dict(prior)
        out["gap"] = ({**gap, "values": values[keep].tolist(), "weights": weights[keep].tolist()} if keep.any() and weights[keep].sum() > 0
                      else FLUSH_GAP)
        return out
    return at_a_wall(prior)


def at_a_wall(prior: dict | None) -> dict | None:
    """``prior`` made to stand its piece against a wall, facing the room, flush (:func:`labelled_wall_prior`'s
    rule for a class that does not stand there: its hanging and top shares kept, ``"by_label": True``,
    the prior itself under ``"free"``); a prior that stands against a wall already, or None, as it is."""
    if stands_against_wall(prior):
        return prior
    out = {k: v for k, v in prior.items() if k not in ("distance", "gap", "orientation")}
    out.update(against_wall=1.0, by_label=True, free=prior, gap=FLUSH_GAP)
    return out


#: the gap draw of a piece set flush against a wall (:func:`at_a_wall`): the wall gap of a piece set on a wall, so that
#: its footprint is inside the room and a candidate pose there can be found clear by :func:`box_clean` (a footprint
#: on the wall's line is not inside the room, and lost to the borrowed prior's draws out in the room)
FLUSH_GAP = {"values": [WALL_GAP], "weights": [1.0]}
#: labels of pieces that stand at a wall when the floor pieces of their group are all of these labels: a chair
#: (or two) at no table or desk (the homes stand 63 % of theirs within 0.1 m of a wall; arranged by the chairs'
#: prior, 14 %)
LONE_WALL_LABELS = frozenset({"chair"})
#: labels of tables that stand at a wall when no floor piece of their group is a seat
#: (:data:`synthesis.online.tables.SITTING_LABELS`): a dining table at no chair is a console or a desk to people (the
#: homes stand 14 of their 15 within 0.1 m of a wall)
SEATLESS_WALL_LABELS = frozenset({"dining table"})
#: labels of pieces with no back: at a wall, any of their sides may stand on it (:func:`edge_gaps`)
SIDELESS_LABELS = frozenset({"dining table", "coffee table"})


#: metres: floor edges shorter than this, in runs, may be a curved wall (:func:`chord_walls`)
SHORT_EDGE = 0.6
#: metres a curved wall's chord may stray from the dropped vertices (:func:`chord_walls`)
CHORD_TOL = 0.05
#: short edges in a row from which they are taken for a curved wall (:func:`chord_walls`)
MIN_RUN = 4
#: metres of passage a free-standing group keeps from the furniture placed before it, where it can
PASSAGE = 0.6
#: cost per metre between a wall-standing dominant's back edge and the nearest wall, beside penetration metres
BACK_WEIGHT = 0.5
#: cost per metre between a wall-standing dominant's nearer side and the nearest wall or placed footprint
SIDE_WEIGHT = 0.2
#: candidates whose room penetration is measured at a time, best lower bound first (place_group)
PRUNE_CHUNK = 8


@dataclass(frozen=True)
class WallPose:
    """Candidate poses of one object: ``positions (n, 2)`` (x, z), ``yaws (n,)``, ``walls (n,)`` edge index."""

    positions: np.ndarray
    yaws: np.ndarray
    walls: np.ndarray


def draw_discrete(dist: dict | None, n: int, rng, default: float = 0.0) -> np.ndarray:
    """``(n,)`` draws from a saved discrete distribution (``{"values", "weights"}``), or ``default``."""
    if not dist or not dist.get("values"):
        return np.full(n, float(default))
    v = np.asarray(dist["values"], dtype=np.float64)
    w = np.asarray(dist["weights"], dtype=np.float64)
    w = w / w.sum() if w.sum() > 0 else np.full(len(v), 1.0 / len(v))
    return v[rng.choice(len(v), size=n, p=w)]


def chord_walls(floor, short: float = SHORT_EDGE, tol: float = CHORD_TOL) -> np.ndarray:
    """The floor polygon with each curved wall taken as chords, for drawing poses along walls.

    A round wall or a bow window comes as a run of edges too short for a
    cabinet to stand against any one of them. Each run of at least
    :data:`MIN_RUN` consecutive edges shorter than ``short`` metres is simplified (Douglas-Peucker, shapely)
    to the fewest chords that keep every dropped vertex within ``tol``
    metres; longer edges, and the corners between them, are kept as they are,
    so a room of straight walls comes back unchanged. An object drawn against
    a chord stands at most ``tol`` off the curve (or into it, for a wall that
    bulges into the room: the room tests reject or push those).

    Parameters
    ----------
    floor : (m, 2) float
        Positive-area room polygon.
    short, tol : float

    Returns
    -------
    (k, 2) float
        A positive-area polygon whose vertices are some of ``floor``'s (``floor``
        itself when nothing is simplified or the result would not be a simple polygon).
    """
    import shapely

    floor = np.asarray(floor, dtype=np.float64)
    n = len(floor)
    edge_short = np.linalg.norm(np.roll(floor, -1, axis=0) - floor, axis=1) < short
    if edge_short.sum() < MIN_RUN:
        return floor
    if edge_short.all():  # a round room: the whole ring at once
        got = shapely.Polygon(floor).simplify(tol, preserve_topology=True)
        out = np.asarray(got.exterior.coords)[:-1] if got.geom_type == "Polygon" and not got.is_empty else floor
        return out if len(out) >= 3 and got.is_valid else floor
    start = int(np.flatnonzero(~edge_short)[0])  # walk from the start of a long edge
    order = (start + np.arange(n)) % n
    out, i = [], 0
    while i < n:
        v = order[i]
        if not edge_short[v]:
            out.append(floor[v])
            i += 1
            continue
        j = i
        while j < n and edge_short[order[j]]:
            j += 1  # edges order[i] .. order[j - 1] are short: vertices order[i] .. order[j] (mod n)
        run = floor[[order[t % n] for t in range(i, j + 1)]]
        if len(run) > MIN_RUN:  # a few short edges are a jog or a niche, not a curve: kept
            run = np.asarray(shapely.LineString(run).simplify(tol, preserve_topology=False).coords)
        out.extend(run[:-1])
        i = j
    out = np.asarray(out)
    poly = shapely.Polygon(out)
    if len(out) < 3 or not poly.is_valid or poly.area <= 0:
        return floor
    return out


def half_extents(size, turn):
    """A footprint's half extents along a wall's normal and along the wall, ``size`` its (w, h, d) and
    ``turn`` (float or ``(n,)``) radians from facing along the normal: ``(half_normal, half_along)``."""
    c, s = np.abs(np.cos(turn)), np.abs(np.sin(turn))
    return 0.5 * (c * size[2] + s * size[0]), 0.5 * (c * size[0] + s * size[2])


def sample_wall_poses(prior: dict | None, floor, size, n: int, rng) -> WallPose:
    """``n`` candidate poses for an object of ``size`` (w, h, d) from its wall prior.

    Parameters
    ----------
    prior : dict or None
        A class's wall prior (``distance``, ``gap``, ``orientation``,
        ``against_wall``), None for "against a wall, facing the room".
    floor : (m, 2) float
        Positive-area room polygon.
    size : (3,) float
    n : int
    rng : numpy Generator

    Poses are drawn along :func:`chord_walls` (a curved wall's chords); the
    returned ``walls`` index its edges.
    """
    floor = chord_walls(floor)
    a, b = floor, np.roll(floor, -1, axis=0)
    length = np.linalg.norm(b - a, axis=1)
    normal = inward_normals(floor)
    size = np.asarray(size, dtype=np.float64)
    orient = wrap_angle(draw_discrete((prior or {}).get("orientation"), n, rng, 0.0))
    half_normal, half_along = half_extents(size, orient)
    against = stands_against_wall(prior)
    if against:
        off = half_normal + np.maximum(draw_discrete((prior or {}).get("gap"), n, rng, 0.0), 0.0)
    else:
        off = np.maximum(draw_discrete(prior.get("distance"), n, rng, 1.0), half_normal)
    # walls long enough for the object, drawn by usable length
    usable = np.maximum(length[None, :] - 2.0 * half_along[:, None], 0.0)  # (n, m)
    fallback = usable.sum(axis=1) <= 0
    usable[fallback] = length  # nothing fits: any wall, the solver pushes it inside
    p = usable / usable.sum(axis=1, keepdims=True)
    wall = (p.cumsum(axis=1) < rng.random(n)[:, None]).sum(axis=1).clip(0, len(floor) - 1)
    lo = np.where(fallback, length[wall] / 2.0, half_along)
    hi = np.where(fallback, length[wall] / 2.0, length[wall] - half_along)
    along = lo + rng.random(n) * np.maximum(hi - lo, 0.0)
    direction = (b - a)[wall] / np.maximum(length[wall], 1e-12)[:, None]
    pos = a[wall] + direction * along[:, None] + normal[wall] * off[:, None]
    heading = np.arctan2(normal[wall, 0], normal[wall, 1])
    return WallPose(pos, wrap_angle(heading + orient), wall)


def wall_scan_poses(prior: dict | None, floor, size, step: float = 0.05, gap: float = 0.002) -> WallPose:
    """Every pose against a wall, ``step`` metres apart, for an object of ``size`` (w, h, d).

    The deterministic complement of :func:`sample_wall_poses` for the repair
    step: on each wall long enough for the footprint, positions from one
    corner to the other (both ends flush with the corners, where a narrow
    free stretch of a small room most often is), the footprint ``gap``
    metres off the wall, for each orientation (to the degree) the class's wall
    prior gives at least a tenth of its weight (facing the room when it gives none).

    Parameters
    ----------
    prior : dict or None
        A class's wall prior (its ``orientation`` is used), None for "facing the room".
    floor : (m, 2) float
        Positive-area room polygon.
    size : (3,) float
    step : float
        Metres between neighbouring positions along a wall.
    gap : float
        Metres between the footprint and the wall.

    Returns
    -------
    WallPose
        ``positions (n, 2)``, ``yaws (n,)``, ``walls (n,)``; empty when no wall is long enough.
    """
    if step <= 0:
        raise ValueError(f"wall_scan_poses: step must be positive metres, got {step!r}")
    floor = chord_walls(floor)  # a curved wall's chords
    a, b = floor, np.roll(floor, -1, axis=0)
    length = np.linalg.norm(b - a, axis=1)
    normal = inward_normals(floor)
    size = np.asarray(size, dtype=np.float64)
    dist = (prior or {}).get("orientation") or {}
    orients = [0.0]
    if dist.get("values"):
        w = np.asarray(dist["weights"], dtype=np.float64)
        w = w / w.sum() if w.sum() > 0 else np.full(len(w), 1.0 / len(w))
        deg = np.round(np.degrees(np.asarray(dist["values"], dtype=np.float64))).astype(int) % 360  # to the degree
        share = np.bincount(deg, weights=w, minlength=360)
        orients = np.radians(np.flatnonzero(share >= 0.1)).tolist() or [float(np.radians(np.argmax(share)))]
    pos, yaws, walls = [], [], []
    for o in orients:
        half_normal, half_along = half_extents(size, o)
        for k in np.flatnonzero(length >= 2.0 * half_along):
            span = length[k] - 2.0 * half_along
            along = half_along + np.linspace(0.0, span, int(np.ceil(span / step)) + 1)
            direction = (b[k] - a[k]) / length[k]
            pos.append(a[k] + direction * along[:, None] + normal[k] * (half_normal + gap))
            yaws.append(np.full(len(along), wrap_angle(np.arctan2(normal[k, 0], normal[k, 1]) + o)))
            walls.append(np.full(len(along), k))
    if not pos:
        return WallPose(np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=int))
    return WallPose(np.concatenate(pos), np.concatenate(yaws), np.concatenate(walls))


def group_poses(dominant_pos, dominant_yaw, relatives) -> tuple:
    """World poses of a group for one or many poses of its dominant.

    ``dominant_pos (..., 3)``, ``dominant_yaw (...)`` and the members' relatives ``(k, 4)`` in the
    dominant's frame give ``(positions (..., k, 3), yaws (..., k))``.
    """
    rel = np.asarray(relatives, dtype=np.float64).reshape(-1, 4)
    pos = np.asarray(dominant_pos, dtype=np.float64)
    yaw = np.asarray(dominant_yaw, dtype=np.float64)
    return apply_relative(pos[..., None, :], yaw[..., None], rel)


def back_gaps(positions, yaws, depth, floor) -> np.ndarray:
    """``(n,)`` distance from the middle of each footprint's back edge to the nearest wall, metres.

    ``positions`` are ``(n, 2)`` (x, z) footprint centres, ``yaws (n,)``, ``depth`` the footprint
    depth (one for all, or ``(n,)``).
    """
    yaws = np.asarray(yaws, dtype=np.float64)
    depth = np.asarray(depth, dtype=np.float64).reshape(-1, 1)
    back = np.asarray(positions, dtype=np.float64).reshape(-1, 2) - 0.5 * depth * np.stack([np.sin(yaws), np.cos(yaws)], axis=1)
    floor = np.asarray(floor, dtype=np.float64)
    dist, _ = point_segment_distance(back, floor, np.roll(floor, -1, axis=0))
    return dist.min(axis=1)


def edge_gaps(positions, yaws, size, floor) -> np.ndarray:
    """``(n,)`` distance from the nearest of each footprint's four edge middles to the nearest wall, metres:
    :func:`back_gaps` for a piece with no back (a table stands at a wall by any of its sides).

    ``positions (n, 2)`` (x, z), ``yaws (n,)``, ``size`` its (w, h, d).
    """
    yaws = np.asarray(yaws, dtype=np.float64)
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    front = np.stack([np.sin(yaws), np.cos(yaws)], axis=1)
    side = np.stack([np.cos(yaws), -np.sin(yaws)], axis=1)
    w, d = float(size[0]) / 2.0, float(size[2]) / 2.0
    mids = np.concatenate([pos + d * front, pos - d * front, pos + w * side, pos - w * side])  # (4n, 2)
    floor = np.asarray(floor, dtype=np.float64)
    dist, _ = point_segment_distance(mids, floor, np.roll(floor, -1, axis=0))
    return dist.min(axis=1).reshape(4, -1).min(axis=0)


def side_gaps(positions, yaws, width: float, floor) -> np.ndarray:
    """``(n,)`` the smaller of the two gaps between a footprint's side edges and the nearest wall (the
    walls only: measured to furniture placed before, it packed wall pieces side by side).

    ``positions (n, 2)`` (x, z), ``yaws (n,)``, ``width`` the footprint width.
    """
    yaws = np.asarray(yaws, dtype=np.float64)
    side = 0.5 * width * np.stack([np.cos(yaws), -np.sin(yaws)], axis=1)  # local +x in (x, z)
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    pts = np.concatenate([pos + side, pos - side])  # (2n, 2)
    floor = np.asarray(floor, dtype=np.float64)
    dist, _ = point_segment_distance(pts, floor, np.roll(floor, -1, axis=0))
    gap = dist.min(axis=1)
    n = len(pos)
    return np.minimum(gap[:n], gap[n:])


def clearances(positions, yaws, sizes, placed_corners) -> np.ndarray:
    """``(c,)`` plan distance from each candidate group pose to the nearest placed footprint (shapely).

    Parameters
    ----------
    positions : (c, k, 3) float
        Each candidate's members' positions.
    yaws : (c, k) float
    sizes : (k, 3) float
    placed_corners : (n, 4, 2) float
        Footprints already in the room.
    """
    import shapely

    cand = box_corners(positions, yaws, np.broadcast_to(sizes, positions.shape))  # (c, k, 4, 2)
    d = shapely.distance(shapely.polygons(cand.reshape(-1, 4, 2))[:, None], shapely.polygons(np.asarray(placed_corners))[None, :])
    return d.reshape(len(cand), -1).min(axis=1)


def box_clean(positions, yaws, sizes, floor, placed_boxes, obstacles, min_overlap: float = 0.01) -> np.ndarray:
    """Which candidate group poses are clear by their bounding boxes alone.

    A mesh proxy lies inside its bounding box, so a pose whose boxes are inside
    the room, clear of every obstacle and of every placed box (where heights
    overlap by more than ``min_overlap``) is clear with mesh proxies too; this
    vectorised test settles most candidates of a roomy room at once.

    Parameters
    ----------
    positions : (c, k, 3) float
        Candidate poses of the group's k members.
    yaws : (c, k) float
    sizes : (k, 3) float
    floor : (m, 2) float
    placed_boxes : tuple
        ``(corners (p, 4, 2), y0 (p,), y1 (p,))`` of the objects already placed.
    obstacles : list of (y0, y1, polygon (4, 2))

    Returns
    -------
    (c,) bool
    """
    import shapely

    pos = np.asarray(positions, dtype=np.float64)
    c, k = pos.shape[:2]
    size = np.broadcast_to(np.asarray(sizes, dtype=np.float64), (c, k, 3))
    quads = box_corners(pos, np.asarray(yaws, dtype=np.float64), size)  # (c, k, 4, 2)
    y0, y1 = pos[..., 1], pos[..., 1] + size[..., 1]
    pts = quads.reshape(-1, 2)
    ok = shapely.contains_xy(shapely.Polygon(np.asarray(floor)), pts[:, 0], pts[:, 1]).reshape(c, k * 4).all(axis=1)
    ring = np.asarray(floor, dtype=np.float64)
    # a reflex corner of a concave room strictly inside a box: not clean (quads are counter-clockwise)
    edge = np.roll(quads, -1, axis=-2) - quads  # (c, k, 4, 2)
    rel = ring[None, None, :, None, :] - quads[:, :, None]  # (c, k, v, 4, 2)
    cross = edge[:, :, None, :, 0] * rel[..., 1] - edge[:, :, None, :, 1] * rel[..., 0]
    ok &= ~(cross > 1e-6).all(axis=-1).any(axis=(1, 2))
    # a thin piece of wall across a box, with no corner on either side showing it
    ok &= ~rings_cross(quads, ring, eps=1e-9).any(axis=1)
    for oy0, oy1, poly in obstacles:
        hit = quads_overlap(quads, np.broadcast_to(np.asarray(poly, dtype=np.float64), quads.shape)) & (
            (np.minimum(y1, oy1) - np.maximum(y0, oy0)) > min_overlap)
        ok &= ~hit.any(axis=1)
    pc, py0, py1 = placed_boxes
    if len(pc):
        hit = quads_overlap(quads[:, :, None], pc[None, None]) & (
            (np.minimum(y1[..., None], py1) - np.maximum(y0[..., None], py0)) > min_overlap)
        ok &= ~hit.any(axis=(1, 2))
    return ok


def _zones_taken(positions, yaws, sizes, depth, zones, boxes, floor_y: float, floor) -> np.ndarray:
    """``(c,)`` metres of access zone depth that candidate group poses ``positions (c, k, 3)``, ``yaws (c, k)``
    take (:func:`synthesis.online.access.zone_intrusion`); ``sizes (k, 3)``, ``depth (k,)`` the members'
    zone depths, ``zones`` and ``boxes`` the placed objects' (:func:`place_group`), ``floor (m, 2)``."""
    size = np.broadcast_to(np.asarray(sizes, dtype=np.float64), positions.shape)
    quads = box_corners(positions, yaws, size)
    y0 = positions[..., 1]
    own = front_zones(positions, yaws, size, np.broadcast_to(depth, yaws.shape)) if (depth > 0).any() else None
    widths = np.where(depth > 0, np.asarray(sizes, dtype=np.float64)[:, 0], 0.0)
    return zone_intrusion(quads, y0, y0 + size[..., 1], own, widths, zones, boxes, floor_y=floor_y, floor=floor)


def place_group(members, relatives, dominant_prior, proxies, sizes, room, obstacles, placed, rng, candidates: int = 48,
                back_weight: float = BACK_WEIGHT, elevation: float = 0.0, batches: int = 4,
                side_weight: float = SIDE_WEIGHT, passage: float | None = None, access=None, zones=(), keep=None,
                to_wall=None, any_side: bool = False):
    """Choose the pose of one group in the room.

    Parameters
    ----------
    members : (k,) int
        Object indices of the group, the dominant first.
    relatives : (k, 4) float
        Each member's relative transform in the dominant's frame (row 0 is zeros).
    dominant_prior : dict or None
        The dominant's wall prior.
    proxies : list of CollisionProxy
        Every object's proxy (indexed by object index).
    sizes : (n, 3) float
        Every object's (w, h, d).
    room : Room
        Its ``floor`` and ``floor_y`` are used.
    obstacles : list
        ``(y0, y1, polygon)`` of doors and windows.
    placed : list of (index, position (3,), yaw)
        Objects already in the room.
    rng : numpy Generator
    candidates : int
    back_weight : float
        Cost per metre between a wall-standing dominant's back and the
        nearest wall (module docstring).
    elevation : float
        Height of the dominant's bottom above the floor (a wall cabinet).
    side_weight : float
        Cost per metre between a wall-standing dominant's nearer side edge
        and the nearest wall (module docstring).
    batches : int
        Further batches of ``candidates`` drawn while no candidate so far is
        free of penetration (a crowded room), at most this many in all. For
        a floor dominant whose prior came from :func:`labelled_wall_prior`,
        every second one is drawn from the borrowed prior (its ``"free"``),
        without the back term.
    passage : float, optional
        Metres of plan distance from the furniture placed before it up to
        which a free-standing floor group (its dominant not against a wall,
        not hung) prefers its clear candidates (default :data:`PASSAGE`; 0:
        the first clear one).
    access : (k,) float, optional
        Metres of access zone before each member's front
        (:mod:`synthesis.online.access`; 0: none).
    zones : list of (y0, y1, polygon (4, 2), width)
        The access zones of the objects already placed. Each metre of zone
        depth that a candidate pose takes (its members in placed zones,
        placed objects or the walls in its members' own zones:
        :func:`~synthesis.online.access.zone_intrusion`) costs
        :data:`~synthesis.online.access.ACCESS_WEIGHT`, beside the back term
        and the penetration depth; while the best pose so far takes some, a
        further batch is drawn (up to :data:`~synthesis.online.access.ACCESS_BATCHES`
        batches in all).
    keep : tuple of ((2,) float, float), optional
        The dominant's current plan position (x, z) and yaw, put in the
        first batch in place of one drawn candidate: a group placed again
        (the arranger's second look at blocked fronts) keeps its pose unless
        one drawn costs less.
    to_wall : (k,) bool, optional
        Members (never the dominant) that stand at a wall by their label:
        in each candidate pose each is moved onto a wall near it where it
        stands clear of the other members
        (:func:`~synthesis.online.wallsnap.snap_members`), each metre moved
        costing :data:`~synthesis.online.wallsnap.SNAP_WEIGHT`, each metre a
        member could not move :data:`~synthesis.online.wallsnap.STAY_WEIGHT`.
    any_side : bool
        The dominant has no back (:data:`SIDELESS_LABELS`): a wall-standing
        one's back term measures its nearest edge to the wall
        (:func:`edge_gaps`), so that it stands at a wall along its length or
        by its end as its orientation draw says, and it has no side term.

    Returns
    -------
    positions : (k, 3) float
    yaws : (k,) float
    cost : float
        The chosen pose's cost: its summed penetration depth (0 when clear
        by bounding boxes), plus the back term and the access zones' term.
    """
    members = np.asarray(members, dtype=int)
    relatives = np.asarray(relatives, dtype=np.float64).reshape(-1, 4)
    dom = int(members[0])
    against = stands_against_wall(dominant_prior)
    best, best_cost, best_pen = None, np.inf, np.inf
    if placed:
        idx = np.array([o for o, _, _ in placed])
        ppos = np.stack([p for _, p, _ in placed])
        pyaw = np.array([y for _, _, y in placed])
        boxes = (box_corners(ppos, pyaw, np.asarray(sizes)[idx]), ppos[:, 1],
                 ppos[:, 1] + np.asarray(sizes)[idx, 1])
    else:
        boxes = (np.zeros((0, 4, 2)), np.zeros(0), np.zeros(0))
    zone_depth = np.zeros(len(members)) if access is None else np.asarray(access, dtype=np.float64).reshape(-1)
    use_access = bool(len(zones)) or bool((zone_depth > 0).any())
    best_taken = 0.0
    snap = np.zeros(len(members), dtype=bool) if to_wall is None else np.asarray(to_wall, dtype=bool).reshape(-1).copy()
    snap[0] = False
    # a floor piece at a wall by its label (labelled_wall_prior): out in the room too where no wall pose is clear
    free = (dominant_prior or {}).get("free") if elevation <= 0 else None
    for b in range(max(1, batches)):
        from_free = free is not None and b % 2 == 1 and best_pen > 0.0
        cand = sample_wall_poses(free if from_free else dominant_prior, room.floor, sizes[dom], candidates, rng)
        if keep is not None and b == 0:
            cand.positions[0], cand.yaws[0] = np.asarray(keep[0], dtype=np.float64), float(keep[1])
        walled = against and not from_free  # the free draws of a piece at a wall by its label: no back term
        if not walled:
            back = np.zeros(candidates)
        elif any_side:
            back = back_weight * edge_gaps(cand.positions, cand.yaws, sizes[dom], room.floor)
        else:
            back = back_weight * back_gaps(cand.positions, cand.yaws, sizes[dom][2], room.floor)
            if side_weight > 0:
                back = back + side_weight * side_gaps(cand.positions, cand.yaws, sizes[dom][0], room.floor)
        dom_pos = np.stack([cand.positions[:, 0], np.full(candidates, room.floor_y + elevation), cand.positions[:, 1]], axis=1)
        all_pos, all_yaw = group_poses(dom_pos, cand.yaws, relatives)  # (c, k, 3), (c, k)
        if snap.any():  # the members at a wall by their label, onto one, each candidate
            moved, left = snap_members(all_pos, all_yaw, np.asarray(sizes)[members], snap, room.floor)
            back = back + SNAP_WEIGHT * moved + STAY_WEIGHT * left
        taken = np.zeros(candidates)
        if use_access:  # the access zones each pose would take (module synthesis.online.access)
            taken = _zones_taken(all_pos, all_yaw, np.asarray(sizes)[members], zone_depth, zones, boxes, room.floor_y,
                                 room.floor)
        cost = back + ACCESS_WEIGHT * taken
        # another batch while the best pose so far takes an access zone (at most ACCESS_BATCHES in all)
        settled = (not use_access) or b + 1 >= ACCESS_BATCHES
        clean = box_clean(all_pos, all_yaw, np.asarray(sizes)[members], room.floor, boxes, obstacles)
        if clean.any():  # clear by bounding boxes: no penetration; the back term (and the zones) decide among these
            ok = np.flatnonzero(clean)
            want = PASSAGE if passage is None else passage
            if want > 0 and not against and elevation <= 0 and len(boxes[0]):  # a free-standing floor group keeps a passage
                ok = ok[taken[ok] <= taken[ok].min() + ACCESS_TOL]  # the zones first
                room_gap = np.minimum(clearances(all_pos[ok], all_yaw[ok], np.asarray(sizes)[members], boxes[0]), want)
                ok = ok[room_gap >= room_gap.max() - 1e-9]
            c = int(ok[np.argmin(cost[ok])])
            if cost[c] < best_cost:
                best, best_cost, best_pen, best_taken = (all_pos[c], all_yaw[c]), float(cost[c]), 0.0, float(taken[c])
            if settled or best_taken <= ACCESS_TOL:
                break
            continue
        # depth into the placed furniture, every candidate at once
        cpos, cyaw = all_pos.reshape(-1, 3), all_yaw.reshape(-1)
        flat = [proxies[m] for _ in range(candidates) for m in members]  # candidate after candidate
        if placed:
            cross = cross_penetration(flat, cpos, cyaw, [proxies[o] for o in idx], ppos, pyaw)
            pair_pen = cross.reshape(candidates, -1).sum(axis=1)
        else:
            pair_pen = np.zeros(candidates)
        # and into the walls and the openings' clearances, for the members near them; the room term only
        # adds, so candidates are measured best lower bound first, until none left could still win
        k = len(members)
        near = near_boundary(cpos, flat, room.floor, obstacles).reshape(candidates, k)
        pen = pair_pen.copy()
        bound = pair_pen + cost
        order = np.argsort(bound, kind="stable")
        done = np.zeros(candidates, dtype=bool)
        for lo in range(0, candidates, PRUNE_CHUNK):
            if lo and bound[order[lo]] > (pen + cost)[done].min():
                break
            chunk = order[lo: lo + PRUNE_CHUNK]
            done[chunk] = True
            rows = (chunk[:, None] * k + np.arange(k)[None, :])[near[chunk]]
            if len(rows):
                depth, _ = room_penetrations([flat[i] for i in rows], cpos[rows], cyaw[rows], room.floor, obstacles,
                                             pushes=False)
                pen += np.bincount(rows // k, weights=depth, minlength=candidates)
        pen[~done] = np.inf  # could not beat the best measured
        c = int(np.argmin(pen + cost))
        if pen[c] + cost[c] < best_cost:
            best, best_cost, best_pen, best_taken = (all_pos[c], all_yaw[c]), float(pen[c] + cost[c]), float(pen[c]), float(taken[c])
        if best_pen <= 0.0 and (settled or best_taken <= ACCESS_TOL):
            break  # a collision-free pose among this batch: no further batches
    return best[0], best[1], float(best_cost)
