"""An arranged room written as a Sweet Home 3D home (``.sh3d``) that Sweet Home 3D 7 opens.

:func:`write_sh3d` writes a zip holding ``Home.xml`` and the content entries it
names (:mod:`synthesis.sh3d_content`: every model with its MTL and textures in
a folder of its own, icons), which Sweet Home 3D reads since version 5.3 (it
prefers ``Home.xml`` to the serialised ``Home`` entry; no ``Home`` entry is
written). Two cases:

* ``home`` given (a :class:`~synthesis.readers.sh3d_file.Sh3dHome`, or a path
  :func:`~synthesis.readers.sh3d_file.read_sh3d` reads): the arranged room is
  the home's room whose id is the arrangement's (``furnish arrange
  HOME.sh3d --room NAME``; a corpus room of an example home). The rest of the
  document is written back as it was (other rooms, walls, levels, cameras,
  their furniture and every attribute); of the arranged room's own pieces, a
  piece the arrangement kept where it stands (``--keep``: a fixed object at
  the piece's pose) stays as it was written, the others are removed (a group
  left empty goes too), and every other arranged object is added as a piece
  on the room's level. Content entries the document still names are copied;
  models it names in the Sweet Home 3D jar (an example home) are copied from
  the jar.
* no ``home``: a new home of the one room: its floor, walls of
  :data:`WALL_THICKNESS_CM` standing outside the floor's outline (their inner
  faces on it, joined at the corners), its doors and windows (the catalogue
  model their ``asset_key`` names when the jar's catalogue has one, else the
  catalogue's door or window, set in the wall) and a level when its floor is
  not at 0.

A piece's fields (:func:`plan_pose`) invert the reader
(:mod:`synthesis.readers.sh3d_home`): plan ``x, y`` = world ``x, z`` times 100,
``elevation`` = (bottom - the level's elevation) times 100, ``angle`` =
``-yaw`` in [0, 2 pi), ``width, height, depth`` = the size times 100, so
Sweet Home 3D's chain (centre the model's box, ``modelRotation``, stretch to
the size, ``modelMirrored``) draws the mesh the arrangement placed. A
catalogue model keeps its ``modelRotation`` and mirroring; a mesh file its
recovered rotation (its axes to y up, front +z).
"""

from __future__ import annotations

import io
import math
import posixpath
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from index.errors import ArchiveError
from index.meshio import open_zip
from index.safezip import safe_member_name
from index.sources import atomic_write_bytes

from .errors import SynthesisError
from .readers.sh3d_file import HOME_ENTRY, Sh3dHome, read_sh3d, room_line
from .readers.sh3d_home import parse_home_document
from .sh3d_content import ContentPacker, plain_icon

__all__ = ["PlanPose", "plan_pose", "write_sh3d", "WALL_THICKNESS_CM", "KEPT_TOL"]

#: thickness of the walls of a new home, cm
WALL_THICKNESS_CM = 10.0
#: an arranged object within this many metres (and radians) of one of its room's own pieces is that piece, kept
KEPT_TOL = 1e-4
#: the content attributes of Home.xml: values name entries of the archive (or URLs)
CONTENT_ATTRS = ("model", "icon", "planIcon", "image")
#: the catalogue models of the jar a new home's doors and windows take when theirs is unknown
DEFAULT_DOOR, DEFAULT_WINDOW = "eTeks#door", "eTeks#window85x123"

_PIECE_TAGS = ("pieceOfFurniture", "light", "doorOrWindow")
_FURNITURE_TAGS = _PIECE_TAGS + ("furnitureGroup",)
_AFTER_FURNITURE = ("wall", "room", "polyline", "dimensionLine", "label")
_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PlanPose:
    """A piece's placement as ``Home.xml`` writes it: plan cm (y down the screen), radians clockwise.

    Attributes
    ----------
    x, y : float
        Plan centre of the footprint, cm.
    elevation : float
        Bottom above its level's floor, cm.
    angle : float
        Radians in [0, 2 pi): the width axis is plan ``(cos a, sin a)``.
    width, height, depth : float
        cm.
    """

    x: float
    y: float
    elevation: float
    angle: float
    width: float
    height: float
    depth: float


