"""What a mesh's own geometry says about its up axis: mirror symmetry and where it can rest.

Furniture is shaped by gravity and by the person in front of it: it is
seldom the same upside down (a seat, legs, a base), usually the same
mirrored left to right, and less often the same back to front.
:func:`axis_asymmetry` measures, for each file axis, how far the mesh is
from its own mirror image across the mid-plane of its box perpendicular to
that axis (the mean distance of seeded surface samples, mirrored, to the
nearest sample, over the largest extent: 0 for a perfect mirror).
:func:`symmetry_costs` turns it into a cost per candidate pose: the up axis
should be the least mirror-symmetric of the three and the side axis
(canonical x) the most.

:func:`resting_axes` says on which axis-aligned bottoms the mesh rests
stably: the centre of mass of its surface (uniform area density) projects
inside the support polygon (the convex hull of the vertices within
``SUPPORT_TOL`` of the lowest one) by at least ``STABLE_MARGIN`` of the
footprint's size.

Measured once, outside ``benchmarks/`` (canonical models of the five Sweet
Home 3D libraries; see docs/design.md "Poses from physics"): the true up
axis is more asymmetric than the left-right axis for 89 % of 265 models and
than the front-back one for 62 %; stability is a weak cue for furniture,
which rests as stably on its back or side (a cabinet, a bed, a sofa): the true
up axis rests stably for 97 % of 120 models, but only 7 % of the wrong
horizontal ones do not (trimesh's quasi-static ``compute_stable_poses``:
93 % and 28 %, 110 ms a model), and ranking the up axes by support area, by
the margin or by the pose probability put the true one first less often
than chance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shapesim.mesh import face_areas

from .errors import AssetError

__all__ = ["SYMMETRY_SAMPLES", "SUPPORT_TOL", "STABLE_MARGIN", "AxisCues", "surface_samples", "axis_asymmetry",
           "resting_axes", "axis_cues", "symmetry_costs"]

#: surface samples drawn (seeded) to measure mirror symmetry
SYMMETRY_SAMPLES = 2000
#: vertices within this share of the extent above the lowest one support the mesh
SUPPORT_TOL = 0.02
#: the least margin of the centre of mass inside the support polygon (share of the footprint's size) to rest stably
STABLE_MARGIN = 0.0
_INDEX = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class AxisCues:
    """Per file axis, what the mesh's geometry says.

    Attributes
    ----------
    asymmetry : (3,) float
        :func:`axis_asymmetry` for file axes x, y, z.
    resting : dict
        ``{signed axis name: bool}`` (:func:`resting_axes`): whether the mesh rests stably with
        that axis up.
    """

    asymmetry: np.ndarray
    resting: dict


def surface_samples(vertices, faces, n: int = SYMMETRY_SAMPLES, seed: int = 0) -> np.ndarray:
    """``(n, 3)`` points drawn uniformly by area on the mesh's surface (seeded).

    Raises
    ------
    AssetError
        A mesh without any face of positive area.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    tri = v[f]
    area = face_areas(v, f) if len(f) else np.zeros(0)
    if not len(f) or area.sum() <= 0:
        raise AssetError("the mesh has no face of positive area to sample")
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(f), n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    t = tri[pick]
    return t[:, 0] * (1 - s)[:, None] + t[:, 1] * (s * (1 - r2))[:, None] + t[:, 2] * (s * r2)[:, None]


def axis_asymmetry(points) -> np.ndarray:
    """``(3,)``: for each axis, the mean distance of ``points`` ``(n, 3)`` mirrored across their box's
    mid-plane perpendicular to it to the nearest of ``points``, over the box's largest extent."""
    from scipy.spatial import cKDTree

    p = np.asarray(points, dtype=np.float64)
    centre = (p.min(axis=0) + p.max(axis=0)) / 2.0
    scale = max(float(np.ptp(p, axis=0).max()), 1e-12)
    tree = cKDTree(p)
    out = np.zeros(3)
    for a in range(3):
        q = p.copy()
        q[:, a] = 2.0 * centre[a] - q[:, a]
        out[a] = float(np.mean(tree.query(q)[0])) / scale
    return out


def resting_axes(vertices, faces, tol: float = SUPPORT_TOL, margin: float = STABLE_MARGIN) -> dict:
    """``{axis: bool}`` for the six signed file axes: whether the mesh rests stably with it up
    (module docstring)."""
    from scipy.spatial import ConvexHull, QhullError

    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    tri = v[f]
    area = face_areas(v, f)
    centre = (tri.mean(axis=1) * area[:, None]).sum(axis=0) / max(float(area.sum()), 1e-12)
    ext = np.ptp(v, axis=0)
    out = {}
    for name, i in _INDEX.items():
        others = [j for j in range(3) if j != i]
        size = max(float(np.sqrt(ext[others[0]] * ext[others[1]])), 1e-12)
        for sign, axis in ((1.0, name), (-1.0, "-" + name)):
            h = v[:, i] * sign
            base = v[h <= h.min() + tol * max(float(ext[i]), 1e-12)][:, others]
            try:
                hull = ConvexHull(base)
                inside = -float((hull.equations[:, :2] @ centre[others] + hull.equations[:, 2]).max())
            except (QhullError, ValueError):
                inside = -np.inf  # a point or a line of support: it tips over
            out[axis] = inside / size >= margin
    return out


def axis_cues(vertices, faces, seed: int = 0) -> AxisCues:
    """:class:`AxisCues` of a mesh in file axes; a mesh without a face of positive area (nothing to
    measure) gets no preference: no asymmetry, resting on every axis."""
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    if not len(f) or face_areas(v, f).sum() <= 0:
        return AxisCues(np.zeros(3), {a: True for n in _INDEX for a in (n, "-" + n)})
    return AxisCues(axis_asymmetry(surface_samples(v, f, seed=seed)), resting_axes(v, f))


def symmetry_costs(cues: AxisCues, poses) -> np.ndarray:
    """A cost ``(len(poses),)`` in [-1, 1] per candidate pose ``(up, front)`` (file axis names):
    the side axis's asymmetry less the up axis's, over the three's sum (lower: an up axis less
    mirror-symmetric and a side axis more, as furniture is)."""
    a = np.asarray(cues.asymmetry, dtype=np.float64)
    total = max(float(a.sum()), 1e-12)
    out = []
    for up, front in poses:
        u, fr = _INDEX[up.lstrip("-")], _INDEX[front.lstrip("-")]
        side = 3 - u - fr
        out.append((a[side] - a[u]) / total)
    return np.asarray(out)
