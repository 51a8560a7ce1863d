"""Area-weighted random sampling of points on a triangle surface.

Each point picks a triangle with probability proportional to its area, then a
uniform point in it (the square-root barycentric rule of Osada et al. 2002).
The generator is ``np.random.default_rng(seed)``: the same seed gives the same
points. A slow per-point loop, :func:`sample_surface_naive`, is kept as the
reference the tests compare the vectorised version against.
"""

from __future__ import annotations

import numpy as np

from .errors import MeshError
from .mesh import face_areas

__all__ = ["sample_surface", "sample_surface_naive"]


def _check(vertices, faces, count):
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise MeshError(f"sample_surface: expected (n, 3) vertices and non-empty (m, 3) faces, got {v.shape} and {f.shape}")
    if int(count) < 1:
        raise MeshError(f"sample_surface: count must be at least 1, got {count}")
    area = face_areas(v, f)
    total = float(area.sum())
    if not np.isfinite(total) or total <= 0.0:
        raise MeshError(f"sample_surface: the surface area must be positive and finite, got {total}")
    return v, f, area, total


def sample_surface(vertices, faces, count: int, seed=0):
    """``count`` points uniform on the surface.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    count : int
    seed : int or numpy.random.Generator

    Returns
    -------
    points : (count, 3) float64
    face_index : (count,) int64
        The triangle each point lies on.
    """
    v, f, area, total = _check(vertices, faces, count)
    rng = np.random.default_rng(seed)
    cdf = np.cumsum(area)
    u = rng.random((int(count), 3))
    face_index = np.searchsorted(cdf, u[:, 0] * cdf[-1], side="right")
    face_index = np.minimum(face_index, len(f) - 1).astype(np.int64)
    tri = v[f[face_index]]
    r1 = np.sqrt(u[:, 1:2])
    r2 = u[:, 2:3]
    points = (1.0 - r1) * tri[:, 0] + r1 * (1.0 - r2) * tri[:, 1] + r1 * r2 * tri[:, 2]
    return points, face_index


def sample_surface_naive(vertices, faces, count: int, seed=0):
    """Reference twin of :func:`sample_surface`: one point at a time, same draws."""
    v, f, area, total = _check(vertices, faces, count)
    rng = np.random.default_rng(seed)
    u = rng.random((int(count), 3))
    points = np.empty((int(count), 3))
    index = np.empty(int(count), dtype=np.int64)
    running = 0.0
    for a in area:  # left-to-right sum, as a cumulative sum adds
        running += float(a)
    for k in range(int(count)):
        target = u[k, 0] * running
        acc, j = 0.0, 0
        for j in range(len(f)):
            acc += area[j]
            if acc > target:
                break
        a, b, c = v[f[j]]
        r1, r2 = np.sqrt(u[k, 1]), u[k, 2]
        points[k] = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c
        index[k] = j
    return points, index
