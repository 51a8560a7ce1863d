"""A band's geometry in convex pieces: separate parts (table legs) and concave parts cut (an L-shaped sofa).

Steps 6 and 7 of :func:`synthesis.online.proxy.proxy_from_mesh`: a band whose
geometry falls apart becomes one band per part (:func:`band_pieces`); a merged
band that is one part is split again where its legs end (:func:`legs_below`); a
part that is concave in plan is cut along axis-aligned lines into convex pieces
(:func:`cut_piece`, with the exact sections of the triangles the cuts go
through: :func:`section_points`).
"""

from __future__ import annotations

import numpy as np
import shapely

from .hulls import EPS, hull2d, hull_area, hull_ccw

__all__ = ["MAX_PIECES", "PIECES_SAVING", "PIECES_GAP", "MAX_PARTS", "CUT_SAVING", "CUT_DEPTH", "CUT_FRACTIONS",
           "CUT_MIN_AREA", "CUT_MAX_TRIANGLES", "LEGS_TRIES", "weld_vertices", "band_pieces", "section_points",
           "looks_filled", "cut_piece", "legs_below"]


#: a band becomes up to this many convex pieces where its geometry falls apart (table legs) ...
MAX_PIECES = 6
#: ... when the pieces' hulls cover at most this share of the band's one hull
PIECES_SAVING = 0.65
#: metres: parts of a band nearer each other than this make one piece
PIECES_GAP = 0.03
#: a band whose geometry falls into more separate parts than this keeps its one hull
MAX_PARTS = 64
#: a concave piece (an L-shaped corner sofa) is cut in two along an axis-aligned line when the two
#: halves' hulls cover at most this share of its hull (:func:`cut_piece`) ...
CUT_SAVING = 0.85
#: ... at most this many cuts deep (an L needs one, a U two) ...
CUT_DEPTH = 2
#: ... trying cuts at these fractions of the piece's extent along x and along z ...
CUT_FRACTIONS = np.linspace(0.1, 0.9, 9)
#: ... on pieces whose hull covers at least this many m2 (a seat, not an armrest), of at most this many triangles
CUT_MIN_AREA = 0.25
CUT_MAX_TRIANGLES = 100_000
#: a merged band that is one part is tried for legs below its top at most at this many heights (:func:`legs_below`)
LEGS_TRIES = 6


def weld_vertices(v) -> np.ndarray:
    """``(n,)`` int64: one id per distinct vertex position (to the micrometre)."""
    q = np.round(np.asarray(v, dtype=np.float64) * 1e6).astype(np.int64)
    order = np.lexsort(q.T[::-1])
    step = np.r_[True, (np.diff(q[order], axis=0) != 0).any(axis=1)]
    ids = np.empty(len(q), dtype=np.int64)
    ids[order] = np.cumsum(step) - 1
    return ids


