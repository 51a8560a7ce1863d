"""An arranged room as a glTF binary scene that looks like it: the models' own materials and textures.

:func:`glb_scene` builds it, :func:`glb_bytes` returns the file's bytes and
:func:`export_glb` writes it (atomically) and says what it holds
(:class:`GlbReport`); :func:`synthesis.online.export.write_glb` is the same,
returning the path. Y up, metres, the room's world frame:

* ``floor``: the floor polygon facing up, in :data:`FLOOR_RGB`;
* ``walls``: along each edge of the floor polygon where the room has a wall
  (a corpus room's ``walls``: a side open to the next room stays open; a room
  file has none, and a wall on every edge), ``room.height`` tall, facing into
  the room (seen from outside, a viewer looks through the near walls), the
  doors and windows standing in it cut out, in :data:`WALL_RGB`;
* one node per arranged object, ``<k>:<name>`` (``k`` its index in
  ``arrangement.items``), holding its model's parts as the model file draws them
  (:func:`index.textured.load_textured`, read once per model file and process,
  only here: arranging reads geometry only), stretched to the arranged mesh
  when the item was resized, placed at the object's pose. An item without a
  model file (a box, a mesh handed over as arrays) is its arranged mesh or box
  in :data:`BOX_RGB`; so is every object with ``textures=False``.

Nothing is dropped silently: what could not be kept of a model's look (a
texture missing from its archive, a material named nowhere, a file that no
longer reads) is a line of :attr:`GlbReport.notes`, and the part is drawn in its
plain colour.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from index.errors import ArchiveError, AssetError
from index.textured import Part, load_textured, plain_material

from ..footprint import place_vertices
from .gltfwrite import GlbBuilder

__all__ = ["GlbReport", "glb_scene", "glb_bytes", "export_glb", "wall_parts", "floor_mesh", "box_mesh", "FLOOR_RGB",
           "WALL_RGB", "BOX_RGB", "OPENING_REACH", "WALL_REACH", "WALL_MIN"]

#: sRGB colours (0..1) of the room's floor and walls, and of objects drawn without their model's materials
FLOOR_RGB = (0.78, 0.72, 0.63)
WALL_RGB = (0.93, 0.92, 0.90)
BOX_RGB = (0.62, 0.63, 0.66)
#: an opening is cut out of each wall its footprint comes this close to (metres)
OPENING_REACH = 0.05
#: a floor edge stands against a wall record when within half its thickness and this many metres of its centre line
WALL_REACH = 0.05
#: stretches of a floor edge shorter than this (metres) along a wall are left open
WALL_MIN = 0.05
#: the model file read again may differ from the extent it was arranged at by this many metres plus this share
#: of it along each axis and still be that model (an item's ``resized_from`` is rounded to 0.1 mm)
EXTENT_TOL = (1e-3, 1e-3)


@dataclass
class GlbReport:
    """What :func:`export_glb` wrote.

    Attributes
    ----------
    path : Path or None
    size : int
        Bytes of the file.
    materials, textures : int
        Distinct materials and texture images in it.
    textured : list of int
        Indices of the objects drawn with their model's materials.
    notes : list of str
        What could not be kept of a model's look, one line each (module docstring).
    """

    path: Path | None
    size: int
    materials: int
    textures: int
    textured: list = field(default_factory=list)
    notes: list = field(default_factory=list)


def box_mesh(size) -> tuple:
    """``(vertices (8, 3), faces (12, 3))`` of a canonical box of ``size`` (w, h, d): bottom at y = 0,
    centred in plan (what an item without a mesh is drawn and judged as)."""
    import trimesh

    size = np.asarray(size, dtype=np.float64)
    box = trimesh.creation.box(extents=size)
    return np.asarray(box.vertices, dtype=np.float64) + [0.0, float(size[1]) / 2.0, 0.0], np.asarray(box.faces)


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


def _inside(floor, points) -> np.ndarray:
    import shapely

    return shapely.contains_xy(shapely.Polygon(floor), points[:, 0], points[:, 1])


def _walled(room, a, b, length: float) -> list:
    """``[(s0, s1), ...]``: the stretches of the floor edge ``a``-``b`` (metres along it) that stand
    against one of ``room.walls`` (within half its thickness and :data:`WALL_REACH` of its centre line,
    a round wall's arc); the whole edge when the room has no wall records."""
    import shapely

    if not room.walls:
        return [(0.0, length)]
    near = shapely.union_all([shapely.LineString(w.centre_line()).buffer(w.thickness / 2.0 + WALL_REACH)
                              for w in room.walls])
    hit = shapely.LineString([a, b]).intersection(near)
    lines = [hit] if isinstance(hit, shapely.LineString) else [g for g in getattr(hit, "geoms", []) if g.length > 0]
    u = (b - a) / length
    out = []
    for line in lines:
        if line.is_empty:
            continue
        s = (np.asarray(line.coords) - a) @ u
        if s.max() - s.min() >= min(WALL_MIN, 0.9 * length):  # a short edge wholly against a wall stays
            out.append((float(max(s.min(), 0.0)), float(min(s.max(), length))))
    return out


def wall_parts(room) -> list:
    """One :class:`~index.textured.Part` per walled edge of the floor polygon (module docstring): a wall
    ``room.height`` tall from ``room.floor_y`` along the stretches of the edge that stand against the
    room's walls (every edge of a room without wall records), facing the floor's inside, with each door
    and window whose footprint comes within :data:`OPENING_REACH` of it cut out (as wide as its
    footprint reaches along the wall, from its bottom up its height)."""
    import shapely

    material = plain_material("wall", WALL_RGB, double_sided=False)
    y0, y1 = float(room.floor_y), float(room.floor_y) + float(room.height)
    openings = [(o, shapely.Polygon(o.footprint())) for o in list(room.doors) + list(room.windows)]
    out = []
    for a, b in room.wall_segments():
        length = float(np.linalg.norm(b - a))
        if length < 1e-6:
            continue
        u = (b - a) / length
        line = shapely.LineString([a, b])
        stretches = _walled(room, a, b, length)
        if not stretches:
            continue
        face = shapely.union_all([shapely.box(s0, y0, s1, y1) for s0, s1 in stretches])
        for o, foot in openings:
            if foot.distance(line) > OPENING_REACH:
                continue
            s = (np.asarray(o.footprint()) - a) @ u  # the footprint's reach along the wall
            bottom = float(o.position[1])
            face = face.difference(shapely.box(float(s.min()), bottom, float(s.max()), bottom + float(o.size[1])))
        if face.is_empty or face.area < 1e-9:
            continue
        tris = shapely.constrained_delaunay_triangles(face)
        corners = np.array([np.asarray(t.exterior.coords)[:3] for t in tris.geoms if t.area > 1e-12])  # (t, 3, 2) (s, y)
        if not len(corners):
            continue
        xz = a + corners[..., :1] * u  # (t, 3, 2)
        v = np.stack([xz[..., 0], corners[..., 1], xz[..., 1]], axis=-1).reshape(-1, 3)
        f = np.arange(len(v)).reshape(-1, 3)
        inward = np.array([-u[1], u[0]])  # left of the edge ...
        if not _inside(room.floor, ((a + b) / 2.0 + 1e-3 * inward)[None])[0]:
            inward = -inward  # ... or right of it, whichever is the floor's inside
        normal = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])[:, [0, 2]] @ inward
        f[normal < 0] = f[normal < 0][:, ::-1]
        out.append(Part(v, f, material))
    return out


