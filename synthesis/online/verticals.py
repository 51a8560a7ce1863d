"""Where vertical lines meet a mesh: the heights of its surfaces over plan points.

Resting a lamp on a nightstand asks, over a few dozen points of the lamp's
footprint, for the height of the nightstand's highest surface there and of
the lamp's own underside. A vertical line through a plan point ``(x, z)``
meets a triangle where the point lies inside the triangle's plan projection,
at the height its barycentric weights give, so these are plan
point-in-triangle tests, not general ray casts: :class:`PlanHeights` bins
the triangles' plan bounding boxes into a grid, tests each point against
the triangles of its cell and keeps the highest (or lowest) hit. A general
ray caster (open3d's ``RaycastingScene``, which the shape descriptor's
depth views use) would do as well, but importing it costs about half a
second, which an ``arrange`` call would pay for every lamp on a table.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PlanHeights"]

#: plan-area tolerance (m^2, twice the area) under which a triangle is vertical and never met
FLAT_EPS = 1e-12
#: barycentric tolerance: a point this far outside a triangle's edge still meets it (shared edges)
EDGE_EPS = 1e-9
#: mean triangles per grid cell the binning aims at
PER_CELL = 4


class PlanHeights:
    """A mesh ready for vertical-line queries.

    Parameters
    ----------
    vertices : (n, 3) float
        Positions (x, y, z), y up.
    faces : (m, 3) int
    """

    def __init__(self, vertices, faces):
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        tri = v[f]  # (m, 3, 3)
        a = tri[:, 0, [0, 2]]
        e1 = tri[:, 1, [0, 2]] - a
        e2 = tri[:, 2, [0, 2]] - a
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        keep = np.abs(det) > FLAT_EPS
        tri, a, e1, e2, det = tri[keep], a[keep], e1[keep], e2[keep], det[keep]
        self._a, self._e1, self._e2, self._det = a, e1, e2, det
        self._y = tri[:, :, 1]  # (t, 3)
        plan = tri[:, :, [0, 2]]
        lo, hi = plan.min(axis=1), plan.max(axis=1)
        t = len(tri)
        if not t:
            self._lo, self._cell, self._g = np.zeros(2), np.ones(2), 1
            self._start, self._members = np.zeros(2, dtype=np.int64), np.zeros(0, dtype=np.int64)
            return
        g = int(np.clip(np.sqrt(t / PER_CELL), 1, 64))
        self._lo = lo.min(axis=0)
        self._cell = np.maximum((hi.max(axis=0) - self._lo) / g, 1e-9)
        self._g = g
        c0 = np.clip(((lo - self._lo) / self._cell).astype(np.int64), 0, g - 1)
        c1 = np.clip(((hi - self._lo) / self._cell).astype(np.int64), 0, g - 1)
        nx, nz = c1[:, 0] - c0[:, 0] + 1, c1[:, 1] - c0[:, 1] + 1
        count = nx * nz
        owner = np.repeat(np.arange(t), count)
        k = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)
        cx = c0[owner, 0] + k % nx[owner]
        cz = c0[owner, 1] + k // nx[owner]
        cell = cx * g + cz
        order = np.argsort(cell, kind="stable")
        self._members = owner[order]
        self._start = np.searchsorted(cell[order], np.arange(g * g + 1))

    def heights(self, points, highest: bool = True) -> np.ndarray:
        """``(p,)`` height of the highest surface over each plan point ``(p, 2)`` (x, z) (``highest``
        False: the lowest); NaN where the vertical line misses the mesh."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        out = np.full(len(pts), -np.inf if highest else np.inf)
        if not len(self._members) or not len(pts):
            return np.full(len(pts), np.nan)
        rel = (pts - self._lo) / self._cell
        inside = (rel >= 0).all(axis=1) & (rel <= self._g).all(axis=1)
        cells = np.clip(rel.astype(np.int64), 0, self._g - 1)
        cell = np.where(inside, cells[:, 0] * self._g + cells[:, 1], 0)
        n = np.where(inside, self._start[cell + 1] - self._start[cell], 0)
        pi = np.repeat(np.arange(len(pts)), n)
        k = np.arange(len(pi)) - np.repeat(np.cumsum(n) - n, n)
        ti = self._members[self._start[cell[pi]] + k]
        d = pts[pi] - self._a[ti]
        e1, e2, det = self._e1[ti], self._e2[ti], self._det[ti]
        u = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        w = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        hit = (u >= -EDGE_EPS) & (w >= -EDGE_EPS) & (u + w <= 1.0 + EDGE_EPS)
        y = self._y[ti]
        h = y[:, 0] + u * (y[:, 1] - y[:, 0]) + w * (y[:, 2] - y[:, 0])
        (np.maximum if highest else np.minimum).at(out, pi[hit], h[hit])
        return np.where(np.isfinite(out), out, np.nan)
