"""3D-FRONT house JSON files (for users who have the dataset).

Schema (as in the 3D-FRONT release and its official toolbox, which reads it
the same way; confirmed against the 3D-FRONT-ToolBox ``scripts/scene.py`` and
``scripts/utils.py``, BlenderProc's ``Front3DLoader`` and ATISS's scene
classes):

``uid``
    The house id.
``furniture``
    ``[{uid, jid, title, category?, size?, bbox?, valid?, ...}]``: the models
    placed in the house; ``jid`` names the 3D-FUTURE model; ``bbox`` / ``size``
    are the model's (x, y, z) extents in metres.
``mesh``
    ``[{uid, jid, type, xyz, faces, normal, uv, constructid?, instanceid?}]``:
    the architecture, in **world** coordinates already; ``type`` is ``Floor``,
    ``Ceiling``, ``WallInner``, ``Door``, ``Window``, ``Front``... ``xyz`` is a
    flat list of vertex coordinates, ``faces`` a flat list of triangle indices.
``scene.room``
    ``[{type, instanceid, size, pos, rot, scale, children}]``; each child is
    ``{ref, instanceid, pos [x, y, z], rot [x, y, z, w] quaternion, scale
    [sx, sy, sz]}`` and ``ref`` is the ``uid`` of a furniture or mesh entry. A
    piece's world vertices are ``R(rot) @ (v * scale) + pos``.

Frame: y up, metres. We treat it as right-handed, as the official toolbox
does: its quaternion-to-matrix is the standard right-handed one and it writes
the meshes to OBJ unchanged. Nothing is converted, then, and a piece's yaw is
read from its quaternion by rotating local +z and taking
``atan2(f_x, f_z)``, so that its front is ``(sin yaw, cos yaw)`` as
everywhere in furnish. Tilt (a rotated +y) is recorded in
``extra["tilt_deg"]`` when over 1 degree.

Rooms
-----
The floor polygon is the union (shapely) of the room's ``Floor`` mesh
triangles (see :data:`FLOOR_MESH_TYPES`) projected on x-z; cracks narrower
than :data:`CRACK_TOL` are closed. A floor in several parts keeps the largest
and records the others as skipped (reason ``"floor in several parts"``); holes
in it are dropped (``extra["floor_holes"]``); a room without floor triangles
is skipped (reason ``"no floor mesh"``). ``floor_y`` is the floor mesh's
median height, ``height`` the room's ceiling mesh top above it (else
:data:`DEFAULT_HEIGHT`). ``room_type`` is the ``type`` split into lower-case
words (``MasterBedroom`` -> ``master bedroom``); the original is in
``extra["type"]``.

Doors and windows
-----------------
Meshes of type ``Door`` / ``Window`` (:data:`OPENING_MESH_TYPES`), grouped
by ``constructid`` (else one per mesh), anywhere in the file: their x-z points'
minimum rotated rectangle gives the width (long side), depth (short side) and
footprint centre; y from the lowest to the highest vertex. Each opening is
attached to every room whose floor boundary is within :data:`ATTACH_TOL` of
its centre (a door between two rooms belongs to both), else to the nearest
room (counted in that room's ``extra["far_openings"]``); its yaw points from
the wall into that room.

Furniture
---------
Children whose ``ref`` is a furniture entry: position = the child's ``pos``
(3D-FUTURE models have their origin at the bottom centre of their footprint;
without the model file this cannot be checked), yaw from ``rot``, size =
``bbox`` (else ``size``) times ``|scale|`` per axis (a size whose largest
value is over :data:`CM_THRESHOLD` is read as centimetres and flagged),
category = ``category`` (else ``title`` up to a ``/``) lower-cased,
``asset_key`` = ``jid``. Skipped, with reasons: a ``ref`` that is neither a
furniture nor a mesh uid (``"unknown reference"``), a furniture entry marked
``valid: false`` (``"marked invalid"``), one with no usable size (``"no
size"``). A file that is not JSON or lacks a required key raises
:class:`~synthesis.errors.CorpusError` naming the file;
:func:`read_front_folder` records such files as skipped and goes on.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon

from ..errors import CorpusError, RoomError
from ..footprint import mesh_footprint
from ..room import Opening, PlacedObject, Room, wrap_angle
from .report import ReaderResult

__all__ = [
    "FLOOR_MESH_TYPES",
    "CEILING_MESH_TYPES",
    "OPENING_MESH_TYPES",
    "quaternion_matrix",
    "yaw_from_quaternion",
    "floor_polygon",
    "read_front_house",
    "read_front_folder",
]

#: mesh ``type`` -> role (compared case-insensitively)
FLOOR_MESH_TYPES = ("floor",)
CEILING_MESH_TYPES = ("ceiling",)
OPENING_MESH_TYPES = {"door": "door", "window": "window"}

#: Tolerances (metres), in one place.
CRACK_TOL = 1e-3  # gaps between floor triangles narrower than this are closed
MIN_PART_AREA = 1e-4  # floor parts smaller than this (m^2) are numerical dust, not parts
ATTACH_TOL = 0.35  # an opening belongs to every room whose boundary is this close
DEFAULT_HEIGHT = 2.5
CM_THRESHOLD = 20.0  # a furniture extent over 20 "metres" is centimetres
TILT_REPORT_DEG = 1.0

_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])")


def _words(name: str) -> str:
    return " ".join(_CAMEL.sub(" ", str(name)).replace("_", " ").lower().split())


def quaternion_matrix(q) -> np.ndarray:
    """``(3, 3)`` rotation of a quaternion ``[x, y, z, w]`` (normalised first).

    Raises
    ------
    ValueError
        Not 4 finite numbers, or zero norm.
    """
    q = np.asarray(q, dtype=np.float64).reshape(-1)
    if q.shape != (4,) or not np.isfinite(q).all():
        raise ValueError(f"quaternion: expected 4 finite numbers [x, y, z, w], got {q.tolist()}")
    n = np.linalg.norm(q)
    if n < 1e-12:
        raise ValueError("quaternion: zero norm")
    x, y, z, w = q / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def yaw_from_quaternion(q) -> float:
    """Yaw (radians, [-pi, pi)) of ``[x, y, z, w]``: rotate +z, ``atan2(f_x, f_z)``.

    >>> round(yaw_from_quaternion([0, np.sin(np.pi / 4), 0, np.cos(np.pi / 4)]), 6)
    1.570796
    """
    f = quaternion_matrix(q) @ np.array([0.0, 0.0, 1.0])
    return float(wrap_angle(np.arctan2(f[0], f[2])))


def _tilt_deg(rot: np.ndarray) -> float:
    up = rot @ np.array([0.0, 1.0, 0.0])
    return float(np.degrees(np.arccos(np.clip(up[1], -1.0, 1.0))))


# ---------------------------------------------------------------------------
# meshes


def _mesh_arrays(mesh: dict, where: str) -> tuple[np.ndarray, np.ndarray]:
    """``(n, 3)`` float64 vertices and ``(m, 3)`` int64 triangles of a mesh entry."""
    for key in ("xyz", "faces"):
        if key not in mesh:
            raise CorpusError(f"{where}: mesh entry lacks {key!r}")
    try:
        xyz = np.asarray(mesh["xyz"], dtype=np.float64).reshape(-1)
        faces = np.asarray(mesh["faces"], dtype=np.int64).reshape(-1)
    except (TypeError, ValueError):
        raise CorpusError(f"{where}: 'xyz' must be numbers and 'faces' integers") from None
    if xyz.size % 3 or faces.size % 3:
        raise CorpusError(
            f"{where}: 'xyz' ({xyz.size} values) and 'faces' ({faces.size}) must hold multiples of 3"
        )
    v = xyz.reshape(-1, 3)
    f = faces.reshape(-1, 3)
    if not np.isfinite(v).all():
        raise CorpusError(f"{where}: 'xyz' holds NaN or infinite values")
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise CorpusError(f"{where}: face index out of range 0..{len(v) - 1} (found {f.min()}..{f.max()})")
    return v, f


def floor_polygon(vertices, faces) -> tuple[list, float]:
    """Union of triangles projected on x-z.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    parts : list of shapely Polygon
        Largest first; parts under :data:`MIN_PART_AREA` dropped.
    area : float
        Total area of the union, m^2.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"floor_polygon: expected (n, 3) vertices and (m, 3) faces, got {v.shape}, {f.shape}")
    tri = v[f][:, :, [0, 2]]  # (m, 3, 2)
    # twice the signed area; only vertical or collapsed triangles: no floor
    a2 = (tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1]) - (tri[:, 2, 0] - tri[:, 0, 0]) * (
        tri[:, 1, 1] - tri[:, 0, 1]
    )
    if not (np.abs(a2) > 1e-12).any():
        return [], 0.0
    union = mesh_footprint(v, f, min_area=5e-13, simplify=0.0)
    union = union.buffer(CRACK_TOL / 2, join_style="mitre").buffer(-CRACK_TOL / 2, join_style="mitre")
    union = union.simplify(1e-6)
    if isinstance(union, Polygon):
        parts = [union]
    elif isinstance(union, MultiPolygon):
        parts = list(union.geoms)
    else:  # a GeometryCollection after buffering: keep its polygons
        parts = [g for g in getattr(union, "geoms", []) if isinstance(g, Polygon)]
    parts = sorted((p for p in parts if p.area >= MIN_PART_AREA), key=lambda p: -p.area)
    return parts, float(union.area)


