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

Fronts are the models' own: the local +z of iTHOR's ``Bed_*`` models is the
**headboard** end (28 of 32 iTHOR beds have their +z end at the nearest wall,
and side tables stand at the +z end 18 times out of 20), while RoboTHOR's
``RoboTHOR_bed_*`` models differ from model to model. We keep the source's
yaw: relative transforms stay consistent per model, and a per-model front
correction would need data the metadata does not hold.

Floor
-----
iTHOR rooms: the x-z extent of the ``Floor`` object's axis-aligned box (a
rectangle; L-shaped rooms get their bounding rectangle), ``floor_y`` its top.
RoboTHOR apartments have **no** ``Floor`` object (none of the 75): we take the
x-z extent of the axis-aligned boxes of *all* objects of the apartment
(pickupable ones and wall paintings included: paintings hang on the walls, so
the extent reaches the outer walls up to their thickness), and ``floor_y`` the
median bottom of the objects that stand within 20 cm of y = 0. An apartment
is several rooms whose interior walls are not in the metadata: it is one
``Room`` of type ``apartment``. ``Room.extra["floor_from"]`` says which rule
applied. Ceiling height is not in the metadata either: ``max(2.5, highest
object top above the floor)``.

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
from ..room import Opening, PlacedObject, Room, wrap_angle
from .report import ReaderResult

__all__ = [
    "METADATA_MEMBER",
    "SCENE_KEYS",
    "PART_TYPES",
    "FIXTURE_TYPES",
    "LABEL_OVERRIDES",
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

    def contains_point(self, p: np.ndarray, slack: float) -> bool:
        return bool(np.all(p >= self.lo - slack) and np.all(p <= self.hi + slack))

    def volume(self) -> float:
        return float(np.prod(np.maximum(self.hi - self.lo, 1e-6)))


# ---------------------------------------------------------------------------
# one room


def _floor_rect(objs: list, where: str) -> tuple[np.ndarray, float, str]:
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
    x0, z0, x1, z1 = lo[0], lo[2], hi[0], hi[2]
    rect = np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]])
    return rect, fy, how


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
    rect, floor_y, floor_from = _floor_rect(objs, where)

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
        objects.append(
            PlacedObject(
                asset_key=asset_id or o.type,
                category=thor_label(o.type),
                position=[fx, o.bottom, fz],
                yaw=o.yaw,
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