def plan_pose(position, yaw: float, size, floor_y: float = 0.0) -> PlanPose:
    """The :class:`PlanPose` of an object at ``position (3,)`` (m, y its bottom), ``yaw`` (radians) and
    ``size (3,)`` (w, h, d m) in a room whose floor (its level) is at ``floor_y`` m: the inverse of the
    reader's conversion (module docstring)."""
    p = np.asarray(position, dtype=np.float64).reshape(3)
    s = np.asarray(size, dtype=np.float64).reshape(3)
    elevation = (p[1] - float(floor_y)) * 100.0
    angle = (-float(yaw)) % _TWO_PI
    if angle >= _TWO_PI - 1e-12:
        angle = 0.0
    return PlanPose(float(p[0] * 100.0), float(p[2] * 100.0), 0.0 if abs(elevation) < 1e-6 else float(elevation),
                    float(angle), float(s[0] * 100.0), float(s[1] * 100.0), float(s[2] * 100.0))


def _num(v: float) -> str:
    """A number as Sweet Home 3D writes one (it reads 32-bit floats: 9 significant digits keep all of it)."""
    text = f"{float(v):.9g}"
    return "0" if text in ("-0", "0") else text


def _pose_attrs(el, pose: PlanPose) -> None:
    for key in ("x", "y", "elevation", "angle", "width", "depth", "height"):
        el.set(key, _num(getattr(pose, key)))


# --------------------------------------------------------------------------- a new home


def _outward_walls(floor_cm: np.ndarray, thickness: float) -> np.ndarray:
    """``(n, 2)`` corners of the wall centre lines around a positive-area floor: each edge moved out by
    half the thickness, consecutive ones met at their crossing (parallel neighbours at the moved vertex)."""
    p = np.asarray(floor_cm, dtype=np.float64)
    d = np.roll(p, -1, axis=0) - p
    n_out = np.stack([d[:, 1], -d[:, 0]], axis=1) / np.linalg.norm(d, axis=1, keepdims=True)  # interior is left
    a = p + n_out * thickness / 2.0  # edge i moved: a[i] + t d[i]
    corners = np.empty_like(p)
    for i in range(len(p)):
        j = i - 1  # the edge before vertex i
        m = np.array([d[j], -d[i]]).T
        if abs(np.linalg.det(m)) < 1e-9 * np.linalg.norm(d[j]) * np.linalg.norm(d[i]):
            corners[i] = a[i]
        else:
            t = np.linalg.solve(m, a[i] - a[j])
            corners[i] = a[j] + t[0] * d[j]
    return corners


def _in_wall(room, position, thickness_cm: float):
    """``(x, y)`` plan cm of an opening moved from the floor's outline to the middle of its new wall,
    or its own place when it stands farther than a wall's thickness from the outline (a roof window)."""
    import shapely

    c = np.asarray(position, dtype=np.float64)[[0, 2]]
    outline = shapely.LinearRing(room.floor)
    near = outline.interpolate(outline.project(shapely.Point(c)))
    foot = np.array([near.x, near.y])
    if np.linalg.norm(foot - c) * 100.0 > thickness_cm:
        return c * 100.0
    seg = room.wall_segments()
    k = int(np.argmin([shapely.LineString(s).distance(near) for s in seg]))
    d = seg[k, 1] - seg[k, 0]
    n_out = np.array([d[1], -d[0]]) / np.linalg.norm(d)
    return (foot + n_out * thickness_cm / 200.0) * 100.0


def _opening_entry(opening, catalogue: dict) -> tuple:
    """``(catalogue id, fields)`` of the jar's catalogue model an opening is drawn with."""
    entry = catalogue.get(opening.asset_key)
    if entry is not None and entry.get("doorOrWindow", "").strip().lower() == "true":
        return opening.asset_key, entry
    cid = DEFAULT_DOOR if opening.kind == "door" else DEFAULT_WINDOW
    return cid, catalogue[cid]


