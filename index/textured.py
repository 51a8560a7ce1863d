"""A model as it looks: its mesh in parts, each with its material and texture, in the canonical frame.

The shape index and the arranger read geometry only (:mod:`index.meshio`); this
is the second, separate read of a model file for what shows its colours (a glTF
export, :mod:`synthesis.online.glb`). :func:`load_textured` reads a
:class:`~index.asset.MeshRef`'s file once per process (cached by the file, the
member and its version) and brings every part into the canonical frame with
the very transform the geometry gets (:func:`index.asset.canonical_affine`).

* An OBJ (in an archive or on disk) keeps its ``usemtl`` parts; their materials
  come from :func:`index.materials.obj_materials` (its MTL files, Sweet Home 3D's
  default materials for a model of an archive, textures found by file name) and
  its texture coordinates from the file. A material with a texture shows the
  texture as it is and a plain one its ``Kd`` colour, as Sweet Home 3D draws
  them (docs/design.md, "Textured glTF export").
* A glTF/GLB keeps its own materials (base colour, texture, alpha mode).
* A PLY, or an OBJ without materials, keeps its vertex colours; a STL, an OFF
  (or an OBJ part whose material is named nowhere) is drawn in
  :data:`~index.materials.PLAIN_RGB`.

Colours follow glTF: factors are linear (an MTL ``Kd`` is an sRGB colour, turned
linear by :func:`srgb_to_linear`), texture images sRGB.
"""

from __future__ import annotations

import io
import os
import re
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from .asset import MeshRef, canonical_affine
from .errors import ArchiveError, AssetError
from .materials import PLAIN_RGB, ObjMaterials, compose_mtl, obj_materials, sh3d_default_materials

__all__ = ["Texture", "Material", "Part", "TexturedModel", "load_textured", "srgb_to_linear", "linear_to_srgb",
           "texture_from_bytes", "plain_material"]

_MTL_NAME = "furnish-materials.mtl"
#: what trimesh's readers raise on a file they cannot parse
_READ_ERRORS = (ValueError, KeyError, IndexError, TypeError, AttributeError, UnicodeDecodeError, OSError,
                NotImplementedError, EOFError)


def srgb_to_linear(c):
    """sRGB colour values (0..1) -> linear (the glTF factors' space)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    """Linear colour values (0..1) -> sRGB."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)


@dataclass(frozen=True)
class Texture:
    """A texture image as a glTF file embeds it: ``data`` (PNG or JPEG bytes), ``mime``
    (``image/png`` or ``image/jpeg``), ``name`` (where it came from), ``has_alpha``
    (some texel is not opaque)."""

    data: bytes
    mime: str
    name: str = ""
    has_alpha: bool = False


@dataclass(frozen=True)
class Material:
    """A glTF metallic-roughness material.

    Attributes
    ----------
    name : str
    base_color : (4,) tuple of float
        Linear RGBA factor, 0..1 (multiplies the texture).
    texture : Texture or None
    roughness, metallic : float
    double_sided : bool
        Catalogue models' windings are not to be trusted: their parts are drawn from both sides.
    blend : bool
        Alpha blending (alpha below 1, or a texture with transparent texels).
    """

    name: str
    base_color: tuple = (1.0, 1.0, 1.0, 1.0)
    texture: Texture | None = None
    roughness: float = 0.9
    metallic: float = 0.0
    double_sided: bool = True
    blend: bool = False


def plain_material(name: str, srgb=PLAIN_RGB, double_sided: bool = True) -> Material:
    """A plain, matte material of the sRGB colour ``srgb`` (0..1)."""
    return Material(name, tuple(float(x) for x in srgb_to_linear(srgb)) + (1.0,), double_sided=double_sided)


@dataclass
class Part:
    """One part of a model: faces of one material.

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    material : Material
    uv : (n, 2) float64 or None
        Texture coordinates, OBJ convention (v up from the image's bottom).
    normals : (n, 3) float64 or None
        Unit vertex normals given by the file, None when it gives none.
    colors : (n, 4) uint8 or None
        sRGB vertex colours (a PLY's).
    """

    vertices: np.ndarray
    faces: np.ndarray
    material: Material
    uv: np.ndarray | None = None
    normals: np.ndarray | None = None
    colors: np.ndarray | None = None


