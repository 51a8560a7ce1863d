"""Rooms in and out: a plain JSON room format, and arranged rooms as JSON or a glTF binary scene.

The JSON room format (``furnish-room``, version 1) is what ``furnish arrange``
reads for a user's own room and writes for its result::

    {"format": "furnish-room", "version": 1, "id": "my-bedroom",
     "floor": [[x, z], ...],                  # metres, either orientation
     "height": 2.5, "room_type": "bedroom",
     "doors":   [{"position": [x, y, z], "yaw": 0.0, "size": [w, h, d]}],   # yaw optional
     "windows": [{"position": [x, y, z], "yaw": 0.0, "size": [w, h, d]}],
     "objects": [{"asset_key": ..., "category": ..., "position": [x, y, z],
                  "yaw": ..., "size": [w, h, d], "name": ..., "extra": {...}}]}

Its JSON Schema is ``synthesis/schemas/room.schema.json`` (:mod:`synthesis.schemas`):
every field's type and range (heights finite and above 0, coordinates within
10 km, no ``NaN`` or ``Infinity``). What a schema cannot say is checked here: the
floor does not cross itself, and each opening stands in a wall it fits
(:func:`opening_wall_fault`).

Positions follow the room model (:mod:`synthesis.room`): footprint centre,
y at the bottom (a window's y is its sill height); yaws are radians about +y.
An opening stands in a wall: its width (local x) runs along the wall its
centre is nearest (a door at ``[x, 0, 0]`` of a room whose wall is ``z = 0``
has yaw 0 or pi; one in the wall ``x = 5``, +-pi/2). Without ``yaw`` it takes
its wall's (:func:`wall_yaw`); a yaw that turns it more than 10 degrees off a
wall within 0.5 m is refused, with the radians of the degrees it probably is
(:func:`wall_misalignment`). ``objects`` is optional on input; the arranger
ignores them unless told to keep them where they stand (``furnish arrange
--keep``, :mod:`synthesis.online.keep`: what each object is comes from
``extra["item"]``, the item spec an arrangement writes for each object, else
its ``asset_key`` in the index, else a box of its ``category`` and ``size``).

:func:`write_glb` writes the arranged room as a binary glTF scene (y up, metres) for any glTF
viewer: the floor and walls, each object with its model's own materials and textures
(:mod:`synthesis.online.glb`; :func:`glb_bytes` for the bytes alone).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from index.sources import atomic_write_json

from ..errors import SynthesisError
from ..footprint import place_vertices
from ..learn.walls import point_segment_distance
from ..room import Opening, PlacedObject, Room, RoomError, box_corners
from .glb import box_mesh, export_glb, floor_mesh, glb_bytes

__all__ = ["room_from_json", "room_to_dict", "write_room_json", "write_glb", "export_glb", "glb_bytes", "floor_mesh",
           "object_world_mesh", "box_mesh", "FORMAT", "wall_yaw", "wall_misalignment", "opening_wall_fault"]

FORMAT = "furnish-room"
VERSION = 1


def room_from_json(path) -> Room:
    """Read a ``furnish-room`` JSON file (module docstring).

    The file is checked against ``synthesis/schemas/room.schema.json`` (every field's type
    and range; ``NaN`` and ``Infinity`` are refused wherever they stand), then its geometry:
    the floor (:class:`~synthesis.room.Room`), each opening on a wall it fits
    (:func:`opening_wall_fault`) and along it (:func:`wall_misalignment`).

    Raises
    ------
    SynthesisError
        Not JSON, another format, or a missing / malformed field (named, with
        what was expected and what was found).
    """
    from .. import schemas

    path = Path(path)
    try:
        data = json.loads(path.read_text(), parse_constant=schemas.NonFinite)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise SynthesisError(f"{path}: not a readable JSON room file ({str(exc)[:200]})") from None
    if not isinstance(data, dict) or data.get("format", FORMAT) != FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise SynthesisError(f"{path}: expected a {FORMAT!r} JSON object, found format {found!r}")
    schemas.check("room", data, str(path))
    if data.get("version", VERSION) > VERSION:
        raise SynthesisError(f"{path}: room format version {data['version']} is newer than this furnish reads ({VERSION})")
    try:
        room = Room(data.get("id", path.stem), np.asarray(data["floor"], dtype=np.float64), height=float(data.get("height", 2.5)),
                    room_type=data.get("room_type", ""), source=str(path))
    except RoomError as exc:
        raise SynthesisError(f"{path}: {exc}") from None

    def opening(kind, d, k):
        where = f"{path}: {kind}s[{k}]"
        position, size = np.asarray(d["position"], dtype=np.float64), np.asarray(d["size"], dtype=np.float64)
        fault = opening_wall_fault(room, kind, position, size, d.get("yaw"))
        if fault is not None:
            raise SynthesisError(f"{where} at ({position[0]:g}, {position[2]:g}): {fault}")
        if "yaw" not in d:  # along its wall, facing into the room
            return Opening(kind, position, wall_yaw(room, position), size, name=d.get("name", ""))
        yaw = float(d["yaw"])
        off = wall_misalignment(room, position, yaw)
        if off is not None:
            hint = ""
            if wall_misalignment(room, position, np.radians(yaw)) is None:
                hint = f"; yaw is in radians: {yaw:g} degrees is {np.radians(yaw):.4f}"
            raise SynthesisError(f"{where}: yaw {yaw:g} (radians) turns it {off:.0f} degrees off the wall it stands "
                                 f"in; expected its width along the wall (leave 'yaw' out to take the wall's){hint}")
        return Opening(kind, position, yaw, size, name=d.get("name", ""))

    room.doors = [opening("door", d, k) for k, d in enumerate(data.get("doors", []))]
    room.windows = [opening("window", d, k) for k, d in enumerate(data.get("windows", []))]
    for d in data.get("objects", []):
        room.objects.append(PlacedObject(d.get("asset_key", ""), d.get("category", ""), d["position"], float(d.get("yaw", 0.0)),
                                         d["size"], name=d.get("name", ""), extra=dict(d.get("extra", {}))))
    return room


#: an opening whose centre is this close to a wall (metres) stands in it; its width must run along it
OPENING_WALL_DISTANCE = 0.5
#: how far (degrees) an opening's width may turn away from its wall
OPENING_WALL_ANGLE = 10.0


#: how far an opening's width may reach past the walls it stands in (beyond its centre's own offset):
#: this many metres plus :data:`OPENING_FIT_SHARE` of its width (a Sweet Home 3D window drawn
#: across a corner passes its 3.3 m wall by 0.54 m of its 3.74 m)
OPENING_FIT_TOL = 0.1
OPENING_FIT_SHARE = 0.25


def opening_wall_fault(room: Room, kind: str, position, size, yaw=None) -> str | None:
    """Why an opening of a room file does not stand in the room's walls, or None when it does.

    It stands in a wall when its footprint (``size`` turned by ``yaw``, else by its
    wall's, :func:`wall_yaw`) comes within :data:`OPENING_WALL_DISTANCE` of the floor's
    outline; a window farther in over the floor is a roof window and is left as it is.
    One whose centre stands within :data:`OPENING_WALL_DISTANCE` of a wall, along it
    (:func:`wall_misalignment`), must fit it: its width, offset as its centre is, may pass
    the outline by at most :data:`OPENING_FIT_TOL` plus :data:`OPENING_FIT_SHARE` of
    its width (a 10 m door in a 4 m wall does not; one in a round wall of short segments does).
    """
    import shapely

    position, size = np.asarray(position, dtype=np.float64), np.asarray(size, dtype=np.float64)
    yaw = wall_yaw(room, position) if yaw is None else float(yaw)
    outline = shapely.LinearRing(room.floor)
    centre = shapely.Point(position[[0, 2]])
    foot = shapely.Polygon(box_corners(position, yaw, size)) if size[0] > 0 and size[2] > 0 else centre
    gap = float(foot.distance(outline))
    seg = room.wall_segments()
    k = int(np.argmin(point_segment_distance(position[None, [0, 2]], seg[:, 0], seg[:, 1])[0][0]))
    wall = f"({seg[k, 0, 0]:g}, {seg[k, 0, 1]:g})-({seg[k, 1, 0]:g}, {seg[k, 1, 1]:g})"
    if gap > OPENING_WALL_DISTANCE:
        if kind == "window" and shapely.Polygon(room.floor).contains(centre):
            return None
        return (f"expected a {kind} standing in a wall (within {OPENING_WALL_DISTANCE:g} m of the floor's outline), "
                f"found it {gap:.2f} m from its nearest wall {wall}")
    offset = float(centre.distance(outline))
    if offset > OPENING_WALL_DISTANCE or wall_misalignment(room, position, yaw) is not None or size[0] <= 0:
        return None  # beside a wall, or turned off it (wall_misalignment's message says so)
    u = np.array([np.cos(yaw), -np.sin(yaw)]) * size[0] / 2.0
    width = shapely.LineString([position[[0, 2]] - u, position[[0, 2]] + u])
    beyond = float(width.difference(outline.buffer(offset + OPENING_FIT_TOL)).length)
    if beyond > OPENING_FIT_SHARE * size[0]:
        length = float(np.linalg.norm(seg[k, 1] - seg[k, 0]))
        return (f"expected a {kind} that fits its wall {wall} ({length:.2f} m long), found it {size[0]:g} m wide, "
                f"{beyond:.2f} m of it past the walls")
    return None


def _walls_near(room: Room, position) -> tuple:
    """``(directions (k, 2), distances (k,))`` of the room's walls within 5 cm of the nearest
    to an opening at ``position`` (corners have two), nearest first."""
    seg = room.wall_segments()
    d = seg[:, 1] - seg[:, 0]
    length = np.linalg.norm(d, axis=1)
    dist = point_segment_distance(np.asarray(position, dtype=np.float64)[None, [0, 2]], seg[:, 0], seg[:, 1])[0][0]
    order = np.argsort(dist, kind="stable")
    order = order[dist[order] <= dist[order[0]] + 0.05]
    return d[order] / np.maximum(length[order, None], 1e-12), dist[order]


def wall_yaw(room: Room, position) -> float:
    """Yaw (radians) of an opening at ``position`` that runs along its nearest wall, its front
    (local +z) into the room: the floor polygon is counter-clockwise in (x, z), so the
    interior is left of each wall, and local x along the wall ``(dx, dz)`` is ``atan2(-dz, dx)``."""
    dirs, _ = _walls_near(room, position)
    return float(np.arctan2(-dirs[0, 1], dirs[0, 0]))


def wall_misalignment(room: Room, position, yaw: float):
    """Degrees by which an opening's width (local x, ``(cos yaw, -sin yaw)``) turns away from
    the wall it stands in, or None when it runs along one (within :data:`OPENING_WALL_ANGLE`)
    or stands farther than :data:`OPENING_WALL_DISTANCE` from every wall (corpus rooms have
    such windows: nothing to check it against)."""
    dirs, dist = _walls_near(room, position)
    if dist[0] > OPENING_WALL_DISTANCE:
        return None
    u = np.array([np.cos(yaw), -np.sin(yaw)])
    off = np.degrees(np.arccos(np.clip(np.abs(dirs @ u), 0.0, 1.0))).min()
    return None if off <= OPENING_WALL_ANGLE else float(off)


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
    """Write ``room`` (and ``extra`` keys, e.g. the solver report) as strict JSON, atomically.

    Raises
    ------
    OutputError
        A non-finite number in the room or ``extra`` (named; nothing is written).
    """
    data = room_to_dict(room)
    if extra:
        data.update(_jsonable(extra))
    path = Path(path)
    if path.parent and not path.parent.exists():
        os.makedirs(path.parent, exist_ok=True)
    atomic_write_json(path, data, indent=1)
    return path


def object_world_mesh(vertices, faces, position, yaw) -> tuple:
    """``(world vertices (n, 3), faces)`` of a canonical mesh placed at ``position`` with ``yaw``
    (:func:`synthesis.footprint.place_vertices`)."""
    return place_vertices(vertices, position, yaw), np.asarray(faces)


def write_glb(arrangement, path, textures: bool = True) -> Path:
    """Write the arranged room as a binary glTF scene, atomically: the floor and walls, and each
    object with its model's own materials and textures (``textures=False``: every object plain);
    :func:`synthesis.online.glb.export_glb` also says what the file holds."""
    return export_glb(arrangement, path, textures=textures).path
