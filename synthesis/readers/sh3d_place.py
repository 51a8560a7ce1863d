"""The Sweet Home 3D placement chain: a piece's model, transformed as the program shows it.

For one piece (as Sweet Home 3D places it; docs/design.md, "Coordinates"):

1. load its OBJ (the ``model`` attribute: a member of the jar, or of the
   ``.sh3d`` file it came from) and keep only the vertices faces use;
2. centre their bounding box and apply the row-major 3x3 ``modelRotation``
   (the piece's own, else its catalogue entry's, else the identity);
3. scale each axis to the unit box and then to ``(width, height, depth)``:
   OBJ x becomes width, y (up) height, z plan depth;
4. ``modelMirrored`` negates x (and flips the winding);
5. roll and pitch: rotate about Z by ``-roll``, then about X by ``-pitch``,
   and re-centre (bottom at 0, footprint centred).

Steps 1-4 are :func:`index.asset.canonical_transform`. The result is in the
piece's **plan frame**, centimetres: x along its width axis, y up, z along its
depth axis (its front). Its axis-aligned extents must equal the file's
``widthInPlan``, ``heightInPlan``, ``depthInPlan`` (width/height/depth when
absent) to within :data:`PLAN_SIZE_TOL_CM`; :func:`piece_plan_size` computes
them and the tests check every piece of the 9 example homes.

:func:`piece_world_vertices` then applies the yaw and the position (the
conversion of :mod:`synthesis.readers.sh3d_home`) to give world metres.

Meshes are loaded once per (archive, model) and cached; cached arrays are
read-only.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from index.asset import canonical_transform
from index.errors import ArchiveError, AssetError
from index.javaprops import parse_properties
from index.meshio import MESH_SUFFIXES, load_mesh_bytes, open_zip

from ..errors import CorpusError
from ..room import PlacedObject
from .sh3d_home import PieceRecord, parse_piece

__all__ = [
    "CATALOGUE_MEMBER",
    "PLAN_SIZE_TOL_CM",
    "default_catalogue",
    "catalogue_from_properties",
    "as_piece_record",
    "piece_rotation",
    "model_vertices",
    "piece_mesh",
    "piece_plan_size",
    "piece_world_vertices",
    "roll_pitch_matrix",
]

#: The default furniture catalogue inside the Sweet Home 3D jar.
CATALOGUE_MEMBER = "com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties"
#: How closely the chain must reproduce the file's in-plan size, cm.
PLAN_SIZE_TOL_CM = 0.05


def _jar_path(jar=None) -> str:
    if jar is not None:
        return str(jar)
    from index.sources import source_path

    return str(source_path("sweethome3d", "sweethome3d.jar"))


def catalogue_from_properties(props: dict) -> dict:
    """``{catalogue id: {field: value}}`` from a parsed catalogue (keys ``field#N``)."""
    by_number: dict = {}
    for key, value in props.items():
        fld, sep, num = key.rpartition("#")
        if sep and num.isdigit():
            by_number.setdefault(num, {})[fld] = value
    return {entry["id"]: entry for entry in by_number.values() if entry.get("id")}


@lru_cache(maxsize=4)
def _default_catalogue(jar: str) -> dict:
    try:
        data = open_zip(jar).read(CATALOGUE_MEMBER)
    except ArchiveError as exc:
        raise CorpusError(f"{jar}: cannot read the default furniture catalogue: {exc}") from None
    return catalogue_from_properties(parse_properties(data, where=f"{jar}!{CATALOGUE_MEMBER}"))


def default_catalogue(jar=None) -> dict:
    """The jar's ``DefaultFurnitureCatalog.properties`` as ``{id: {field: value}}`` (cached)."""
    return _default_catalogue(_jar_path(jar))


def as_piece_record(piece) -> PieceRecord:
    """A :class:`PieceRecord` from a record, a ``Home.xml`` piece element or a :class:`PlacedObject`.

    A :class:`PlacedObject` must come from :mod:`sh3d_home` (its ``extra``
    keeps the raw fields); an element carries no level, so its level
    elevation is 0.
    """
    if isinstance(piece, PieceRecord):
        return piece
    if isinstance(piece, PlacedObject):
        e = piece.extra
        missing = [k for k in ("model", "width_cm", "height_cm", "depth_cm") if k not in e]
        if missing:
            raise CorpusError(f"placed object {piece.name!r} ({piece.asset_key}): not read from a Sweet Home 3D "
                              f"home, its extra lacks {missing}")
        rot = e.get("model_rotation") or ""
        w, h, d = (float(e[k]) for k in ("width_cm", "height_cm", "depth_cm"))
        wp, hp, dp = (piece.size * 100.0).tolist()
        return PieceRecord(
            source=str(e.get("file", "")), index=int(e.get("piece_index", 0)),
            tag="light" if e.get("kind") == "light" else "pieceOfFurniture", kind=str(e.get("kind", "furniture")),
            catalog_id=piece.asset_key, name=piece.name, model=str(e["model"]),
            x=float(e.get("x_cm", piece.position[0] * 100.0)), y=float(e.get("y_cm", piece.position[2] * 100.0)),
            elevation=float(e.get("elevation_cm", 0.0)), angle=float(e.get("angle", -piece.yaw)),
            width=w, height=h, depth=d, width_in_plan=wp, height_in_plan=hp, depth_in_plan=dp,
            model_mirrored=e.get("model_mirrored") == "true",
            model_rotation=tuple(float(v) for v in rot.split()) if rot else None,
            roll=float(e.get("roll", 0.0)), pitch=float(e.get("pitch", 0.0)), level=e.get("level") or None,
            level_elevation=float(e.get("level_elevation_cm", 0.0)), archive=e.get("model_archive") or None,
        )
    if hasattr(piece, "tag") and hasattr(piece, "attrib"):
        return parse_piece(piece)
    raise CorpusError(f"expected a PieceRecord, a Home.xml piece element or a PlacedObject, got {type(piece).__name__}")


def piece_rotation(piece, catalogue=None) -> np.ndarray:
    """The ``(3, 3)`` model rotation of a piece: its own, else its catalogue entry's, else identity.

    ``catalogue`` is ``{id: {field: value}}``; default: the jar's catalogue
    (only read when the piece has no ``modelRotation`` of its own).
    """
    rec = as_piece_record(piece)
    values = rec.model_rotation
    if values is None:
        cat = default_catalogue() if catalogue is None else catalogue
        text = (cat.get(rec.catalog_id) or {}).get("modelRotation") if rec.catalog_id else None
        if text:
            try:
                values = tuple(float(v) for v in text.split())
            except ValueError:
                values = ()
            if len(values) != 9:
                raise CorpusError(f"catalogue entry {rec.catalog_id!r}: modelRotation={text!r} is not 9 numbers")
    if values is None:
        return np.eye(3)
    return np.asarray(values, dtype=np.float64).reshape(3, 3)


@lru_cache(maxsize=256)
def _model(archive: str, member: str) -> tuple:
    file_type = MESH_SUFFIXES.get(Path(member).suffix.lower(), "obj")  # .sh3d entries may lack a suffix: OBJ
    name = f"{archive}!{member}"
    try:
        data = open_zip(archive).read(member)
    except ArchiveError as exc:
        raise AssetError(f"{name}: cannot read the model: {exc}") from None
    mesh = load_mesh_bytes(data, file_type, name=name)
    v = np.array(mesh.vertices, dtype=np.float64)
    f = np.array(mesh.faces, dtype=np.int64)
    v.setflags(write=False)
    f.setflags(write=False)
    return v, f


def model_vertices(piece, jar=None) -> tuple:
    """The raw model of a piece: ``(vertices (n, 3) float64, faces (m, 3) int64)``, read-only, cached.

    The model is looked up in the piece's own archive (a ``.sh3d``) first,
    then in the jar.

    Raises
    ------
    AssetError
        The model is in neither, or cannot be parsed.
    """
    rec = as_piece_record(piece)
    if not rec.model:
        raise AssetError(f"{rec.source}: {rec.label} has no 'model' attribute")
    candidates = ([rec.archive] if rec.archive else []) + [_jar_path(jar)]
    for archive in candidates:
        if rec.model in open_zip(str(archive)):
            return _model(str(archive), rec.model)
    raise AssetError(f"{rec.source}: {rec.label}: model {rec.model!r} is in none of {candidates}")


def roll_pitch_matrix(roll: float, pitch: float) -> np.ndarray:
    """``(3, 3)``: rotate about Z by ``-roll``, then about X by ``-pitch`` (applied as ``v @ M.T``)."""
    c, s = math.cos(-roll), math.sin(-roll)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    c, s = math.cos(-pitch), math.sin(-pitch)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return rx @ rz


def piece_mesh(piece, catalogue=None, jar=None) -> tuple:
    """The piece's mesh in its plan frame, centimetres.

    Returns
    -------
    vertices : (k, 3) float64
        x along the width axis, y up (bottom at 0), z along the depth axis
        (front), footprint centred.
    faces : (m, 3) int64
    """
    rec = as_piece_record(piece)
    raw_v, raw_f = model_vertices(rec, jar=jar)
    size = (rec.width, rec.height, rec.depth)
    v, f = canonical_transform(raw_v, raw_f, rotation=piece_rotation(rec, catalogue), fit_size=size,
                               mirrored=rec.model_mirrored, name=f"{rec.source}: {rec.label}")
    if rec.roll or rec.pitch:
        v = v @ roll_pitch_matrix(rec.roll, rec.pitch).T
        lo, hi = v.min(axis=0), v.max(axis=0)
        v = v - np.array([(lo[0] + hi[0]) / 2.0, lo[1], (lo[2] + hi[2]) / 2.0])
    return v, f


def piece_plan_size(piece, catalogue=None, jar=None) -> np.ndarray:
    """``(3,)`` cm: (width, height, depth) extents of the transformed mesh in the piece's plan frame.

    Compare with :attr:`PieceRecord.plan_size` (the file's ``*InPlan``
    values, else width/height/depth).
    """
    v, _ = piece_mesh(piece, catalogue=catalogue, jar=jar)
    return v.max(axis=0) - v.min(axis=0)


def piece_world_vertices(piece, catalogue=None, jar=None) -> np.ndarray:
    """``(k, 3)`` world metres: the plan-frame mesh turned by the yaw and moved to the piece.

    Local x (width) goes to world (x, z) ``(cos a, sin a)``, local z (front)
    to ``(-sin a, cos a)`` for plan angle ``a`` (yaw ``-a``); the bottom sits
    at ``(elevation + level elevation) / 100``.
    """
    rec = as_piece_record(piece)
    v, _ = piece_mesh(rec, catalogue=catalogue, jar=jar)
    c, s = math.cos(rec.angle), math.sin(rec.angle)
    x = v[:, 0] * c - v[:, 2] * s
    z = v[:, 0] * s + v[:, 2] * c
    return np.stack([x, v[:, 1], z], axis=1) / 100.0 + rec.world_position