def _new_home(room, name: str):
    """``(root element, level id or None)`` of a home holding only ``room`` and its openings, models named by
    their jar members (copied by the content step)."""
    from .readers.sh3d_place import default_catalogue

    t = WALL_THICKNESS_CM
    height = room.height * 100.0
    root = ET.Element("home", {"version": "7000", "name": name, "wallHeight": _num(height)})
    level = None
    if abs(room.floor_y) > 1e-9:
        level = "level0"
        ET.SubElement(root, "level", {"id": level, "name": "Level 0", "elevation": _num(room.floor_y * 100.0),
                                      "floorThickness": "12", "height": _num(height), "elevationIndex": "0"})
    catalogue = default_catalogue()
    for opening in list(room.doors) + list(room.windows):
        cid, entry = _opening_entry(opening, catalogue)
        pose = plan_pose(opening.position, opening.yaw, opening.size, room.floor_y)
        x, y = _in_wall(room, opening.position, t)
        el = ET.SubElement(root, "doorOrWindow", {"catalogId": cid, "name": opening.name or entry.get("name", cid),
                                                  "model": entry["model"], "icon": entry.get("icon", "")})
        _pose_attrs(el, PlanPose(float(x), float(y), pose.elevation, pose.angle, pose.width, pose.height,
                                 max(pose.depth, t)))
        el.attrib.update({"movable": "false", "wallThickness": "1", "wallDistance": "0",
                          "cutOutShape": "M0,0 v1 h1 v-1 z", "wallCutOutOnBothSides": "true"})
        if level:
            el.set("level", level)
        if not el.get("icon"):
            del el.attrib["icon"]
    floor_cm = room.floor * 100.0
    corners = _outward_walls(floor_cm, t)
    n = len(corners)
    for i in range(n):
        a, b = corners[i], corners[(i + 1) % n]
        el = ET.SubElement(root, "wall", {"id": f"wall{i}", "wallAtStart": f"wall{(i - 1) % n}",
                                          "wallAtEnd": f"wall{(i + 1) % n}", "xStart": _num(a[0]), "yStart": _num(a[1]),
                                          "xEnd": _num(b[0]), "yEnd": _num(b[1]), "height": _num(height),
                                          "thickness": _num(t), "pattern": "hatchUp"})
        if level:
            el.set("level", level)
    el = ET.SubElement(root, "room", {"name": room.extra.get("name") or room.room_type.capitalize() or room.id,
                                      "areaVisible": "true"})
    if level:
        el.set("level", level)
    for x, y in floor_cm:
        ET.SubElement(el, "point", {"x": _num(x), "y": _num(y)})
    return root, level


# --------------------------------------------------------------------------- the document


def _leaves(parent, out: list) -> list:
    """``[(element, parent)]`` of the leaf pieces under ``parent`` in the reader's document order."""
    for child in parent:
        if child.tag == "furnitureGroup":
            _leaves(child, out)
        elif child.tag in _PIECE_TAGS:
            out.append((child, parent))
    return out


def _remove(root, doomed: list) -> None:
    """Remove leaf pieces (``(element, parent)``) and then every group they leave empty."""
    parents = {c: p for p in root.iter() for c in p}
    for el, parent in doomed:
        parent.remove(el)
        while parent is not root and parent.tag == "furnitureGroup" and not any(
                c.tag in _FURNITURE_TAGS for c in parent):
            up = parents[parent]
            up.remove(parent)
            parent = up


def _insert(root, elements: list) -> None:
    """Put new top-level pieces after the home's last top-level furniture (before its walls, rooms... when it has none)."""
    children = list(root)
    at = max((i + 1 for i, c in enumerate(children) if c.tag in _FURNITURE_TAGS), default=None)
    if at is None:
        at = next((i for i, c in enumerate(children) if c.tag in _AFTER_FURNITURE), len(children))
    for k, el in enumerate(elements):
        el.tail = "\n  "
        root.insert(at + k, el)


def _jar() -> str:
    from index.sources import source_path

    return str(source_path("sweethome3d", "sweethome3d.jar"))


def _own_folder(member: str) -> bool:
    """Whether a model member lies in a folder named after it (a multi-part model: ``box/box.obj``)."""
    folder = posixpath.dirname(member)
    return bool(folder) and posixpath.basename(folder) == posixpath.splitext(posixpath.basename(member))[0]