class _Opening:
    """One door or window construct in world coordinates (internal)."""

    def __init__(self, kind: str, key: str, pts: np.ndarray, name: str, jid: str):
        self.kind, self.key, self.name, self.jid = kind, key, name, jid
        xz = pts[:, [0, 2]]
        self.bottom, self.top = float(pts[:, 1].min()), float(pts[:, 1].max())
        mp = shapely.MultiPoint(xz)
        rect = mp.minimum_rotated_rectangle
        if isinstance(rect, Polygon):
            c = np.asarray(rect.exterior.coords)[:4]
            e1, e2 = c[1] - c[0], c[2] - c[1]
            l1, l2 = np.linalg.norm(e1), np.linalg.norm(e2)
            along = e1 if l1 >= l2 else e2
            self.width, self.depth = max(l1, l2), min(l1, l2)
            self.centre = c.mean(axis=0)
        else:  # a segment or a point: an opening with no thickness
            lo, hi = xz.min(axis=0), xz.max(axis=0)
            along = hi - lo
            self.width, self.depth = float(np.linalg.norm(along)), 0.0
            self.centre = (lo + hi) / 2.0
        n = np.linalg.norm(along)
        self.along = along / n if n > 0 else np.array([1.0, 0.0])

    def to_room(self, poly: Polygon) -> Opening:
        """The Opening as seen from a room: local +z points into it."""
        normal = np.array([-self.along[1], self.along[0]])
        probe = Point(*(self.centre + normal * max(self.depth, 0.05)))
        back = Point(*(self.centre - normal * max(self.depth, 0.05)))
        if poly.distance(back) < poly.distance(probe) or (poly.contains(back) and not poly.contains(probe)):
            normal = -normal
        yaw = float(np.arctan2(normal[0], normal[1]))
        return Opening(
            kind=self.kind,
            position=[self.centre[0], self.bottom, self.centre[1]],
            yaw=yaw,
            size=[self.width, self.top - self.bottom, self.depth],
            name=self.name,
            asset_key=self.jid,
        )


