"""Penetration between objects: every pair of their height bands that overlap in height.

For two objects, the minimal translation distance (separating axis test,
:mod:`synthesis.online.sat`) of the two convex band hulls of every pair of
bands that overlap in height; the pair's depth is the deepest such band pair
(:func:`pair_penetration`, :func:`penetration_matrix`; a candidate group
against the furniture already placed: :func:`cross_penetration`), with the
normal (unit) that undoes it.
"""

from __future__ import annotations

import numpy as np

from ..errors import RoomError
from .sat import TOUCH, sat

__all__ = ["BAND_OVERLAP", "BandTable", "band_table", "world_bands", "check_objects", "pair_penetration",
           "penetration_matrix", "cross_penetration"]


#: metres two bands of objects that overlap in height (by more than ``min_overlap``) must share in
#: height to be tested against each other: ``min_overlap`` is for objects standing on one another, and
#: at band level it hid real contacts (a plant's leaves ending 0.2 mm above the underside of the
#: table top beside it, its wide band and the top's band sharing 0.2 mm of height)
BAND_OVERLAP = 1e-4


class BandTable:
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


TABLES: dict = {}


def band_table(proxies) -> tuple:
    """``(table, (n,) slot of each proxy in it)``; tables are cached by the distinct proxies' ids
    (an arrangement asks for the same few sets thousands of times)."""
    ids = [id(p) for p in proxies]
    key = tuple(dict.fromkeys(ids))
    table = TABLES.get(key)
    if table is None:
        if len(TABLES) >= 256:
            TABLES.clear()
        seen = {}
        for p in proxies:
            seen.setdefault(id(p), p)
        table = TABLES[key] = BandTable(list(seen.values()))
    return table, np.fromiter((table.slot[i] for i in ids), dtype=np.int64, count=len(ids))


def world_bands(proxies, positions, yaws):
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
    table, slot = band_table(proxies)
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


def check_objects(proxies, positions, yaws):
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
    pos, yaw = check_objects([proxy_a, proxy_b], [pos_a, pos_b], [yaw_a, yaw_b])
    if (np.hypot(*(pos[0, [0, 2]] - pos[1, [0, 2]])) >= proxy_a.radius + proxy_b.radius
            or min(pos[0, 1] + proxy_a.height, pos[1, 1] + proxy_b.height)
            - max(pos[0, 1] + proxy_a.bottom, pos[1, 1] + proxy_b.bottom) <= min_overlap):
        return 0.0, np.zeros(2)
    y, h, n, owner, (nr, ok) = world_bands([proxy_a, proxy_b], pos, yaw)
    ia, ib = np.flatnonzero(owner == 0), np.flatnonzero(owner == 1)
    ia, ib = np.repeat(ia, len(ib)), np.tile(ib, len(ia))
    lo_xz, hi_xz = h.min(axis=1), h.max(axis=1)
    keep = ((np.minimum(y[ia, 1], y[ib, 1]) - np.maximum(y[ia, 0], y[ib, 0])) > min(min_overlap, BAND_OVERLAP)) & (
        (np.minimum(hi_xz[ia], hi_xz[ib]) - np.maximum(lo_xz[ia], lo_xz[ib])) > TOUCH).all(axis=1)
    if not keep.any():
        return 0.0, np.zeros(2)
    ia, ib = ia[keep], ib[keep]
    d, nn = sat(h[ia], n[ia], h[ib], n[ib], (nr[ia], ok[ia]), (nr[ib], ok[ib]))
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
    :func:`world_bands`) that overlaps in height by more than ``min_overlap`` or :data:`BAND_OVERLAP`,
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
        (np.minimum(hi_xz[ba], hi_xz[bb]) - np.maximum(lo_xz[ba], lo_xz[bb])) > TOUCH - margin).all(axis=1)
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
        :func:`sat`); 0 measures plain penetration.

    Returns
    -------
    depths : (n, n) float64
        Symmetric, zero diagonal.
    normals : (n, n, 2) float64
        ``normals[i, j]``: unit direction in which moving object ``j`` frees
        it from object ``i``; ``normals[j, i] == -normals[i, j]``.
    """
    pos, yaw = check_objects(proxies, positions, yaws)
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
    y, h, cnt, owner, (nr, ok) = world_bands(proxies, pos, yaw)
    pair, ba, bb = _band_pairs(y, h, owner, n, i, j, min_overlap, margin)
    if len(pair) == 0:
        return depths, normals
    d, nn = sat(h[ba], cnt[ba], h[bb], cnt[bb], (nr[ba], ok[ba]), (nr[bb], ok[bb]), margin=margin)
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
    pa, ya = check_objects(proxies_a, positions_a, yaws_a)
    pb, yb = check_objects(proxies_b, positions_b, yaws_b)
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
    y, h, cnt, owner, (nr, ok) = world_bands([proxies[u] for u in used], pos[used], yaw[used])
    pair, ba, bb = _band_pairs(y, h, owner, len(used), remap[i], remap[j], min_overlap)
    if len(pair) == 0:
        return depths
    # a (proxy b) against b (proxy a) as pair_penetration(b_j, a_i) would: depth is symmetric
    d, _ = sat(h[bb], cnt[bb], h[ba], cnt[ba], (nr[bb], ok[bb]), (nr[ba], ok[ba]))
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
