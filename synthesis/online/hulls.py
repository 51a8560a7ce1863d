"""Convex hulls in plan for the collision proxies: built, measured and simplified outward.

The tolerances of the proxy builder live here, in one place (:data:`EPS`,
:data:`MAX_HULL_VERTICES`, :data:`SIMPLIFY_TOL`).
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.spatial import ConvexHull, QhullError

__all__ = ["EPS", "MAX_HULL_VERTICES", "SIMPLIFY_TOL", "hull_area", "hull_ccw", "min_width", "hull2d", "simplify_hull",
           "OCTAGON", "maybe_hull"]


# Tolerances, in one place: points and lengths below EPS metres are "the same".
EPS = 1e-9
# A band hull keeps at most this many vertices: rounder hulls are simplified
# outward (never inward), once per slab and once after merging, each time by
# about SIMPLIFY_TOL metres (2 x tol / 2); a large round hull needs more: the
# tolerance starts at r (1 - cos(pi / 20)) for a hull of radius r (4.9 mm for
# r = 0.4 m) and grows by half until the hull fits.
MAX_HULL_VERTICES = 24
SIMPLIFY_TOL = 0.002


def hull_area(h) -> float:
    """Shoelace area of an (n, 2) polygon (the sign of :func:`synthesis.room.shoelace_area`), without np.roll."""
    x, z = h[:, 0], h[:, 1]
    return 0.5 * float(x[:-1] @ z[1:] - x[1:] @ z[:-1] + x[-1] * z[0] - x[0] * z[-1])


def hull_ccw(points):
    """Convex hull of (n, 2) points, counter-clockwise (positive shoelace area).

    Returns None when the points span no area (collinear or coincident).
    GEOS is quicker than qhull for a few dozen points, qhull for more.
    """
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 3:
        return None
    if len(p) <= 64:
        h = shapely.get_coordinates(shapely.convex_hull(shapely.multipoints(p)))[:-1]
        if len(h) < 3:
            return None
        area = hull_area(h)
        if area <= 0:
            return h[::-1].copy() if area < 0 else None
        return h
    try:
        return p[ConvexHull(p).vertices]  # qhull gives 2-D hulls counter-clockwise
    except QhullError:
        return None


def min_width(hull):
    """Smallest width of a convex polygon and the unit normal it is measured along."""
    e = np.concatenate([hull[1:], hull[:1]]) - hull
    n = np.stack([e[:, 1], -e[:, 0]], axis=1)
    ln = np.linalg.norm(n, axis=1)
    n = n[ln > EPS] / ln[ln > EPS, None]
    proj = hull @ n.T  # (k, edges)
    w = np.ptp(proj, axis=0)
    i = int(np.argmin(w))
    return float(w[i]), n[i]


def hull2d(points, min_thickness: float) -> np.ndarray:
    """Convex hull of (n, 2) points, at least ``min_thickness`` wide in every direction.

    Collinear points (a vertical panel seen from above) and single points give
    a thin rectangle instead of failing.
    """
    p = np.asarray(points, dtype=np.float64)
    t = max(float(min_thickness), 1e-6)
    hull = hull_ccw(p)
    if hull is None:  # degenerate: a segment or a point
        c = p.mean(axis=0)
        x = p - c
        _, vec = np.linalg.eigh(x.T @ x)
        minor, major = vec[:, 0], vec[:, 1]
        s = x @ major
        lo, hi = float(s.min()), float(s.max())
        if hi - lo < t:
            mid = (lo + hi) / 2.0
            lo, hi = mid - t / 2.0, mid + t / 2.0
        m = float(np.mean(x @ minor))
        a, b = c + m * minor - t / 2.0 * minor, c + m * minor + t / 2.0 * minor
        hull = np.array([a + lo * major, a + hi * major, b + hi * major, b + lo * major])
        return hull if hull_area(hull) > 0 else hull[::-1].copy()
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    if hull_area(hull) >= t * float(np.hypot(*(hi - lo))):
        return hull  # width >= area / diameter >= t
    for _ in range(2):  # thicken the thin direction(s)
        w, n = min_width(hull)
        if w >= t * (1 - 1e-9):
            break
        dlt = (t - w) / 2.0
        hull = hull_ccw(np.concatenate([hull + dlt * n, hull - dlt * n]))
    return hull


def simplify_hull(hull, max_vertices: int = MAX_HULL_VERTICES, tol: float = SIMPLIFY_TOL) -> np.ndarray:
    """An outer convex approximation of ``hull`` with at most ``max_vertices`` vertices.

    Douglas-Peucker keeps a subset of the vertices (so it stays convex and
    within ``tol`` of the hull), then every edge moves out by ``tol`` (mitred
    corners), which puts the whole hull back inside; last, the result is
    clipped to the hull's bounding rectangle (which holds the hull), so it
    never reaches beyond the geometry's extent. The result contains the hull
    and lies within ``2 tol`` of it; ``tol`` starts at what a round hull needs
    to fit and grows until the hull fits.
    """
    if len(hull) <= max_vertices:
        return hull
    poly = shapely.Polygon(hull)
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    # a round hull of radius r needs a tolerance near r (1 - cos(pi / k)) to fit in k vertices
    r = float(np.linalg.norm(hull - hull.mean(axis=0), axis=1).max())
    tol = max(float(tol), r * (1.0 - np.cos(np.pi / (max_vertices - 4))))
    while tol < r:
        simple = shapely.simplify(poly, tol, preserve_topology=False)
        grown = shapely.buffer(simple, tol, join_style="mitre", mitre_limit=10.0)
        if len(grown.exterior.coords) - 1 <= max_vertices - 4:  # the clip adds at most 4 corners
            clipped = shapely.clip_by_rect(grown, lo[0], lo[1], hi[0], hi[1])
            out = np.asarray(clipped.exterior.coords)[:-1]
            if len(out) >= 3:
                return out if hull_area(out) > 0 else out[::-1].copy()
        tol *= 1.5
    return np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])  # never reached for real hulls: the bounding box


OCTAGON = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1]], dtype=np.float64)


def maybe_hull(xz, starts):
    """Mask of the points that can be hull vertices of their slab (Akl-Toussaint filter).

    Per slab (points sorted by slab, ``starts`` the first index of each), the
    points extreme in 8 directions span a convex polygon inside the slab's
    hull: a point strictly inside it is no hull vertex. This drops most of a
    slab's points for a few vectorised passes, cheaper than giving them to qhull.
    """
    n = len(xz)
    counts = np.diff(np.r_[starts, n])
    group = np.repeat(np.arange(len(starts)), counts)
    x, z = xz[:, 0], xz[:, 1]
    extreme = []
    for dx, dz in OCTAGON:
        p = dx * x + dz * z
        hit = np.flatnonzero(p >= np.repeat(np.maximum.reduceat(p, starts), counts))
        g = group[hit]
        extreme.append(hit[np.r_[True, g[1:] != g[:-1]]])  # the first extreme point of each slab
    ext = np.array(extreme)  # (8, slabs), counter-clockwise around each slab's hull
    px, pz = x[ext], z[ext]
    ex, ez = np.roll(px, -1, axis=0) - px, np.roll(pz, -1, axis=0) - pz
    real = (np.abs(ex) + np.abs(ez)) > EPS
    c = ex * pz - ez * px
    inside = np.repeat(real.sum(axis=0) >= 3, counts)  # a polygon with area, else keep all
    for d in range(len(OCTAGON)):
        left = np.repeat(ex[d], counts) * z - np.repeat(ez[d], counts) * x - np.repeat(c[d], counts) > 1e-12
        inside &= left | ~np.repeat(real[d], counts)
    return ~inside