@dataclass
class TexturedModel:
    """A model's parts in the canonical frame, and what could not be kept of its look (``notes``)."""

    parts: list
    notes: list = field(default_factory=list)

    @property
    def extent(self) -> np.ndarray:
        """``(3,)`` extent of all parts."""
        v = np.concatenate([p.vertices for p in self.parts])
        return v.max(axis=0) - v.min(axis=0)


def texture_from_bytes(data: bytes, name: str) -> Texture:
    """A :class:`Texture` of image file bytes: PNG and JPEG kept as they are, any other format PIL
    reads (GIF, BMP...) turned into PNG.

    Raises
    ------
    AssetError
        Not an image PIL can read, naming ``name``.
    """
    from PIL import Image

    try:
        img = Image.open(io.BytesIO(data))
        img.load()
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise AssetError(f"{name}: not a readable image ({exc})") from None
    has_alpha = img.mode in ("RGBA", "LA", "PA") or (img.mode == "P" and "transparency" in img.info)
    if has_alpha:
        alpha = np.asarray(img.convert("RGBA"))[..., 3]
        has_alpha = bool((alpha < 250).mean() > 0.001)
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return Texture(data, "image/png", name, has_alpha)
    if data[:3] == b"\xff\xd8\xff" and img.mode in ("RGB", "L"):
        return Texture(data, "image/jpeg", name, False)
    buf = io.BytesIO()
    img.convert("RGBA" if has_alpha else "RGB").save(buf, format="PNG")
    return Texture(buf.getvalue(), "image/png", name, has_alpha)


class _Resolver:
    """What trimesh's OBJ reader asks for: the composed MTL text, nothing else."""

    def __init__(self, mtl: str):
        self.mtl = mtl.encode()

    def get(self, name):
        if name != _MTL_NAME:
            raise OSError(f"{name}: not served")
        return self.mtl

    __getitem__ = get


def _obj_parts(text: str, found: ObjMaterials, read, name: str) -> tuple:
    """``(parts in the file's frame, notes)`` of OBJ ``text`` with its resolved materials;
    ``read(member) -> bytes`` reads a texture."""
    import trimesh

    # one MTL of its resolved materials, named by the first and only mtllib line the reader sees
    body = re.sub(r"^[ \t]*mtllib[^\n]*$|^[ \t]*#[^\n]*$", "", text, flags=re.M)
    body = f"mtllib {_MTL_NAME}\n{body}"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(io.BytesIO(body.encode()), file_type="obj", resolver=_Resolver(compose_mtl(found)),
                                  process=False, group_material=True)
    except _READ_ERRORS as exc:
        raise AssetError(f"{name}: could not be read as obj ({type(exc).__name__}: {exc})") from None
    geoms = list(loaded.geometry.values()) if isinstance(loaded, trimesh.Scene) else [loaded]
    notes = list(found.notes)
    textures: dict = {}
    for mat_name, member in found.textures.items():
        try:
            textures[mat_name] = texture_from_bytes(read(member), f"{name}: texture {member}")
        except (AssetError, ArchiveError, OSError) as exc:
            notes.append(f"{exc}; drawn in its colour")
    parts = []
    for g in geoms:
        if not isinstance(g, trimesh.Trimesh) or len(g.faces) == 0:
            continue
        mat = getattr(getattr(g.visual, "material", None), "name", None)
        mtl = found.materials.get(mat) if mat is not None else None
        uv = getattr(g.visual, "uv", None)
        colors = None
        if mtl is None and getattr(g.visual, "kind", None) == "vertex":  # an OBJ's "v x y z r g b"
            colors = np.asarray(g.visual.vertex_colors, dtype=np.uint8)
            material = plain_material("vertex colours", (1.0, 1.0, 1.0))
        elif mtl is None:
            material = plain_material("plain")
        elif mat in textures and uv is not None and len(uv) == len(g.vertices):
            tex = textures[mat]
            material = Material(mat, (1.0, 1.0, 1.0, mtl.alpha), tex, roughness=_roughness(mtl.shininess),
                                blend=mtl.alpha < 1.0 or tex.has_alpha)
        else:
            if mat in textures:
                notes.append(f"material {mat!r} has a texture but its faces no texture coordinates; drawn in its colour")
            material = Material(mat, tuple(float(x) for x in srgb_to_linear(mtl.kd)) + (mtl.alpha,),
                                roughness=_roughness(mtl.shininess), blend=mtl.alpha < 1.0)
        keep_uv = material.texture is not None
        parts.append(Part(np.asarray(g.vertices, dtype=np.float64), np.asarray(g.faces, dtype=np.int64), material,
                          uv=np.asarray(uv, dtype=np.float64) if keep_uv else None, normals=_file_normals(g), colors=colors))
    return parts, notes