# ---------------------------------------------------------------------------
# one house


def _require(d, key: str, where: str, kind=None):
    if not isinstance(d, dict) or key not in d:
        raise CorpusError(f"{where}: missing key {key!r}")
    val = d[key]
    if kind is not None and not isinstance(val, kind):
        name = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
        raise CorpusError(f"{where}: {key!r} must be a {name}, found {type(val).__name__}")
    return val


def _vec3(val, where: str, key: str) -> np.ndarray:
    try:
        arr = np.asarray(val, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise CorpusError(f"{where}: {key!r} must be 3 numbers, found {val!r}") from None
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise CorpusError(f"{where}: {key!r} must be 3 finite numbers, found {val!r}")
    return arr


def _furniture_size(entry: dict) -> tuple[np.ndarray | None, str]:
    for key in ("bbox", "size"):
        val = entry.get(key)
        if val is None:
            continue
        try:
            arr = np.abs(np.asarray(val, dtype=np.float64).reshape(-1))
        except (TypeError, ValueError):
            continue
        if arr.shape == (3,) and np.isfinite(arr).all() and arr.max() > 0:
            if arr.max() > CM_THRESHOLD:
                return arr / 100.0, f"{key} (centimetres)"
            return arr, key
    return None, ""


def _category(entry: dict) -> str:
    cat = str(entry.get("category") or "").strip()
    if not cat:
        cat = str(entry.get("title") or "").split("/")[0].strip()
    return " ".join(cat.lower().replace("_", " ").split()) or "other"


def _load_json(path: Path):
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CorpusError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CorpusError(f"{path}: cannot be read as UTF-8 text ({exc})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise CorpusError(f"{path}: not valid JSON ({exc})") from None


def read_front_house(path) -> ReaderResult:
    """Rooms of one 3D-FRONT house JSON file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    ReaderResult
        One :class:`~synthesis.room.Room` per room with a floor; skipped items
        with reasons ``"no floor mesh"``, ``"floor in several parts"``,
        ``"unknown reference"``, ``"marked invalid"``, ``"no size"``,
        ``"bad floor polygon"``.

    Raises
    ------
    CorpusError
        Not JSON, or a required key (``uid``, ``furniture``, ``mesh``,
        ``scene.room``, a room's ``children``, a child's ``ref``/``pos``/
        ``rot``/``scale``...) missing or malformed; the message names the file.
    """
    path = Path(path)
    data = _load_json(path)
    src = str(path)
    if not isinstance(data, dict):
        raise CorpusError(f"{src}: expected a JSON object (a 3D-FRONT house), found {type(data).__name__}")
    house = str(_require(data, "uid", src))
    furniture = _require(data, "furniture", src, list)
    meshes = _require(data, "mesh", src, list)
    rooms_in = _require(_require(data, "scene", src, dict), "room", f"{src}: scene", list)

    furn_by_uid = {}
    for i, f in enumerate(furniture):
        furn_by_uid[str(_require(f, "uid", f"{src}: furniture[{i}]"))] = f
    mesh_by_uid = {}
    for i, m in enumerate(meshes):
        uid = str(_require(m, "uid", f"{src}: mesh[{i}]"))
        mesh_by_uid[uid] = (i, m)

    result = ReaderResult()
    built = []  # (Room, shapely polygon)
    for r_i, rm in enumerate(rooms_in):
        where = f"{src}: scene.room[{r_i}]"
        rtype = str(_require(rm, "type", where))
        rid = str(rm.get("instanceid") or f"room{r_i}")
        children = _require(rm, "children", where, list)
        room_id = f"3d-front/{house}/{rid}"
        floor_v, floor_f, ceil_top = [], [], []
        objects = []
        offset = 0
        for c_i, child in enumerate(children):
            cwhere = f"{where}.children[{c_i}]"
            ref = str(_require(child, "ref", cwhere))
            if ref in mesh_by_uid:
                m_i, mesh = mesh_by_uid[ref]
                mtype = str(mesh.get("type", "")).strip().lower()
                if mtype in FLOOR_MESH_TYPES:
                    v, f = _mesh_arrays(mesh, f"{src}: mesh[{m_i}]")
                    floor_v.append(v)
                    floor_f.append(f + offset)
                    offset += len(v)
                elif mtype in CEILING_MESH_TYPES:
                    v, _ = _mesh_arrays(mesh, f"{src}: mesh[{m_i}]")
                    if len(v):
                        ceil_top.append(float(v[:, 1].max()))
                continue
            if ref not in furn_by_uid:
                result.skip(src, f"{room_id}: child {c_i} ref {ref}", "unknown reference",
                            "ref is neither a furniture nor a mesh uid")
                continue
            entry = furn_by_uid[ref]
            label = f"{room_id}: {entry.get('jid', ref)} ({_category(entry)})"
            if entry.get("valid", True) is False:
                result.skip(src, label, "marked invalid", "furniture entry has valid: false")
                continue
            pos = _vec3(_require(child, "pos", cwhere), cwhere, "pos")
            scale = _vec3(_require(child, "scale", cwhere), cwhere, "scale")
            try:
                rot = quaternion_matrix(_require(child, "rot", cwhere))
            except ValueError as exc:
                raise CorpusError(f"{cwhere}: 'rot' {exc}") from None
            base, size_from = _furniture_size(entry)
            if base is None:
                result.skip(src, label, "no size", "furniture entry has no usable 'bbox' or 'size'")
                continue
            f = rot @ np.array([0.0, 0.0, 1.0])
            extra = {"ref": ref, "instanceid": str(child.get("instanceid", "")), "size_from": size_from}
            if entry.get("title"):
                extra["title"] = str(entry["title"])
            tilt = _tilt_deg(rot)
            if tilt > TILT_REPORT_DEG:
                extra["tilt_deg"] = tilt
            objects.append(
                PlacedObject(
                    asset_key=str(entry.get("jid") or ref),
                    category=_category(entry),
                    position=pos,
                    yaw=float(np.arctan2(f[0], f[2])),
                    size=base * np.abs(scale),
                    name=str(entry.get("title") or entry.get("jid") or ref),
                    extra=extra,
                )
            )
        if not floor_v:
            result.skip(src, room_id, "no floor mesh", f"room type {rtype}, {len(objects)} pieces lost")
            continue
        v = np.concatenate(floor_v)
        parts, _ = floor_polygon(v, np.concatenate(floor_f))
        if not parts:
            result.skip(src, room_id, "no floor mesh", "floor triangles have no area in x-z")
            continue
        main = parts[0]
        if len(parts) > 1:
            lost = ", ".join(f"{p.area:.2f}" for p in parts[1:])
            result.skip(src, f"{room_id}: floor", "floor in several parts",
                        f"kept the largest ({main.area:.2f} m^2), dropped {len(parts) - 1} ({lost} m^2)")
        ring = np.asarray(main.exterior.coords)[:-1]
        floor_y = float(np.median(v[:, 1]))
        height = (max(ceil_top) - floor_y) if ceil_top else DEFAULT_HEIGHT
        try:
            room = Room(
                id=room_id,
                floor=ring,
                height=float(height if height > 0 else DEFAULT_HEIGHT),
                room_type=_words(rtype),
                source="3d-front",
                floor_y=floor_y,
                objects=objects,
                extra={
                    "type": rtype,
                    "house": house,
                    "floor_parts": len(parts),
                    "floor_holes": len(main.interiors),
                    "height_from": "ceiling mesh" if ceil_top else "default",
                },
            )
        except RoomError as exc:
            result.skip(src, room_id, "bad floor polygon", str(exc))
            continue
        built.append((room, Polygon(room.floor)))

    _attach_openings(meshes, built, src)
    result.rooms.extend(r for r, _ in built)
    return result


def _attach_openings(meshes: list, built: list, src: str) -> None:
    groups = {}
    for i, m in enumerate(meshes):
        kind = OPENING_MESH_TYPES.get(str(m.get("type", "")).strip().lower())
        if kind is None:
            continue
        v, f = _mesh_arrays(m, f"{src}: mesh[{i}]")
        if len(v) == 0:
            continue
        used = v[np.unique(f)] if f.size else v
        key = f"{kind}:{m.get('constructid') or m.get('uid')}"
        g = groups.setdefault(key, {"kind": kind, "pts": [], "jid": str(m.get("jid", "")), "uid": str(m["uid"])})
        g["pts"].append(used)
    if not built:
        return
    for key, g in groups.items():
        op = _Opening(g["kind"], key, np.concatenate(g["pts"]), name=key, jid=g["jid"])
        c = Point(*op.centre)
        dists = np.array([poly.exterior.distance(c) for _, poly in built])
        near = np.flatnonzero(dists <= ATTACH_TOL)
        far = len(near) == 0
        if far:
            near = [int(np.argmin(dists))]
        for k in near:
            room, poly = built[k]
            if far:  # kept, but counted: its room may be wrong
                room.extra["far_openings"] = room.extra.get("far_openings", 0) + 1
            target = room.doors if op.kind == "door" else room.windows
            target.append(op.to_room(poly))


def read_front_folder(path, pattern: str = "*.json") -> ReaderResult:
    """All house files of a folder (sorted by name); unreadable files are skipped.

    A file that raises :class:`CorpusError` is recorded as skipped (reason
    ``"unreadable house file"``, the error as detail) and the others are read.

    Raises
    ------
    CorpusError
        ``path`` is not a folder.
    """
    folder = Path(path)
    if not folder.is_dir():
        raise CorpusError(f"{folder}: expected a folder of 3D-FRONT house JSON files")
    result = ReaderResult()
    for f in sorted(folder.glob(pattern)):
        if not f.is_file():
            continue
        try:
            result.extend(read_front_house(f))
        except CorpusError as exc:
            result.skip(str(f), f.name, "unreadable house file", str(exc))
    return result