def band_pieces(v, f, weld, y0: float, y1: float, min_thickness: float, gap: float, top: bool = False):
    """Convex hulls of the separate parts of the mesh between two heights.

    The triangles reaching into ``(y0, y1)`` are clipped to the band; those
    sharing a vertex (``weld (n,)``: one id per vertex position) form one part, and parts
    whose hulls come within ``gap`` of each other join. Returns a list of
    ``(hull (k, 2), points (p, 2), triangles (t,) int)`` per part: its hull
    (at least ``min_thickness`` wide), the (x, z) points of its triangles
    clipped to the band, and the rows of ``f`` of its triangles; the hulls'
    union holds the clipped geometry. None when the band holds no triangle or
    more than :data:`MAX_PARTS` parts. ``top``:
    the band is the mesh's highest (it holds the faces lying on its top).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    ty = v[f, 1]
    lo, hi = ty.min(axis=1), ty.max(axis=1)
    flat = hi - lo <= EPS
    # sloped triangles reaching into the band; flat ones on its floor or inside it (a flat face on a
    # cut belongs to the band above it, as in slab_points; the mesh's top face to the top band)
    keep = np.flatnonzero(np.where(flat, (lo >= y0 - EPS) & ((lo < y1 - EPS) | (top and lo <= y1 + EPS)),
                                   (hi > y0 + EPS) & (lo < y1 - EPS)))
    if not len(keep):
        return None
    tri = f[keep]
    # triangles sharing a (welded) vertex are one part
    _, corner = np.unique(weld[tri.ravel()], return_inverse=True)
    m = len(tri)
    rows = np.repeat(np.arange(m), 3)
    g = coo_matrix((np.ones(3 * m), (rows, m + corner.reshape(-1))), shape=(m + corner.max() + 1,) * 2)
    _, label = connected_components(g, directed=False)
    part = label[:m]
    # each triangle clipped to [y0, y1]: its corners inside and its edges' crossings of the two planes
    a = v[tri]  # (m, 3, 3)
    b = np.roll(a, -1, axis=1)
    pts, owner = [], []
    inside = (a[..., 1] >= y0 - EPS) & (a[..., 1] <= y1 + EPS)
    pts.append(a[inside][:, [0, 2]])
    owner.append(np.broadcast_to(part[:, None], inside.shape)[inside])
    for plane in (y0, y1):
        da, db = a[..., 1] - plane, b[..., 1] - plane
        cross = (da * db) < 0
        t = da[cross] / (da[cross] - db[cross])
        pa, pb = a[cross][:, [0, 2]], b[cross][:, [0, 2]]
        pts.append(pa + t[:, None] * (pb - pa))
        owner.append(np.broadcast_to(part[:, None], cross.shape)[cross])
    pts, owner = np.concatenate(pts), np.concatenate(owner)
    ids, owner = np.unique(owner, return_inverse=True)
    if len(ids) > MAX_PARTS:
        return None  # foliage, a triangle soup: too many to be worth pieces
    index_of = np.full(int(part.max()) + 1, -1)
    index_of[ids] = np.arange(len(ids))
    tri_part = index_of[part]  # -1: a triangle that left no point in the band (it only touches it)
    members = [[k] for k in range(len(ids))]  # original parts making each joined part
    hulls = [hull2d(pts[owner == k], min_thickness) for k in range(len(ids))]
    # parts that touch or nearly do (a chair's welded-apart legs and seat) are one; merged hulls
    # may reach others, so again until nothing changes
    while len(hulls) > 1:
        polys = shapely.polygons([shapely.linearrings(h) for h in hulls])
        i, j = shapely.STRtree(polys).query(polys, predicate="dwithin", distance=gap)
        near = i < j
        if not near.any():
            break
        n = len(hulls)
        _, comp = connected_components(coo_matrix((np.ones(int(near.sum())), (i[near], j[near])), shape=(n, n)),
                                       directed=False)
        hulls = [hull2d(np.concatenate([hulls[k] for k in np.flatnonzero(comp == c)]), min_thickness)
                 for c in range(comp.max() + 1)]
        members = [sum((members[k] for k in np.flatnonzero(comp == c)), []) for c in range(comp.max() + 1)]
    out = []
    for h, mem in zip(hulls, members):
        mem = np.asarray(mem)
        out.append((h, pts[np.isin(owner, mem)], keep[np.isin(tri_part, mem)]))
    return out


def section_points(a, axis: int, c: float, y0: float, y1: float, region) -> np.ndarray:
    """``(k, 2)`` (x, z) end points of the triangles' sections by the vertical plane ``coordinate[axis] = c``
    that lie in the band ``[y0, y1]`` and in ``region`` (a list of ``(axis, value, side)`` half-spaces,
    ``side * (coordinate[axis] - value) >= 0``). With the triangles' band points on one side of the plane,
    they are the points whose hull holds the geometry on that side: a triangle the plane cuts
    contributes the ends of its cut, clipped to the band and the region. ``a (m, 3, 3)``: the
    triangles' corners."""
    span = a[..., axis]
    a = a[(span.min(axis=1) < c + 1e-12) & (span.max(axis=1) > c - 1e-12)]  # those the plane can cut
    sd = a[..., axis] - c
    sd = np.where(np.abs(sd) < 1e-12, 1e-12, sd)  # a vertex on the plane counts as just past it
    b, sb = np.roll(a, -1, axis=1), np.roll(sd, -1, axis=1)
    cross = sd * sb < 0
    cut = cross.sum(axis=1) == 2
    if not cut.any():
        return np.zeros((0, 2))
    a, b, sd, sb, cross = a[cut], b[cut], sd[cut], sb[cut], cross[cut]
    with np.errstate(divide="ignore", invalid="ignore"):  # edges that do not cross: not used
        p = a + (sd / (sd - sb))[..., None] * (b - a)  # (m, 3 edges, 3): each edge's crossing
    two = np.argsort(~cross, axis=1, kind="stable")[:, :2]  # the two edges that cross
    p = np.take_along_axis(p, two[..., None], axis=1)
    p0, d = p[:, 0], p[:, 1] - p[:, 0]
    lo, hi = np.zeros(len(p0)), np.ones(len(p0))
    for ax, val, side in [(1, y0, 1.0), (1, y1, -1.0), *region]:  # clip p0 + u d, u in [0, 1]
        f0, fd = side * (p0[:, ax] - val) + 1e-9, side * d[:, ax]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = -f0 / fd
        lo = np.where(fd > 1e-15, np.maximum(lo, u), lo)
        hi = np.where(fd < -1e-15, np.minimum(hi, u), hi)
        lo = np.where((np.abs(fd) <= 1e-15) & (f0 < 0), 2.0, lo)  # parallel and outside
    ok = lo <= hi
    ends = np.concatenate([p0[ok] + lo[ok, None] * d[ok], p0[ok] + hi[ok, None] * d[ok]])
    return ends[:, [0, 2]]


