"""Footprints: the floor-plan shadow of a mesh and of placed objects.

A footprint is the union of a mesh's triangles projected onto the x-z plane
(shapely). It is what a top-down render draws and the start of a collision
proxy: unlike the bounding box, it keeps the empty space under a table top's
overhang out only when the mesh really has none there.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["mesh_footprint", "place_vertices", "box_footprint"]


def mesh_footprint(vertices, faces, min_area: float = 1e-10, simplify: float = 0.002):
    """Union of the mesh's triangles projected onto x-z.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    min_area : float
        Triangles whose projection is smaller (square metres) are skipped:
        vertical faces project to slivers that add nothing.
    simplify : float
        Tolerance (metres) of the final simplification.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must be (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must be (m, 3), got {f.shape}")
    tri = v[f][:, :, [0, 2]]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    tri = tri[area > min_area]
    if len(tri) == 0:
        hull = shapely.MultiPoint(v[:, [0, 2]]).convex_hull
        return hull.buffer(1e-3) if hull.area == 0 else hull
    rings = np.concatenate([tri, tri[:, :1]], axis=1)
    polys = shapely.polygons(rings)
    shape = shapely.union_all(shapely.make_valid(polys), grid_size=1e-4)
    return shape.simplify(simplify) if simplify else shape


def place_vertices(vertices, position, yaw: float, scale=None):
    """Canonical-frame vertices -> world: scale per axis, turn by yaw about +y, move.

    Parameters
    ----------
    vertices : (n, 3) float
    position : (3,) float
    yaw : float
        Radians; local +z goes to world ``(sin yaw, 0, cos yaw)``.
    scale : (3,) float, optional

    Returns
    -------
    (n, 3) float64
    """
    v = np.asarray(vertices, dtype=np.float64)
    if scale is not None:
        v = v * np.asarray(scale, dtype=np.float64)
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return v @ rot.T + np.asarray(position, dtype=np.float64)


def box_footprint(obj):
    """The oriented footprint box of a placed object as a shapely Polygon."""
    return shapely.Polygon(obj.footprint())
