"""The asset record: one furniture model of a library, and how to get its mesh.

Canonical asset frame (every mesh furnish hands out is in it)
-------------------------------------------------------------
Metres, right-handed, **y up**, the model's front facing **+z**, the
footprint's bounding box centred on x = z = 0 and the bottom at y = 0. The
asset's ``size`` is its extent in that frame: ``(width along x, height along y,
depth along z)``.

An :class:`Asset` holds only plain data (strings, floats, a :class:`MeshRef`),
so it can be stored in the index catalogue and rebuilt from it.
"""

from __future__ import annotations

import hashlib
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import AssetError

__all__ = ["MeshRef", "Asset", "canonical_transform", "canonical_affine", "mesh_content_sha"]


@dataclass(frozen=True)
class MeshRef:
    """Where a mesh lives and how to bring it into the canonical frame.

    Attributes
    ----------
    path : str
        A mesh file, or the zip archive holding it when ``member`` is set.
    member : str or None
        Member name inside the archive at ``path``.
    file_type : str
        ``"obj"``, ``"glb"``, ``"gltf"``, ``"ply"``, ``"stl"``, ``"off"``.
    rotation : tuple of 9 float
        Row-major 3x3 matrix applied to the centred raw vertices (Sweet Home 3D
        ``modelRotation``; an up/front fix for imported files).
    unit : float
        Metres per raw unit, used when ``fit_size`` is None.
    fit_size : tuple of 3 float or None
        When set, the rotated mesh is scaled per axis to exactly this
        ``(width, height, depth)`` in metres (Sweet Home 3D catalogues give the
        real size and the model is stretched to it).
    mirrored : bool
        Negate x (and flip the winding), as Sweet Home 3D's ``modelMirrored``.
    """

    path: str
    member: str | None = None
    file_type: str = "obj"
    rotation: tuple = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    unit: float = 1.0
    fit_size: tuple | None = None
    mirrored: bool = False

    def load_raw(self):
        """The mesh as stored, as a ``trimesh.Trimesh`` (no transform)."""
        from .meshio import load_mesh_bytes, load_mesh_file, read_member

        if self.member is None:
            return load_mesh_file(self.path, file_type=self.file_type)
        data, resolver = read_member(self.path, self.member)
        return load_mesh_bytes(data, self.file_type, resolver=resolver, name=f"{self.path}!{self.member}")

    def load(self):
        """The mesh in the canonical asset frame, as a ``trimesh.Trimesh``."""
        mesh = self.load_raw()
        vertices, faces = canonical_transform(
            np.asarray(mesh.vertices, dtype=np.float64),
            np.asarray(mesh.faces, dtype=np.int64),
            rotation=np.asarray(self.rotation, dtype=np.float64).reshape(3, 3),
            unit=self.unit,
            fit_size=self.fit_size,
            mirrored=self.mirrored,
            name=self.member or self.path,
        )
        import trimesh

        return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def canonical_transform(vertices, faces, rotation=None, unit=1.0, fit_size=None, mirrored=False, name="mesh"):
    """Bring raw vertices into the canonical asset frame.

    The Sweet Home 3D placement chain: centre the bounding box of the vertices
    that faces use, rotate, then either scale each axis to ``fit_size`` or
    multiply by ``unit``; mirror x if asked; finally put the bottom at y = 0
    with the footprint centred.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    rotation : (3, 3) float, optional
    unit : float
    fit_size : (3,) float, optional
        ``(width, height, depth)`` in metres.
    mirrored : bool
    name : str
        Used in error messages.

    Returns
    -------
    vertices : (k, 3) float64
        Only the used vertices, in the canonical frame.
    faces : (m, 3) int64
        Re-indexed faces (winding flipped when mirrored).
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise AssetError(f"{name}: vertices must be (n, 3), got {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise AssetError(f"{name}: faces must be a non-empty (m, 3) array, got {faces.shape}")
    flat = faces.ravel()
    if flat.min() < 0 or flat.max() >= len(vertices):
        raise AssetError(f"{name}: face indices out of range for {len(vertices)} vertices")
    # the used vertices in index order and the faces re-indexed to them (np.unique's answer, in linear time)
    mask = np.zeros(len(vertices), dtype=bool)
    mask[flat] = True
    if mask.all():
        v, f = vertices, faces.copy()
    else:
        v = vertices[mask]
        f = (np.cumsum(mask) - 1)[faces].astype(np.int64)
    if not np.isfinite(v).all():
        raise AssetError(f"{name}: vertices hold NaN or infinite values")
    lo, hi = v.min(axis=0), v.max(axis=0)
    v = v - (lo + hi) / 2.0
    if rotation is not None:
        v = v @ np.asarray(rotation, dtype=np.float64).T
    if fit_size is not None:
        ext = v.max(axis=0) - v.min(axis=0)
        target = np.asarray(fit_size, dtype=np.float64)
        scale = np.where(ext > 1e-12, target / np.where(ext > 1e-12, ext, 1.0), 1.0)
        v = v * scale
    else:
        v = v * float(unit)
    if mirrored:
        v[:, 0] = -v[:, 0]
        f = f[:, ::-1].copy()
    lo, hi = v.min(axis=0), v.max(axis=0)
    v = v - np.array([(lo[0] + hi[0]) / 2.0, lo[1], (lo[2] + hi[2]) / 2.0])
    return v, f


def canonical_affine(vertices, faces, rotation=None, unit=1.0, fit_size=None, mirrored=False, name="mesh") -> np.ndarray:
    """The ``(4, 4)`` matrix that :func:`canonical_transform` applies to the vertices the faces use
    (``v' = M[:3, :3] @ v + M[:3, 3]``), for data that travels with the vertices (texture
    coordinates, normals, a model's parts): apply it to every part of a model read in pieces.
    The winding flips when ``mirrored``, as there.

    Raises
    ------
    AssetError
        As :func:`canonical_transform`.
    """
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise AssetError(f"{name}: expected (n, 3) vertices and a non-empty (m, 3) array of faces, got {v.shape} and {f.shape}")
    if f.min() < 0 or f.max() >= len(v):
        raise AssetError(f"{name}: face indices out of range for {len(v)} vertices")
    used = v[np.unique(f.ravel())]
    if not np.isfinite(used).all():
        raise AssetError(f"{name}: vertices hold NaN or infinite values")
    centre = (used.min(axis=0) + used.max(axis=0)) / 2.0
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64).reshape(3, 3)
    turned = (used - centre) @ rot.T
    if fit_size is not None:
        ext = turned.max(axis=0) - turned.min(axis=0)
        scale = np.where(ext > 1e-12, np.asarray(fit_size, dtype=np.float64) / np.where(ext > 1e-12, ext, 1.0), 1.0)
    else:
        scale = np.full(3, float(unit))
    if mirrored:
        scale = scale * np.array([-1.0, 1.0, 1.0])
    linear = np.diag(scale) @ rot
    placed = (used - centre) @ linear.T
    lo, hi = placed.min(axis=0), placed.max(axis=0)
    shift = np.array([(lo[0] + hi[0]) / 2.0, lo[1], (lo[2] + hi[2]) / 2.0])
    out = np.eye(4)
    out[:3, :3] = linear
    out[:3, 3] = -linear @ centre - shift
    return out


@dataclass
class Asset:
    """One furniture model of a library.

    Attributes
    ----------
    id : str
        Unique key: the catalogue id for Sweet Home 3D (``eTeks#chair``), else
        ``library#stem`` for imported files.
    name : str
    category : str
        Library category (``Bedroom``, ``Living room``...), lower-cased label
        where the source has a class instead.
    source : str
        Library name (``sweethome3d-default``, ``Scopia``, a folder name...).
    licence : str
    size : (3,) float
        ``(width, height, depth)`` in metres in the canonical frame.
    mesh : MeshRef or None
        How to load the mesh; None for sources without meshes (AI2-THOR).
    creator : str
    tags : tuple of str
    door_or_window : bool
    elevation : float
        Default height above the floor of the model's bottom, metres.
    extra : dict
        Source-specific fields kept for provenance (str -> str).
    """

    id: str
    name: str
    category: str
    source: str
    licence: str
    size: np.ndarray
    mesh: MeshRef | None = None
    creator: str = ""
    tags: tuple = ()
    door_or_window: bool = False
    elevation: float = 0.0
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        size = np.asarray(self.size, dtype=np.float64).reshape(-1)
        if size.shape != (3,) or not np.isfinite(size).all() or (size <= 0).any():
            raise AssetError(f"asset {self.id!r}: size must be 3 positive metres (w, h, d), got {self.size!r}")
        self.size = size

    def load_mesh(self):
        """The mesh in the canonical asset frame (``trimesh.Trimesh``)."""
        if self.mesh is None:
            raise AssetError(f"asset {self.id!r} from {self.source!r} has no mesh")
        return self.mesh.load()


def mesh_content_sha(asset: Asset) -> str | None:
    """sha256 of the bytes the asset's mesh is read from (None without a mesh)."""
    ref = asset.mesh
    if ref is None:
        return None
    h = hashlib.sha256()
    if ref.member is None:
        with open(ref.path, "rb") as fh:  # in blocks: a huge file is never all in memory
            for block in iter(lambda: fh.read(1 << 22), b""):
                h.update(block)
    else:
        from .meshio import open_zip

        h.update(open_zip(str(ref.path)).read(ref.member))
    # the same bytes with another pose or size are another asset
    h.update(json.dumps([ref.rotation, ref.unit, ref.fit_size, ref.mirrored]).encode())
    return h.hexdigest()
