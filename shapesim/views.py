"""Orthographic depth views of a normalised mesh, and features of each view.

Cameras
-------
A camera sits at a unit direction ``c`` from the centre and looks along
``-c``. :data:`CAMERAS_26` are the 26 directions towards the faces, edges and
corners of the cube; :data:`CAMERAS_13` keep one of each opposite pair, the
one that looks from above, else from the front, else from the right (the
sides that show most of a piece of furniture standing on the floor against a
wall). Each image's "up" is world +y projected onto the image plane (world
-z for the cameras straight above or below), its "right" completes a
right-handed frame, so a chair seen from the front stands upright in its
image.

Images
------
The mesh must already be in ``[-1, 1]^3`` (see :func:`shapesim.frame.normalise`).
The image window is the cube's outline in that view (its half-width is the
cube's support along the image axes), sampled at ``resolution^2`` pixel
centres. A pixel holds ``1`` where its ray meets the cube's nearest point,
falling linearly to ``0`` at the cube's farthest point, and ``0`` where the ray
misses the mesh. Rays are cast with open3d's ``RaycastingScene`` (a BVH; one
scene serves any number of cameras and rotations).

Features
--------
:func:`dct_features` (low-frequency 2-D DCT coefficients of each image, the
classic depth-buffer descriptor), :func:`hog_features` (histograms of
oriented depth gradients on a grid of cells, square-rooted and L2-normalised
per view: robust to small shifts and to how deep a part is),
:func:`lbp_features` (per view, the histogram of 4-neighbour local depth
patterns: which of a pixel's up, down, left and right neighbours stand
nearer than it by more than a step; a local texture summary of slats, bars,
drawers and edges that the coarse gradient cells average away) and
:func:`view_statistics` (per view: fraction of pixels covered and mean depth
of the covered ones).
"""

from __future__ import annotations

import itertools

import numpy as np

from .errors import MeshError

__all__ = [
    "CAMERAS_26",
    "CAMERAS_13",
    "camera_frames",
    "RayScene",
    "depth_views",
    "dct_features",
    "hog_features",
    "lbp_features",
    "view_statistics",
]


def _cameras_26():
    dirs = [np.array(p, dtype=np.float64) for p in itertools.product((-1, 0, 1), repeat=3) if any(p)]
    return np.stack([d / np.linalg.norm(d) for d in dirs])


def _keep_13(c):
    x, y, z = np.round(c, 9)
    return y > 0 or (y == 0 and z > 0) or (y == 0 and z == 0 and x > 0)


CAMERAS_26 = _cameras_26()
CAMERAS_26.setflags(write=False)
CAMERAS_13 = np.stack([c for c in CAMERAS_26 if _keep_13(c)])
CAMERAS_13.setflags(write=False)


def camera_frames(cameras):
    """Image axes of each camera.

    Parameters
    ----------
    cameras : (k, 3) float
        Unit directions from the centre to the cameras.

    Returns
    -------
    (k, 3, 3) float64
        Rows ``right``, ``up``, ``view`` (``view = -camera``: the ray direction).
    """
    cams = np.asarray(cameras, dtype=np.float64).reshape(-1, 3)
    out = np.empty((len(cams), 3, 3))
    for i, c in enumerate(cams):
        view = -c / np.linalg.norm(c)
        up = np.array([0.0, 1.0, 0.0])
        if abs(view @ up) > 0.999:
            up = np.array([0.0, 0.0, -1.0]) if view[1] < 0 else np.array([0.0, 0.0, 1.0])
        up = up - (up @ view) * view
        up /= np.linalg.norm(up)
        right = np.cross(up, -view)  # right-handed: right x up = towards the camera
        out[i] = (right, up, view)
    return out