def _roughness(ns: float) -> float:
    """A glTF roughness for an MTL specular exponent (0..1000): 0 is matte, 1000 a mirror."""
    return float(np.clip(1.0 - np.sqrt(ns / 1000.0), 0.05, 1.0))


def _file_normals(mesh):
    """The vertex normals the file gave (trimesh keeps them in its cache), else None."""
    n = mesh._cache.cache.get("vertex_normals") if hasattr(mesh, "_cache") else None
    if n is None or np.shape(n) != np.shape(mesh.vertices):
        return None
    return np.asarray(n, dtype=np.float64)


def _gltf_parts(loaded, name: str) -> tuple:
    """Parts of a trimesh Scene read from a glTF/GLB, PLY, STL or OFF file."""
    import trimesh
    from PIL import Image

    geoms = loaded.dump() if isinstance(loaded, trimesh.Scene) else [loaded]
    parts, notes = [], []
    for k, g in enumerate(geoms):
        if not isinstance(g, trimesh.Trimesh) or len(g.faces) == 0:
            continue
        vis, uv, colors, material = g.visual, None, None, plain_material("plain")
        mat = getattr(vis, "material", None)
        if mat is not None:
            pbr = mat.to_pbr() if hasattr(mat, "to_pbr") and not hasattr(mat, "baseColorTexture") else mat
            factor = np.asarray(pbr.baseColorFactor if pbr.baseColorFactor is not None else [255] * 4, dtype=np.float64) / 255.0
            tex = None
            img = getattr(pbr, "baseColorTexture", None)
            if isinstance(img, Image.Image) and getattr(vis, "uv", None) is not None:
                buf = io.BytesIO()
                jpeg = img.format == "JPEG" and img.mode in ("RGB", "L")
                img.save(buf, format="JPEG" if jpeg else "PNG", quality=95)
                tex = texture_from_bytes(buf.getvalue(), f"{name}: texture {k}")
                uv = np.asarray(vis.uv, dtype=np.float64)
            blend = (getattr(pbr, "alphaMode", None) or "OPAQUE") != "OPAQUE"
            material = Material(getattr(mat, "name", None) or f"material {k}", tuple(float(x) for x in factor), tex,
                                roughness=float(pbr.roughnessFactor) if pbr.roughnessFactor is not None else 0.9,
                                metallic=float(pbr.metallicFactor) if pbr.metallicFactor is not None else 0.0,
                                blend=blend)
        elif getattr(vis, "kind", None) == "vertex":
            colors = np.asarray(vis.vertex_colors, dtype=np.uint8)
            material = plain_material("vertex colours", (1.0, 1.0, 1.0))
        elif getattr(vis, "kind", None) == "face":
            notes.append(f"{name}: face colours are not kept; drawn plain")
        parts.append(Part(np.asarray(g.vertices, dtype=np.float64), np.asarray(g.faces, dtype=np.int64), material,
                          uv=uv, normals=_file_normals(g), colors=colors))
    return parts, notes


def _lines(data: bytes) -> str:
    """OBJ bytes as text with ``\n`` line ends (libraries ship files written on Windows and old Macs)."""
    return data.decode("utf-8", "replace").replace("\r\n", "\n").replace("\r", "\n")


