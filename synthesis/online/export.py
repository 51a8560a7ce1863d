"""Rooms in and out: a plain JSON room format, and arranged rooms as JSON or a glTF binary scene.

The JSON room format (``furnish-room``, version 1) is what ``furnish arrange``
reads for a user's own room and writes for its result::

    {"format": "furnish-room", "version": 1, "id": "my-bedroom",
     "floor": [[x, z], ...],                  # metres, either orientation
     "height": 2.5, "room_type": "bedroom",
     "doors":   [{"position": [x, y, z], "yaw": 0.0, "size": [w, h, d]}],
     "windows": [{"position": [x, y, z], "yaw": 0.0, "size": [w, h, d]}],
     "objects": [{"asset_key": ..., "category": ..., "position": [x, y, z],
                  "yaw": ..., "size": [w, h, d], "name": ..., "extra": {...}}]}

Positions follow the room model (:mod:`synthesis.room`): footprint centre,
y at the bottom (a window's y is its sill height). ``objects`` is optional on
input and ignored by the arranger.

:func:`write_glb` writes the arranged meshes (boxes for items without a
mesh) on a floor slab, y up, in metres, for any glTF viewer.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from index.sources import atomic_write_text

from ..errors import SynthesisError
from ..footprint import place_vertices
from ..room import Opening, PlacedObject, Room, RoomError

__all__ = ["room_from_json", "room_to_dict", "write_room_json", "write_glb", "floor_mesh", "object_world_mesh", "FORMAT"]

FORMAT = "furnish-room"
VERSION = 1


def _vec(d: dict, key: str, n: int, where: str, default=None) -> np.ndarray:
    if key not in d:
        if default is not None:
            return np.asarray(default, dtype=np.float64)
        raise SynthesisError(f"{where}: missing {key!r} (expected {n} numbers)")
    try:
        v = np.asarray(d[key], dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise SynthesisError(f"{where}: {key!r} must be {n} numbers, found {d[key]!r}") from None
    if v.shape != (n,) or not np.isfinite(v).all():
        raise SynthesisError(f"{where}: {key!r} must be {n} finite numbers, found {d[key]!r}")
    return v


def room_from_json(path) -> Room:
    """Read a ``furnish-room`` JSON file (module docstring).

    Raises
    ------
    SynthesisError
        Not JSON, another format, or a missing / malformed field (named, with
        what was expected and what was found).
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SynthesisError(f"{path}: not a readable JSON room file ({exc})") from None
    if not isinstance(data, dict) or data.get("format", FORMAT) != FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise SynthesisError(f"{path}: expected a {FORMAT!r} JSON object, found format {found!r}")
    if int(data.get("version", VERSION)) > VERSION:
        raise SynthesisError(f"{path}: room format version {data['version']} is newer than this furnish reads ({VERSION})")
    if "floor" not in data:
        raise SynthesisError(f"{path}: missing 'floor' (a list of [x, z] vertices in metres)")
    try:
        floor = np.asarray(data["floor"], dtype=np.float64)
    except (TypeError, ValueError):
        raise SynthesisError(f"{path}: 'floor' must be a list of [x, z] pairs, found {str(data['floor'])[:80]}") from None

    def opening(kind, d, k):
        where = f"{path}: {kind}s[{k}]"
        if not isinstance(d, dict):
            raise SynthesisError(f"{where}: expected an object with position, yaw, size; found {d!r}")
        return Opening(kind, _vec(d, "position", 3, where), float(d.get("yaw", 0.0)), _vec(d, "size", 3, where),
                       name=str(d.get("name", "")))

    try:
        room = Room(str(data.get("id", path.stem)), floor, height=float(data.get("height", 2.5)),
                    room_type=str(data.get("room_type", "")), source=str(path))
    except RoomError as exc:
        raise SynthesisError(f"{path}: {exc}") from None
    room.doors = [opening("door", d, k) for k, d in enumerate(data.get("doors", []))]
    room.windows = [opening("window", d, k) for k, d in enumerate(data.get("windows", []))]
    for k, d in enumerate(data.get("objects", [])):
        where = f"{path}: objects[{k}]"
        room.objects.append(PlacedObject(str(d.get("asset_key", "")), str(d.get("category", "")), _vec(d, "position", 3, where),
                                         float(d.get("yaw", 0.0)), _vec(d, "size", 3, where), name=str(d.get("name", "")),
                                         extra=dict(d.get("extra", {}))))
    return room


