"""Statistics of the surface itself: normal orientations and support heights.

- :func:`normal_histogram` (an extended Gaussian image): the share of the
  surface area whose normal is nearest each of 42 directions (icosphere
  vertices). Normals are folded (``n`` and ``-n`` count alike) because
  catalogue meshes often have inconsistent winding. Boxy furniture puts its
  area on 3 axes; plants and upholstery spread it.
- :func:`support_heights`: the area of near-horizontal faces
  (``|n_y| >`` :data:`HORIZONTAL_COS`) per 10 cm height band from the floor
  up to 2.5 m, divided by the footprint area. This one is **metric**: it is
  computed on the mesh at its real size, bottom at y = 0, so a seat at 45 cm,
  a table top at 75 cm and a bed at 50 cm fall in different bands.

Both are square-rooted by the descriptor (a Hellinger-style distance).
"""

from __future__ import annotations

import numpy as np

__all__ = ["HORIZONTAL_COS", "icosphere_directions", "face_normals", "normal_histogram", "support_heights"]

#: A face counts as horizontal when the y part of its unit normal exceeds this.
HORIZONTAL_COS = 0.9


def icosphere_directions(subdivisions: int = 1):
    """``(k, 3) float64``: unit vertices of an icosphere (42 for one subdivision)."""
    import trimesh

    return np.asarray(trimesh.creation.icosphere(subdivisions=int(subdivisions)).vertices, dtype=np.float64)


_ICO42 = icosphere_directions(1)
_ICO42.setflags(write=False)


def face_normals(vertices, faces):
    """Unit normals, areas and centroids of the faces.

    Returns
    -------
    normals : (m, 3) float64
    areas : (m,) float64
    centroids : (m, 3) float64
    """
    tri = np.asarray(vertices, dtype=np.float64)[np.asarray(faces)]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1)
    areas = 0.5 * length
    normals = np.divide(n, length[:, None], out=np.zeros_like(n), where=length[:, None] > 0)
    return normals, areas, tri.mean(axis=1)


def normal_histogram(normals, areas, directions=None):
    """Share of the area per direction bin (folded normals).

    Parameters
    ----------
    normals : (m, 3) float
    areas : (m,) float
    directions : (k, 3) float, optional
        Default: the 42 icosphere directions.

    Returns
    -------
    (k,) float64
        Sums to 1.
    """
    dirs = _ICO42 if directions is None else np.asarray(directions, dtype=np.float64)
    # einsum, not a BLAS product: tiny matrices, and BLAS threads only get in the way here
    b = np.abs(np.einsum("ij,kj->ik", np.asarray(normals, dtype=np.float64), dirs)).argmax(axis=1)
    hist = np.bincount(b, weights=np.asarray(areas, dtype=np.float64), minlength=len(dirs))
    total = hist.sum()
    return hist / total if total > 0 else hist


def support_heights(normals, areas, heights, footprint: float, bins: int = 25, top: float = 2.5):
    """Horizontal area per height band, divided by the footprint area.

    Parameters
    ----------
    normals : (m, 3) float
    areas : (m,) float
    heights : (m,) float
        Face heights above the floor (metres).
    footprint : float
        Width x depth of the box (square metres).
    bins : int
    top : float
        Upper edge of the last band (metres); higher faces count in it.

    Returns
    -------
    (bins,) float64
    """
    n = np.asarray(normals, dtype=np.float64)
    flat = np.abs(n[:, 1]) > HORIZONTAL_COS
    h = np.clip(np.asarray(heights, dtype=np.float64)[flat], 0.0, top * (1 - 1e-9))
    hist, _ = np.histogram(h, bins=int(bins), range=(0.0, float(top)), weights=np.asarray(areas)[flat])
    return hist / max(float(footprint), 1e-6)