class RayScene:
    """One mesh in an open3d ``RaycastingScene``, ready for depth views.

    Parameters
    ----------
    vertices : (n, 3) float
        Normalised into ``[-1, 1]^3``.
    faces : (m, 3) int
    """

    def __init__(self, vertices, faces):
        try:
            import open3d as o3d
        except ImportError as exc:  # open3d needs the system library libusb-1.0
            raise ImportError(
                f"shapesim.views needs open3d (pip install open3d-cpu) and its system libraries "
                f"(Debian: apt-get install libusb-1.0-0); import failed: {exc}"
            ) from exc
        self._o3d = o3d
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(
            o3d.core.Tensor(np.ascontiguousarray(vertices, dtype=np.float32)),
            o3d.core.Tensor(np.ascontiguousarray(faces, dtype=np.uint32)),
        )

    def cast(self, rays):
        """Distances to the first hit, ``inf`` for a miss.

        Parameters
        ----------
        rays : (r, 6) float
            Origin and unit direction of each ray.

        Returns
        -------
        (r,) float64
        """
        rays = np.ascontiguousarray(rays, dtype=np.float32)
        ans = self.scene.cast_rays(self._o3d.core.Tensor(rays))
        return ans["t_hit"].numpy().astype(np.float64)


def _rays(cameras, resolution, rotation=None):
    """Rays of every pixel of every camera, and the depth normalisers."""
    frames = camera_frames(cameras)
    k = len(frames)
    right, up, view = frames[:, 0], frames[:, 1], frames[:, 2]
    half = np.maximum(np.abs(right).sum(axis=1), np.abs(up).sum(axis=1))  # cube outline in the image
    depth_half = np.abs(view).sum(axis=1)  # cube support along the view direction
    g = (np.arange(resolution) + 0.5) / resolution * 2.0 - 1.0
    u = np.tile(g, resolution)  # column: left to right
    w = np.repeat(g[::-1], resolution)  # row: top to bottom
    start = 4.0  # camera plane distance from the centre (outside the cube)
    origins = (
        -start * view[:, None, :]
        + (half[:, None, None] * u[None, :, None]) * right[:, None, :]
        + (half[:, None, None] * w[None, :, None]) * up[:, None, :]
    )
    dirs = np.broadcast_to(view[:, None, :], origins.shape)
    if rotation is not None:
        # the rotated mesh R v, seen by a fixed camera, is the mesh seen by the camera turned by R^T
        rot = np.asarray(rotation, dtype=np.float64)
        origins = origins @ rot
        dirs = dirs @ rot
    rays = np.concatenate([origins, dirs], axis=2).reshape(-1, 6)
    return rays, k, start, depth_half


def depth_views(vertices=None, faces=None, cameras=CAMERAS_13, resolution: int = 32, rotation=None, scene=None):
    """Depth images of a normalised mesh (see the module docstring).

    Parameters
    ----------
    vertices : (n, 3) float, optional
        In ``[-1, 1]^3``; not needed when ``scene`` is given.
    faces : (m, 3) int, optional
    cameras : (k, 3) float
    resolution : int
    rotation : (3, 3) float, optional
        Render the mesh turned by this rotation (``p -> p @ R.T``) without
        rebuilding the scene.
    scene : RayScene, optional
        Reuse a scene already built for this mesh.

    Returns
    -------
    (k, resolution, resolution) float32
        1 at the cube's nearest point, 0 at its farthest or where nothing is hit.
    """
    if int(resolution) < 2:
        raise MeshError(f"depth_views: resolution must be at least 2, got {resolution}")
    if scene is None:
        if vertices is None or faces is None:
            raise MeshError("depth_views: give vertices and faces, or a RayScene")
        scene = RayScene(vertices, faces)
    rays, k, start, depth_half = _rays(cameras, int(resolution), rotation)
    t = scene.cast(rays).reshape(k, -1)
    near = start - depth_half[:, None]
    depth = 1.0 - (t - near) / (2.0 * depth_half[:, None])
    depth = np.where(np.isfinite(t), np.clip(depth, 0.0, 1.0), 0.0)
    return depth.reshape(k, int(resolution), int(resolution)).astype(np.float32)


def dct_features(images, keep: int = 8):
    """Low-frequency 2-D DCT-II coefficients (orthonormal) of each image.

    Parameters
    ----------
    images : (k, r, r) float
    keep : int
        The ``keep x keep`` lowest frequencies are kept.

    Returns
    -------
    (k * keep * keep,) float64
    """
    from scipy.fft import dctn

    imgs = np.asarray(images, dtype=np.float64)
    coeffs = dctn(imgs, axes=(1, 2), norm="ortho")[:, :keep, :keep]
    return coeffs.reshape(-1)


