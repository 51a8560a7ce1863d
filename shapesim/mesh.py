"""Mesh input: coerce, validate, repair, and simplify above a face budget.

Every descriptor starts here. :func:`prepare_mesh` turns whatever the caller
has (``(n, 3)`` vertices and ``(m, 3)`` faces, or a ``trimesh.Trimesh``) into
clean ``float64`` / ``int64`` arrays, or raises :class:`~shapesim.errors.MeshError`
with a message naming the input, what was expected and what was found.

What is refused and what is repaired
------------------------------------
- **refused** (``MeshError``): vertices that are not ``(n, 3)``; faces that are
  not ``(m, 3)`` integers or index a missing vertex; an empty mesh (no vertices);
  a point cloud (vertices but no faces); NaN or infinite coordinates in a vertex
  that a face uses (a broken file: we do not guess where the point should be);
  a mesh whose faces all have zero area (a line or a point set); a mesh whose
  used vertices all coincide.
- **repaired, silently and always the same way**: faces of zero area
  (:data:`AREA_EPS` relative to the squared bounding-box diagonal) are dropped;
  vertices no face uses (even non-finite ones) are dropped and faces
  re-indexed. :class:`MeshReport` says how many of each when asked.

Simplification
--------------
A mesh above ``max_faces`` (default :data:`DEFAULT_MAX_FACES`) is simplified
with pymeshlab so that every model costs about the same: first vertex
clustering (fast, about 1 s for a million faces) with a cell size estimated
from the surface area, repeated with a coarser cell while still over budget,
then quadric edge collapse down to the budget when the clustered mesh is
still above it. The descriptors are coarse (32 x 32 views, 16^3 voxels), so
the clustering's loss of detail does not show in them.

Above :data:`PRE_CLUSTER_FACES` faces (a million-face scan or subdivided
model) the vertices are first merged in numpy on a grid of a quarter of
that first cell (:func:`cluster_vertices`), so that pymeshlab copies (some
200 bytes a face, twice over) a mesh a tenth the size: 1.35 M faces cost it
0.3 GB at the peak of a file's analysis. Smaller meshes go to pymeshlab as
they are, and come out as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import MeshError

__all__ = [
    "AREA_EPS",
    "DEFAULT_MAX_FACES",
    "MeshReport",
    "as_arrays",
    "check_mesh",
    "cluster_vertices",
    "face_areas",
    "simplify",
    "prepare_mesh",
]

#: A face is degenerate when its area is below ``AREA_EPS * diagonal**2``.
AREA_EPS = 1e-12
#: Meshes above this many faces are simplified before description.
DEFAULT_MAX_FACES = 100_000
#: Target of the clustering step, as a fraction of the face budget.
_CLUSTER_TARGET = 0.8
#: Meshes above this many faces (and above twice the budget) are merged on a grid in numpy before pymeshlab.
PRE_CLUSTER_FACES = 500_000
#: The cell of that merge, as a fraction of pymeshlab's first clustering cell.
_PRE_CELL = 0.25


@dataclass(frozen=True)
class MeshReport:
    """What :func:`check_mesh` and :func:`prepare_mesh` changed.

    Attributes
    ----------
    faces_in, faces_out : int
        Face counts before and after.
    degenerate_dropped : int
        Zero-area faces removed.
    unused_vertices_dropped : int
        Vertices no face used.
    simplified : bool
        True when the mesh was over the face budget and was simplified.
    """

    faces_in: int
    faces_out: int
    degenerate_dropped: int
    unused_vertices_dropped: int
    simplified: bool = False


def as_arrays(vertices, faces=None, name: str = "mesh"):
    """Vertices and faces as arrays, from arrays or from a ``trimesh.Trimesh``.

    Parameters
    ----------
    vertices : (n, 3) float or trimesh.Trimesh
        When a mesh-like object with ``vertices`` and ``faces`` attributes is
        given, ``faces`` must be None.
    faces : (m, 3) int, optional
    name : str
        Used in error messages.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    """
    if faces is None and hasattr(vertices, "vertices") and hasattr(vertices, "faces"):
        vertices, faces = vertices.vertices, vertices.faces
    if faces is None:
        v = np.asarray(vertices)
        count = len(v) if v.ndim >= 1 else 0
        raise MeshError(
            f"{name}: expected a triangle mesh (vertices and faces), got {count} points and no faces; "
            "a point cloud cannot be described (reconstruct a surface first)"
        )
    try:
        v = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"{name}: vertices must be an (n, 3) array of numbers ({exc})") from None
    f = np.asarray(faces)
    if v.size == 0:
        raise MeshError(f"{name}: mesh is empty (0 vertices, {len(f) if f.ndim else 0} faces)")
    if v.ndim != 2 or v.shape[1] != 3:
        raise MeshError(f"{name}: vertices must have shape (n, 3), got {v.shape}")
    if f.size == 0:
        raise MeshError(
            f"{name}: mesh has {len(v)} vertices but no faces: a point cloud cannot be described "
            "(reconstruct a surface first)"
        )
    if f.ndim != 2 or f.shape[1] != 3:
        raise MeshError(f"{name}: faces must have shape (m, 3) (triangles), got {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        if not (np.issubdtype(f.dtype, np.floating) and np.isfinite(f).all() and (f == np.round(f)).all()):
            raise MeshError(f"{name}: faces must hold integer vertex indices, got dtype {f.dtype}")
    f = f.astype(np.int64)
    if f.min() < 0 or f.max() >= len(v):
        raise MeshError(f"{name}: face indices must lie in [0, {len(v) - 1}], found [{f.min()}, {f.max()}]")
    return v, f


def face_areas(vertices, faces):
    """Area of each triangle.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    (m,) float64
    """
    tri = np.asarray(vertices, dtype=np.float64)[np.asarray(faces)]
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def check_mesh(vertices, faces=None, name: str = "mesh", report: bool = False):
    """Validate a mesh and apply the documented repairs (see the module docstring).

    Parameters
    ----------
    vertices : (n, 3) float or trimesh.Trimesh
    faces : (m, 3) int, optional
    name : str
        Used in error messages.
    report : bool
        Also return a :class:`MeshReport`.

    Returns
    -------
    vertices : (k, 3) float64
        Only vertices that faces use, all finite.
    faces : (p, 3) int64
        Faces of positive area, re-indexed.
    report : MeshReport
        Only when ``report`` is true.

    Raises
    ------
    MeshError
        Empty mesh, point cloud, bad shapes or indices, non-finite used
        vertices, all faces of zero area.
    """
    v, f = as_arrays(vertices, faces, name)
    used_mask = np.zeros(len(v), dtype=bool)
    used_mask[f.ravel()] = True
    used = np.flatnonzero(used_mask)
    bad = ~np.isfinite(v[used]).all(axis=1)
    if bad.any():
        raise MeshError(
            f"{name}: {int(bad.sum())} of the {len(used)} vertices used by faces hold NaN or infinite "
            f"coordinates (first: vertex {int(used[np.argmax(bad)])}); expected finite numbers"
        )
    lo, hi = v[used].min(axis=0), v[used].max(axis=0)
    diag2 = float(np.sum((hi - lo) ** 2))
    if diag2 == 0.0:
        raise MeshError(f"{name}: all {len(used)} used vertices coincide at {lo.tolist()}; expected a surface")
    area = face_areas(v, f)
    keep = area > AREA_EPS * diag2
    if not keep.any():
        raise MeshError(
            f"{name}: all {len(f)} faces have zero area (collinear or repeated vertices); "
            "expected at least one triangle with positive area (a line or point set is not a surface)"
        )
    f_kept = f[keep]
    used_mask = np.zeros(len(v), dtype=bool)
    used_mask[f_kept.ravel()] = True
    new_index = np.cumsum(used_mask) - 1
    used = np.flatnonzero(used_mask)
    v_out = v[used]
    f_out = new_index[f_kept].astype(np.int64)
    if not report:
        return v_out, f_out
    rep = MeshReport(
        faces_in=len(f),
        faces_out=len(f_out),
        degenerate_dropped=int((~keep).sum()),
        unused_vertices_dropped=len(v) - len(used),
    )
    return v_out, f_out, rep


def cluster_vertices(vertices, faces, cell: float):
    """Vertex clustering on a grid of cubes of side ``cell`` (numpy, as pymeshlab's first step does).

    The vertices in each cube become one, at the mean of the face corners in
    it (pymeshlab's placement); faces with two corners in one cube are
    dropped, faces repeated with the same orientation kept once, and cubes no
    face is left in dropped.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    cell : float
        Side of the cubes, positive.

    Returns
    -------
    vertices : (k, 3) float64
    faces : (p, 3) int64
    """
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    cell = max(float(cell), 1e-5 * float(np.linalg.norm(hi - lo)))  # at most 1e5 cubes a side: the key fits in int64
    q = np.floor((vertices - lo) / cell).astype(np.int64)
    dims = q.max(axis=0) + 1
    _, cube = np.unique((q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2], return_inverse=True)
    del q
    corners = cube.reshape(-1)[faces]  # (m, 3)
    flat = corners.reshape(-1)
    count = np.maximum(np.bincount(flat), 1)
    v = np.stack([np.bincount(flat, weights=vertices[:, j][faces].reshape(-1)) / count for j in range(3)], axis=1)
    del flat, count
    keep = (corners[:, 0] != corners[:, 1]) & (corners[:, 1] != corners[:, 2]) & (corners[:, 2] != corners[:, 0])
    f = corners[keep]
    del corners, keep
    first = np.argmin(f, axis=1)[:, None]  # each face from its lowest corner, its orientation kept
    f = np.unique(np.take_along_axis(f, (first + np.arange(3)) % 3, axis=1), axis=0)
    used = np.zeros(len(v), dtype=bool)
    used[f.reshape(-1)] = True
    return v[used], (np.cumsum(used) - 1)[f]


def _from_meshset(ms):
    m = ms.current_mesh()
    return np.asarray(m.vertex_matrix(), dtype=np.float64), np.asarray(m.face_matrix(), dtype=np.int64)


#: faces above which :func:`simplify` estimates the surface area from a regular sample of this many
AREA_SAMPLE = 100_000


def simplify(vertices, faces, max_faces: int = DEFAULT_MAX_FACES, name: str = "mesh"):
    """Simplify a mesh to at most ``max_faces`` triangles (pymeshlab).

    Vertex clustering first (fast), then quadric edge collapse to reach the
    budget exactly when clustering alone did not. A mesh above
    :data:`PRE_CLUSTER_FACES` faces is first merged on a grid a quarter of
    the first clustering cell (:func:`cluster_vertices`), so that pymeshlab
    copies a fraction of it. A mesh already within the budget is returned
    unchanged (the same arrays).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    max_faces : int
        The face budget, at least 4.
    name : str
        Used in error messages.

    Returns
    -------
    vertices : (k, 3) float64
    faces : (p, 3) int64
        ``p <= max_faces``.
    """
    if int(max_faces) < 4:
        raise MeshError(f"{name}: max_faces must be at least 4, got {max_faces}")
    max_faces = int(max_faces)
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if len(f) <= max_faces:
        return v, f
    import pymeshlab

    # the surface area only sets the first clustering cell (the loop below widens it until the budget is met),
    # so above AREA_SAMPLE faces it is estimated from every k-th face: on a 1.35 M-face mesh the full sum
    # took 0.8 s and 0.3 GB of temporaries, before pymeshlab holds its copy
    step = max(1, len(f) // AREA_SAMPLE)
    area = float(face_areas(v, f[::step]).sum()) * (len(f) / len(f[::step]))
    # a clustered closed surface keeps about 2 * area / cell**2 triangles
    cell = np.sqrt(2.0 * area / (_CLUSTER_TARGET * max_faces))
    cluster = len(f) > 2 * max_faces
    if cluster and len(f) > PRE_CLUSTER_FACES:
        v, f = cluster_vertices(v, f, _PRE_CELL * cell)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))  # pymeshlab's cell is a fraction of the diagonal it holds
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f.astype(np.int32)))
    if cluster:
        for _ in range(8):
            pct = float(np.clip(100.0 * cell / diag, 0.01, 50.0))
            ms.meshing_decimation_clustering(threshold=pymeshlab.PercentageValue(pct))
            if ms.current_mesh().face_number() <= 2 * max_faces:
                break
            cell *= 1.5
    if ms.current_mesh().face_number() > max_faces:
        ms.meshing_decimation_quadric_edge_collapse(targetfacenum=max_faces, preservenormal=True, autoclean=True)
    v2, f2 = _from_meshset(ms)
    if len(f2) > max_faces or len(f2) == 0:
        raise MeshError(f"{name}: simplification left {len(f2)} faces; expected between 1 and {max_faces}")
    return v2, f2


def prepare_mesh(vertices, faces=None, max_faces: int | None = DEFAULT_MAX_FACES, name: str = "mesh", report: bool = False):
    """:func:`check_mesh`, then :func:`simplify` above ``max_faces`` (None: never).

    Returns
    -------
    vertices : (k, 3) float64
    faces : (p, 3) int64
    report : MeshReport
        Only when ``report`` is true.
    """
    v, f, rep = check_mesh(vertices, faces, name=name, report=True)
    simplified = False
    if max_faces is not None and len(f) > max_faces:
        v, f = simplify(v, f, max_faces=max_faces, name=name)
        v, f = check_mesh(v, f, name=f"{name} (simplified)")
        simplified = True
    if not report:
        return v, f
    return v, f, MeshReport(rep.faces_in, len(f), rep.degenerate_dropped, rep.unused_vertices_dropped, simplified)