def _jsonable(v):
    if isinstance(v, (np.floating, float)):
        return round(float(v), 6)
    if isinstance(v, (np.integer, int, bool, np.bool_)):
        return v.item() if hasattr(v, "item") else v
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    return v


def room_to_dict(room: Room) -> dict:
    """A room (with its objects) in the ``furnish-room`` format."""
    op = lambda o: {"position": o.position, "yaw": o.yaw, "size": o.size, "name": o.name}
    return _jsonable({
        "format": FORMAT, "version": VERSION, "id": room.id, "floor": room.floor, "height": room.height,
        "room_type": room.room_type, "doors": [op(d) for d in room.doors], "windows": [op(w) for w in room.windows],
        "objects": [{"asset_key": o.asset_key, "category": o.category, "position": o.position, "yaw": o.yaw, "size": o.size,
                     "name": o.name, "extra": o.extra} for o in room.objects],
    })


def write_room_json(room: Room, path, extra: dict | None = None) -> Path:
    """Write ``room`` (and ``extra`` keys, e.g. the solver report) as JSON, atomically."""
    data = room_to_dict(room)
    if extra:
        data.update(_jsonable(extra))
    path = Path(path)
    if path.parent and not path.parent.exists():
        os.makedirs(path.parent, exist_ok=True)
    atomic_write_text(path, json.dumps(data, indent=1) + "\n")
    return path


def object_world_mesh(vertices, faces, position, yaw) -> tuple:
    """``(world vertices (n, 3), faces)`` of a canonical mesh placed at ``position`` with ``yaw``
    (:func:`synthesis.footprint.place_vertices`)."""
    return place_vertices(vertices, position, yaw), np.asarray(faces)


def floor_mesh(floor, floor_y: float = 0.0):
    """The floor polygon as a ``trimesh.Trimesh`` at height ``floor_y``, facing up (shapely's constrained Delaunay)."""
    import shapely
    import trimesh

    tris = shapely.constrained_delaunay_triangles(shapely.Polygon(np.asarray(floor, dtype=np.float64)))
    corners = np.array([np.asarray(t.exterior.coords)[:3] for t in tris.geoms])  # (t, 3, 2) (x, z)
    v = np.concatenate([corners[..., :1], np.full(corners.shape[:2] + (1,), float(floor_y)), corners[..., 1:]], axis=2)
    v = v.reshape(-1, 3)
    f = np.arange(len(v)).reshape(-1, 3)
    # face normals up (+y): with (x, y, z) = (x, floor_y, z), a counter-clockwise (x, z) triangle faces -y
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    ccw = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] > 0
    f[ccw] = f[ccw][:, ::-1]
    return trimesh.Trimesh(v, f, process=True)


def write_glb(arrangement, path) -> Path:
    """Write the arranged room as a binary glTF scene (floor slab + one node per object)."""
    import trimesh

    room = arrangement.room
    scene = trimesh.Scene()
    scene.add_geometry(floor_mesh(room.floor, room.floor_y), node_name="floor", geom_name="floor")
    for k, (it, obj) in enumerate(zip(arrangement.items, room.objects)):
        if it.mesh is not None:
            v, f = object_world_mesh(it.mesh[0], it.mesh[1], obj.position, obj.yaw)
        else:
            box = trimesh.creation.box(extents=obj.size)
            bv = np.asarray(box.vertices) + np.array([0.0, obj.size[1] / 2.0, 0.0])
            v, f = object_world_mesh(bv, box.faces, obj.position, obj.yaw)
        scene.add_geometry(trimesh.Trimesh(v, f, process=False), node_name=f"{k}:{it.name or it.label}",
                           geom_name=f"{k}:{it.asset_key}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    tmp.write_bytes(scene.export(file_type="glb"))
    os.replace(tmp, path)
    return path
