"""The in-memory room model every reader produces and every stage consumes.

Coordinates (docs/design.md, "Coordinates"; the one convention everywhere): metres,
right-handed, **y up**, the floor is the x-z plane. ``yaw`` is a rotation about
+y in radians wrapped to [-pi, pi); an object's local front is +z, so yaw turns
its front to world ``(sin yaw, 0, cos yaw)``. Floor polygons are ``(n, 2)``
arrays of (x, z) vertices without a repeated closing vertex, ordered so that
the shoelace area is **positive**. Readers convert their source's convention at
load time and nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import RoomError

__all__ = [
    "wrap_angle",
    "shoelace_area",
    "normalise_polygon",
    "front_vector",
    "box_corners",
    "quads_overlap",
    "PlacedObject",
    "Opening",
    "Wall",
    "Room",
]


#: the largest coordinate (metres, either sign) a polygon may hold: beyond it the
#: arithmetic on walls and areas loses the centimetres rooms are made of
MAX_COORDINATE = 1.0e4


def wrap_angle(theta):
    """Wrap angles (radians, scalar or array) to [-pi, pi)."""
    return (np.asarray(theta, dtype=np.float64) + np.pi) % (2.0 * np.pi) - np.pi


def shoelace_area(polygon) -> float:
    """Signed area of an ``(n, 2)`` (x, z) polygon: ``sum(x_i z_i+1 - x_i+1 z_i) / 2``."""
    p = np.asarray(polygon, dtype=np.float64)
    x, z = p[:, 0], p[:, 1]
    return float(np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z) / 2.0)


def normalise_polygon(polygon, name: str = "polygon", tol: float = 1e-9) -> np.ndarray:
    """Return an ``(n, 2)`` float64 polygon with positive shoelace area.

    Drops a repeated closing vertex and consecutive duplicates; accepts either
    orientation.

    Raises
    ------
    RoomError
        Fewer than 3 distinct vertices, non-finite values, coordinates beyond
        :data:`MAX_COORDINATE`, zero area (or a self-crossing polygon whose signed area is zero).
    """
    p = np.asarray(polygon, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise RoomError(f"{name}: expected an (n, 2) array of (x, z) vertices, got shape {p.shape}")
    if not np.isfinite(p).all():
        raise RoomError(f"{name}: vertices hold NaN or infinite values")
    if p.size and np.abs(p).max() > MAX_COORDINATE:
        raise RoomError(f"{name}: expected coordinates within +-{MAX_COORDINATE:g} m, found {np.abs(p).max():g}")
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > tol
    p = p[keep]
    if len(p) > 1 and np.linalg.norm(p[0] - p[-1]) <= tol:
        p = p[:-1]
    if len(p) < 3:
        raise RoomError(f"{name}: needs at least 3 distinct vertices, found {len(p)}")
    area = shoelace_area(p)
    if abs(area) <= tol:
        if _encloses_area(p):  # a symmetric bow tie: its two loops' signed areas cancel
            raise RoomError(f"{name}: the polygon crosses itself (its signed area is zero); expected its vertices "
                            "in order around the room")
        raise RoomError(f"{name}: polygon has zero area")
    return p[::-1].copy() if area < 0 else p


def _encloses_area(polygon) -> bool:
    """Whether an ``(n, 2)`` polygon encloses a region (shapely's repair of it has area)."""
    import shapely

    return shapely.make_valid(shapely.Polygon(polygon)).area > 0


def floor_crossing(polygon, share: float = 0.01) -> str | None:
    """Where an ``(n, 2)`` polygon crosses itself (shapely's words), or None when it does not.

    A polygon that only touches itself (a vertex on another edge: a Sweet
    Home 3D attic drawn that way) is accepted: it encloses one region, whose
    area its repaired form keeps within ``share``; a bow tie does not.
    """
    import shapely
    from shapely.validation import explain_validity

    poly = shapely.Polygon(polygon)
    if poly.is_valid:
        return None
    fixed = shapely.make_valid(poly)  # a polygon, or pieces of one (with zero-area slivers where it touches itself)
    parts = [g for g in getattr(fixed, "geoms", [fixed]) if g.area > 0]
    area = abs(shoelace_area(polygon))
    if len(parts) == 1 and parts[0].geom_type == "Polygon" and abs(parts[0].area - area) <= share * area:
        return None
    return explain_validity(poly)


def box_corners(position, yaw, size) -> np.ndarray:
    """The ``(..., 4, 2)`` (x, z) corners of box footprints centred at ``position``.

    ``size`` is (width, height, depth): width along the local x axis, depth
    along the local front (+z), turned by ``yaw`` about +y. One box:
    ``position (3,)``, scalar ``yaw``, ``size (3,)`` -> ``(4, 2)``; arrays
    ``(..., 3)``, ``(...)``, ``(..., 3)`` broadcast to ``(..., 4, 2)``.
    """
    size = np.asarray(size, dtype=np.float64)
    w, d = size[..., 0] / 2.0, size[..., 2] / 2.0
    local = np.stack([np.stack([-w, -d], -1), np.stack([w, -d], -1), np.stack([w, d], -1), np.stack([-w, d], -1)], -2)
    c = np.cos(np.asarray(yaw, dtype=np.float64))[..., None]
    s = np.sin(np.asarray(yaw, dtype=np.float64))[..., None]
    # rotation about +y by yaw: local x -> (c, -s), local z -> (s, c) in (x, z)
    x = local[..., 0] * c + local[..., 1] * s
    z = -local[..., 0] * s + local[..., 1] * c
    return np.stack([x, z], -1) + np.asarray(position, dtype=np.float64)[..., None, [0, 2]]


def quads_overlap(a, b, eps: float = 1e-6):
    """Separating-axis test of convex quads ``a (..., 4, 2)`` and ``b (..., 4, 2)`` (broadcast): True where they overlap."""
    out = np.ones(np.broadcast_shapes(a.shape[:-2], b.shape[:-2]), dtype=bool)

    def span(q, ax, az):  # lowest and highest projection of each quad's 4 corners, written out: numpy
        p = [q[..., c, 0] * ax + q[..., c, 1] * az for c in range(4)]  # reduces a 4-long last axis slowly
        return np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3])), np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))

    for poly in (a, b):
        for k in range(2):
            e = poly[..., k + 1, :] - poly[..., k, :]
            ax, az = -e[..., 1], e[..., 0]
            (alo, ahi), (blo, bhi) = span(a, ax, az), span(b, ax, az)
            out &= (ahi > blo + eps) & (bhi > alo + eps)
    return out


