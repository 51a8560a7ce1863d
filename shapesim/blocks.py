"""The descriptor's blocks: what each one computes from a prepared mesh.

A descriptor is the concatenation of **blocks**, each one concern:

==================  ======  ===================================================
block               dims    what it holds
==================  ======  ===================================================
``proportions``     3       box sides over their norm (what size-based
                            retrieval compares)
``log_size``        3       log of the real sides in metres
``d2``              64      square root of the upright D2 histogram
``depth_dct``       k*64    8 x 8 lowest DCT coefficients of each depth view
``depth_hog``       k*128   oriented-gradient histograms of each depth view
``depth_lbp``       k*16    square root of the share of each 4-neighbour local
                            depth pattern in each depth view
``view_stats``      2k      covered fraction and mean depth of each view
``occupancy``       r^3     occupancy of the box stretched into the cube
``distance_field``  r^3     smooth distance field of the same, mirror-averaged
``normals``         42      square root of the area share per normal direction
``support``         25      square root of horizontal area per 10 cm of height
==================  ======  ===================================================

(``k`` views, 13 by default; ``r = 16``.) A block is a function of a
:class:`MeshContext` (the mesh checked, simplified, stretched to its size,
with the samples, views and face geometry several blocks share) and keyword
parameters, returning a 1-D float64 array; :data:`BLOCKS` names them. How
blocks are weighted and put together is :mod:`shapesim.spec` and
:mod:`shapesim.descriptor`.

Frames
------
Meshes come in the canonical asset frame (metres, y up, front +z). When
``size`` (width, height, depth in metres, the asset's ``size``) is given, the
mesh is first stretched per axis to exactly that size, as Sweet Home 3D does;
otherwise its own extents are its size. Shape blocks are computed in the
normalised frame of :func:`shapesim.frame.normalise`; ``log_size`` and
``support`` use the real size.

Surface samples come from ``np.random.default_rng(seed)``, so the same mesh
always gives the same blocks. :data:`CODE_VERSION` is part of every
:attr:`shapesim.spec.DescriptorSpec.version`.
"""

from __future__ import annotations

import numpy as np

from .errors import MeshError
from .frame import normalise
from .mesh import DEFAULT_MAX_FACES, prepare_mesh
from .sampling import sample_surface
from .shape_distributions import upright_d2
from .surface import face_normals, normal_histogram, support_heights
from .views import CAMERAS_13, CAMERAS_26, RayScene, dct_features, depth_views, hog_features, lbp_features, view_statistics
from .voxels import distance_field, mirror_symmetrise, occupancy_grid

__all__ = ["CODE_VERSION", "BLOCKS", "MeshContext"]

#: Bumped whenever a block's algorithm changes the numbers it gives.
CODE_VERSION = 1

_CAMERAS = {"13": CAMERAS_13, "26": CAMERAS_26}


def _check_size(size, name):
    s = np.asarray(size, dtype=np.float64).reshape(-1)
    if s.shape != (3,) or not np.isfinite(s).all() or (s < 0).any() or s.max() <= 0:
        raise MeshError(f"{name}: size must be 3 finite non-negative metres (width, height, depth), got {size!r}")
    return s