def _resolve_content(root, archive, packer: ContentPacker, source: str) -> None:
    """Make every content attribute of the document name an entry of the file being written: an entry of
    ``archive`` (a .sh3d) is copied with its folder; without an archive (an example home, a plain Home.xml),
    the member of the Sweet Home 3D jar it names is packed anew; URLs stay."""
    names = set(open_zip(str(archive)).names()) if archive is not None else set()
    jar = None
    for el in root.iter():
        for attr in CONTENT_ATTRS:
            value = el.get(attr)
            if not value or "://" in value or value.startswith("jar:"):
                continue
            try:
                member = safe_member_name(value)
            except ArchiveError:
                raise SynthesisError(f"{source}: <{el.tag}> {el.get('name', '')!r}: {attr}={value!r} escapes the "
                                     "archive") from None
            if archive is not None:  # as Sweet Home 3D reads a .sh3d: its own entries only
                if member not in names:
                    raise SynthesisError(f"{source}: <{el.tag}> {el.get('name', '')!r}: {attr}={value!r} is no entry "
                                         f"of {archive} (a damaged home?)")
                group = member.split("/", 1)[0]
                packer.copy_entries(str(archive), [n for n in names if n == group or n.startswith(group + "/")])
                continue
            jar = jar or _jar()
            z = open_zip(jar)
            if member not in z:
                raise SynthesisError(f"{source}: <{el.tag}> {el.get('name', '')!r}: {attr}={value!r} is not a member "
                                     f"of the Sweet Home 3D jar {jar}")
            if attr == "model":
                el.set(attr, packer.model_from_zip(jar, member, whole_folder=_own_folder(member)))
            else:
                el.set(attr, packer.single(z.read(member), key=("jar", member)))


# --------------------------------------------------------------------------- new pieces


def _is_catalogue(ref) -> bool:
    return ref is not None and ref.member is not None and ref.file_type == "obj"


def _icon(asset, packer: ContentPacker) -> str:
    """The catalogue icon of an asset (a member of its archive), else the plain icon."""
    ref = asset.mesh if asset is not None else None
    icon = (asset.extra.get("icon") or "").strip() if asset is not None else ""
    if _is_catalogue(ref) and icon:
        try:
            member = safe_member_name(icon)
            z = open_zip(ref.path)
            if member in z:
                return packer.single(z.read(member), key=("icon", ref.path, member))
        except ArchiveError:
            pass  # an icon that cannot be read: the plain one, a piece still shows
    return packer.single(plain_icon(), key=("icon", "plain"))


def _light_sources(asset) -> list:
    """The ``<lightSource>`` attributes of a catalogue light (its ``lightSourceX/Y/Z/Color/Diameter`` fields, cm
    of its catalogue size, as ratios of that size the way Sweet Home 3D's catalogue reader makes them); [] for
    anything else, or fields that do not parse (the piece is then written without light)."""
    extra = asset.extra if asset is not None else {}
    if not extra.get("lightSourceX"):
        return []
    try:
        cols = [extra.get(f"lightSource{k}", "").split() for k in ("X", "Y", "Z", "Color")]
        diam = extra.get("lightSourceDiameter", "").split()
        if len({len(c) for c in cols}) != 1 or (diam and len(diam) != len(cols[0])):
            return []
        w, h, d = (float(v) * 100.0 for v in asset.size)
        out = []
        for i, (x, y, z, color) in enumerate(zip(*cols)):
            rgb = int(color[1:], 16) if color.startswith("#") else int(color)
            src = {"x": _num(float(x) / w), "y": _num(float(y) / d), "z": _num(float(z) / h), "color": f"{rgb:08X}"}
            if diam:
                src["diameter"] = _num(float(diam[i]) / w)
            out.append(src)
        return out
    except (ValueError, ZeroDivisionError):
        return []