def looks_filled(corners, hull, y0: float, y1: float, probes: int = 6) -> bool:
    """True when every probe of a ``probes`` x ``probes`` grid inside ``hull`` lies under some triangle
    of the band (one lying within ``[y0, y1]``), seen from above: the part fills its hull, so no cut
    can free anything (a seat, a mattress). A pocket between an L's arms leaves probes uncovered.
    Only a shortcut: a part that fails it is searched for cuts."""
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    g = (np.arange(probes) + 0.5) / probes
    pts = np.stack(np.meshgrid(lo[0] + g * (hi[0] - lo[0]), lo[1] + g * (hi[1] - lo[1])), axis=-1).reshape(-1, 2)
    pts = pts[shapely.contains_xy(shapely.Polygon(hull), pts[:, 0], pts[:, 1])]
    ty = corners[..., 1]
    tri = corners[(ty.min(axis=1) >= y0 - 1e-6) & (ty.max(axis=1) <= y1 + 1e-6)][..., [0, 2]]
    if not len(pts) or not len(tri):
        return False
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    covered = np.zeros(len(pts), dtype=bool)
    for start in range(0, len(tri), 4096):  # (probes, triangles) in chunks
        sl = slice(start, start + 4096)
        v0, v1 = b[sl] - a[sl], c[sl] - a[sl]
        det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
        ok = np.abs(det) > 1e-12
        d = pts[:, None, :] - a[None, sl]
        with np.errstate(divide="ignore", invalid="ignore"):  # flat-in-plan triangles: ok is False
            u = (d[..., 0] * v1[None, :, 1] - d[..., 1] * v1[None, :, 0]) / det
            w = (v0[None, :, 0] * d[..., 1] - v0[None, :, 1] * d[..., 0]) / det
            covered |= (ok & (u >= -1e-9) & (w >= -1e-9) & (u + w <= 1 + 1e-9)).any(axis=1)
        if covered.all():
            return True
    return bool(covered.all())


