"""iTHOR and RoboTHOR rooms from the AI2-THOR object metadata in the procthor wheel.

Source: ``procthor/databases/ai2thor-object-metadata.json`` inside the cached
``procthor==0.0.1.dev2`` wheel (``index.sources.source_path("procthor")``),
read in place with :class:`index.safezip.SafeZip`; procthor is never installed
or imported. Keys ``bathrooms``, ``bedrooms``, ``kitchens``, ``living_rooms``
hold 30 artist-made iTHOR rooms each (source ``ithor``) and ``robothor`` 75
RoboTHOR apartments (source ``robothor``, room type ``apartment``): 195 rooms.
Each room is a list of object records (``objectType``, ``assetId``,
``objectId``, ``position``, ``rotation``, ``axisAlignedBoundingBox``,
``objectOrientedBoundingBox``, ``pickupable``, ``parentReceptacles``...).
There are no meshes, walls or doors in this file.

Coordinates
-----------
Unity is **left-handed**, y up, metres. We negate x: a Unity point
``(x, y, z)`` becomes ``(-x, y, z)``, which is right-handed with y still up.
A Unity yaw of ``r`` degrees turns local +z toward +x, so the Unity front is
``(sin r, cos r)`` in Unity (x, z); after negating x it is ``(-sin r, cos r)``
= ``(sin(-r), cos(-r))``: our yaw is ``wrap(-radians(r))`` and the front stays
local +z. Checked on one object (the first bedroom's desk chair,
``Chair|+02.43|+00.01|-00.99``, Unity yaw 189.13 degrees, beside
``Desk|+02.21|+00.01|-01.26``): converted, its front points at the desk (the
test suite asserts it), and over the whole corpus chairs next to a table or desk
face it far more often than not (see ``tests/synthesis/test_ithor.py``).
(158 of 175 chairs within 1.2 m of a table or desk face it with this yaw,
93 with the mirrored one; all 30 fridges and 29 of 30 toilets face the room's
centre). Mirroring a layout is harmless for layout statistics, but mixing the
two handednesses would not be: this is the one place the conversion happens.

Fronts are the models' own except where a model family is known to face
the other way (:data:`FRONT_TURNS`): the local +z of the ``Bed_*`` models is
their **headboard** end (28 of 32 iTHOR beds and 12 of 17 RoboTHOR ones have
their +z end nearer a wall, side tables stand at the +z end 19 times out of
21), against the convention every other source follows (a bed's front is its
foot end, the headboard at the back against the wall; the
``RoboTHOR_bed_*`` models already have it at -z for 24 of 33). Their yaw is
turned by pi (``PlacedObject.extra["front_turn_deg"]`` records it; the
footprint is unchanged), so beds pooled by category share one front: after
the turn the back of 60 of the 82 beds is the end nearer a wall (29 before)
(``tests/synthesis/test_ithor_floor.py``).

Floor
-----
iTHOR rooms: the x-z extent of the ``Floor`` object's axis-aligned box (a
rectangle; L-shaped rooms get their bounding rectangle), ``floor_y`` its top,
then trimmed to the walls (below): the ``Floor`` box reaches under the walls
and, in some rooms, metres past them (wall-mounted objects stood a median
0.30 m inside it).
RoboTHOR apartments have **no** ``Floor`` object (none of the 75): we take the
x-z extent of the axis-aligned boxes of *all* objects of the apartment
(pickupable ones and wall paintings included: paintings hang on the walls, so
the extent reaches the outer walls up to their thickness), and ``floor_y`` the
median bottom of the objects that stand within 20 cm of y = 0. An apartment
is several rooms whose interior walls are not in the metadata: it is one
``Room`` of type ``apartment``. ``Room.extra["floor_from"]`` says which rule
applied. Ceiling height is not in the metadata either: ``max(2.5, highest
object top above the floor)``.

Both rectangles are then trimmed to the walls (:func:`_trim_to_walls`): each
side with a wall-mounted object (:data:`WALL_MOUNTED_TYPES`, flat against
that side) or a window on it moves in to the outermost such wall surface,
never past the outermost box or footprint of any object (window dressing
aside), so no object is moved outside the floor; sides without such evidence
stay.
``Room.extra["floor_trim"]`` says per side how far it moved and on what
evidence (``"x- 0.312 m (2 wall-mounted, 1 windows); x+ 0 (no evidence); ..."``)
and ``Room.extra["floor_trim_x-"]`` (``x+``, ``z-``, ``z+``) hold the
distances in metres. The iTHOR sides move by a median 0.25 m; the RoboTHOR
extents do not move (the figures are in :func:`_trim_to_walls`).

Openings
--------
``Window`` objects become ``Opening(kind="window")``: centre of their box,
bottom at the sill, oriented by the nearest floor edge (local +z = the edge's
inward normal, width along the edge, depth across). There are no door objects
anywhere in the file (no ``Door``/``Doorway``/``Doorframe`` type among the
118), so ``Room.doors`` is empty and ``Room.extra["doors"]`` says so.

Objects
-------
Pickupable objects (books, mugs, pillows...) are skipped (reason
``"pickupable"``) unless ``include_pickupable``. Non-pickupable types that are
parts of another object or fixtures of the building are skipped too: see
:data:`PART_TYPES` and :data:`FIXTURE_TYPES`, each with the evidence from the
data. Everything else is kept, wall-mounted controls (paintings, light
switches, mirrors, towel holders) included: they are plainly independent
objects. ``category`` is :func:`thor_label` of the ``objectType``
(``DiningTable`` -> ``dining table``); the original is in
``extra["objectType"]``; ``asset_key`` is the ``assetId`` (the ``objectType``
when it is empty).

Box and size: position is the footprint centre of the oriented box (of the
axis-aligned box when there is no oriented one) with y at the bottom of the
axis-aligned box. Size ``(w, h, d)`` is in the object's own frame: from the
oriented box's corners projected on the object's local axes when it exists;
otherwise from the axis-aligned box, swapping x and z when the yaw is within
10 degrees of +-90, and for other yaws solving
``X = w|cos| + d|sin|, Z = w|sin| + d|cos|`` (exact for a box, an
under-estimate for round shapes; below 35 degrees from an axis only, beyond that
the axis-aligned extents are kept as they are, an over-estimate).
``extra["size_from"]`` records the rule. Measured on the 1,327 kept objects
that have both boxes (largest footprint error against the oriented box):
plain and swapped axis-aligned sizes median 0, 90th percentile 9 mm; the
un-rotated solve median 3 cm, 90th percentile 19 cm; the near-45-degree
fallback median 11 cm. Of the 2,863 kept objects, 1,327 use the oriented box,
1,434 the plain or swapped axis-aligned box, 79 the solve and 23 the fallback.

Support: ``parent`` is the index of the object the piece stands on, from
``parentReceptacles`` (the Floor ignored). That list is not a clean support
relation (it says 38 dining tables stand "on" a chair), so a candidate is kept only if its bottom is lower than the child's
and the child's footprint centre lies over its box (5 cm slack); among
several, the one whose top is nearest below the child's bottom. A receptacle
that is a skipped part (a drawer, a shelf) is replaced by the kept object
whose box contains it (its owner); one that is a skipped fixture (a counter
top) leaves ``parent`` at None and names it in ``extra["stands_on"]``.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import numpy as np

from index.safezip import SafeZip
from index.sources import source_path

from ..errors import CorpusError
from ..room import Opening, PlacedObject, Room, box_corners, wrap_angle
from .report import ReaderResult

__all__ = [
    "METADATA_MEMBER",
    "SCENE_KEYS",
    "PART_TYPES",
    "FIXTURE_TYPES",
    "LABEL_OVERRIDES",
    "FRONT_TURNS",
    "thor_label",
    "unity_to_world",
    "unity_yaw",
    "procthor_wheel",
    "read_wheel_json",
    "rooms_from_metadata",
    "load_ithor",
    "ithor_summary",
]

METADATA_MEMBER = "procthor/databases/ai2thor-object-metadata.json"

#: metadata key -> (source, room_type)
SCENE_KEYS = {
    "bathrooms": ("ithor", "bathroom"),
    "bedrooms": ("ithor", "bedroom"),
    "kitchens": ("ithor", "kitchen"),
    "living_rooms": ("ithor", "living room"),
    "robothor": ("robothor", "apartment"),
}

#: Non-pickupable types that are parts of another object, with the evidence
#: (measured on the 195 rooms: instances whose box centre lies inside the box
#: of a larger kept object, the owner this reader finds).
PART_TYPES = {
    "Drawer": "drawer of a dresser, side table, coffee table, desk or shelving unit (407 of 649 lie in one "
    "of those) or of built-in kitchen/bathroom cabinetry (the rest)",
    "Cabinet": "door of built-in kitchen/bathroom cabinetry (490 of 516 lie in no object's box: under the "
    "counter top or on the wall; 21 in a dresser or desk)",
    "Shelf": "shelf of a shelving unit, TV stand, desk, side table or dining table (247 of 327 lie in a kept "
    "object), else a board of built-in wall shelving",
    "StoveBurner": "burner of the cooktop built into a kitchen counter (there is no Stove object)",
    "StoveKnob": "knob of the cooktop built into a kitchen counter",
    "SinkBasin": "basin of a Sink (73 of 75 lie in a Sink box)",
    "BathtubBasin": "basin of a Bathtub (19 of 19 lie in a Bathtub box)",
    "Faucet": "tap mounted on a Sink, CounterTop or Bathtub (their parentReceptacles)",
}

#: Non-pickupable types that belong to the building, not the furniture.
FIXTURE_TYPES = {
    "CounterTop": "slab of the built-in kitchen counter (2 cm thick, 0.9 m up; L- and U-shaped counters give "
    "one box spanning most of the kitchen): not a piece of furniture",
    "ShowerDoor": "part of the shower enclosure",
    "ShowerGlass": "part of the shower enclosure",
    "ShowerHead": "plumbing of the shower",
    "ShowerCurtain": "part of the shower enclosure (hangs from a bathtub rail)",
    "Blinds": "window dressing (15 of 49 inside a Window box, the rest just in front of one)",
    "Curtains": "window dressing",
}

#: Object types read as the room itself or as openings, never as furniture.
STRUCTURE_TYPES = {"Floor": "floor", "Window": "window"}

#: Labels that the CamelCase split gets wrong or that other corpora spell as one word.
LABEL_OVERRIDES = {
    "ArmChair": "armchair",
    "BasketBall": "basketball",
    "CounterTop": "countertop",
}

#: Tolerances (metres / degrees), in one place.
SUPPORT_SLACK = 0.05  # child's footprint centre may overhang the parent's box by this much
SUPPORT_MIN_DROP = 0.02  # a parent's bottom must lie at least this far below the child's
CONTAIN_SLACK = 0.02  # a part's box centre may lie this far outside its owner's box
SWAP_TOL_DEG = 10.0  # yaw within this of +-90: swap the axis-aligned x and z
SOLVE_LIMIT_DEG = 35.0  # beyond this from an axis the axis-aligned box cannot be un-rotated
DEFAULT_HEIGHT = 2.5
ROBOTHOR_FLOOR_BAND = 0.2
#: assetId prefix -> turn (radians) added to the yaw so the model's local +z is its front (see above)
FRONT_TURNS = {"Bed_": float(np.pi)}
WALL_MAX_DEPTH = 0.25  # a wall-mounted object's box is at most this deep across its wall (and deeper than wide)
WINDOW_MAX_DEPTH = 0.3  # deeper window boxes (a few reach 0.4 to 2.8 m) say nothing reliable about the wall
MIN_WALL_EVIDENCE = 1  # pieces of evidence a side needs before it moves in
MIN_FLOOR_SIDE = 0.5  # a trim never leaves a rectangle side shorter than this

#: Types whose boxes may lie partly outside the floor: they sit in or on the walls' openings.
FLOOR_UNBOUNDED_TYPES = ("Floor", "Window", "Blinds", "Curtains")

#: Rectangle sides in our frame, in the order used by the floor trim: the low and high x, the low and high z.
FLOOR_SIDES = ("x-", "x+", "z-", "z+")

#: Object types that hang flat on a wall: the back of the box is the wall's surface. The placement
#: annotations of the procthor wheel mark Painting, LightSwitch, HandTowelHolder, TowelHolder and
#: ToiletPaperHanger ``onWall``; Mirror and Poster are not annotated but hang on walls too (66 of
#: the 67 iTHOR mirrors and all 10 posters are at least 0.5 m up, 66 mirrors and all posters are
#: boxes under 0.25 m deep). Of the 385 iTHOR and 268 RoboTHOR records of these types, 383 and 268
#: are at most :data:`WALL_MAX_DEPTH` deep across one wall and count as evidence.
WALL_MOUNTED_TYPES = ("Painting", "Poster", "Mirror", "LightSwitch", "HandTowelHolder", "TowelHolder",
                      "ToiletPaperHanger")

_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])")
_REQUIRED = ("objectType", "objectId", "position", "rotation", "axisAlignedBoundingBox", "pickupable")


def thor_label(object_type: str) -> str:
    """Category label of an AI2-THOR ``objectType``: lower case, words spaced.

    Shared by this reader and :mod:`synthesis.readers.procthor_truth`, so the
    ground truth and the corpus speak the same labels.

    >>> thor_label("DiningTable"), thor_label("TVStand"), thor_label("ArmChair")
    ('dining table', 'tv stand', 'armchair')
    """
    name = str(object_type).strip()
    if name in LABEL_OVERRIDES:
        return LABEL_OVERRIDES[name]
    return " ".join(_CAMEL.sub(" ", name).replace("_", " ").lower().split())


def unity_to_world(points) -> np.ndarray:
    """Unity (left-handed, y up) points ``(..., 3)`` to ours: ``(x, y, z) -> (-x, y, z)``."""
    p = np.array(points, dtype=np.float64)
    if p.shape[-1] != 3:
        raise ValueError(f"unity_to_world: expected (..., 3) points, got shape {p.shape}")
    p[..., 0] = -p[..., 0]
    return p


def unity_yaw(degrees) -> np.ndarray | float:
    """Our yaw (radians, [-pi, pi)) of a Unity yaw in degrees: ``wrap(-radians(r))``."""
    out = wrap_angle(-np.radians(np.asarray(degrees, dtype=np.float64)))
    return float(out) if out.ndim == 0 else out


def procthor_wheel(home: Path | None = None) -> Path:
    """The cached procthor wheel (fetched when missing)."""
    return source_path("procthor", home=home)


def read_wheel_json(member: str, home: Path | None = None, wheel: Path | None = None):
    """Parse one JSON member of the procthor wheel, read in place.

    Raises
    ------
    CorpusError
        The member is not valid JSON (names the wheel and member).
    ArchiveError
        The wheel is unreadable or lacks the member.
    """
    path = Path(wheel) if wheel is not None else procthor_wheel(home)
    with SafeZip(path) as zf:
        raw = zf.read(member)
    try:
        return json.loads(raw)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CorpusError(f"{path}:{member}: not valid JSON ({exc})") from None


# ---------------------------------------------------------------------------
# one object record


def _vec(rec: dict, key: str, where: str) -> np.ndarray:
    v = rec.get(key)
    if not isinstance(v, dict) or not all(k in v for k in "xyz"):
        raise CorpusError(f"{where}: {key!r} must be an object with x, y, z; found {v!r}")
    try:
        return np.array([float(v["x"]), float(v["y"]), float(v["z"])])
    except (TypeError, ValueError):
        raise CorpusError(f"{where}: {key!r} holds non-numbers: {v!r}") from None


def _corners(box, where: str, key: str) -> np.ndarray | None:
    """``(8, 3)`` Unity corner points of a box record, or None when absent."""
    if box is None:
        return None
    pts = box.get("cornerPoints") if isinstance(box, dict) else None
    if pts is None:
        return None
    try:
        arr = np.asarray(pts, dtype=np.float64)
    except (TypeError, ValueError):
        raise CorpusError(f"{where}: {key}.cornerPoints holds non-numbers") from None
    if arr.shape != (8, 3) or not np.isfinite(arr).all():
        raise CorpusError(f"{where}: {key}.cornerPoints must be 8 finite (x, y, z) points, found shape {arr.shape}")
    return arr


class _Obj:
    """One object record in our frame (internal)."""

    __slots__ = ("rec", "type", "oid", "yaw", "rot", "lo", "hi", "oobb", "index")

    def __init__(self, rec: dict, where: str):
        if not isinstance(rec, dict):
            raise CorpusError(f"{where}: expected an object record, found {type(rec).__name__}")
        missing = [k for k in _REQUIRED if k not in rec]
        if missing:
            raise CorpusError(f"{where}: object record lacks {missing}")
        self.rec = rec
        self.type = str(rec["objectType"])
        self.oid = str(rec["objectId"])
        where = f"{where} ({self.oid})"
        self.rot = _vec(rec, "rotation", where)
        self.yaw = unity_yaw(self.rot[1])
        aabb = _corners(rec["axisAlignedBoundingBox"], where, "axisAlignedBoundingBox")
        if aabb is None:
            raise CorpusError(f"{where}: axisAlignedBoundingBox has no cornerPoints")
        aabb = unity_to_world(aabb)
        self.lo, self.hi = aabb.min(axis=0), aabb.max(axis=0)
        ob = _corners(rec.get("objectOrientedBoundingBox"), where, "objectOrientedBoundingBox")
        self.oobb = None if ob is None else unity_to_world(ob)
        self.index = None  # index in Room.objects once kept

    @property
    def bottom(self) -> float:
        return float(self.lo[1])

    @property
    def top(self) -> float:
        return float(self.hi[1])

    def footprint_centre(self) -> np.ndarray:
        """(x, z) of the footprint centre."""
        if self.oobb is not None:
            return self.oobb[:, [0, 2]].mean(axis=0)
        return (self.lo[[0, 2]] + self.hi[[0, 2]]) / 2.0

    def size(self) -> tuple[np.ndarray, str]:
        """``(w, h, d)`` in the object's frame and the rule used."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        # local axes in world (x, z): x -> (c, -s), z -> (s, c) (see PlacedObject.footprint)
        if self.oobb is not None:
            ax = np.array([c, 0.0, -s])
            az = np.array([s, 0.0, c])
            ay = np.array([0.0, 1.0, 0.0])
            proj = self.oobb @ np.stack([ax, ay, az], axis=1)
            return np.ptp(proj, axis=0), "oobb"
        ext = self.hi - self.lo
        big_x, h, big_z = ext
        off = abs((np.degrees(self.yaw) + 45.0) % 90.0 - 45.0)  # degrees from the nearest axis
        quarter = int(np.round(np.degrees(self.yaw) / 90.0)) % 2  # 1 when near +-90
        if off <= SWAP_TOL_DEG:
            w, d = (big_z, big_x) if quarter else (big_x, big_z)
            return np.array([w, h, d]), "aabb" if quarter == 0 else "aabb (x/z swapped)"
        if off <= SOLVE_LIMIT_DEG:
            ac, as_ = abs(c), abs(s)
            m = np.array([[ac, as_], [as_, ac]])
            w, d = np.linalg.solve(m, [big_x, big_z])
            w, d = max(w, 0.01), max(d, 0.01)
            return np.array([w, h, d]), "aabb (un-rotated)"
        return np.array([big_x, h, big_z]), "aabb (yaw near 45 degrees, over-estimate)"

    def xz_extent(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` ``(2,)`` (x, z) corners of everything this record occupies on the floor plan.

        The union of the axis-aligned box, the oriented box (whose corners can
        poke out of the axis-aligned one for round objects at an angle) and the
        footprint the reader gives its :class:`PlacedObject` (position, yaw and
        :meth:`size`; an over-estimate near 45 degrees).
        """
        size, _ = self.size()
        c = self.footprint_centre()
        pts = [self.lo[[0, 2]][None], self.hi[[0, 2]][None], box_corners([c[0], 0.0, c[1]], self.yaw, size)]
        if self.oobb is not None:
            pts.append(self.oobb[:, [0, 2]])
        pts = np.concatenate(pts, axis=0)
        return pts.min(axis=0), pts.max(axis=0)

    def contains_point(self, p: np.ndarray, slack: float) -> bool:
        return bool(np.all(p >= self.lo - slack) and np.all(p <= self.hi + slack))

    def volume(self) -> float:
        return float(np.prod(np.maximum(self.hi - self.lo, 1e-6)))


# ---------------------------------------------------------------------------
# one room


def _bounds_floor(o: _Obj) -> bool:
    """True for a record whose box the trimmed floor must still contain (everything but the window dressing)."""
    return o.type not in FLOOR_UNBOUNDED_TYPES


def _wall_evidence(objs: list, lo: np.ndarray, hi: np.ndarray) -> list:
    """Where wall-mounted objects and windows put each wall, as insets from the rectangle's sides.

    Parameters
    ----------
    objs : list of _Obj
    lo, hi : (2,) float
        ``(x, z)`` corners of the current rectangle.

    Returns
    -------
    list of 4 lists of ``(inset, kind)``
        One list per side, in the order of :data:`FLOOR_SIDES`; ``inset`` is
        metres inwards from that side (negative: outside it), ``kind`` is
        ``"wall-mounted"`` or ``"window"``.
    """
    out = [[] for _ in FLOOR_SIDES]
    for o in objs:
        if o.type in WALL_MOUNTED_TYPES:
            max_depth, kind = WALL_MAX_DEPTH, "wall-mounted"
        elif o.type == "Window":
            max_depth, kind = WINDOW_MAX_DEPTH, "window"
        else:
            continue
        ext = (o.hi - o.lo)[[0, 2]]
        axis = int(np.argmin(ext))  # 0: the box is thin along x, so it is on an x side
        depth = float(ext[axis])
        if depth > max_depth or depth >= ext[1 - axis]:
            continue  # not flat against one wall
        a = 0 if axis == 0 else 2  # index in the (x, y, z) box
        low = float(o.lo[a] - lo[axis])  # gap of the face towards the low side
        high = float(hi[axis] - o.hi[a])
        side = 2 * axis + (0 if low <= high else 1)
        outer = low if low <= high else high
        # a wall-mounted object's back is the wall's surface; a window's box spans the wall and
        # its inner face is the surface (measured on the 55 window / wall-mounted pairs on one
        # side of an iTHOR rectangle: inner face minus the outermost wall-mounted back, median
        # -0.3 cm, quartiles -23 cm and +4 cm, 90th percentile +9 cm)
        out[side].append((outer if kind == "wall-mounted" else outer + depth, kind))
    return out


def _trim_to_walls(objs: list, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict]:
    """Move each side of the rectangle in to the wall that wall-mounted objects and windows show.

    Rule, per side: with at least :data:`MIN_WALL_EVIDENCE` pieces of
    evidence (:func:`_wall_evidence`: the back of a wall-mounted object, the
    inner face of a window) the side moves in to the outermost of them, but
    never past the outermost point of what any record except
    :data:`FLOOR_UNBOUNDED_TYPES` occupies (:meth:`_Obj.xz_extent`: its
    axis-aligned box, oriented box and reader footprint; kept objects,
    pickupable ones, parts and fixtures alike), so no object that lay inside
    the rectangle ends up outside it; it never moves out. A side without
    evidence stays as it was. A wall-mounted object is itself one of the
    bounding records, so on its side the new edge is the outermost object
    there; a window alone can stop short of that.

    Why the bound is that wide: bounded by the kept objects' axis-aligned
    boxes only, 7 shower heads, shower doors and a shelf of 4 bathrooms (a
    shower recess) fell outside the trimmed floor; bounded by every record's
    axis-aligned box only, 20 oriented footprints (lamps, plants, bins at an
    angle) still crossed it by 1 to 14 cm.

    Measured on the 120 iTHOR rooms (the ``Floor`` box): 337 of 480 sides
    have evidence (184 of them a single piece), 309 move by more than 1 cm;
    over the 337, a median 0.25 m (10th and 90th percentiles 0.03 and
    0.86 m: some ``Floor`` boxes reach metres past the last wall, bathrooms
    and living rooms most); the floor area drops by a median 15 % (at most
    61 %). Gap
    (:func:`synthesis.learn.walls.wall_attributes`) between the footprint
    box of a wall-mounted object (:data:`WALL_MOUNTED_TYPES`, 385 objects)
    and its nearest floor edge: median 0.299 m before, 0.012 m after (share
    within 0.1 m: 16 % before, 75 % after); beds 0.333 m before, 0.108 m
    after (beds mostly stand against walls without a wall-mounted object or
    window; those sides stay); all 1,467 kept iTHOR objects 0.374 m before,
    0.133 m after. No footprint that lay inside the rectangle crosses the
    trimmed one (of 6,253 objects with pickupable ones; 1 mirror centre lay
    outside the ``Floor`` box before and still does). RoboTHOR (rectangle =
    extent of all objects, paintings included): 193 of 300 sides have
    evidence and none moves by more than 1 cm (the paintings already make
    the extent).

    Returns
    -------
    lo, hi : (2,) float
        The new ``(x, z)`` corners.
    trim : dict
        ``{side: (moved_m, n_wall_mounted, n_windows)}`` for each of
        :data:`FLOOR_SIDES`.
    """
    evidence = _wall_evidence(objs, lo, hi)
    extents = [o.xz_extent() for o in objs if _bounds_floor(o)]
    lo, hi = np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64)
    new_lo, new_hi = lo.copy(), hi.copy()
    trim = {}
    for side, name in enumerate(FLOOR_SIDES):
        axis, is_high = divmod(side, 2)
        ev = evidence[side]
        n_mounted = sum(kind == "wall-mounted" for _, kind in ev)
        moved = 0.0
        if len(ev) >= MIN_WALL_EVIDENCE:
            wall = min(inset for inset, _ in ev)
            if extents:
                faces = [hi[axis] - e_hi[axis] if is_high else e_lo[axis] - lo[axis] for e_lo, e_hi in extents]
                wall = min(wall, min(faces))
            moved = max(0.0, float(wall))
        if is_high:
            new_hi[axis] = hi[axis] - moved
        else:
            new_lo[axis] = lo[axis] + moved
        trim[name] = (moved, n_mounted, len(ev) - n_mounted)
    for axis in (0, 1):  # cannot happen with kept objects; guard the degenerate case anyway
        if new_hi[axis] - new_lo[axis] < MIN_FLOOR_SIDE:
            new_lo[axis], new_hi[axis] = lo[axis], hi[axis]
            for name in FLOOR_SIDES[2 * axis : 2 * axis + 2]:
                trim[name] = (0.0, *trim[name][1:])
    return new_lo, new_hi, trim


def _floor_rect(objs: list, where: str) -> tuple[np.ndarray, float, str, dict]:
    """The floor rectangle ``(4, 2)``, ``floor_y``, the rule used and the trim per side.

    The starting rectangle is the ``Floor`` box (iTHOR) or the extent of all
    objects (RoboTHOR); both are then trimmed to the walls by
    :func:`_trim_to_walls` (the iTHOR ``Floor`` box reaches under the walls:
    wall-mounted objects stood a median 0.30 m inside it).
    """
    floors = [o for o in objs if o.type == "Floor"]
    if floors:
        f = floors[0]
        lo, hi, fy, how = f.lo, f.hi, f.top, "Floor object"
    else:
        if not objs:
            raise CorpusError(f"{where}: a room with no objects and no Floor")
        lo = np.min([o.lo for o in objs], axis=0)
        hi = np.max([o.hi for o in objs], axis=0)
        bottoms = np.array([o.bottom for o in objs])
        near = bottoms[np.abs(bottoms) <= ROBOTHOR_FLOOR_BAND]
        fy = float(np.median(near)) if len(near) else float(bottoms.min())
        how = "extent of all objects (no Floor object)"
    (x0, z0), (x1, z1), trim = _trim_to_walls(objs, lo[[0, 2]], hi[[0, 2]])
    rect = np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]])
    return rect, fy, how, trim


def _window(o: _Obj, rect: np.ndarray) -> Opening:
    cx, cz = (o.lo[[0, 2]] + o.hi[[0, 2]]) / 2.0
    (x0, z0), (x1, z1) = rect[0], rect[2]
    # distances to the four edges and the inward normal of each (x, z)
    dist = np.array([cx - x0, x1 - cx, cz - z0, z1 - cz])
    normals = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    k = int(np.argmin(np.abs(dist)))
    n = normals[k]
    yaw = float(np.arctan2(n[0], n[1]))
    ext = o.hi - o.lo
    along_x = k >= 2  # window on an edge of constant z runs along x
    w, d = (ext[0], ext[2]) if along_x else (ext[2], ext[0])
    return Opening(
        kind="window",
        position=[cx, o.bottom, cz],
        yaw=yaw,
        size=[w, ext[1], d],
        name=str(o.rec.get("name") or o.oid),
        asset_key=str(o.rec.get("assetId") or o.type),
    )


def _owner(part: _Obj, kept: list) -> _Obj | None:
    """The smallest kept object whose box contains the part's box centre."""
    c = (part.lo + part.hi) / 2.0
    best = None
    for o in kept:
        if o.volume() <= part.volume() * 1.01 or not o.contains_point(c, CONTAIN_SLACK):
            continue
        if best is None or o.volume() < best.volume():
            best = o
    return best


def _supports(child: _Obj, parent: _Obj) -> bool:
    if parent is child or parent.bottom > child.bottom - SUPPORT_MIN_DROP:
        return False
    fx, fz = child.footprint_centre()
    return bool(
        parent.lo[0] - SUPPORT_SLACK <= fx <= parent.hi[0] + SUPPORT_SLACK
        and parent.lo[2] - SUPPORT_SLACK <= fz <= parent.hi[2] + SUPPORT_SLACK
    )


def _read_room(records, key: str, index: int, source_name: str, include_pickupable: bool, result: ReaderResult):
    source, room_type = SCENE_KEYS[key]
    room_id = f"{source}/{key}/{index:02d}"
    where = f"{source_name}: {key}[{index}]"
    if not isinstance(records, list):
        raise CorpusError(f"{where}: a room must be a list of object records, found {type(records).__name__}")
    objs = [_Obj(rec, f"{where} object {j}") for j, rec in enumerate(records)]
    by_id = {o.oid: o for o in objs}
    rect, floor_y, floor_from, trim = _floor_rect(objs, where)

    kept, windows, parts, fixtures = [], [], [], []
    for o in objs:
        item = f"{room_id}: {o.oid}"
        if o.type == "Floor":
            continue
        if o.type == "Window":
            windows.append(_window(o, rect))
            continue
        if bool(o.rec["pickupable"]) and not include_pickupable:
            result.skip(source_name, item, "pickupable", o.type)
        elif o.type in PART_TYPES:
            parts.append(o)
        elif o.type in FIXTURE_TYPES:
            fixtures.append(o)
            result.skip(source_name, item, "fixture", f"{o.type}: {FIXTURE_TYPES[o.type]}")
        else:
            kept.append(o)
    owners = {}
    for p in parts:
        own = _owner(p, kept)
        owners[p.oid] = own
        detail = f"{p.type}: {PART_TYPES[p.type]}; " + (
            f"inside {own.oid}" if own is not None else "no kept object contains it (built in)"
        )
        result.skip(source_name, f"{room_id}: {p.oid}", "part of another object", detail)
    fixture_ids = {f.oid for f in fixtures}
    for i, o in enumerate(kept):
        o.index = i

    objects = []
    for o in kept:
        cands, via, stands_on, rejected = [], {}, [], []
        for rid in o.rec.get("parentReceptacles") or []:
            rid = str(rid)
            r = by_id.get(rid)
            if r is None or r.type == "Floor":
                continue
            if rid in owners:
                if owners[rid] is None:
                    continue
                via[owners[rid].oid] = rid
                r = owners[rid]
            elif rid in fixture_ids:
                stands_on.append(r.type)
                continue
            elif r.index is None:  # a skipped pickupable
                continue
            (cands if _supports(o, r) else rejected).append(r)
        parent = None
        extra = {"objectType": o.type, "objectId": o.oid, "unity_yaw_deg": float(o.rot[1])}
        if cands:
            best = min(cands, key=lambda r: abs(o.bottom - r.top))
            parent = best.index
            if best.oid in via:
                extra["parent_via"] = via[best.oid]
        if rejected:
            extra["receptacles_rejected"] = ",".join(sorted({r.oid for r in rejected if r.index != parent}))
        if stands_on and parent is None:
            extra["stands_on"] = ",".join(sorted(set(stands_on)))
        tilt = max(abs(((a + 180.0) % 360.0) - 180.0) for a in (o.rot[0], o.rot[2]))
        if tilt > 5.0:
            extra["tilt_deg"] = float(tilt)
        size, size_from = o.size()
        extra["size_from"] = size_from
        fx, fz = o.footprint_centre()
        asset_id = str(o.rec.get("assetId") or "")
        yaw = o.yaw
        turn = next((t for prefix, t in FRONT_TURNS.items() if asset_id.startswith(prefix)), 0.0)
        if turn:
            yaw = wrap_angle(yaw + turn)
            extra["front_turn_deg"] = float(np.degrees(turn))
        objects.append(
            PlacedObject(
                asset_key=asset_id or o.type,
                category=thor_label(o.type),
                position=[fx, o.bottom, fz],
                yaw=yaw,
                size=size,
                name=str(o.rec.get("name") or o.oid),
                parent=parent,
                extra=extra,
            )
        )
    tops = [o.top for o in objs if o.type != "Floor"]
    height = max(DEFAULT_HEIGHT, (max(tops) - floor_y) if tops else 0.0)
    room = Room(
        id=room_id,
        floor=rect,
        height=float(height),
        room_type=room_type,
        source=source,
        floor_y=float(floor_y),
        doors=[],
        windows=windows,
        objects=objects,
        extra={
            "floor_from": floor_from,
            "floor_trim": "; ".join(
                f"{side} {m:.3f} m ({nm} wall-mounted, {nw} windows)" if (nm or nw) else f"{side} 0 (no evidence)"
                for side, (m, nm, nw) in trim.items()
            ),
            **{f"floor_trim_{side}": float(m) for side, (m, _, _) in trim.items()},
            "doors": "none in source (the metadata has no door objects)",
            "height_from": "max(2.5, highest object top)",
            "scene_key": key,
            "scene_index": index,
        },
    )
    result.rooms.append(room)


def rooms_from_metadata(data, source_name: str = METADATA_MEMBER, include_pickupable: bool = False) -> ReaderResult:
    """Build rooms from the parsed metadata dict (``{key: [room, ...]}``).

    Parameters
    ----------
    data : dict
        Parsed ``ai2thor-object-metadata.json``; only the keys of
        :data:`SCENE_KEYS` are read (a missing key is an error).
    source_name : str
        Named in errors and in :class:`~synthesis.readers.report.Skipped`.
    include_pickupable : bool
        Keep pickupable objects too.

    Raises
    ------
    CorpusError
        Wrong top-level layout, a room that is not a list, a record missing a
        required key or holding malformed boxes; the message names the file,
        key, room and object.
    """
    if not isinstance(data, dict):
        raise CorpusError(f"{source_name}: expected an object with keys {list(SCENE_KEYS)}, found {type(data).__name__}")
    missing = [k for k in SCENE_KEYS if k not in data]
    if missing:
        raise CorpusError(f"{source_name}: missing keys {missing}; expected {list(SCENE_KEYS)}")
    result = ReaderResult()
    for key in SCENE_KEYS:
        rooms = data[key]
        if not isinstance(rooms, list):
            raise CorpusError(f"{source_name}: {key!r} must be a list of rooms, found {type(rooms).__name__}")
        for i, records in enumerate(rooms):
            _read_room(records, key, i, source_name, include_pickupable, result)
    return result


def load_ithor(home: Path | None = None, include_pickupable: bool = False) -> ReaderResult:
    """The 195 iTHOR/RoboTHOR rooms of the cached procthor wheel.

    Parameters
    ----------
    home : Path, optional
        Cache root (default ``$FURNISH_HOME`` or ``~/.cache/furnish``).
    include_pickupable : bool
        Keep pickupable objects (books, mugs...) instead of skipping them.

    Returns
    -------
    ReaderResult
        120 ``ithor`` rooms then 75 ``robothor`` apartments; skipped items with
        reasons ``"pickupable"``, ``"part of another object"``, ``"fixture"``.
    """
    wheel = procthor_wheel(home)
    data = read_wheel_json(METADATA_MEMBER, wheel=wheel)
    return rooms_from_metadata(data, source_name=f"{wheel.name}:{METADATA_MEMBER}", include_pickupable=include_pickupable)


def ithor_summary(result: ReaderResult, top: int = 10) -> dict:
    """Counts for ``corpus stats``: rooms per source and type, objects, categories, skips, parents.

    ``inside_floor`` is the share of kept objects whose footprint centre lies
    within 10 cm of the room's floor rectangle.
    """
    rooms_by_source = Counter(r.source for r in result.rooms)
    rooms_by_type = Counter(f"{r.source}/{r.room_type}" for r in result.rooms)
    cats = Counter()
    n_obj = n_parent = n_inside = n_windows = 0
    for r in result.rooms:
        (x0, z0), (x1, z1) = r.floor.min(axis=0), r.floor.max(axis=0)
        n_windows += len(r.windows)
        for o in r.objects:
            n_obj += 1
            cats[o.category] += 1
            n_parent += o.parent is not None
            x, z = o.position[[0, 2]]
            n_inside += bool(x0 - 0.1 <= x <= x1 + 0.1 and z0 - 0.1 <= z <= z1 + 0.1)
    return {
        "rooms": len(result.rooms),
        "rooms_by_source": dict(rooms_by_source),
        "rooms_by_type": dict(rooms_by_type),
        "objects": n_obj,
        "windows": n_windows,
        "categories": len(cats),
        "top_categories": dict(cats.most_common(top)),
        "with_parent": n_parent,
        "inside_floor": (n_inside / n_obj) if n_obj else float("nan"),
        "skipped": result.skipped_by_reason(),
    }
