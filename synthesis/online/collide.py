"""Penetration measures between collision proxies, and against the room.

``METHOD.md`` (online stage, item 4) replaces the paper's ``Col`` term (products
of truncated to-left tests, zero for every point of a convex room and wrong for
concave ones) by true penetration measures:

* two objects: for every pair of their height bands that overlap in height,
  the minimal translation distance (separating axis test) of the two convex
  band hulls; the pair's depth is the deepest such band pair
  (:func:`pair_penetration`, :func:`penetration_matrix`; a candidate group
  against the furniture already placed: :func:`cross_penetration`);
* object and room: for every band hull vertex outside the floor polygon, its
  distance to the boundary (right for concave, L-shaped rooms); for a reflex
  corner of the room that pokes into a band hull, the distance that pushes the
  hull off it; for a thin piece of wall right across a hull (no vertex of
  either inside the other), the depth of the pieces outside the floor; and for
  doors and windows (:func:`obstacles_for_room`), the band's penetration into
  the opening's clearance box (:func:`room_penetration`, many objects at once:
  :func:`room_penetrations`).

Every measure comes with the direction that undoes it, for position-based
dynamics: a normal (unit) for pairs, a push vector for the room (its length
the depth, except out of a clearance box or a thin wall, where the shortest
way out that stays in the room may be longer). The floor's edges are kept per
polygon (a small cache keyed by its bytes) and points are tested against it
with numpy (even-odd rule), not shapely: an arrangement asks thousands of
times. Conventions: world (x, z) arrays, positive shoelace area polygons, the
object frames of :mod:`synthesis.online.proxy`.

The separating axis test is vectorised over many polygon pairs at once: hulls
are padded to a common vertex count by repeating their first vertex (which
changes no projection), and the padded edges are masked out.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..errors import RoomError
from ..room import normalise_polygon, shoelace_area
from .proxy import edge_normals

__all__ = [
    "near_boundary",
    "convex_penetration",
    "pair_penetration",
    "penetration_matrix",
    "cross_penetration",
    "outside_depth",
    "room_penetration",
    "room_penetrations",
    "rings_cross",
    "obstacles_for_room",
]

# Tolerances, in one place (metres): overlaps up to _TOUCH count as touching.
_TOUCH = 1e-12
#: metres two bands of objects that overlap in height (by more than ``min_overlap``) must share in
#: height to be tested against each other: ``min_overlap`` is for objects standing on one another, and
#: at band level it hid real contacts (a plant's leaves ending 0.2 mm above the underside of the
#: table top beside it, its wide band and the top's band sharing 0.2 mm of height)
BAND_OVERLAP = 1e-4
#: bisection steps that cut a way out of an obstacle short where the walls stop it (:func:`_exit_move`)
EXIT_BISECTIONS = 12
_TIE = 1e-12


def _polygon(p, name: str) -> np.ndarray:
    a = np.asarray(p, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3:
        raise RoomError(f"{name}: expected an (n, 2) array of (x, z) vertices with n >= 3, found shape {a.shape}")
    if not np.isfinite(a).all():
        raise RoomError(f"{name}: expected finite vertices, found NaN or infinite values")
    return a


def _pad(polys):
    """List of (k_i, 2) polygons -> ``(P, K, 2)`` padded with each first vertex, and ``(P,)`` counts."""
    counts = np.array([len(p) for p in polys], dtype=np.int64)
    k = int(counts.max())
    out = np.empty((len(polys), k, 2))
    for i, p in enumerate(polys):
        out[i, : len(p)] = p
        out[i, len(p):] = p[0]
    return out, counts


def _sat(a, na, b, nb, normals_a=None, normals_b=None, margin: float = 0.0):
    """Separating axis test for P pairs of convex polygons at once.

    Parameters
    ----------
    a : (P, Ka, 2) float
        Padded polygons (see :func:`_pad`), ``na`` their vertex counts.
    b : (P, Kb, 2) float
        Padded polygons, ``nb`` their vertex counts.
    normals_a, normals_b : ((P, K, 2), (P, K) bool), optional
        Their unit edge normals and which are real (:func:`synthesis.online.proxy.edge_normals`),
        when the caller has them already.
    margin : float
        Clearance wanted between the polygons: pairs closer than this along
        every axis count as penetrating by ``margin - gap`` (the polygons
        grown by ``margin / 2`` along their edge normals).

    Returns
    -------
    depth : (P,) float64
        Minimal translation distance, 0 when disjoint or touching.
    normal : (P, 2) float64
        Unit direction in which moving ``b`` by ``depth`` separates it from
        ``a``; zeros when ``depth == 0``. The axis is chosen independently of
        the polygons' order (ties go to the smallest canonical angle) and its
        sign from the overlap, so swapping ``a`` and ``b`` flips the normal
        (unless the two are centred on each other with equal overlaps both
        ways, where either sign is right).
    """
    p = len(a)
    axa, oka = normals_a if normals_a is not None else edge_normals(a, na)
    axb, okb = normals_b if normals_b is not None else edge_normals(b, nb)
    axes = np.concatenate([axa, axb], axis=1)  # (P, A, 2)
    ok = np.concatenate([oka, okb], axis=1)
    # canonical sign: angle in [0, pi), so both orders see the same axes
    flip = (axes[..., 1] < 0) | ((axes[..., 1] == 0) & (axes[..., 0] < 0))
    axes = np.where(flip[..., None], -axes, axes)
    # projections (P, Ka, A): reduced over the middle axis, which numpy does row against row, several
    # times faster than over a short last axis (the same values)
    at = axes.transpose(0, 2, 1)
    pa, pb = np.matmul(a, at), np.matmul(b, at)
    amin, amax = pa.min(axis=1), pa.max(axis=1)
    bmin, bmax = pb.min(axis=1), pb.max(axis=1)
    plus = amax - bmin  # move b along +axis by this
    minus = bmax - amin  # or along -axis by this
    over = np.where(ok, np.minimum(plus, minus), np.inf)
    dmin = over.min(axis=1) + margin
    cand = over <= dmin[:, None] + _TIE * (1.0 + np.abs(dmin[:, None]))
    # among equally shallow axes the smallest angle (x descends from 1 to -1 over [0, pi))
    pick = np.where(cand, -axes[..., 0], np.inf).argmin(axis=1)
    rows = np.arange(p)
    ax = axes[rows, pick]
    pl, mi = plus[rows, pick], minus[rows, pick]
    # sign: the shorter way out; a tie (one centred on the other) goes by the centroids
    sign = np.where(pl < mi, 1.0, -1.0)
    tie = np.flatnonzero(np.abs(pl - mi) <= _TIE * (1.0 + np.abs(pl)))
    if len(tie):
        # centroids (padded vertices repeat vertex 0: average the true ones only)
        ma = np.arange(a.shape[1])[None, :, None] < na[tie, None, None]
        mb = np.arange(b.shape[1])[None, :, None] < nb[tie, None, None]
        ca = (a[tie] * ma).sum(axis=1) / na[tie, None]
        cb = (b[tie] * mb).sum(axis=1) / nb[tie, None]
        sign[tie] = np.where(((cb - ca) * ax[tie]).sum(axis=1) < 0, -1.0, 1.0)
    hit = dmin > _TOUCH
    depth = np.where(hit, dmin, 0.0)
    normal = np.where(hit[:, None], sign[:, None] * ax, 0.0)
    return depth, normal


def convex_penetration(a, b) -> tuple:
    """Penetration of two convex polygons (separating axis test).

    Parameters
    ----------
    a : (k, 2) float
        Convex polygon, world (x, z) (either orientation).
    b : (l, 2) float
        Convex polygon.

    Returns
    -------
    depth : float
        Minimal translation distance that separates them; 0.0 when they are
        disjoint or touching.
    normal : (2,) float64
        Unit direction in which moving ``b`` by ``depth`` separates it from
        ``a`` (zeros when ``depth == 0``); swapping ``a`` and ``b`` flips it.
    """
    a = _polygon(a, "convex_penetration a")
    b = _polygon(b, "convex_penetration b")
    d, n = _sat(a[None], np.array([len(a)]), b[None], np.array([len(b)]))
    return float(d[0]), n[0]


def _convex_penetration_naive(a, b, directions: int = 7200):
    """Reference: the overlap of the support intervals minimised over many sampled directions."""
    t = np.linspace(0.0, 2.0 * np.pi, directions, endpoint=False)
    u = np.stack([np.cos(t), np.sin(t)], axis=1)
    pa, pb = np.asarray(a) @ u.T, np.asarray(b) @ u.T
    plus = pa.max(axis=0) - pb.min(axis=0)  # move b along +u
    i = int(np.argmin(plus))
    return (max(float(plus[i]), 0.0), u[i])


# --------------------------------------------------------------------------- objects

class _BandTable:
    """The bands of a set of distinct proxies as one padded table (local frame)."""

    __slots__ = ("proxies", "slot", "start", "nbands", "y", "hulls", "counts", "normals", "valid")

    def __init__(self, proxies):
        self.proxies = proxies  # kept alive: the table is found again by their ids
        self.slot = {id(p): u for u, p in enumerate(proxies)}
        parts = [p.padded for p in proxies]
        norms = [p.padded_normals for p in proxies]
        k = max(h.shape[1] for _, h, _ in parts)
        self.nbands = np.array([len(c) for _, _, c in parts], dtype=np.int64)
        self.start = np.concatenate([[0], np.cumsum(self.nbands)[:-1]]).astype(np.int64)
        self.y = np.concatenate([y for y, _, _ in parts])
        self.counts = np.concatenate([c for _, _, c in parts])
        self.hulls = np.concatenate([np.concatenate([h, np.repeat(h[:, :1], k - h.shape[1], axis=1)], axis=1)
                                     for _, h, _ in parts])
        self.normals = np.concatenate([np.concatenate([m, np.zeros((len(m), k - m.shape[1], 2))], axis=1)
                                       for m, _ in norms])
        self.valid = np.concatenate([np.concatenate([m, np.zeros((len(m), k - m.shape[1]), dtype=bool)], axis=1)
                                     for _, m in norms])


_TABLES: dict = {}


def _band_table(proxies) -> tuple:
    """``(table, (n,) slot of each proxy in it)``; tables are cached by the distinct proxies' ids
    (an arrangement asks for the same few sets thousands of times)."""
    ids = [id(p) for p in proxies]
    key = tuple(dict.fromkeys(ids))
    table = _TABLES.get(key)
    if table is None:
        if len(_TABLES) >= 256:
            _TABLES.clear()
        seen = {}
        for p in proxies:
            seen.setdefault(id(p), p)
        table = _TABLES[key] = _BandTable(list(seen.values()))
    return table, np.fromiter((table.slot[i] for i in ids), dtype=np.int64, count=len(ids))


def _world(proxies, positions, yaws):
    """All bands of all objects in the world.

    Returns
    -------
    y : (B, 2) float64
        World ``(y0, y1)`` per band.
    hulls : (B, K, 2) float64
        World hulls padded to one length.
    counts : (B,) int64
    owner : (B,) int64
        Index of each band's object.
    normals : ((B, K, 2) float64, (B, K) bool)
        World unit edge normals and which are real.
    """
    if not len(proxies):
        return (np.zeros((0, 2)), np.zeros((0, 1, 2)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64),
                (np.zeros((0, 1, 2)), np.zeros((0, 1), dtype=bool)))
    table, slot = _band_table(proxies)
    nb = table.nbands[slot]
    owner = np.repeat(np.arange(len(slot)), nb)
    first = np.cumsum(nb) - nb
    src = table.start[slot][owner] + (np.arange(len(owner)) - first[owner])
    c, s = np.cos(yaws)[owner, None], np.sin(yaws)[owner, None]
    h, nr = table.hulls[src], table.normals[src]
    # (x, z) @ [[c, -s], [s, c]]: the local frame turned by yaw about +y
    hulls = np.stack([h[..., 0] * c + h[..., 1] * s + positions[owner, 0, None],
                      h[..., 1] * c - h[..., 0] * s + positions[owner, 2, None]], axis=-1)
    normals = np.stack([nr[..., 0] * c + nr[..., 1] * s, nr[..., 1] * c - nr[..., 0] * s], axis=-1)
    return table.y[src] + positions[owner, 1, None], hulls, table.counts[src], owner, (normals, table.valid[src])


def _check_objects(proxies, positions, yaws):
    pos = np.asarray(positions, dtype=np.float64)
    yaw = np.asarray(yaws, dtype=np.float64).reshape(-1)
    n = len(proxies)
    if pos.shape != (n, 3):
        raise RoomError(f"positions: expected ({n}, 3) for {n} proxies, found shape {pos.shape}")
    if yaw.shape != (n,):
        raise RoomError(f"yaws: expected ({n},) for {n} proxies, found shape {yaw.shape}")
    if not (np.isfinite(pos).all() and np.isfinite(yaw).all()):
        raise RoomError("positions/yaws: expected finite values, found NaN or infinite values")
    return pos, yaw


def pair_penetration(proxy_a, pos_a, yaw_a, proxy_b, pos_b, yaw_b, min_overlap: float = 0.01) -> tuple:
    """Deepest band-pair penetration of two placed objects.

    Parameters
    ----------
    proxy_a, proxy_b : CollisionProxy
    pos_a, pos_b : (3,) float
        Footprint centre, y at the object's bottom.
    yaw_a, yaw_b : float
    min_overlap : float
        Objects count as overlapping in height when their y ranges share
        more than this many metres (objects standing on each other touch);
        the bands of two such objects, when theirs share more than this or
        :data:`BAND_OVERLAP` (0.1 mm), whichever is less.

    Returns
    -------
    depth : float
        0.0 when no band pair penetrates.
    normal : (2,) float64
        Unit direction in which moving ``b`` by ``depth`` frees it from ``a``.
    """
    pos, yaw = _check_objects([proxy_a, proxy_b], [pos_a, pos_b], [yaw_a, yaw_b])
    if (np.hypot(*(pos[0, [0, 2]] - pos[1, [0, 2]])) >= proxy_a.radius + proxy_b.radius
            or min(pos[0, 1] + proxy_a.height, pos[1, 1] + proxy_b.height)
            - max(pos[0, 1] + proxy_a.bottom, pos[1, 1] + proxy_b.bottom) <= min_overlap):
        return 0.0, np.zeros(2)
    y, h, n, owner, (nr, ok) = _world([proxy_a, proxy_b], pos, yaw)
    ia, ib = np.flatnonzero(owner == 0), np.flatnonzero(owner == 1)
    ia, ib = np.repeat(ia, len(ib)), np.tile(ib, len(ia))
    lo_xz, hi_xz = h.min(axis=1), h.max(axis=1)
    keep = ((np.minimum(y[ia, 1], y[ib, 1]) - np.maximum(y[ia, 0], y[ib, 0])) > min(min_overlap, BAND_OVERLAP)) & (
        (np.minimum(hi_xz[ia], hi_xz[ib]) - np.maximum(lo_xz[ia], lo_xz[ib])) > _TOUCH).all(axis=1)
    if not keep.any():
        return 0.0, np.zeros(2)
    ia, ib = ia[keep], ib[keep]
    d, nn = _sat(h[ia], n[ia], h[ib], n[ib], (nr[ia], ok[ia]), (nr[ib], ok[ib]))
    j = int(np.argmax(d))
    return float(d[j]), nn[j]


def _near_pairs(proxies, pos, i, j, min_overlap: float, margin: float = 0.0) -> np.ndarray:
    """Mask of the object pairs ``(i, j)`` whose footprint bounding circles come within ``margin``
    and whose height ranges share more than ``min_overlap`` (the cheap first cull)."""
    radius = np.array([p.radius for p in proxies])
    lo = pos[:, 1] + np.array([p.bottom for p in proxies])
    hi = pos[:, 1] + np.array([p.height for p in proxies])
    xz = pos[:, [0, 2]]
    return (np.linalg.norm(xz[i] - xz[j], axis=1) < radius[i] + radius[j] + margin) & (
        (np.minimum(hi[i], hi[j]) - np.maximum(lo[i], lo[j])) > min_overlap)


def _band_pairs(y, hulls, owner, n, i, j, min_overlap: float, margin: float = 0.0) -> tuple:
    """Every band pair of the object pairs ``(i, j)`` (indices into the ``n`` objects of a
    :func:`_world`) that overlaps in height by more than ``min_overlap`` or :data:`BAND_OVERLAP`,
    whichever is less, and in plan by its
    bounding boxes (within ``margin``): ``(pair (p,) index into i/j, band a (p,), band b (p,))``."""
    first = np.searchsorted(owner, np.arange(n))
    nb = np.bincount(owner, minlength=n)
    reps = nb[i] * nb[j]
    pair = np.repeat(np.arange(len(i)), reps)
    r = np.arange(len(pair)) - np.repeat(np.cumsum(reps) - reps, reps)
    ba = first[i[pair]] + r // nb[j[pair]]
    bb = first[j[pair]] + r % nb[j[pair]]
    lo_xz, hi_xz = hulls.min(axis=1), hulls.max(axis=1)
    keep = ((np.minimum(y[ba, 1], y[bb, 1]) - np.maximum(y[ba, 0], y[bb, 0])) > min(min_overlap, BAND_OVERLAP)) & (
        (np.minimum(hi_xz[ba], hi_xz[bb]) - np.maximum(lo_xz[ba], lo_xz[bb])) > _TOUCH - margin).all(axis=1)
    return pair[keep], ba[keep], bb[keep]


def penetration_matrix(proxies, positions, yaws, min_overlap: float = 0.01, margin: float = 0.0) -> tuple:
    """Penetration depth and normal of every pair of placed objects.

    Pairs whose footprint bounding circles do not overlap, or whose height
    ranges share no more than ``min_overlap``, are culled first, then band
    pairs whose heights or plan bounding boxes do not overlap; the band pairs
    left go to one vectorised separating axis test.

    Parameters
    ----------
    proxies : list of CollisionProxy, length n
    positions : (n, 3) float
    yaws : (n,) float
    min_overlap : float
        See :func:`pair_penetration`.
    margin : float
        Clearance wanted between objects, metres: a pair closer than this in
        plan counts as penetrating by ``margin`` minus its gap (see
        :func:`_sat`); 0 measures plain penetration.

    Returns
    -------
    depths : (n, n) float64
        Symmetric, zero diagonal.
    normals : (n, n, 2) float64
        ``normals[i, j]``: unit direction in which moving object ``j`` frees
        it from object ``i``; ``normals[j, i] == -normals[i, j]``.
    """
    pos, yaw = _check_objects(proxies, positions, yaws)
    n = len(proxies)
    depths = np.zeros((n, n))
    normals = np.zeros((n, n, 2))
    if n < 2:
        return depths, normals
    i, j = np.triu_indices(n, 1)
    near = _near_pairs(proxies, pos, i, j, min_overlap, margin)
    i, j = i[near], j[near]
    if len(i) == 0:
        return depths, normals
    y, h, cnt, owner, (nr, ok) = _world(proxies, pos, yaw)
    pair, ba, bb = _band_pairs(y, h, owner, n, i, j, min_overlap, margin)
    if len(pair) == 0:
        return depths, normals
    d, nn = _sat(h[ba], cnt[ba], h[bb], cnt[bb], (nr[ba], ok[ba]), (nr[bb], ok[bb]), margin=margin)
    # deepest band pair per object pair
    order = np.lexsort((-d, pair))
    pair, d, nn = pair[order], d[order], nn[order]
    head = np.r_[True, pair[1:] != pair[:-1]]
    pi, pj = i[pair[head]], j[pair[head]]
    depths[pi, pj] = depths[pj, pi] = d[head]
    normals[pi, pj] = nn[head]
    normals[pj, pi] = -nn[head]
    return depths, normals


def cross_penetration(proxies_a, positions_a, yaws_a, proxies_b, positions_b, yaws_b, min_overlap: float = 0.01):
    """Penetration depth of every object of set ``a`` against every object of set ``b``.

    The placement's question, "how deep does each candidate pose of a group
    go into the furniture already placed?", in one vectorised separating axis
    test over all near band pairs (culled as in :func:`penetration_matrix`).

    Parameters
    ----------
    proxies_a : list of CollisionProxy, length na
    positions_a : (na, 3) float
    yaws_a : (na,) float
    proxies_b, positions_b, yaws_b
        The same for the ``nb`` objects of set ``b``.
    min_overlap : float
        See :func:`pair_penetration`.

    Returns
    -------
    depths : (na, nb) float64
        ``depths[i, j]`` equals ``pair_penetration(a_i, b_j)[0]``.
    """
    pa, ya = _check_objects(proxies_a, positions_a, yaws_a)
    pb, yb = _check_objects(proxies_b, positions_b, yaws_b)
    na, nb = len(proxies_a), len(proxies_b)
    depths = np.zeros((na, nb))
    if na == 0 or nb == 0:
        return depths
    proxies = list(proxies_a) + list(proxies_b)
    pos, yaw = np.concatenate([pa, pb]), np.concatenate([ya, yb])
    i, j = np.repeat(np.arange(na), nb), np.tile(np.arange(na, na + nb), na)
    near = _near_pairs(proxies, pos, i, j, min_overlap)
    i, j = i[near], j[near]
    if len(i) == 0:
        return depths
    used = np.unique(np.concatenate([i, j]))
    remap = np.full(len(proxies), -1)
    remap[used] = np.arange(len(used))
    y, h, cnt, owner, (nr, ok) = _world([proxies[u] for u in used], pos[used], yaw[used])
    pair, ba, bb = _band_pairs(y, h, owner, len(used), remap[i], remap[j], min_overlap)
    if len(pair) == 0:
        return depths
    # a (proxy b) against b (proxy a) as pair_penetration(b_j, a_i) would: depth is symmetric
    d, _ = _sat(h[bb], cnt[bb], h[ba], cnt[ba], (nr[bb], ok[bb]), (nr[ba], ok[ba]))
    best = np.zeros(len(i))
    np.maximum.at(best, pair, d)
    depths[i, j - na] = best
    return depths


def _penetration_matrix_naive(proxies, positions, yaws, min_overlap: float = 0.01):
    """Reference: :func:`pair_penetration` for every pair, no culling."""
    n = len(proxies)
    depths, normals = np.zeros((n, n)), np.zeros((n, n, 2))
    for i in range(n):
        for j in range(i + 1, n):
            d, nn = pair_penetration(proxies[i], positions[i], yaws[i], proxies[j], positions[j], yaws[j],
                                     min_overlap=min_overlap)
            depths[i, j] = depths[j, i] = d
            normals[i, j], normals[j, i] = nn, -nn
    return depths, normals


# --------------------------------------------------------------------------- room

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
    ring = _polygon(floor, name)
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
      barely in (session 24: a 7.5 cm wall stub's end 0.6 mm into a cooker,
      a metre of it through): the separating-axis depth of the hull and each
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
    polys = [_polygon(poly, f"obstacle {o}") for o, (_, _, poly) in enumerate(obstacles)]
    padded, counts = _pad(polys)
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
    pos, yaw = _check_objects(proxies, positions, yaws)
    n = len(proxies)
    depth, push = np.zeros(n), np.zeros((n, 2))
    if n == 0:
        return depth, push
    ys, hulls, counts, owner, _ = _world(proxies, pos, yaw)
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
            dd, _ = _sat(opoly[oi], ocount[oi], hulls[bi], counts[bi])
            obj = owner[bi]
            for i in np.unique(obj[dd > depth[obj]]):  # objects an obstacle goes deeper into than the walls
                rows = np.flatnonzero(obj == i)
                j = rows[int(np.argmax(dd[rows]))]
                depth[i] = dd[j]
                poly = opoly[oi[j], : ocount[oi[j]]]
                push[i] = _exit_move(poly, hulls[bi[j], : counts[bi[j]]], verts[vowner == i], fl,
                                     walls_hold)[1] if pushes else 0.0
    return depth, push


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
    back in: it never settles. With ``walls_hold`` (the repair's settling,
    session 15), when every one leaves the room each is instead cut short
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
    ``window_depth`` deep, from its sill (``position[1]``) to its top. "Into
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
    for kind, openings, depth in (("door", room.doors, door_clearance), ("window", room.windows, window_depth)):
        for o in openings:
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
            if kind == "door":
                y0, y1 = float(room.floor_y), float(o.position[1] + o.size[1])
            else:
                y0, y1 = float(o.position[1]), float(o.position[1] + o.size[1])
            out.append((y0, y1, rect))
    return out