def _version(path: str) -> tuple:
    try:
        st = os.stat(path)
    except OSError:
        raise AssetError(f"{path}: no such file") from None
    return st.st_mtime_ns, st.st_size


@lru_cache(maxsize=64)
def _raw(path: str, member: str | None, file_type: str, version: tuple) -> TexturedModel:
    """The model's parts as the file holds them (no transform); cached per file version."""
    import trimesh

    from .meshio import open_zip

    name = f"{path}!{member}" if member else path
    if file_type == "obj":
        if member is not None:
            archive = open_zip(path)
            text = _lines(archive.read(member))
            extra = []
            try:  # a Sweet Home 3D library: its reader's defaults stand behind the model's own MTL
                defaults = sh3d_default_materials()
            except (AssetError, ArchiveError) as exc:
                defaults = {}
                extra.append(f"Sweet Home 3D's default materials are not at hand ({exc})")
            found = obj_materials(text, archive, member, defaults)
            parts, notes = _obj_parts(text, found, archive.read, name)
            return TexturedModel(parts, extra + notes)
        folder = _DiskFolder(Path(path).parent)
        text = _lines(Path(path).read_bytes())
        found = obj_materials(text, folder, Path(path).name, None)
        parts, notes = _obj_parts(text, found, folder.read, name)
        return TexturedModel(parts, notes)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if member is not None:
                loaded = trimesh.load(io.BytesIO(open_zip(path).read(member)), file_type=file_type, process=False)
            else:
                loaded = trimesh.load(path, file_type=file_type, process=False)
    except _READ_ERRORS as exc:
        raise AssetError(f"{name}: could not be read as {file_type} ({type(exc).__name__}: {exc})") from None
    parts, notes = _gltf_parts(loaded, name)
    return TexturedModel(parts, notes)


class _DiskFolder:
    """The folder of an OBJ on disk, read as :func:`index.materials.obj_materials` reads an archive
    (members are paths relative to it; none may climb out of it)."""

    def __init__(self, root: Path):
        self.root = root.resolve()

    def _path(self, name: str) -> Path:
        p = (self.root / name).resolve()
        if self.root not in p.parents and p != self.root:
            raise ArchiveError(f"{name}: outside the model's folder {self.root}")
        return p

    def __contains__(self, name: str) -> bool:
        try:
            return self._path(name).is_file()
        except ArchiveError:
            return False

    def read(self, name: str) -> bytes:
        p = self._path(name)
        try:
            return p.read_bytes()
        except OSError as exc:
            raise ArchiveError(f"{p}: cannot be read ({exc.strerror})") from None


def load_textured(ref: MeshRef) -> TexturedModel:
    """The model of ``ref`` in parts with their materials, in the canonical frame (module docstring).

    Raises
    ------
    AssetError, ArchiveError
        The file cannot be read, or holds no faces (named).
    """
    version = _version(ref.path)
    raw = _raw(ref.path, ref.member, ref.file_type, version)
    name = f"{ref.path}!{ref.member}" if ref.member else ref.path
    if not raw.parts:
        raise AssetError(f"{name}: holds no triangle faces to draw")
    offsets = np.cumsum([0] + [len(p.vertices) for p in raw.parts])
    v = np.concatenate([p.vertices for p in raw.parts])
    f = np.concatenate([p.faces + o for p, o in zip(raw.parts, offsets)])
    m = canonical_affine(v, f, rotation=ref.rotation, unit=ref.unit, fit_size=ref.fit_size, mirrored=ref.mirrored, name=name)
    linear, shift = m[:3, :3], m[:3, 3]
    normal_map = np.linalg.inv(linear).T
    parts = []
    for p in raw.parts:
        normals = None
        if p.normals is not None:
            n = p.normals @ normal_map.T
            length = np.linalg.norm(n, axis=1)
            if np.isfinite(n).all() and (length > 1e-9).all():
                normals = n / length[:, None]
        faces = p.faces[:, ::-1].copy() if ref.mirrored else p.faces
        parts.append(Part(p.vertices @ linear.T + shift, faces, p.material, p.uv, normals, p.colors))
    return TexturedModel(parts, list(raw.notes))
