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

- :func:`surface_cells`: the share of the surface area in each cell of a
  ``grid``^3 division of the bounding box, square-rooted; not a descriptor
  block, but the pose vote's second term (:func:`index.pose.recover_pose`):
  where the surface lies in the box tells a front from a back more often
  than the descriptor alone. :func:`turn_cells` gives the cells of the same
  mesh turned by a quarter-turn rotation without recomputing them.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["HORIZONTAL_COS", "icosphere_directions", "face_normals", "normal_histogram", "support_heights",
           "surface_cells", "turn_cells"]

#: A face counts as horizontal when the y part of its unit normal exceeds this.
HORIZONTAL_COS = 0.9


def icosphere_directions(subdivisions: int = 1):
    """``(k, 3) float64``: unit vertices of an icosphere (42 for one subdivision)."""
    import trimesh

    return np.asarray(trimesh.creation.icosphere(subdivisions=int(subdivisions)).vertices, dtype=np.float64)


@functools.cache
def _ico42() -> np.ndarray:
    """The 42 directions of :func:`icosphere_directions` ``(1)``, read-only, made on first use (trimesh is
    imported only by what describes a mesh)."""
    out = icosphere_directions(1)
    out.setflags(write=False)
    return out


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
    dirs = _ico42() if directions is None else np.asarray(directions, dtype=np.float64)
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


def surface_cells(vertices, faces, grid: int = 5) -> np.ndarray:
    """Where the surface lies in the bounding box: ``(grid**3,) float64``.

    Each face's area goes to the cell of a ``grid`` x ``grid`` x ``grid``
    division of the mesh's bounding box (stretched to it along each axis)
    that holds the face's centroid; the result is the square root of each
    cell's share of the total area (a Hellinger-style vector: its Euclidean
    distance compares shares), cells in C order of (x, y, z) cell indices.
    A mesh with no area gives zeros.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    grid : int
        Cells per axis, at least 1.
    """
    grid = int(grid)
    if grid < 1:
        raise ValueError(f"grid must be at least 1, got {grid}")
    v = np.asarray(vertices, dtype=np.float64)
    _, areas, centroids = face_normals(v, faces)
    lo, hi = v.min(axis=0), v.max(axis=0)
    ext = np.where(hi - lo > 0, hi - lo, 1.0)
    cell = np.clip(np.floor((centroids - lo) / ext * grid).astype(np.int64), 0, grid - 1)
    flat = (cell[:, 0] * grid + cell[:, 1]) * grid + cell[:, 2]
    share = np.bincount(flat, weights=areas, minlength=grid**3)
    total = share.sum()
    return np.sqrt(share / total) if total > 0 else share


def turn_cells(cells, rotation, grid: int = 5) -> np.ndarray:
    """:func:`surface_cells` of the mesh turned by ``rotation`` (vertices ``v @ rotation.T``), from the
    unturned mesh's cells: ``rotation`` must be a signed permutation (a quarter-turn pose), which
    maps the bounding box's cells onto each other.

    Parameters
    ----------
    cells : (grid**3,) float
    rotation : (3, 3) float
        Entries -1, 0, 1, one non-zero per row and column.
    grid : int

    Returns
    -------
    (grid**3,) float64
    """
    rot = np.rint(np.asarray(rotation, dtype=np.float64)).astype(int)
    if sorted(np.abs(rot).sum(axis=0).tolist()) != [1, 1, 1] or sorted(np.abs(rot).sum(axis=1).tolist()) != [1, 1, 1]:
        raise ValueError(f"rotation must be a signed permutation matrix, got {np.asarray(rotation).tolist()}")
    cube = np.asarray(cells, dtype=np.float64).reshape(grid, grid, grid)
    source = np.abs(rot).argmax(axis=1)  # new axis i is old axis source[i]
    out = np.transpose(cube, source)
    for axis in range(3):
        if rot[axis, source[axis]] < 0:
            out = np.flip(out, axis=axis)
    return np.ascontiguousarray(out).ravel()
