"""How high an object stands on another's top: on the support's surface, not on its bounding box.

The solver puts an object that stands on another (a lamp on a nightstand, a
TV on a TV unit) at the support's bounding-box top. A support whose top is
not its highest point everywhere (a TV unit whose sides rise past its shelf,
a nightstand with a raised rim) leaves the object floating above its real
surface. :func:`resting_height` drops the object straight down onto it:
through points covering the object's plan footprint (its convex hull in
plan, hull corners and a grid inside), vertical lines through the
support's triangles give the support's surface and through the object's
the height of its underside (0 under its foot, more under a TV's screen;
:mod:`synthesis.online.verticals`); it stops where the first point meets, so nothing of the support is
inside it (a back rail under its foot holds it up; a side panel under a
TV's screen, not reaching the screen, does not).

:func:`base_box` is the part of an object that must be on the top (its
foot), for :func:`synthesis.online.pbd.keep_on_top`; :func:`over_share` is
how much of that foot a resting place has over the support's top (a vase in
a corner of a round table's bounding box has its middle past the rim).

Frames: meshes are canonical (:mod:`synthesis.footprint`): bottom at y = 0,
footprint centred on the origin, front +z. Relative placements are
``(x, z, yaw)`` of the object in the support's frame.
"""

from __future__ import annotations

import numpy as np
import shapely

from .proxytypes import to_world
from .verticals import PlanHeights

__all__ = ["GRID", "BASE_HEIGHT", "base_box", "footprint_samples", "surface_heights", "resting_height", "over_share", "UNDER_DEPTH"]

#: metres between the grid points sampled inside a footprint
GRID = 0.01
#: at most this many grid points per footprint (the spacing grows beyond it)
MAX_SAMPLES = 2500
#: metres a footprint's hull corners are taken inside it (:func:`footprint_samples`)
RIM = 1e-4
#: metres above its lowest point within which a mesh's vertices make its base
BASE_HEIGHT = 0.01


def base_box(vertices, size=None, height: float = BASE_HEIGHT) -> np.ndarray:
    """``(4,)`` ``(cx, cz, w, d)``: the plan box, in the object's frame, of what a canonical mesh stands
    on (its vertices within ``height`` of its lowest point: a lamp's foot, a TV's stand, a vase's
    bottom), at least 1 cm each way; without vertices, the whole footprint of ``size`` (w, h, d)."""
    if vertices is None:
        return np.array([0.0, 0.0, float(size[0]), float(size[2])])
    v = np.asarray(vertices, dtype=np.float64)
    low = v[v[:, 1] <= v[:, 1].min() + height][:, [0, 2]]
    lo, hi = low.min(axis=0), low.max(axis=0)
    c, e = (lo + hi) / 2.0, np.maximum(hi - lo, 0.01)
    return np.array([c[0], c[1], e[0], e[1]])


def footprint_samples(vertices, spacing: float = GRID, max_samples: int = MAX_SAMPLES) -> np.ndarray:
    """Plan points ``(m, 2)`` (x, z) covering a mesh's footprint: its plan convex hull's corners, each
    :data:`RIM` towards the hull's centre (a foot whose edge is exactly over a step's edge stands on
    the lower step, not on the line), and a grid of ``spacing`` metres inside it (coarser when it
    would exceed ``max_samples`` points)."""
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 3 or not len(v):
        raise ValueError(f"vertices: expected (n, 3) with n > 0, found {v.shape}")
    hull = shapely.MultiPoint(v[:, [0, 2]]).convex_hull
    corners = np.asarray(shapely.get_coordinates(hull), dtype=np.float64)
    if hull.area <= 0:
        return corners
    lo, hi = np.asarray(hull.bounds[:2]), np.asarray(hull.bounds[2:])
    spacing = max(float(spacing), float(np.sqrt(hull.area / max_samples)))
    gx = np.arange(lo[0] + spacing / 2.0, hi[0], spacing)
    gz = np.arange(lo[1] + spacing / 2.0, hi[1], spacing)
    grid = np.stack(np.meshgrid(gx, gz, indexing="ij"), axis=-1).reshape(-1, 2)
    inside = grid[shapely.contains_xy(hull, grid[:, 0], grid[:, 1])] if len(grid) else grid
    centre = np.asarray(shapely.get_coordinates(hull.centroid), dtype=np.float64)[0]
    out = corners - centre
    out *= np.maximum(1.0 - RIM / np.maximum(np.linalg.norm(out, axis=1), 1e-12), 0.0)[:, None]
    return np.vstack([centre + out, inside])


