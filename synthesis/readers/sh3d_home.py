"""Sweet Home 3D homes (``Home.xml``) read into :class:`~synthesis.room.Room` objects.

Sources read: the 9 example homes inside the cached Sweet Home 3D jar
(``com/eteks/sweethome3d/io/resources/examples/*.xml``, read in place),
``.sh3d`` files (a zip holding an entry ``Home.xml``) and plain XML files.
XML is untrusted: it is parsed with ``defusedxml.ElementTree`` only, so entity
declarations (the "billion laughs" bomb) and external references are refused.

Two steps, kept apart:

1. :func:`parse_home` reads the document as it is (centimetres, plan y
   pointing down the screen, angles clockwise on the plan) into plain records:
   :class:`Level`, :class:`RoomRecord`, :class:`WallRecord`,
   :class:`PieceRecord` (furniture, lights, doors and windows, with
   ``<furnitureGroup>`` flattened to its leaf pieces).
2. :func:`read_home_xml` converts those records to our convention
   (docs/design.md, "Coordinates") and assigns pieces to rooms.

Conversion (the only place it happens)
--------------------------------------
* plan ``(x, y)`` cm -> world ``(x / 100, z = y / 100)`` m; world y is up. The
  frame stays right-handed: seen from above with x to the right, plan y (and
  so world z) points down the screen and y points at the viewer.
* A piece's ``angle`` ``a`` (radians, clockwise on the plan) -> ``yaw =
  wrap(-a)``. At angle ``a`` the model's front (OBJ +z, plan +y at ``a = 0``)
  faces plan ``(-sin a, cos a)`` = world (x, z) ``(-sin a, cos a)`` =
  ``(sin yaw, cos yaw)``; its width axis ``(cos a, sin a)`` is the local x axis
  :meth:`PlacedObject.footprint` uses for that yaw.
* Position: ``x, y`` is the centre of the footprint; world y of the bottom is
  ``(elevation + level elevation) / 100``.
* Size: ``(widthInPlan, heightInPlan, depthInPlan) / 100`` when the file gives
  them (pieces with a roll or pitch: roofs, beams, slopes), else ``(width,
  height, depth) / 100``: the box the piece fills in its own (yawed) frame,
  which is what collision needs. The raw width/height/depth (cm),
  ``modelMirrored``, ``modelRotation``, ``roll`` and ``pitch`` are kept in
  ``extra`` for the placement chain (:mod:`synthesis.readers.sh3d_place`).

Decisions (the format leaves these to the reader)
-------------------------------------------------
* **Groups**: a ``<furnitureGroup>`` (nested to any depth) contributes its leaf
  pieces only. Children carry absolute coordinates (checked on the 9 example
  homes: every child's footprint lies in its group's box); a child without a
  ``level`` takes its group's. ``extra['group']`` holds the group names,
  outermost first, joined by ``/``.
* **Visibility**: a level's ``visible='false'`` is a viewing toggle (the
  upper floors of a house are hidden while its ground floor is edited), so its
  rooms and pieces are kept, marked ``extra['level_visible'] = 'false'``. A
  piece with ``visible='false'`` was hidden by the designer and is not part
  of the home as shown: it is skipped with reason ``"invisible piece"``.
* **Lights** (``<light>``) are furniture, with ``extra['kind'] = 'light'``
  (other pieces: ``'furniture'``).
* **Doors and windows** (``<doorOrWindow>``) become :class:`Opening` objects:
  ``kind = 'door'`` when the word "door" appears (any case) in the name or
  the catalogue id (``Door``, ``Front door``, ``Door frame``, ``Double door``),
  else ``'window'`` (so a "French window" is a window). An opening is attached
  to every room (same level) whose boundary it lies in: at least half of its
  width segment, drawn through the centre of the part that sits in the wall
  (``wallThickness``/``wallDistance``: an open door's footprint reaches far
  out of its wall), lies within ``t + OPENING_TOL_CM`` of the room's polygon,
  ``t`` being the thickness of the nearest wall of its level (its own depth
  when the level has no wall). A door between two rooms is in both; an
  opening in a partition standing inside a room (an arch) is in that room.
  An opening near no room is skipped (``"opening on no room boundary"``).
* **Room of a piece**: the room of the same level whose polygon covers the
  footprint centre (shapely; concave and self-touching polygons work, invalid
  ones are repaired with ``make_valid``). When several do (a ceiling-only
  room drawn over others, a terrace around the house), a room with a visible
  floor wins, then the smallest. A piece in no room is skipped with reason
  ``"outside every room"``.
* **Walls**: a wall goes to every room of its level that it bounds or stands
  in: at least ``min(WALL_MIN_OVERLAP_CM, half its length)`` of its centre
  line (the arc, for a round wall) lies within ``thickness / 2 + WALL_TOL_CM``
  of the room's polygon (so a wall ending against a room from outside, at a
  T-junction, is not that room's). A wall touching no room is skipped
  (``"wall on no room boundary"``). :class:`Wall` is straight: a round wall
  is stored as its chord. Its height is ``max(height, heightAtEnd)``, else
  its level's height, else the home's ``wallHeight``. Each room gets its own
  :class:`Wall` objects.
* **Rooms**: ``room_type`` is the name lower-cased with a trailing number
  (``"Bedroom #2"`` -> ``"bedroom"``) removed; unnamed rooms get ``""``. The
  id is ``sh3d-homes/<home>/<index>-<slug of name>``, ``index`` the room's
  position among the document's ``<room>`` elements. Height: the level's
  height, else the home's ``wallHeight``, else 250 cm. ``floor_y`` is the
  level's elevation. A room whose polygon has fewer than 3 distinct points or
  no area is skipped (``"bad room polygon"``).
* **Catalogue**: when a catalogue (any mapping or set keyed by catalogue id)
  is given, a piece whose ``catalogId`` is missing from it is skipped with
  reason ``"unknown catalogue id"``.
* An element with a missing or non-numeric required attribute is skipped
  (``"malformed <tag>"``); a document that is not XML, is refused by
  defusedxml, has no ``<home>`` root or a malformed ``<level>`` raises
  :class:`CorpusError` naming the file.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as _stdlib_et  # only for its ParseError type; parsing is defusedxml's
from dataclasses import dataclass, field, replace
from pathlib import Path

import defusedxml
import defusedxml.ElementTree as DET
import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon

from index.errors import ArchiveError
from index.labels import label_from_name
from index.safezip import SafeZip

from ..errors import CorpusError, RoomError
from ..room import Opening, PlacedObject, Room, Wall, wrap_angle
from .report import ReaderResult, Skipped

__all__ = [
    "SOURCE",
    "EXAMPLES_PREFIX",
    "Level",
    "RoomRecord",
    "WallRecord",
    "PieceRecord",
    "HomeDocument",
    "parse_home_document",
    "parse_piece",
    "parse_home",
    "convert_home",
    "read_home_xml",
    "read_home_file",
    "example_home_names",
    "example_home_xml",
    "parse_example_homes",
    "load_example_homes",
    "opening_kind",
]

#: Corpus name of rooms read here (``Room.source``, first part of ``Room.id``).
SOURCE = "sh3d-homes"
#: Folder of the example homes inside the Sweet Home 3D jar.
EXAMPLES_PREFIX = "com/eteks/sweethome3d/io/resources/examples/"
#: Home wall height when the document gives none (Sweet Home 3D's default), cm.
DEFAULT_WALL_HEIGHT_CM = 250.0

# Tolerances, all in plan centimetres, in one place.
#: extra distance beyond the wall thickness within which an opening lies on a room boundary
OPENING_TOL_CM = 5.0
#: share of an opening's width that must lie near a room's boundary
OPENING_MIN_FRACTION = 0.5
#: extra distance beyond half the wall thickness within which a wall bounds a room
WALL_TOL_CM = 5.0
#: length of wall centre line near the boundary that makes a wall bound a room (capped at half its length)
WALL_MIN_OVERLAP_CM = 50.0
#: segments per radian when a round wall's arc is sampled
ARC_SEGMENTS_PER_RADIAN = 16

_PIECE_TAGS = ("pieceOfFurniture", "light", "doorOrWindow")


# --------------------------------------------------------------------------- records


@dataclass(frozen=True)
class Level:
    """A ``<level>``: elevation (of its floor's top), height and floor thickness, cm."""

    id: str
    name: str = ""
    elevation: float = 0.0
    height: float = DEFAULT_WALL_HEIGHT_CM
    floor_thickness: float = 12.0
    visible: bool = True
    elevation_index: int = 0


@dataclass(frozen=True)
class RoomRecord:
    """A ``<room>`` as written: plan points ``(n, 2)`` cm (any orientation)."""

    index: int
    name: str
    level: str | None
    points: np.ndarray
    floor_visible: bool = True
    ceiling_visible: bool = True


@dataclass(frozen=True)
class WallRecord:
    """A ``<wall>`` as written, plan cm; ``arc_extent`` radians or None."""

    index: int
    id: str
    level: str | None
    start: np.ndarray
    end: np.ndarray
    thickness: float
    height: float | None = None
    height_at_end: float | None = None
    arc_extent: float | None = None

    def centre_line(self) -> np.ndarray:
        """The centre line as ``(k, 2)`` plan points: the segment, or the sampled arc.

        Sweet Home 3D's arc (fitted on the example home with a round wall):
        the circle centre is ``mid + n * (L / 2) / tan(ext / 2)`` with ``n``
        the left normal ``(-dy, dx) / L`` of the chord, and the arc sweeps
        ``ext`` from the start point.
        """
        s, e = np.asarray(self.start, float), np.asarray(self.end, float)
        ext = self.arc_extent
        chord = e - s
        length = float(np.hypot(*chord))
        if ext is None or abs(ext) < 1e-6 or length < 1e-9:
            return np.stack([s, e])
        normal = np.array([-chord[1], chord[0]]) / length
        centre = (s + e) / 2.0 + normal * (length / 2.0) / math.tan(ext / 2.0)
        radius = float(np.hypot(*(s - centre)))
        a0 = math.atan2(s[1] - centre[1], s[0] - centre[0])
        n = max(2, int(math.ceil(abs(ext) * ARC_SEGMENTS_PER_RADIAN)) + 1)
        ang = a0 + np.linspace(0.0, ext, n)
        pts = centre + radius * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        pts[0], pts[-1] = s, e
        return pts


@dataclass(frozen=True)
class PieceRecord:
    """One leaf piece (furniture, light, door or window) as written, cm and radians.

    Attributes
    ----------
    source : str
        File (and member) it came from.
    index : int
        Position among the document's leaf pieces (document order).
    tag : str
        ``pieceOfFurniture``, ``light`` or ``doorOrWindow``.
    kind : str
        ``furniture``, ``light``, ``door`` or ``window`` (see :func:`opening_kind`).
    catalog_id, name, model : str
        ``catalogId``, ``name`` and ``model`` (a member path of ``archive``,
        or of the Sweet Home 3D jar when ``archive`` is None).
    archive : str or None
        The zip the model lives in (a ``.sh3d`` file), None for the jar.
    x, y : float
        Plan centre of the footprint, cm.
    elevation : float
        Bottom above its level's floor, cm.
    angle : float
        Radians, clockwise on the plan.
    width, height, depth : float
        Model size, cm.
    width_in_plan, height_in_plan, depth_in_plan : float
        The box after roll and pitch, cm (equal to width/height/depth when the
        file omits them).
    has_plan_size : bool
        Whether the file gave any ``*InPlan`` attribute.
    model_mirrored : bool
    model_rotation : tuple of 9 float or None
        Row-major 3x3 ``modelRotation`` when the piece has one.
    roll, pitch : float
        Radians.
    level : str or None
    level_elevation : float
        Elevation of that level, cm (0 when there are no levels).
    visible : bool
    group : str
        Enclosing group names, outermost first, joined by ``/``.
    wall_thickness, wall_distance : float or None
        Doors and windows: the part in the wall, as fractions of the depth.
    """

    source: str
    index: int
    tag: str
    kind: str
    catalog_id: str
    name: str
    model: str
    x: float
    y: float
    elevation: float
    angle: float
    width: float
    height: float
    depth: float
    width_in_plan: float
    height_in_plan: float
    depth_in_plan: float
    has_plan_size: bool = False
    model_mirrored: bool = False
    model_rotation: tuple | None = None
    roll: float = 0.0
    pitch: float = 0.0
    level: str | None = None
    level_elevation: float = 0.0
    visible: bool = True
    group: str = ""
    archive: str | None = None
    wall_thickness: float | None = None
    wall_distance: float | None = None

    @property
    def wall_centre(self) -> np.ndarray:
        """``(2,)`` plan cm: centre of the part of a door or window that sits in its wall.

        ``wallThickness`` and ``wallDistance`` are fractions of the depth,
        measured from the back face (local -z); without them, the footprint
        centre. (Checked on the example homes: these points lie within 5 cm
        of a wall centre line, the footprint centres of open doors up to 60 cm.)
        """
        centre = np.array([self.x, self.y])
        if self.wall_thickness is None:
            return centre
        offset = self.depth_in_plan * (-0.5 + (self.wall_distance or 0.0) + self.wall_thickness / 2.0)
        return centre + offset * np.array([-math.sin(self.angle), math.cos(self.angle)])

    @property
    def plan_size(self) -> np.ndarray:
        """``(3,)`` cm: (width, height, depth) of the box in the piece's plan frame."""
        return np.array([self.width_in_plan, self.height_in_plan, self.depth_in_plan])

    @property
    def world_position(self) -> np.ndarray:
        """``(3,)`` m: world (x, bottom y, z) of the footprint centre."""
        return np.array([self.x, self.elevation + self.level_elevation, self.y]) / 100.0

    @property
    def yaw(self) -> float:
        """World yaw, radians in [-pi, pi): ``wrap(-angle)``."""
        return float(wrap_angle(-self.angle))

    @property
    def label(self) -> str:
        """Item name used in reports: ``tag index 'name' (catalogId)``."""
        return f"{self.tag} {self.index} {self.name!r} ({self.catalog_id or 'no catalogId'})"


@dataclass
class HomeDocument:
    """A parsed ``Home.xml``: records in the file's own units, plus what was skipped."""

    source: str
    home: str
    wall_height: float
    levels: dict
    rooms: list = field(default_factory=list)
    walls: list = field(default_factory=list)
    pieces: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    archive: str | None = None


# --------------------------------------------------------------------------- parsing


def parse_home_document(data, name: str):
    """Parse ``Home.xml`` bytes or text with defusedxml; return the ``<home>`` element.

    Raises
    ------
    CorpusError
        Not well-formed XML, refused by defusedxml (entity declarations,
        external references), or a root other than ``<home>``; names ``name``.
    """
    if isinstance(data, bytearray):
        data = bytes(data)
    if not isinstance(data, (bytes, str)):
        raise CorpusError(f"{name}: expected Home.xml as bytes or str, got {type(data).__name__}")
    try:
        root = DET.fromstring(data, forbid_dtd=False, forbid_entities=True, forbid_external=True)
    except defusedxml.DefusedXmlException as exc:
        raise CorpusError(
            f"{name}: refused by defusedxml ({type(exc).__name__}: {exc}); Home.xml must not declare "
            "entities or reference external resources"
        ) from None
    except _stdlib_et.ParseError as exc:
        raise CorpusError(f"{name}: not well-formed XML ({exc})") from None
    if root.tag != "home":
        raise CorpusError(f"{name}: expected a <home> root element (Sweet Home 3D Home.xml), found <{root.tag}>")
    return root


def _where(source: str, el, index=None) -> str:
    ident = el.get("id") or el.get("name") or ""
    pos = f" #{index}" if index is not None else ""
    return f"{source}: <{el.tag}>{pos}" + (f" {ident!r}" if ident else "")


def _num(el, attr: str, where: str, default=None) -> float:
    raw = el.get(attr)
    if raw is None:
        if default is None:
            raise CorpusError(f"{where}: missing attribute {attr!r}")
        return float(default)
    try:
        value = float(raw)
    except ValueError:
        raise CorpusError(f"{where}: attribute {attr}={raw!r} is not a number") from None
    if not math.isfinite(value):
        raise CorpusError(f"{where}: attribute {attr}={raw!r} is not finite")
    return value


def _opt(el, attr: str, where: str):
    return None if el.get(attr) is None else _num(el, attr, where)


def _bool(el, attr: str, default: bool) -> bool:
    raw = el.get(attr)
    return default if raw is None else raw.strip().lower() == "true"


def opening_kind(name: str, catalog_id: str) -> str:
    """``"door"`` when "door" (any case) is in the name or catalogue id, else ``"window"``."""
    return "door" if "door" in f"{name} {catalog_id}".lower() else "window"


def parse_piece(el, source: str = "<element>", index: int = 0, level: str | None = None,
                level_elevation: float = 0.0, group: str = "", archive: str | None = None) -> PieceRecord:
    """A :class:`PieceRecord` from a ``<pieceOfFurniture>``, ``<light>`` or ``<doorOrWindow>``.

    ``level`` is used when the element has no ``level`` attribute (a group
    child inherits its group's).

    Raises
    ------
    CorpusError
        Wrong tag, or a missing / non-numeric required attribute.
    """
    where = _where(source, el, index)
    if el.tag not in _PIECE_TAGS:
        raise CorpusError(f"{where}: expected one of {list(_PIECE_TAGS)}, found <{el.tag}>")
    width, height, depth = (_num(el, k, where) for k in ("width", "height", "depth"))
    if min(width, height, depth) < 0:
        raise CorpusError(f"{where}: negative size ({width}, {height}, {depth}) cm")
    rot = el.get("modelRotation")
    rotation = None
    if rot is not None:
        try:
            rotation = tuple(float(v) for v in rot.split())
        except ValueError:
            rotation = ()
        if len(rotation) != 9 or not all(math.isfinite(v) for v in rotation):
            raise CorpusError(f"{where}: modelRotation={rot!r} is not 9 numbers (a row-major 3x3 matrix)")
    in_plan = [el.get(k) is not None for k in ("widthInPlan", "heightInPlan", "depthInPlan")]
    name = el.get("name", "")
    catalog_id = el.get("catalogId", "")
    kind = {"pieceOfFurniture": "furniture", "light": "light"}.get(el.tag) or opening_kind(name, catalog_id)
    return PieceRecord(
        source=source,
        index=index,
        tag=el.tag,
        kind=kind,
        catalog_id=catalog_id,
        name=name,
        model=el.get("model", ""),
        x=_num(el, "x", where),
        y=_num(el, "y", where),
        elevation=_num(el, "elevation", where, 0.0),
        angle=_num(el, "angle", where, 0.0),
        width=width,
        height=height,
        depth=depth,
        width_in_plan=_num(el, "widthInPlan", where, width),
        height_in_plan=_num(el, "heightInPlan", where, height),
        depth_in_plan=_num(el, "depthInPlan", where, depth),
        has_plan_size=any(in_plan),
        model_mirrored=_bool(el, "modelMirrored", False),
        model_rotation=rotation,
        roll=_num(el, "roll", where, 0.0),
        pitch=_num(el, "pitch", where, 0.0),
        level=el.get("level", level),
        level_elevation=float(level_elevation),
        visible=_bool(el, "visible", True),
        group=group,
        archive=archive,
        wall_thickness=_opt(el, "wallThickness", where),
        wall_distance=_opt(el, "wallDistance", where),
    )


def _parse_levels(root, source: str) -> dict:
    levels = {}
    for i, el in enumerate(root.iter("level")):
        where = _where(source, el, i)
        lid = el.get("id")
        if not lid:
            raise CorpusError(f"{where}: a <level> needs an 'id' attribute")
        if lid in levels:
            raise CorpusError(f"{where}: level id {lid!r} is declared twice")
        try:
            eindex = int(el.get("elevationIndex", "0"))
        except ValueError:
            raise CorpusError(f"{where}: elevationIndex={el.get('elevationIndex')!r} is not an integer") from None
        levels[lid] = Level(
            id=lid,
            name=el.get("name", ""),
            elevation=_num(el, "elevation", where),
            height=_num(el, "height", where, DEFAULT_WALL_HEIGHT_CM),
            floor_thickness=_num(el, "floorThickness", where, 12.0),
            visible=_bool(el, "visible", True),
            elevation_index=eindex,
        )
    return levels


def _walk_pieces(el, doc: HomeDocument, groups: tuple, level: str | None, counter: list) -> None:
    """Append the leaf pieces under ``el`` (a ``<home>`` or ``<furnitureGroup>``) in document order."""
    for child in el:
        if child.tag == "furnitureGroup":
            _walk_pieces(child, doc, groups + (child.get("name", "group"),), child.get("level", level), counter)
        elif child.tag in _PIECE_TAGS:
            index = counter[0]
            counter[0] += 1
            try:
                rec = parse_piece(child, doc.source, index, level=level, group="/".join(groups), archive=doc.archive)
            except CorpusError as exc:
                doc.skipped.append(Skipped(doc.source, f"{child.tag} {index} {child.get('name', '')!r}",
                                           f"malformed {child.tag}", str(exc)))
                continue
            lev = doc.levels.get(rec.level) if rec.level is not None else None
            if lev is not None:
                rec = replace(rec, level_elevation=lev.elevation)
            doc.pieces.append(rec)


def parse_home(data, name: str, home: str | None = None, archive: str | None = None) -> HomeDocument:
    """Read a ``Home.xml`` document into records (no unit conversion).

    Parameters
    ----------
    data : bytes or str
        The document.
    name : str
        Where it came from (a file, ``archive!member``): used in every error
        and :class:`Skipped`.
    home : str, optional
        Short home name for ids; default: the stem of ``name``.
    archive : str, optional
        The zip holding the pieces' models (a ``.sh3d`` file); None: the jar.

    Raises
    ------
    CorpusError
        See :func:`parse_home_document`; also a malformed ``<level>``.
    """
    root = parse_home_document(data, name)
    where = _where(name, root)
    doc = HomeDocument(
        source=name,
        home=home or _home_name(name),
        wall_height=_num(root, "wallHeight", where, DEFAULT_WALL_HEIGHT_CM),
        levels=_parse_levels(root, name),
        archive=None if archive is None else str(archive),
    )
    for i, el in enumerate(root.iter("room")):
        w = _where(name, el, i)
        try:
            pts = np.array([[_num(p, "x", w), _num(p, "y", w)] for p in el.iter("point")], dtype=np.float64)
        except CorpusError as exc:
            doc.skipped.append(Skipped(name, f"room {i} {el.get('name', '')!r}", "malformed room", str(exc)))
            continue
        doc.rooms.append(RoomRecord(
            index=i,
            name=(el.get("name") or "").strip(),
            level=el.get("level"),
            points=pts.reshape(-1, 2),
            floor_visible=_bool(el, "floorVisible", True),
            ceiling_visible=_bool(el, "ceilingVisible", True),
        ))
    for i, el in enumerate(root.iter("wall")):
        w = _where(name, el, i)
        try:
            doc.walls.append(WallRecord(
                index=i,
                id=el.get("id", f"wall{i}"),
                level=el.get("level"),
                start=np.array([_num(el, "xStart", w), _num(el, "yStart", w)]),
                end=np.array([_num(el, "xEnd", w), _num(el, "yEnd", w)]),
                thickness=_num(el, "thickness", w),
                height=_opt(el, "height", w),
                height_at_end=_opt(el, "heightAtEnd", w),
                arc_extent=_opt(el, "arcExtent", w),
            ))
        except CorpusError as exc:
            doc.skipped.append(Skipped(name, f"wall {i} {el.get('id', '')!r}", "malformed wall", str(exc)))
    _walk_pieces(root, doc, (), None, [0])
    return doc


def _home_name(name: str) -> str:
    base = str(name).split("!")[0]
    return Path(base).stem or str(name)


# --------------------------------------------------------------------------- conversion


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "room"


def _room_type(name: str) -> str:
    text = " ".join(name.lower().split())
    return re.sub(r"\s*(#\s*)?\d+$", "", text).strip()


def _plan_polygon(points: np.ndarray):
    """Shapely area of a room's plan points; an invalid (self-crossing) ring is repaired."""
    poly = Polygon(points)
    if not poly.is_valid:
        # make_valid may return a collection holding stray lines: keep the areas only
        parts = [g for g in shapely.get_parts(shapely.make_valid(poly)) if g.area > 0]
        poly = shapely.union_all(parts) if parts else poly
    return poly


@dataclass
class _RoomSlot:
    record: RoomRecord
    room: Room
    geom: object  # shapely (multi)polygon, plan cm


def _level_of(doc: HomeDocument, level_id, what: str, item: str, result: ReaderResult):
    """``(ok, Level or None)``; records a skip for an undeclared level."""
    if level_id is None:
        return True, None
    lev = doc.levels.get(level_id)
    if lev is None:
        result.skip(doc.source, item, "unknown level",
                    f"{what} names level {level_id!r}; declared: {sorted(doc.levels)}")
        return False, None
    return True, lev


def _build_rooms(doc: HomeDocument, result: ReaderResult) -> list:
    slots = []
    for rec in doc.rooms:
        item = f"room {rec.index} {rec.name!r}"
        ok, lev = _level_of(doc, rec.level, "room", item, result)
        if not ok:
            continue
        height = lev.height if lev is not None else doc.wall_height
        room_id = f"{SOURCE}/{doc.home}/{rec.index}-{_slug(rec.name)}"
        try:
            room = Room(
                id=room_id,
                floor=rec.points / 100.0,
                height=height / 100.0,
                room_type=_room_type(rec.name),
                source=SOURCE,
                floor_y=(lev.elevation if lev is not None else 0.0) / 100.0,
                extra={
                    "home": doc.home,
                    "file": doc.source,
                    "name": rec.name,
                    "level": rec.level or "",
                    "level_visible": "true" if lev is None or lev.visible else "false",
                    "floor_visible": "true" if rec.floor_visible else "false",
                    "ceiling_visible": "true" if rec.ceiling_visible else "false",
                },
            )
        except RoomError as exc:
            result.skip(doc.source, item, "bad room polygon", str(exc))
            continue
        geom = _plan_polygon(rec.points)
        slots.append(_RoomSlot(rec, room, geom))
    return slots


def _room_for_point(slots, level, x: float, y: float):
    pt = Point(x, y)
    hits = [s for s in slots if s.record.level == level and s.geom.covers(pt)]
    if not hits:
        return None
    return min(hits, key=lambda s: (not s.record.floor_visible, s.geom.area))


def _wall_height(doc: HomeDocument, wall: WallRecord, lev) -> float:
    heights = [h for h in (wall.height, wall.height_at_end) if h is not None]
    if heights:
        return max(heights)
    return lev.height if lev is not None else doc.wall_height


def _attach_walls(doc: HomeDocument, slots, result: ReaderResult) -> None:
    for wall in doc.walls:
        item = f"wall {wall.index} {wall.id!r}"
        ok, lev = _level_of(doc, wall.level, "wall", item, result)
        if not ok:
            continue
        line = LineString(wall.centre_line())
        need = min(WALL_MIN_OVERLAP_CM, 0.5 * line.length)
        reach = wall.thickness / 2.0 + WALL_TOL_CM
        height = _wall_height(doc, wall, lev) / 100.0
        touched = 0
        for s in slots:
            if s.record.level != wall.level or s.geom.distance(line) > reach:
                continue
            if line.intersection(s.geom.buffer(reach)).length >= need:
                s.room.walls.append(Wall(start=wall.start / 100.0, end=wall.end / 100.0,
                                         thickness=wall.thickness / 100.0, height=height,
                                         centre=wall.centre_line() / 100.0 if wall.arc_extent else None))
                touched += 1
        if not touched:
            result.skip(doc.source, item, "wall on no room boundary",
                        f"level {wall.level or '-'}, from {tuple(wall.start)} to {tuple(wall.end)} cm")


def _nearest_wall_thickness(doc: HomeDocument, level, x: float, y: float):
    pt = Point(x, y)
    best = None
    for wall in doc.walls:
        if wall.level != level:
            continue
        d = LineString(wall.centre_line()).distance(pt)
        if best is None or d < best[0]:
            best = (d, wall.thickness)
    return None if best is None else best[1]


def _object_extra(doc: HomeDocument, rec: PieceRecord, lev) -> dict:
    return {
        "kind": rec.kind,
        "home": doc.home,
        "file": doc.source,
        "level": rec.level or "",
        "level_visible": "true" if lev is None or lev.visible else "false",
        "group": rec.group,
        "piece_index": float(rec.index),
        "model": rec.model,
        "model_archive": rec.archive or "",
        "model_rotation": "" if rec.model_rotation is None else " ".join(repr(v) for v in rec.model_rotation),
        "model_mirrored": "true" if rec.model_mirrored else "false",
        "roll": rec.roll,
        "pitch": rec.pitch,
        "angle": rec.angle,
        "x_cm": rec.x,
        "y_cm": rec.y,
        "elevation_cm": rec.elevation,
        "level_elevation_cm": rec.level_elevation,
        "width_cm": rec.width,
        "height_cm": rec.height,
        "depth_cm": rec.depth,
    }


def _place(doc: HomeDocument, slots, catalogue, result: ReaderResult) -> None:
    for rec in doc.pieces:
        ok, lev = _level_of(doc, rec.level, rec.tag, rec.label, result)
        if not ok:
            continue
        if not rec.visible:
            result.skip(doc.source, rec.label, "invisible piece", "visible='false' in the file")
            continue
        if catalogue is not None and rec.catalog_id not in catalogue:
            result.skip(doc.source, rec.label, "unknown catalogue id",
                        f"catalogId {rec.catalog_id!r} is not in the given catalogue" if rec.catalog_id
                        else "the piece has no catalogId")
            continue
        position, yaw, size = rec.world_position, rec.yaw, rec.plan_size / 100.0
        if rec.tag == "doorOrWindow":
            _attach_opening(doc, slots, rec, position, yaw, size, result)
            continue
        slot = _room_for_point(slots, rec.level, rec.x, rec.y)
        if slot is None:
            result.skip(doc.source, rec.label, "outside every room",
                        f"level {rec.level or '-'}, plan centre ({rec.x:.1f}, {rec.y:.1f}) cm")
            continue
        slot.room.objects.append(PlacedObject(
            asset_key=rec.catalog_id or rec.model,
            category=label_from_name(rec.name),
            position=position,
            yaw=yaw,
            size=size,
            name=rec.name,
            extra=_object_extra(doc, rec, lev),
        ))


def _attach_opening(doc: HomeDocument, slots, rec: PieceRecord, position, yaw, size, result: ReaderResult) -> None:
    thickness = _nearest_wall_thickness(doc, rec.level, *rec.wall_centre)
    if thickness is None:
        thickness = rec.depth_in_plan
    reach = thickness + OPENING_TOL_CM
    half = rec.width_in_plan / 2.0
    axis = np.array([math.cos(rec.angle), math.sin(rec.angle)])
    centre = rec.wall_centre
    segment = LineString([centre - half * axis, centre + half * axis]) if half > 0 else Point(*centre)
    attached = 0
    for s in slots:
        if s.record.level != rec.level or s.geom.distance(segment) > reach:
            continue
        near = segment.intersection(s.geom.buffer(reach))
        if half > 0 and near.length < OPENING_MIN_FRACTION * 2.0 * half:
            continue
        opening = Opening(kind=rec.kind, position=position, yaw=yaw, size=size, name=rec.name,
                          asset_key=rec.catalog_id or rec.model)
        (s.room.doors if rec.kind == "door" else s.room.windows).append(opening)
        attached += 1
    if not attached:
        result.skip(doc.source, rec.label, "opening on no room boundary",
                    f"level {rec.level or '-'}, plan centre ({rec.x:.1f}, {rec.y:.1f}) cm, reach {reach:.1f} cm")


def convert_home(doc: HomeDocument, catalogue=None) -> ReaderResult:
    """Rooms (our convention) from a parsed :class:`HomeDocument`; see the module docstring."""
    result = ReaderResult(skipped=list(doc.skipped))
    result.source_counts.update(p.kind for p in doc.pieces)
    result.source_counts.update(rooms=len(doc.rooms), walls=len(doc.walls))
    slots = _build_rooms(doc, result)
    _attach_walls(doc, slots, result)
    _place(doc, slots, catalogue, result)
    result.rooms.extend(s.room for s in slots)
    return result


def read_home_xml(data, name: str, home: str | None = None, catalogue=None, archive: str | None = None) -> ReaderResult:
    """Rooms of one ``Home.xml`` document.

    Parameters
    ----------
    data : bytes or str
        The document.
    name : str
        Its file (or ``archive!member``), named in errors and skips.
    home : str, optional
        Home name for room ids (default: stem of ``name``).
    catalogue : mapping or set keyed by catalogue id, optional
        When given, pieces whose ``catalogId`` is not in it are skipped
        (``"unknown catalogue id"``).
    archive : str, optional
        Zip holding the models (a ``.sh3d``), recorded for the placement chain.

    Raises
    ------
    CorpusError
        The document cannot be read (see :func:`parse_home_document`).
    """
    return convert_home(parse_home(data, name, home=home, archive=archive), catalogue=catalogue)


def _read_sh3d(path: Path) -> bytes:
    try:
        z = SafeZip(path)
    except ArchiveError as exc:
        raise CorpusError(f"{path}: cannot open as a .sh3d zip: {exc}") from None
    with z:
        if "Home.xml" not in z:
            raise CorpusError(
                f"{path}: the zip has no 'Home.xml' entry (files saved before Sweet Home 3D 5.3 hold only the "
                f"serialised 'Home' entry, which furnish cannot read); entries: {sorted(z.names())[:10]}"
            )
        try:
            return z.read("Home.xml")
        except ArchiveError as exc:
            raise CorpusError(f"{path}: cannot read its Home.xml: {exc}") from None


def read_home_file(path, catalogue=None) -> ReaderResult:
    """Rooms of a ``.sh3d`` file (zip holding ``Home.xml``) or a plain ``Home.xml`` file.

    The kind is taken from the suffix (``.sh3d``/``.zip`` vs ``.xml``), else
    from the content (a zip starts with ``PK``).

    Raises
    ------
    CorpusError
        Missing file, truncated or damaged zip, no ``Home.xml`` entry, or an
        unreadable document; the message names the file.
    """
    path = Path(path)
    if not path.is_file():
        raise CorpusError(f"{path}: no such file (expected a .sh3d or Home.xml file)")
    suffix = path.suffix.lower()
    if suffix != ".xml" and suffix not in (".sh3d", ".zip"):
        with path.open("rb") as fh:
            suffix = ".zip" if fh.read(2) == b"PK" else ".xml"
    if suffix in (".sh3d", ".zip"):
        data = _read_sh3d(path)
        return read_home_xml(data, f"{path}!Home.xml", home=path.stem, catalogue=catalogue, archive=str(path))
    return read_home_xml(path.read_bytes(), str(path), home=path.stem, catalogue=catalogue)


# --------------------------------------------------------------------------- the example homes


def _jar_path(jar=None) -> Path:
    if jar is not None:
        return Path(jar)
    from index.sources import source_path

    return source_path("sweethome3d", "sweethome3d.jar")


def example_home_names(jar=None) -> list:
    """Names (file stems) of the example homes in the jar, sorted."""
    from index.meshio import open_zip

    z = open_zip(str(_jar_path(jar)))
    return sorted(n[len(EXAMPLES_PREFIX):-4] for n in z.names()
                  if n.startswith(EXAMPLES_PREFIX) and n.endswith(".xml") and "/" not in n[len(EXAMPLES_PREFIX):])


def _select(home, names: list) -> list:
    if home is None:
        return names
    wanted = [home] if isinstance(home, str) else list(home)
    unknown = [h for h in wanted if h not in names]
    if unknown:
        raise CorpusError(f"unknown example home(s) {unknown}; expected some of {names}")
    return wanted


def example_home_xml(home: str, jar=None) -> bytes:
    """The ``Home.xml`` bytes of one example home, read in place from the jar."""
    from index.meshio import open_zip

    jar = _jar_path(jar)
    _select(home, example_home_names(jar))
    try:
        return open_zip(str(jar)).read(f"{EXAMPLES_PREFIX}{home}.xml")
    except ArchiveError as exc:
        raise CorpusError(f"{jar}: cannot read example home {home!r}: {exc}") from None


def parse_example_homes(home=None, jar=None) -> list:
    """:class:`HomeDocument` of each selected example home (all 9 by default)."""
    jar = _jar_path(jar)
    return [parse_home(example_home_xml(h, jar), f"{jar}!{EXAMPLES_PREFIX}{h}.xml", home=h)
            for h in _select(home, example_home_names(jar))]


def load_example_homes(home=None, catalogue=None, jar=None) -> ReaderResult:
    """Rooms of the example homes shipped in the Sweet Home 3D jar.

    Parameters
    ----------
    home : str or list of str, optional
        Home name(s) (file stems such as ``"Studio"``); default all 9.
    catalogue : mapping or set keyed by catalogue id, optional
        See :func:`read_home_xml`.
    jar : path, optional
        The jar; default the cached ``sweethome3d`` source (fetched if missing).
    """
    result = ReaderResult()
    for doc in parse_example_homes(home, jar):
        result.extend(convert_home(doc, catalogue=catalogue))
    return result