def _floor_part(room) -> Part:
    m = floor_mesh(room.floor, room.floor_y)
    return Part(np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64),
                plain_material("floor", FLOOR_RGB, double_sided=False))


def _placed(part: Part, position, yaw) -> Part:
    """``part`` (canonical frame) at an object's pose."""
    normals = None if part.normals is None else place_vertices(part.normals, np.zeros(3), yaw)
    return Part(place_vertices(part.vertices, position, yaw), part.faces, part.material, part.uv, normals, part.colors)


def _model_parts(item, where: str, notes: list):
    """The item's model parts in its canonical frame at its arranged extent, or None (a line in ``notes``)."""
    ref = getattr(item, "model", None)
    if ref is None or item.mesh is None:
        return None
    try:
        model = load_textured(ref)
    except (AssetError, ArchiveError, OSError) as exc:
        notes.append(f"{where}: its model's materials could not be read ({exc}); drawn plain")
        return None
    target = np.ptp(np.asarray(item.mesh[0], dtype=np.float64), axis=0)
    extent = model.extent
    # the model as the index read it: the item's size before a resize stretched it (items.resize_item)
    read = np.asarray(item.extra.get("resized_from", target), dtype=np.float64)
    if (np.abs(read - extent) > EXTENT_TOL[0] + EXTENT_TOL[1] * extent).any():
        notes.append(f"{where}: its model file's extent {np.round(extent, 3).tolist()} m is not the "
                     f"{np.round(read, 3).tolist()} m it was arranged at (the file changed?); drawn plain")
        return None
    scale = np.where(extent > 1e-9, target / np.where(extent > 1e-9, extent, 1.0), 1.0)
    notes.extend(f"{where}: {n}" for n in model.notes)
    out = []
    for p in model.parts:  # stretched as the item was: normals by the inverse (transpose) of the stretch
        n = None if p.normals is None else p.normals / scale
        n = None if n is None else n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        out.append(Part(p.vertices * scale, p.faces, p.material, p.uv, n, p.colors))
    return out


def glb_scene(arrangement, textures: bool = True) -> tuple:
    """``(GlbBuilder, GlbReport without path and size)`` of an arrangement (module docstring)."""
    room = arrangement.room
    gltf = GlbBuilder()
    gltf.node("floor", [_floor_part(room)])
    walls = wall_parts(room)
    if walls:
        gltf.node("walls", walls)
    box = plain_material("box", BOX_RGB)
    textured, notes = [], []
    for k, (it, obj) in enumerate(zip(arrangement.items, room.objects)):
        name = f"{k}:{it.name or it.label}"
        parts = _model_parts(it, f"item {k} ({it.spec})", notes) if textures else None
        if parts is not None:
            textured.append(k)
        else:
            v, f = (it.mesh[0], it.mesh[1]) if it.mesh is not None else box_mesh(obj.size)
            parts = [Part(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64), box)]
        gltf.node(name, [_placed(p, obj.position, obj.yaw) for p in parts])
    return gltf, GlbReport(None, 0, len(gltf.materials), len(gltf.images), textured, notes)


def glb_bytes(arrangement, textures: bool = True) -> bytes:
    """The arrangement's GLB file as bytes (for a page that embeds it, or a response body)."""
    gltf, _ = glb_scene(arrangement, textures=textures)
    return gltf.to_bytes()


def export_glb(arrangement, path, textures: bool = True) -> GlbReport:
    """Write the arrangement's GLB to ``path`` (a temporary file renamed onto it) and report what it holds."""
    from index.sources import atomic_write_bytes

    gltf, report = glb_scene(arrangement, textures=textures)
    data = gltf.to_bytes()
    path = Path(path)
    if path.parent and not path.parent.exists():
        os.makedirs(path.parent, exist_ok=True)
    atomic_write_bytes(path, data)
    report.path, report.size = path, len(data)
    return report