class MeshContext:
    """One mesh, checked and simplified, with what several blocks share.

    Built once per mesh; :meth:`rotated` gives the same mesh turned by a
    quarter-turn rotation, sharing the ray scenes and samples (see
    :mod:`shapesim.pose`).

    Parameters
    ----------
    vertices : (n, 3) float or trimesh.Trimesh
    faces : (m, 3) int, optional
    size : (3,) float, optional
        Real (width, height, depth) in metres.
    samples : int
        Surface samples drawn for the point-based blocks.
    seed : int
    max_faces : int or None
        Face budget (see :func:`shapesim.mesh.prepare_mesh`).
    name : str
        Used in error messages.
    """

    def __init__(self, vertices, faces=None, size=None, samples: int = 4096, seed: int = 0,
                 max_faces: int | None = DEFAULT_MAX_FACES, name: str = "mesh"):
        v, f = prepare_mesh(vertices, faces, max_faces=max_faces, name=name)
        lo, hi = v.min(axis=0), v.max(axis=0)
        ext = hi - lo
        if size is not None:
            target = _check_size(size, name)
            scale = np.where(ext > 0, target / np.where(ext > 0, ext, 1.0), 1.0)
            v = (v - (lo + hi) / 2.0) * scale
            ext = target.copy()
        self.name = name
        self.vertices = v
        self.faces = f
        self.size = ext
        self.rotation = np.eye(3)
        self._samples_n, self._seed = int(samples), int(seed)
        self._shared = {}  # caches shared by every rotation of this mesh
        self._own = {}  # caches for this rotation only

    def rotated(self, rotation) -> "MeshContext":
        """The same mesh turned by a quarter-turn ``rotation`` (``p -> p @ R.T``)."""
        r = np.asarray(rotation, dtype=np.float64)
        if r.shape != (3, 3) or not np.allclose(np.abs(r).sum(axis=0), 1.0) or not np.allclose(np.abs(r).sum(axis=1), 1.0):
            raise MeshError(f"{self.name}: rotation must be a signed permutation matrix (a quarter-turn pose), got {r.tolist()}")
        out = object.__new__(MeshContext)
        out.__dict__.update(self.__dict__)
        out.rotation = r @ self.rotation
        out.size = np.abs(r) @ self.size
        out._own = {}
        return out

    # ---- shared pieces -------------------------------------------------
    def _base_samples(self):
        if "samples" not in self._shared:
            self._shared["samples"] = sample_surface(self.vertices, self.faces, self._samples_n, seed=self._seed)[0]
        return self._shared["samples"]

    def _base_normalised(self, stretch):
        key = ("norm", float(stretch))
        if key not in self._shared:
            self._shared[key] = normalise(self.vertices, stretch)
        return self._shared[key]

    def samples(self, stretch: float):
        """Surface samples in the normalised frame of this pose, ``(samples, 3)``."""
        key = ("samples", float(stretch))
        if key not in self._own:
            _, centre, scale = self._base_normalised(stretch)
            p = (self._base_samples() - centre) * scale
            self._own[key] = p @ self.rotation.T
        return self._own[key]

    def views(self, stretch: float, cameras: str, resolution: int):
        """Depth views of this pose, ``(k, resolution, resolution)``."""
        key = ("views", float(stretch), cameras, int(resolution))
        if key not in self._own:
            skey = ("scene", float(stretch))
            if skey not in self._shared:
                vn, _, _ = self._base_normalised(stretch)
                self._shared[skey] = RayScene(vn, self.faces)
            rot = None if np.allclose(self.rotation, np.eye(3)) else self.rotation
            self._own[key] = depth_views(cameras=_CAMERAS[cameras], resolution=resolution, rotation=rot,
                                         scene=self._shared[skey])
        return self._own[key]

    def faces_geometry(self):
        """Unit normals, areas and heights above the floor of the faces in this pose (metres)."""
        if "faces" not in self._own:
            if "faces" not in self._shared:
                self._shared["faces"] = face_normals(self.vertices, self.faces)
            normals, areas, centroids = self._shared["faces"]
            v = self.vertices @ self.rotation.T
            heights = centroids @ self.rotation.T[:, 1] - v[:, 1].min()
            self._own["faces"] = (normals @ self.rotation.T, areas, heights)
        return self._own["faces"]


# ---- blocks: (context, **params) -> 1-D float64 ------------------------------

def _proportions(ctx):
    s = ctx.size
    return s / np.linalg.norm(s)


def _log_size(ctx, floor=1e-3):
    return np.log(np.maximum(ctx.size, floor))


def _d2(ctx, pairs=32768, bins=8):
    return np.sqrt(upright_d2(ctx.samples(0.0), pairs=pairs, bins=bins, seed=ctx._seed))


def _depth_dct(ctx, stretch=1.0, cameras="13", resolution=32, keep=8):
    return dct_features(ctx.views(stretch, cameras, resolution), keep=keep)


def _depth_hog(ctx, stretch=0.5, cameras="13", resolution=32, cell=8, bins=8):
    return hog_features(ctx.views(stretch, cameras, resolution), cell=cell, bins=bins)


def _depth_lbp(ctx, stretch=0.5, cameras="13", resolution=32, step=1, eps=0.02):
    return lbp_features(ctx.views(stretch, cameras, resolution), step=step, eps=eps)


def _view_stats(ctx, stretch=0.0, cameras="13", resolution=32):
    return view_statistics(ctx.views(stretch, cameras, resolution))


def _occupancy(ctx, resolution=16):
    return occupancy_grid(ctx.samples(1.0), resolution).astype(np.float64).reshape(-1)


def _distance_field(ctx, resolution=16, sigma=1.0, mirror=True):
    g = distance_field(ctx.samples(1.0), resolution, sigma)
    return (mirror_symmetrise(g) if mirror else g).reshape(-1)


def _normals(ctx):
    n, a, _ = ctx.faces_geometry()
    return np.sqrt(normal_histogram(n, a))


def _support(ctx, bins=25, top=2.5):
    n, a, h = ctx.faces_geometry()
    return np.sqrt(support_heights(n, a, h, footprint=ctx.size[0] * ctx.size[2], bins=bins, top=top))


#: Block name -> function of a :class:`MeshContext` and keyword parameters.
BLOCKS = {
    "proportions": _proportions,
    "log_size": _log_size,
    "d2": _d2,
    "depth_dct": _depth_dct,
    "depth_hog": _depth_hog,
    "depth_lbp": _depth_lbp,
    "view_stats": _view_stats,
    "occupancy": _occupancy,
    "distance_field": _distance_field,
    "normals": _normals,
    "support": _support,
}
