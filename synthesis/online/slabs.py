"""Height slabs of a mesh: the points of its triangles clipped to each slab, their hulls, and merging.

Steps 1 to 4 of :func:`synthesis.online.proxy.proxy_from_mesh`: the height
range cut into slabs (:func:`slab_levels`), the clipped points of each slab
(:func:`slab_points`, vectorised; :func:`slab_bands_naive` is the slow
reference), a hull per slab (:func:`slab_bands`), and neighbouring bands merged
(:func:`merge_bands`).
"""

from __future__ import annotations

import numpy as np

from ..errors import AssetError
from .hulls import EPS, SIMPLIFY_TOL, hull2d, hull_area, hull_ccw, maybe_hull, simplify_hull

__all__ = ["check_mesh", "slab_levels", "slab_points", "slab_bands", "slab_bands_naive", "merge_bands"]


def check_mesh(vertices, faces):
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
        raise AssetError(f"proxy_from_mesh vertices: expected a non-empty (n, 3) array, found shape {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise AssetError(f"proxy_from_mesh faces: expected a non-empty (m, 3) array, found shape {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        raise AssetError(f"proxy_from_mesh faces: expected integer indices, found dtype {f.dtype}")
    f = f.astype(np.int64)
    if f.min() < 0 or f.max() >= len(v):
        raise AssetError(f"proxy_from_mesh faces: expected indices in [0, {len(v)}), found [{f.min()}, {f.max()}]")
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    if not np.isfinite(v[used]).all():
        raise AssetError("proxy_from_mesh vertices: expected finite coordinates, found NaN or infinite values")
    y = v[used, 1]
    if float(np.ptp(y)) <= 1e-6:
        raise AssetError(f"proxy_from_mesh vertices: expected a mesh with height, found all y within "
                         f"{float(np.ptp(y)):.3g} m of {float(y[0]):.4g}")
    return v, f, y


def slab_levels(y_used, slices: int) -> np.ndarray:
    """``slices + 1`` cut heights; inner ones snap to a vertex height within half a slab."""
    lo, hi = float(y_used.min()), float(y_used.max())
    lev = np.linspace(lo, hi, slices + 1)
    half = (hi - lo) / slices / 2.0
    uy = np.unique(y_used)
    inner = lev[1:-1]
    j = np.clip(np.searchsorted(uy, inner), 1, len(uy) - 1)
    near = np.where(np.abs(uy[j - 1] - inner) <= np.abs(uy[j] - inner), uy[j - 1], uy[j])
    inner = np.where(np.abs(near - inner) < half * (1 - 1e-9), near, inner)
    lev = np.unique(np.concatenate([[lo], inner, [hi]]))
    return lev


def slab_points(v, f, levels):
    """The vertices of the mesh's triangles clipped to each slab, vectorised.

    A triangle clipped to a slab is a convex polygon whose vertices are the
    triangle's vertices inside the slab and the points where its edges cross
    the slab's two planes; so a slab's points are: the mesh vertices strictly
    inside it, and every crossing of a sloped edge with one of its planes, on
    the side where the edge goes on (an edge that ends on a plane from below
    gives its end point to the slab below only: a leg's top stays with the
    leg, a table top's underside with the top). A vertex lying on a cut that
    meets no sloped edge (a flat panel) goes to the slab above it (the top
    slab at the very top).

    Returns
    -------
    slab : (p,) int64
        Slab index of each point.
    xz : (p, 2) float64
    y : (p,) float64
    """
    ns = len(levels) - 1
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    vy = np.ascontiguousarray(v[:, 1])
    # per vertex: first level >= y - eps, last level <= y + eps (an edge's crossings lie between its ends')
    j_lo = np.searchsorted(levels, vy - EPS, side="left")
    j_hi = np.searchsorted(levels, vy + EPS, side="right") - 1
    on_level = j_lo <= j_hi
    # half-edges, lower end first
    ia, ib = f.ravel(), f[:, [1, 2, 0]].ravel()
    ya, yb = vy[ia], vy[ib]
    swap = ya > yb
    ia, ib = np.where(swap, ib, ia), np.where(swap, ia, ib)
    ya, yb = np.where(swap, yb, ya), np.where(swap, ya, yb)
    sloped = (yb - ya) > EPS
    sloped_vertex = np.zeros(len(v), dtype=bool)
    sloped_vertex[ia[sloped]] = True
    sloped_vertex[ib[sloped]] = True
    # 1. vertices strictly inside a slab
    inside = np.flatnonzero(used & ~on_level)
    k_in = np.clip(j_lo[inside] - 1, 0, ns - 1)
    # 2. lone flat vertices on a level: the slab above (the last one at the top)
    lone = np.flatnonzero(used & on_level & ~sloped_vertex)
    k_lone = np.clip(j_hi[lone], 0, ns - 1)
    # 3. crossings of sloped edges with the planes (each edge once: a shared edge comes as two half-edges)
    ia, ib, ya, yb = ia[sloped], ib[sloped], ya[sloped], yb[sloped]
    j0, j1 = j_lo[ia], j_hi[ib]
    crossing = np.flatnonzero(j1 >= j0)
    lo_i, hi_i = ia[crossing], ib[crossing]
    _, once = np.unique(np.minimum(lo_i, hi_i) * len(v) + np.maximum(lo_i, hi_i), return_index=True)
    pick = crossing[once]
    ia, ib, ya, yb, j0, j1 = ia[pick], ib[pick], ya[pick], yb[pick], j0[pick], j1[pick]
    count = j1 - j0 + 1
    edge = np.repeat(np.arange(len(ia)), count)
    start = np.cumsum(count) - count
    jj = j0[edge] + (np.arange(len(edge)) - start[edge])
    lev = levels[jj]
    ya_e, yb_e = ya[edge], yb[edge]
    t = np.clip((lev - ya_e) / (yb_e - ya_e), 0.0, 1.0)
    xz = v[:, [0, 2]]
    a = xz[ia[edge]]
    cross = a + t[:, None] * (xz[ib[edge]] - a)
    below = (lev > ya_e + EPS) & (jj >= 1)
    above = (lev < yb_e - EPS) & (jj <= ns - 1)
    slab = np.concatenate([k_in, k_lone, jj[below] - 1, jj[above]])
    pts = np.concatenate([xz[inside], xz[lone], cross[below], cross[above]])
    y = np.concatenate([vy[inside], vy[lone], lev[below], lev[above]])
    return slab, pts, y


def slab_bands(vertices, faces, slices: int, min_thickness: float, simplify: bool = True):
    """Per-slab bands before merging: list of [y0, y1, hull, slab] (empty slabs left out).

    ``simplify=False`` keeps the exact hulls (to compare with :func:`slab_bands_naive`).
    Also returns ``(y_min, y_max, xz_min (2,), xz_max (2,))`` of the used vertices.
    """
    v, f, y_used = check_mesh(vertices, faces)
    levels = slab_levels(y_used, slices)
    slab, xz, y = slab_points(v, f, levels)
    order = np.argsort(slab.astype(np.int16) if slices < 2**15 else slab, kind="stable")  # int16: radix sort
    slab, xz, y = slab[order], xz[order], y[order]
    starts = np.flatnonzero(np.r_[True, slab[1:] != slab[:-1]])
    y_lo = np.minimum.reduceat(y, starts)
    y_hi = np.maximum.reduceat(y, starts)
    keep = maybe_hull(xz, starts)  # every slab keeps its extreme points, so the groups stay
    slab, xz = slab[keep], xz[keep]
    starts = np.flatnonzero(np.r_[True, slab[1:] != slab[:-1]])
    bands = []
    for g, pts in enumerate(np.split(xz, starts[1:])):
        hull = hull2d(pts, min_thickness)
        if simplify:
            hull = simplify_hull(hull, tol=SIMPLIFY_TOL / 2.0)
        bands.append([float(y_lo[g]), float(y_hi[g]), hull, int(slab[starts[g]])])
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    xz_used = v[used][:, [0, 2]]
    return bands, (float(levels[0]), float(levels[-1]), xz_used.min(axis=0), xz_used.max(axis=0))


def slab_bands_naive(vertices, faces, slices: int, min_thickness: float):
    """Reference for :func:`slab_bands`: clip each triangle to each slab in a Python loop.

    Same conventions: a clipped piece counts when it spans a positive height;
    a horizontal triangle counts in the slab it lies in, or, on an inner cut,
    only through its vertices that meet no sloped edge (in the slab above).
    """
    v, f, y_used = check_mesh(vertices, faces)
    levels = slab_levels(y_used, slices)
    ns = len(levels) - 1
    sloped = set()
    for tri in f:
        for i in range(3):
            p, q = tri[i], tri[(i + 1) % 3]
            if abs(v[p, 1] - v[q, 1]) > EPS:
                sloped.update((int(p), int(q)))
    out = []
    for k in range(ns):
        lo, hi = levels[k], levels[k + 1]
        pts = []
        for tri_idx in f:
            tri = v[tri_idx]
            ys = tri[:, 1]
            if np.ptp(ys) <= EPS:  # horizontal triangle
                y = ys[0]
                cut = any(abs(y - c) <= EPS for c in levels[1:-1])
                if cut:
                    if abs(y - lo) <= EPS:
                        pts.extend(v[i] for i in tri_idx if int(i) not in sloped)
                elif (lo < y < hi) or (k == 0 and abs(y - lo) <= EPS) or (k == ns - 1 and abs(y - hi) <= EPS):
                    pts.extend(tri)
                continue
            poly = list(tri)
            for plane, keep_above in ((lo, True), (hi, False)):
                clipped = []
                for i in range(len(poly)):
                    p, q = poly[i], poly[(i + 1) % len(poly)]
                    pin = p[1] >= plane if keep_above else p[1] <= plane
                    qin = q[1] >= plane if keep_above else q[1] <= plane
                    if pin:
                        clipped.append(p)
                    if pin != qin:
                        t = (plane - p[1]) / (q[1] - p[1])
                        clipped.append(p + t * (q - p))
                poly = clipped
                if not poly:
                    break
            if poly and max(p[1] for p in poly) - min(p[1] for p in poly) > EPS:
                pts.extend(poly)
        if pts:
            pts = np.array(pts)
            out.append([float(pts[:, 1].min()), float(pts[:, 1].max()), hull2d(pts[:, [0, 2]], min_thickness), k])
    return out


def merge_bands(bands, max_bands: int, merge_tol: float):
    """Greedy merge of neighbouring bands; returns a list of [y0, y1, hull, k0, k1].

    First, while two neighbours with no empty slab between them are similar,
    merge the most similar pair. Dissimilarity is the share of the merged hull
    that the smaller band does not cover, ``1 - min(area) / area(merged hull)``
    (``1 - IoU`` when one hull holds the other; cheaper than an overlay, and it
    reuses the merged hull). Then, while more than ``max_bands`` are left,
    merge the pair whose merged band adds the least empty volume (merged hull
    area x merged height - the two bands' volumes; a gap between them counts
    as empty), so that thin slabs join before tall different ones.
    """
    bands = [[b[0], b[1], b[2], b[3], b[3], hull_area(b[2])] for b in bands]

    def pair(i):
        lo, hi = bands[i], bands[i + 1]
        hull = hull_ccw(np.concatenate([lo[2], hi[2]]))
        area = hull_area(hull)
        m = [min(lo[0], hi[0]), max(lo[1], hi[1]), hull, lo[3], hi[4], area]
        similar = 1.0 - min(lo[5], hi[5]) / area if lo[4] + 1 == hi[3] else np.inf
        waste = area * (m[1] - m[0]) - lo[5] * (lo[1] - lo[0]) - hi[5] * (hi[1] - hi[0])
        return similar, waste, m

    pairs = [pair(i) for i in range(len(bands) - 1)]
    for which, done in ((0, lambda c: c >= merge_tol), (1, lambda c: len(bands) <= max_bands)):
        while pairs:
            i = int(np.argmin([p[which] for p in pairs]))
            if done(pairs[i][which]):
                break
            bands[i: i + 2] = [pairs[i][2]]
            del pairs[i]
            if i < len(pairs):
                pairs[i] = pair(i)
            if i > 0:
                pairs[i - 1] = pair(i - 1)
    return bands