def _piece(obj, item, packer: ContentPacker, level, floor_y: float):
    """The ``<pieceOfFurniture>`` (a ``<light>`` for a catalogue light) of one arranged object, its model packed."""
    asset = getattr(item, "asset", None)
    ref = asset.mesh if asset is not None else None
    sources = _light_sources(asset)
    el = ET.Element("light" if sources else "pieceOfFurniture")
    if asset is not None and asset.id:
        el.set("catalogId", asset.id)
    el.set("name", obj.name or item.name or item.label or "piece")
    if asset is not None and asset.creator:
        el.set("creator", asset.creator)
    if ref is not None:
        multipart = (asset.extra.get("multiPartModel") or "").strip().lower() == "true" or (
            ref.member is not None and _own_folder(safe_member_name(ref.member)))
        model = packer.model_of_ref(ref, multipart=multipart)
    elif item.mesh is not None:
        model = packer.model_from_arrays(item.mesh[0], item.mesh[1], key=("item", item.spec))
    else:
        model = packer.box_model()
    el.set("model", model)
    el.set("icon", _icon(asset, packer))
    if level:
        el.set("level", level)
    _pose_attrs(el, plan_pose(obj.position, obj.yaw, obj.size, floor_y))
    rotation = tuple(float(v) for v in ref.rotation) if ref is not None else _IDENTITY
    if not np.allclose(rotation, _IDENTITY, atol=1e-12):
        el.set("modelRotation", " ".join(_num(v) for v in rotation))
    if ref is not None and ref.mirrored:
        el.set("modelMirrored", "true")
    if sources:
        el.set("power", "0.5")
        for src in sources:
            ET.SubElement(el, "lightSource", src)
    return el


def _kept(arrangement, own: list) -> dict:
    """``{object index: own piece index}`` of the arranged objects that are the room's own pieces, where they stood."""
    out = {}
    for k, obj in enumerate(arrangement.room.objects):
        if not obj.extra.get("fixed") or k >= len(own):
            continue
        mine = own[k]
        turn = abs((obj.yaw - mine.yaw + math.pi) % _TWO_PI - math.pi)
        if np.abs(np.asarray(obj.position) - mine.position).max() <= KEPT_TOL and turn <= KEPT_TOL:
            out[k] = k
    return out


def _home_bytes(root, entries: dict) -> bytes:
    xml = ET.tostring(root, encoding="utf-8", xml_declaration=True)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr(HOME_ENTRY, xml)
        for name in sorted(entries, key=lambda n: (len(n.split("/", 1)[0]), n)):
            z.writestr(name, entries[name])
    return buf.getvalue()


def write_sh3d(arrangement, path, home=None) -> Path:
    """Write an arrangement as a Sweet Home 3D home (module docstring); returns ``path``.

    Parameters
    ----------
    arrangement : Arrangement
        What :meth:`synthesis.online.arrange.Arranger.arrange` returned.
    path : str or Path
        The ``.sh3d`` to write (atomically: a temporary file renamed).
    home : Sh3dHome, str or Path, optional
        The home the arranged room belongs to, written back around it; None writes a new home of the room alone.

    Raises
    ------
    SynthesisError
        ``home`` holds no room with the arrangement's room id (its rooms are listed); a model that cannot be
        copied; a document naming content that is in neither its archive nor the Sweet Home 3D jar.
    CorpusError
        ``home`` cannot be read (:func:`~synthesis.readers.sh3d_file.read_sh3d`).
    """
    path = Path(path)
    room = arrangement.room
    if home is None:
        root, level = _new_home(room, path.name)
        archive, source, own, kept = None, str(path), [], {}
    else:
        if not isinstance(home, Sh3dHome):
            home = read_sh3d(home)
        target = home.room_by_id(room.id)
        if target is None:
            listing = "\n  ".join(room_line(r) for r in home.rooms)
            raise SynthesisError(f"{home.source}: the arranged room {room.id!r} is not one of the home's rooms:\n  {listing}")
        root = parse_home_document(home.xml, home.source)
        archive, source, level = home.archive, home.source, target.extra.get("level") or None
        own = list(target.objects)
        kept = _kept(arrangement, own)
        leaves = _leaves(root, [])
        keep_pieces = {int(own[j].extra["piece_index"]) for j in kept.values()}
        doomed = [leaves[int(o.extra["piece_index"])] for o in own if int(o.extra["piece_index"]) not in keep_pieces]
        _remove(root, doomed)
    taken = open_zip(str(archive)).names() if archive is not None else ()
    packer = ContentPacker(taken)
    _resolve_content(root, archive, packer, source)
    new = [_piece(obj, item, packer, level, room.floor_y)
           for k, (obj, item) in enumerate(zip(room.objects, arrangement.items)) if k not in kept]
    _insert(root, new)
    atomic_write_bytes(path, _home_bytes(root, packer.entries))
    return path