def hog_features(images, cell: int = 8, bins: int = 8):
    """Histograms of oriented depth gradients, per cell, per view.

    Unsigned orientations in ``bins`` sectors of ``[0, pi)``, votes weighted by
    the gradient magnitude, summed over ``cell x cell`` pixel cells; then the
    square root of each histogram entry and an L2 normalisation per view (an
    empty view stays all zero).

    Parameters
    ----------
    images : (k, r, r) float
        ``r`` must be a multiple of ``cell``.
    cell, bins : int

    Returns
    -------
    (k * (r // cell)**2 * bins,) float64
    """
    imgs = np.asarray(images, dtype=np.float64)
    k, r, r2 = imgs.shape
    if r != r2 or r % cell:
        raise MeshError(f"hog_features: images must be square with a side that is a multiple of {cell}, got {imgs.shape}")
    gy, gx = np.gradient(imgs, axis=(1, 2))
    mag = np.hypot(gx, gy)
    ang = np.mod(np.arctan2(gy, gx), np.pi)
    b = np.minimum((ang * (bins / np.pi)).astype(np.int64), bins - 1)
    c = r // cell
    cell_of = (np.arange(r) // cell)
    idx = ((np.arange(k)[:, None, None] * c + cell_of[None, :, None]) * c + cell_of[None, None, :]) * bins + b
    hist = np.bincount(idx.ravel(), weights=mag.ravel(), minlength=k * c * c * bins).reshape(k, -1)
    hist = np.sqrt(hist)
    norm = np.linalg.norm(hist, axis=1, keepdims=True)
    hist = np.divide(hist, norm, out=np.zeros_like(hist), where=norm > 1e-12)
    return hist.reshape(-1)


def lbp_features(images, step: int = 1, eps: float = 0.02):
    """Histograms of 4-neighbour local depth patterns, one per view.

    For each pixel at least ``step`` pixels from the border, a 4-bit code: bit
    0, 1, 2, 3 is set when the neighbour ``step`` pixels up, down, left, right
    is nearer (depth value higher) than the pixel by more than ``eps``. The
    codes of the pixels where the pixel or one of those neighbours is covered
    are counted in 16 bins, divided by their number and square-rooted (an
    empty view stays all zero).

    Parameters
    ----------
    images : (k, r, r) float
        Depth views (see :func:`depth_views`); ``r > 2 * step``.
    step : int
        Neighbour distance in pixels.
    eps : float
        Depth difference (in the views' units, the cube's depth) that counts.

    Returns
    -------
    (k * 16,) float64
        Per view, the square root of the share of each code (codes 0 to 15).
    """
    imgs = np.asarray(images, dtype=np.float64)
    s = int(step)
    if imgs.ndim != 3 or s < 1 or min(imgs.shape[1:]) <= 2 * s:
        raise MeshError(f"lbp_features: images must be (k, r, r) with r > 2 * step (step={step}), got {imgs.shape}")
    k = imgs.shape[0]
    centre = imgs[:, s:-s, s:-s]
    neighbours = (imgs[:, :-2 * s, s:-s], imgs[:, 2 * s:, s:-s], imgs[:, s:-s, :-2 * s], imgs[:, s:-s, 2 * s:])
    code = np.zeros(centre.shape, dtype=np.int64)
    covered = centre > 0
    for bit, nb in enumerate(neighbours):
        code |= ((nb - centre) > float(eps)).astype(np.int64) << bit
        covered |= nb > 0
    idx = (np.arange(k)[:, None, None] * 16 + code)[covered]
    hist = np.bincount(idx, minlength=16 * k).reshape(k, 16).astype(np.float64)
    total = hist.sum(axis=1, keepdims=True)
    hist = np.divide(hist, total, out=np.zeros_like(hist), where=total > 0)
    return np.sqrt(hist).reshape(-1)


def view_statistics(images):
    """Per view: the covered fraction of the image and the mean depth where covered.

    Parameters
    ----------
    images : (k, r, r) float

    Returns
    -------
    (2 * k,) float64
        All fractions, then all mean depths.
    """
    imgs = np.asarray(images, dtype=np.float64)
    covered = imgs > 0
    count = covered.sum(axis=(1, 2))
    fill = count / float(imgs.shape[1] * imgs.shape[2])
    mean = np.where(count > 0, imgs.sum(axis=(1, 2)) / np.maximum(count, 1), 0.0)
    return np.concatenate([fill, mean])