def front_vector(yaw):
    """World (x, z) of the front of objects with the given yaw: ``(..., 2)``."""
    yaw = np.asarray(yaw, dtype=np.float64)
    return np.stack([np.sin(yaw), np.cos(yaw)], axis=-1)


@dataclass
class PlacedObject:
    """One piece of furniture in a room.

    Attributes
    ----------
    asset_key : str
        Model id (``eTeks#chair``, an AI2-THOR ``assetId``, a 3D-FRONT jid).
    category : str
        Category label in lower case (``chair``, ``bed``...): a source class
        for AI2-THOR/3D-FRONT, the catalogue category for Sweet Home 3D.
    position : (3,) float
        World position of the footprint centre, y at the object's bottom.
    yaw : float
        Radians, [-pi, pi).
    size : (3,) float
        ``(width, height, depth)`` in metres in the object's own frame.
    name : str
        Human-readable name from the source.
    parent : int or None
        Index (in ``Room.objects``) of the object this one stands on.
    extra : dict
        Source-specific provenance (str -> str or float).
    """

    asset_key: str
    category: str
    position: np.ndarray
    yaw: float
    size: np.ndarray
    name: str = ""
    parent: int | None = None
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        self.position = np.asarray(self.position, dtype=np.float64).reshape(3)
        self.size = np.asarray(self.size, dtype=np.float64).reshape(3)
        self.yaw = float(wrap_angle(self.yaw))

    def footprint(self) -> np.ndarray:
        """The ``(4, 2)`` (x, z) corners of the oriented footprint box."""
        return box_corners(self.position, self.yaw, self.size)