def cut_piece(corners, points, y0: float, y1: float, min_thickness: float, budget: int, region=(), depth: int = 0):
    """Convex pieces of a (possibly concave) part of a band: ``[hull (k, 2)]``, at most ``budget``.

    ``points`` are the part's band points inside ``region`` (and on its
    boundary lines); ``corners (m, 3, 3)`` its triangles. Of the cuts along x
    and along z at :data:`CUT_FRACTIONS` of the points' extent, the one whose
    two halves' hulls have the least total area is made when they cover less
    than the part's hull, and each half is cut again, down to
    :data:`CUT_DEPTH` cuts; the result is kept when the pieces cover at most
    :data:`CUT_SAVING` of the part's hull (an L-shaped corner sofa's seat
    becomes two rectangles, a U three, and the pocket between the arms is
    free). Each half's hull is that of the part's points on its side and the
    ends of the triangles' sections by the cut (:func:`section_points`), so
    the pieces' union still holds the geometry.
    """
    hull = hull2d(points, min_thickness)
    area = hull_area(hull)
    if budget < 2 or depth >= CUT_DEPTH or area < CUT_MIN_AREA:  # (the caller leaves out parts of too many triangles)
        return [hull]
    if depth == 0 and looks_filled(corners, hull, y0, y1):
        return [hull]  # a seat, a mattress: nothing to gain, and the search costs
    lo, hi = points.min(axis=0), points.max(axis=0)
    best = None
    for k, axis in enumerate((0, 2)):
        cuts = lo[k] + CUT_FRACTIONS * (hi[k] - lo[k])
        # the hull of a half is the hull of its strips' hull vertices (strip j: between cuts j - 1 and j)
        strip = np.searchsorted(cuts, points[:, k])
        strips = []
        for j in range(len(cuts) + 1):
            q = points[strip == j]
            h = hull_ccw(q) if len(q) >= 3 else None
            strips.append(q if h is None else h)
        for j, c in enumerate(cuts):
            ends = section_points(corners, axis, float(c), y0, y1, region)
            on = points[np.abs(points[:, k] - c) <= 1e-9]  # on the cut: in both halves
            left = np.concatenate(strips[: j + 1] + [ends, on])
            right = np.concatenate(strips[j + 1:] + [ends, on])
            right = right[right[:, k] >= c - 1e-9]  # strip j + 1 starts just past c; strip j may end on it
            if min(len(left), len(right)) < 3:
                continue
            total = hull_area(hull2d(left, min_thickness)) + hull_area(hull2d(right, min_thickness))
            if best is None or total < best[0]:
                best = (total, axis, k, float(c), ends)
    if best is None or best[0] >= area * (1.0 - 1e-6):
        return [hull]
    _, axis, k, c, ends = best
    side = points[:, k] - c
    halves = [np.concatenate([points[side <= 1e-9], ends]), np.concatenate([points[side >= -1e-9], ends])]
    out = []
    for n, (sign, pts) in enumerate(zip((-1.0, 1.0), halves)):
        room = budget - len(out) - (1 if n == 0 else 0)  # leave one for the other half
        out += cut_piece(corners, pts, y0, y1, min_thickness, room, (*region, (axis, c, sign)), depth + 1)
    if sum(hull_area(h) for h in out) > CUT_SAVING * area:
        return [hull]
    return out


def legs_below(v, f, weld, y0: float, y1: float, cuts, min_thickness: float, max_pieces: int, tries: int = LEGS_TRIES):
    """Where a band that is one part (its top joins everything) has separate parts below: a table's legs
    or a bench table's end panels under the top, merged with it because their hull is the top's.

    ``cuts`` are the slab tops inside the band, low to high; those in its upper half are tried from the
    top down (at most ``tries``, evenly spread) on a thin slice just below them (``min_thickness``
    high, cheap); where the slice falls apart (below the top and its apron), the whole band below is
    taken when it falls into 2 to ``max_pieces`` parts covering at most :data:`PIECES_SAVING` of their
    hull (the highest such height wins). Returns ``(height, [part hulls])`` or None.
    """
    cand = [c for c in cuts if y0 + 0.5 * (y1 - y0) <= c <= y1 - min_thickness][::-1]
    if len(cand) > tries:
        cand = [cand[int(i)] for i in np.linspace(0, len(cand) - 1, tries).round()]
    for ys in cand:
        thin = band_pieces(v, f, weld, max(y0, ys - min_thickness), ys, min_thickness, PIECES_GAP)
        if thin is None or len(thin) < 2:
            continue
        parts = band_pieces(v, f, weld, y0, ys, min_thickness, PIECES_GAP)
        if parts is None or not 1 < len(parts) <= max_pieces:
            continue
        hulls = [h for h, _, _ in parts]
        if sum(hull_area(h) for h in hulls) <= PIECES_SAVING * hull_area(hull2d(np.concatenate(hulls), min_thickness)):
            return float(ys), hulls
    return None