def surface_heights(vertices, faces, points, scene=None, from_below: bool = False) -> np.ndarray:
    """``(m,)`` height of a mesh's highest surface above each plan point ``(m, 2)`` (x, z) of its
    frame (``from_below``: its lowest surface); NaN where a vertical line through the point misses
    the mesh.

    ``scene``: a :class:`~synthesis.online.verticals.PlanHeights` of the mesh, to reuse one across calls."""
    if scene is None:
        scene = PlanHeights(vertices, faces)
    return scene.heights(points, highest=not from_below)


def _underside(obj, obj_scene=None) -> tuple:
    """``(points (m, 2), heights (m,))``: a canonical mesh's footprint points (:func:`footprint_samples`)
    and the height of its underside above its bottom over each (NaN where a vertical line misses it)."""
    pts = footprint_samples(obj[0])
    return pts, surface_heights(obj[0], obj[1], pts, scene=obj_scene, from_below=True) - float(np.min(obj[0][:, 1]))


def resting_height(support, obj, relative, scene=None, obj_scene=None):
    """Height above the support's bottom at which ``obj`` rests on ``support``'s surface.

    The object drops straight down until some part of it meets the support: over every plan point
    of its footprint, the support's highest surface there less the height of the object's own
    underside there (0 under its foot, more under a TV's screen or a lamp's arm); the largest of
    these is where it stops.

    Parameters
    ----------
    support, obj : (vertices (n, 3), faces (m, 3))
        Canonical meshes (bottom at y = 0).
    relative : (3,) float
        ``(x, z, yaw)`` of the object in the support's frame.
    scene, obj_scene : synthesis.online.verticals.PlanHeights, optional
        The support's and the object's, to reuse.

    Returns
    -------
    float or None
        The height of the object's bottom; None when no vertical line through the footprint meets
        both (it stands beside the support, not on it).
    """
    x, z, yaw = (float(a) for a in relative)
    pts, under = _underside(obj, obj_scene)
    moved = to_world(pts, (x, z), yaw)  # the object's plan points in the support's frame
    gap = surface_heights(support[0], support[1], moved, scene=scene) - under
    return float(np.nanmax(gap)) if np.isfinite(gap).any() else None


#: metres below an object's bottom within which the support's surface counts as under its foot
#: (:func:`over_share`): a sloping or recessed top does, a round table's foot past its rim does not
UNDER_DEPTH = 0.25


def over_share(support, obj, relative, height: float, scene=None, obj_scene=None, depth: float = UNDER_DEPTH) -> float:
    """Share of an object's foot that is over the support's top, at ``relative`` ``(x, z, yaw)`` in the
    support's frame with its bottom ``height`` above the support's bottom.

    The foot: the plan points of the object's footprint (:func:`footprint_samples`) whose underside is
    within :data:`BASE_HEIGHT` of its bottom (all of them when fewer than 3 are); a point is over the top
    where the support's highest surface under it is at most ``depth`` below the bottom. A vase whose
    middle is past a round table's rim has less than half of its foot over it (the table's foot, far
    below, does not count); a TV on a unit whose top slopes down to the front, resting on its back edge,
    has all of it. Meshes as for :func:`resting_height`."""
    x, z, yaw = (float(a) for a in relative)
    pts, under = _underside(obj, obj_scene)
    foot = pts[np.isfinite(under) & (under <= BASE_HEIGHT)]
    if len(foot) < 3:
        foot = pts
    top = surface_heights(support[0], support[1], to_world(foot, (x, z), yaw), scene=scene)
    return float(np.mean(np.isfinite(top) & (top >= float(height) - depth)))