@dataclass
class Opening:
    """A door or a window: a fixed obstacle in the wall.

    Attributes
    ----------
    kind : str
        ``"door"`` or ``"window"``.
    position : (3,) float
        Centre of the opening's footprint, y at its bottom (sill height).
    yaw : float
        Orientation; its local +z is the opening's front.
    size : (3,) float
        ``(width, height, depth)``.
    name, asset_key : str
    """

    kind: str
    position: np.ndarray
    yaw: float
    size: np.ndarray
    name: str = ""
    asset_key: str = ""

    def __post_init__(self):
        if self.kind not in ("door", "window"):
            raise RoomError(f"opening kind must be 'door' or 'window', got {self.kind!r}")
        self.position = np.asarray(self.position, dtype=np.float64).reshape(3)
        self.size = np.asarray(self.size, dtype=np.float64).reshape(3)
        self.yaw = float(wrap_angle(self.yaw))

    def footprint(self) -> np.ndarray:
        """The ``(4, 2)`` (x, z) corners of the opening's footprint box."""
        return box_corners(self.position, self.yaw, self.size)


@dataclass
class Wall:
    """A wall segment: ``start``/``end`` (x, z), thickness and height, metres; ``centre``, for a round
    wall, its arc's centre line as ``(k, 2)`` (x, z) points from ``start`` to ``end`` (None: straight)."""

    start: np.ndarray
    end: np.ndarray
    thickness: float = 0.1
    height: float = 2.5
    centre: np.ndarray | None = None

    def __post_init__(self):
        self.start = np.asarray(self.start, dtype=np.float64).reshape(2)
        self.end = np.asarray(self.end, dtype=np.float64).reshape(2)
        if self.centre is not None:
            self.centre = np.asarray(self.centre, dtype=np.float64).reshape(-1, 2)

    def centre_line(self) -> np.ndarray:
        """``(k, 2)`` points of the wall's centre line: ``centre``, else start and end."""
        return self.centre if self.centre is not None else np.stack([self.start, self.end])


@dataclass
class Room:
    """A room: floor polygon, height, openings, walls and placed objects.

    Attributes
    ----------
    id : str
        Unique within its corpus (``source/file/room-index``).
    floor : (n, 2) float
        Positive-area (x, z) polygon.
    height : float
        Ceiling height, metres.
    room_type : str
        ``bedroom``, ``living room``... (lower case; ``""`` when unknown).
    source : str
        Corpus name (``sh3d-homes``, ``ithor``, ``robothor``, ``3d-front``).
    floor_y : float
        World height of the floor.
    doors, windows : list of Opening
    walls : list of Wall
    objects : list of PlacedObject
    """

    id: str
    floor: np.ndarray
    height: float = 2.5
    room_type: str = ""
    source: str = ""
    floor_y: float = 0.0
    doors: list = field(default_factory=list)
    windows: list = field(default_factory=list)
    walls: list = field(default_factory=list)
    objects: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        self.floor = normalise_polygon(self.floor, name=f"room {self.id!r} floor")
        height = float(self.height)
        if not (np.isfinite(height) and height > 0):
            raise RoomError(f"room {self.id!r}: expected a finite ceiling height > 0 m, found {self.height!r}")
        self.height = height
        crossing = floor_crossing(self.floor)
        if crossing is not None:
            raise RoomError(f"room {self.id!r} floor: the polygon crosses itself ({crossing}); expected its vertices "
                            "in order around the room")

    @property
    def area(self) -> float:
        """Floor area in square metres."""
        return shoelace_area(self.floor)

    def wall_segments(self) -> np.ndarray:
        """The floor polygon's edges as ``(n, 2, 2)`` (start, end) x (x, z)."""
        return np.stack([self.floor, np.roll(self.floor, -1, axis=0)], axis=1)
